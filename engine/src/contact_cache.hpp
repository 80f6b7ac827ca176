#pragma once
/// Sphere-sphere neighbour pairs with their contact history (style.md 3: history keyed by
/// PairKey, double-buffered). The pair list is sorted by (i, j) with i < j; the history array is
/// aligned with it. After a neighbour rebuild, transferHistory() walks the old and new sorted lists
/// once (O(N), no hashing) so tangential/rolling/JKR state survives rebuilds.
#include <cstdint>
#include <vector>

#include "dem/types.hpp"
#include "models/contact_types.hpp"

namespace dem {

/// Unique key of a sphere pair (i < j).
struct PairKey {
  SphereIndex i = 0;
  SphereIndex j = 0;
  friend bool operator<(const PairKey& a, const PairKey& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; }
  friend bool operator==(const PairKey& a, const PairKey& b) = default;
};

/// Neighbour pair list in CSR form plus its reverse index.
struct PairList {
  std::vector<SphereIndex> first;     ///< i of pair k
  std::vector<SphereIndex> second;    ///< j of pair k (> i)
  std::vector<std::int32_t> rowStart; ///< pairs of sphere s as i: [rowStart[s], rowStart[s+1])
  std::vector<std::int32_t> colStart; ///< pairs of sphere s as j: colPair[colStart[s] .. colStart[s+1])
  std::vector<std::int32_t> colPair;  ///< ascending pair indices
  /// Owner of each sphere when the list is cut into `ownerRanges` contiguous ranges of pairs
  /// (computeContactForces): the range that holds every pair of the sphere, -1 = a boundary
  /// sphere with pairs in several ranges. Computed on first use; buildIndex() clears it.
  std::vector<std::int16_t> owner;
  int ownerRanges = 0;
  std::size_t size() const { return first.size(); }
  void buildIndex(std::size_t sphereCount);
};

/// Sphere-wall candidate list: sorted by (sphere, wall).
struct WallPairList {
  std::vector<SphereIndex> sphere;
  std::vector<WallIndex> wall;
  std::vector<std::int32_t> rowStart;  ///< entries of sphere s: [rowStart[s], rowStart[s+1])
  std::size_t size() const { return sphere.size(); }
};

/// Up to cMaxWallFeatures simultaneous contact features of one sphere with one wall (faces of a
/// container box, mesh patches), each with its own history.
constexpr int cMaxWallFeatures = 3;
struct WallSlot {
  models::ContactHistory history;
  Vec3 normal = Vec3::Zero();   ///< last normal (matches mesh patches between steps)
  std::int32_t feature = -1;    ///< feature id (face index, -2 = mesh patch), -1 = empty
};
struct WallHistory {
  WallSlot slot[cMaxWallFeatures];
};

/// Copies history of pairs present in both lists from `oldHist` into `newHist` (new list order).
void transferHistory(const PairList& oldList, const std::vector<models::ContactHistory>& oldHist,
                     const PairList& newList, std::vector<models::ContactHistory>& newHist);
void transferWallHistory(const WallPairList& oldList, const std::vector<WallHistory>& oldHist,
                         const WallPairList& newList, std::vector<WallHistory>& newHist);

}  // namespace dem
