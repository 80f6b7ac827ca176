// Single-factor sweep matching (paper section 4.2): a level matches when its simulated mean lies
// in the lab band; the crossing level interpolates linearly between the two bracketing levels
// where (sim - lab) changes sign.
#include "calib/sweep_matching.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace dem::calib {

std::expected<SweepMatch, std::string> matchSweep(const std::vector<SweepLevel>& levels, const LabBand& lab) {
  if (levels.empty()) return std::unexpected(std::string("sweep matching: no levels"));
  if (!std::isfinite(lab.mean) || !(lab.band >= 0.0) || !std::isfinite(lab.band)) {
    return std::unexpected(fmt::format("sweep matching: lab mean must be finite and band >= 0 (got {}, {})", lab.mean,
                                       lab.band));
  }
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (!std::isfinite(levels[i].level) || !std::isfinite(levels[i].simMean) || !(levels[i].simSd >= 0.0)) {
      return std::unexpected(fmt::format("sweep matching: level {} needs finite level and mean and SD >= 0", i + 1));
    }
  }
  SweepMatch m;
  double closest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const double d = levels[i].simMean - lab.mean;
    const bool in = std::abs(d) <= lab.band;
    m.inside.push_back(in);
    if (in) m.matchingLevels.push_back(levels[i].level);
    if (std::abs(d) < closest) {
      closest = std::abs(d);
      m.closestIndex = static_cast<int>(i);
      m.closestLevel = levels[i].level;
    }
  }
  for (std::size_t i = 0; i + 1 < levels.size(); ++i) {
    const double d0 = levels[i].simMean - lab.mean;
    const double d1 = levels[i + 1].simMean - lab.mean;
    if (d0 == 0.0) {
      m.crossings.push_back(levels[i].level);
    } else if (d0 * d1 < 0.0) {
      const double t = d0 / (d0 - d1);
      m.crossings.push_back(levels[i].level + t * (levels[i + 1].level - levels[i].level));
    }
  }
  if (levels.back().simMean == lab.mean) m.crossings.push_back(levels.back().level);
  if (!m.crossings.empty()) m.crossingLevel = m.crossings.front();
  return m;
}

}  // namespace dem::calib
