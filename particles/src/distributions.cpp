// Truncated normal by inverse CDF. std::normal_distribution is not used because its algorithm
// (and so its output for a given engine state) differs between standard libraries; the Boost
// quantile is a deterministic function. Far-tail truncation (alpha > 0) is handled by working
// with the upper tail (complement) so precision is not lost near Phi = 1.
#include "particles/distributions.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <boost/math/distributions/normal.hpp>
#include <fmt/format.h>

namespace dem::particles {
namespace {

const boost::math::normal_distribution<double>& stdNormal() {
  static const boost::math::normal_distribution<double> n(0.0, 1.0);
  return n;
}

double phi(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi); }

}  // namespace

std::expected<void, std::string> TruncatedNormal::validate() const {
  if (!std::isfinite(mean) || !std::isfinite(sd) || !std::isfinite(lo) || !std::isfinite(hi))
    return std::unexpected("truncated normal: mean, sd, lo and hi must be finite");
  if (sd < 0.0) return std::unexpected(fmt::format("truncated normal: sd = {} must be >= 0", sd));
  if (sd == 0.0) {
    if (mean < lo || mean > hi)
      return std::unexpected(fmt::format("truncated normal: with sd = 0 the mean {} must lie in [lo, hi] = [{}, {}]",
                                         mean, lo, hi));
    return {};
  }
  if (!(lo < hi)) return std::unexpected(fmt::format("truncated normal: lo = {} must be < hi = {}", lo, hi));
  // Bounds more than 30 sd outside the mean on the same side leave no representable mass.
  if ((lo - mean) / sd > 30.0 || (hi - mean) / sd < -30.0)
    return std::unexpected(fmt::format("truncated normal: [lo, hi] = [{}, {}] lies more than 30 sd from the mean {}",
                                       lo, hi, mean));
  return {};
}

double TruncatedNormal::quantile(double p) const {
  if (sd == 0.0) return mean;
  const double alpha = (lo - mean) / sd, beta = (hi - mean) / sd;
  const auto& n = stdNormal();
  double z = 0.0;
  if (alpha > 0.0) {  // both bounds in the upper tail: use complements Q = 1 - Phi
    const double qa = boost::math::cdf(boost::math::complement(n, alpha));
    const double qb = boost::math::cdf(boost::math::complement(n, beta));
    z = boost::math::quantile(boost::math::complement(n, qa - p * (qa - qb)));
  } else {
    const double pa = boost::math::cdf(n, alpha), pb = boost::math::cdf(n, beta);
    z = boost::math::quantile(n, pa + p * (pb - pa));
  }
  return std::clamp(mean + sd * z, lo, hi);
}

double TruncatedNormal::sample(Rng& rng) const { return quantile(uniform01(rng)); }

double TruncatedNormal::truncatedMean() const {
  if (sd == 0.0) return mean;
  const double alpha = (lo - mean) / sd, beta = (hi - mean) / sd;
  const auto& n = stdNormal();
  const double z = boost::math::cdf(n, beta) - boost::math::cdf(n, alpha);
  return mean + sd * (phi(alpha) - phi(beta)) / z;
}

double TruncatedNormal::truncatedSd() const {
  if (sd == 0.0) return 0.0;
  const double alpha = (lo - mean) / sd, beta = (hi - mean) / sd;
  const auto& n = stdNormal();
  const double z = boost::math::cdf(n, beta) - boost::math::cdf(n, alpha);
  const double r = (phi(alpha) - phi(beta)) / z;
  const double var = 1.0 + (alpha * phi(alpha) - beta * phi(beta)) / z - r * r;
  return sd * std::sqrt(std::max(var, 0.0));
}

std::vector<double> TruncatedNormal::binMidpoints(int n) const {
  std::vector<double> out;
  for (int k = 0; k < n; ++k) out.push_back(quantile((k + 0.5) / n));
  return out;
}

TruncatedNormal truncatedAround(double mean, double sd, double k) {
  return TruncatedNormal{mean, sd, mean - k * sd, mean + k * sd};
}

std::expected<TruncatedNormal, std::string> VolumeSizeDistribution::cubeDistribution() const {
  if (!(minSize > 0.0) || !(maxSize >= minSize) || !std::isfinite(maxSize))
    return std::unexpected(fmt::format("size distribution: need 0 < minSize <= maxSize, got minSize = {} m, maxSize = {} m",
                                       minSize, maxSize));
  const double q0 = minSize * minSize * minSize, q1 = maxSize * maxSize * maxSize;
  TruncatedNormal t;
  t.lo = q0;
  t.hi = q1;
  t.mean = meanCube > 0.0 ? meanCube : 0.5 * (q0 + q1);
  t.sd = sdCube < 0.0 ? (q1 - q0) / 6.0 : sdCube;
  if (q0 == q1) t.sd = 0.0;
  if (auto ok = t.validate(); !ok) return std::unexpected("size distribution (q = size^3): " + ok.error());
  return t;
}

}  // namespace dem::particles
