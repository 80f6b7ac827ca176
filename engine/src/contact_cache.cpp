#include "contact_cache.hpp"

namespace dem {

void PairList::buildIndex(std::size_t sphereCount) {
  owner.clear();
  sphereCut.clear();
  pairCut.clear();
  partialSlot.clear();
  ownerRanges = 0;
  rowStart.assign(sphereCount + 1, 0);
  colStart.assign(sphereCount + 1, 0);
  for (std::size_t k = 0; k < first.size(); ++k) {
    ++rowStart[static_cast<std::size_t>(first[k]) + 1];
    ++colStart[static_cast<std::size_t>(second[k]) + 1];
  }
  for (std::size_t s = 0; s < sphereCount; ++s) {
    rowStart[s + 1] += rowStart[s];
    colStart[s + 1] += colStart[s];
  }
  colPair.resize(first.size());
  std::vector<std::int32_t> fill(colStart.begin(), colStart.end() - 1);
  for (std::size_t k = 0; k < second.size(); ++k) {
    colPair[static_cast<std::size_t>(fill[static_cast<std::size_t>(second[k])]++)] = static_cast<std::int32_t>(k);
  }
}

void transferHistory(const PairList& oldList, const PairHistory& oldHist, const PairList& newList, PairHistory& newHist) {
  newHist.reset(newList.size(), !oldHist.rolling.empty(), !oldHist.jkrRadius.empty());
  std::size_t a = 0;
  const std::size_t na = oldList.size();
  for (std::size_t b = 0; b < newList.size() && a < na; ++b) {
    const PairKey kb{newList.first[b], newList.second[b]};
    while (a < na && PairKey{oldList.first[a], oldList.second[a]} < kb) ++a;
    if (a < na && PairKey{oldList.first[a], oldList.second[a]} == kb) {
      newHist.xi[b] = oldHist.xi[a];
      if (!oldHist.rolling.empty()) newHist.rolling[b] = oldHist.rolling[a];
      if (!oldHist.jkrRadius.empty()) newHist.jkrRadius[b] = oldHist.jkrRadius[a];
      newHist.state[b] = oldHist.state[a];
    }
  }
}

void transferWallHistory(const WallPairList& oldList, const std::vector<WallHistory>& oldHist,
                         const WallPairList& newList, std::vector<WallHistory>& newHist) {
  newHist.assign(newList.size(), WallHistory{});
  std::size_t a = 0;
  const std::size_t na = oldList.size();
  auto less = [](SphereIndex s1, WallIndex w1, SphereIndex s2, WallIndex w2) { return s1 != s2 ? s1 < s2 : w1 < w2; };
  for (std::size_t b = 0; b < newList.size() && a < na; ++b) {
    while (a < na && less(oldList.sphere[a], oldList.wall[a], newList.sphere[b], newList.wall[b])) ++a;
    if (a < na && oldList.sphere[a] == newList.sphere[b] && oldList.wall[a] == newList.wall[b]) newHist[b] = oldHist[a];
  }
}

}  // namespace dem
