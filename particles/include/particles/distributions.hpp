#pragma once
/// Size and shape distributions: a truncated normal (used for particle VOLUME, the paper's
/// method, section 4.1 "randomly generated according to the normal distribution of the volume",
/// and for the seeds' length-to-width ratio, Table 1 SD), sampled by inverse CDF with
/// Boost.Math's normal quantile, so a seed gives the same draws everywhere.
#include <expected>
#include <string>
#include <vector>

#include "particles/random.hpp"

namespace dem::particles {

/// Normal distribution N(mean, sd^2) truncated to [lo, hi] (units of the variable).
/// sd = 0 is allowed and gives the constant `mean` (which must lie in [lo, hi]).
struct TruncatedNormal {
  double mean = 1.0;  ///< mean of the parent (untruncated) normal
  double sd = 0.0;    ///< standard deviation of the parent normal (>= 0)
  double lo = 0.0;    ///< lower truncation bound (lo < hi unless sd = 0)
  double hi = 2.0;    ///< upper truncation bound

  /// Checks finite values, sd >= 0 and lo < hi (or lo <= mean <= hi when sd = 0); the message names the field.
  std::expected<void, std::string> validate() const;
  /// Inverse CDF of the truncated distribution at p in (0, 1):
  /// mean + sd * Phi^-1(Phi(alpha) + p (Phi(beta) - Phi(alpha))), alpha/beta = standardised bounds.
  double quantile(double p) const;
  /// One draw: quantile(uniform01(rng)) (exactly one engine call).
  double sample(Rng& rng) const;
  /// Mean of the truncated distribution (closed form).
  double truncatedMean() const;
  /// Standard deviation of the truncated distribution (closed form).
  double truncatedSd() const;
  /// Midpoints (by probability) of `n` equal-probability bins: quantile((k + 0.5) / n).
  std::vector<double> binMidpoints(int n) const;
};

/// A parent normal with mean `mean` and SD `sd`, truncated at mean +- k sd (k > 0), or the
/// constant `mean` when sd = 0.
TruncatedNormal truncatedAround(double mean, double sd, double k = 3.0);

/// What "size" of a soil particle means (the paper: "dimensions ranged from 2.4 to 3.0 mm").
enum class SizeMeasure {
  BoundingLength,           ///< largest extent of the sphere union along its principal axes (default)
  EquivalentDiameter        ///< diameter of the sphere of equal (union) volume, (6V/pi)^(1/3)
};

/// Particle size by a truncated normal distribution of VOLUME. For a shape of fixed proportions
/// V = k_shape * size^3, so the drawn variable is q = size^3 ~ N(mean, sd) truncated to
/// [minSize^3, maxSize^3] and each particle's volume is k_shape * q: within every shape the
/// volume is normally distributed, and every size stays within [minSize, maxSize].
/// Defaults (assumptions, the paper gives only the range 2.4-3.0 mm): mean q at the middle of
/// the q range, sd = (range of q) / 6, i.e. the range is +-3 sd.
struct VolumeSizeDistribution {
  double minSize = 2.4e-3;   ///< (unit: m)
  double maxSize = 3.0e-3;   ///< (unit: m)
  double meanCube = 0.0;     ///< mean of q = size^3 (unit: m^3); 0 = (min^3 + max^3) / 2
  double sdCube = -1.0;      ///< SD of q (unit: m^3); < 0 = (max^3 - min^3) / 6; 0 = all at mean
  SizeMeasure measure = SizeMeasure::BoundingLength;  ///< what "size" means

  /// The truncated normal of q = size^3 that these settings resolve to, or an error naming
  /// the field and its allowed range.
  std::expected<TruncatedNormal, std::string> cubeDistribution() const;
};

}  // namespace dem::particles
