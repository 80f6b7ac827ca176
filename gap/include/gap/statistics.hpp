#pragma once
/// Statistics the diagnosis is built from: the standardised gap (history matching's
/// implausibility, Craig et al. 1997; with Kennedy and O'Hagan's 2001 model discrepancy term),
/// seeded Latin hypercube designs, and a bounded least-squares fit.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace dem::gap {

/// The gap of one quantity.
struct GapValue {
  double sim = 0.0;       ///< simulated mean (unit: quantity)
  double lab = 0.0;       ///< lab mean (unit: quantity)
  double gap = 0.0;       ///< sim - lab (unit: quantity)
  double relative = 0.0;  ///< (sim - lab) / |lab| (unit: 1); 0 when lab is 0
  double sigma = 0.0;     ///< combined uncertainty sqrt(sdLab^2/nLab + sdSim^2/nSim + sdDisc^2) (unit: quantity)
  double implausibility = 0.0;  ///< |sim - lab| / sigma (unit: 1)
  double standardised = 0.0;    ///< (sim - lab) / sigma, signed (unit: 1)
};

/// I = |sim - lab| / sqrt(sdLab^2/nLab + sdSim^2/nSim + sdDisc^2). n < 1 counts as 1; a zero
/// sigma gives +inf for a nonzero gap and 0 for none.
GapValue computeGap(double simMean, double simSd, int simN, double labMean, double labSd, int labN,
                    double discrepancySd = 0.0);

/// A Latin hypercube of n points in [0, 1]^dims (McKay et al. 1979): each dimension split into
/// n strata, one point per stratum, strata permuted independently; seeded, deterministic.
std::vector<std::vector<double>> latinHypercube(int n, int dims, std::uint64_t seed);

/// Result of boundedLeastSquares().
struct BoundedFit {
  Eigen::VectorXd x;   ///< best point found, inside [lo, hi]
  double cost = 0.0;   ///< sum of squared residuals there
  int evaluations = 0; ///< residual evaluations used (never more than the budget)
};

/// Minimises sum r(x)^2 over the box [lo, hi] with Levenberg-Marquardt (Eigen's
/// unsupported/NonLinearOptimization, forward-difference Jacobian) on the bounded transform
/// x = lo + (hi - lo) (1 + sin u) / 2 (the MINUIT transform), multi-started from `starts`
/// points (the box centre first, then a seeded Latin hypercube), within `budget` residual
/// evaluations in all. `residuals` returns a vector of fixed length.
BoundedFit boundedLeastSquares(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& residuals,
                               const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int budget, int starts,
                               std::uint64_t seed, const Eigen::VectorXd* start = nullptr);

/// The q-quantile (0..1) of values by linear interpolation between order statistics.
double quantile(std::vector<double> values, double q);

}  // namespace dem::gap
