#pragma once
/// The paper's single-factor calibration (section 4.2): sweep one parameter over levels,
/// compare the simulated mean at each level with the lab measurement's error band, and pick
/// the level(s) inside it; also the level where the simulated curve crosses the lab mean,
/// by linear interpolation between the two bracketing levels.
#include <expected>
#include <optional>
#include <string>
#include <vector>

namespace dem::calib {

/// One level of a sweep with its simulated statistics.
struct SweepLevel {
  double level = 0.0;    ///< the swept parameter's value (unit: the parameter's)
  double simMean = 0.0;  ///< mean simulated response at this level (unit: the response's)
  double simSd = 0.0;    ///< standard deviation over replicates (unit: the response's)
};

/// The lab target: mean and half-width of its error band.
struct LabBand {
  double mean = 0.0;  ///< measured mean (unit: the response's)
  double band = 0.0;  ///< half-width of the band (e.g. one SD) (unit: the response's, >= 0)
};

/// Result of matching a sweep against the lab band.
struct SweepMatch {
  std::vector<bool> inside;             ///< per level: |simMean - lab mean| <= band
  std::vector<double> matchingLevels;   ///< levels inside the band, in sweep order
  std::vector<double> crossings;        ///< every interpolated level where sim = lab mean
  std::optional<double> crossingLevel;  ///< the first crossing (sweep order), if any
  int closestIndex = -1;                ///< level with the smallest |simMean - lab mean|
  double closestLevel = 0.0;            ///< its value (unit: the parameter's)
};

/// Matches a sweep (>= 1 level, levels in sweep order, usually increasing) to a lab band.
/// A level exactly at the mean counts as a crossing; two equal consecutive simulated means at the
/// lab mean give the first of the two levels.
std::expected<SweepMatch, std::string> matchSweep(const std::vector<SweepLevel>& levels, const LabBand& lab);

}  // namespace dem::calib
