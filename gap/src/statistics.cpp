// Implausibility, Latin hypercubes and the bounded least-squares fit.
//
// The fit runs Eigen's MINPACK-derived Levenberg-Marquardt (More 1978) on the MINUIT bounded
// transform x = lo + (hi - lo)(1 + sin u)/2, so that every trial point lies inside the prior box
// and no clamping breaks the Jacobian. The evaluation budget is counted in the residual wrapper,
// which also keeps the best point seen: Levenberg-Marquardt may stop on its own budget check
// slightly after the count is spent, and the wrapper then answers without calling the
// simulator, so the caller's budget is never exceeded.
#include "gap/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

namespace dem::gap {

GapValue computeGap(double simMean, double simSd, int simN, double labMean, double labSd, int labN,
                    double discrepancySd) {
  GapValue g;
  g.sim = simMean;
  g.lab = labMean;
  g.gap = simMean - labMean;
  g.relative = labMean != 0.0 ? g.gap / std::abs(labMean) : 0.0;
  const double nl = std::max(1, labN), ns = std::max(1, simN);
  g.sigma = std::sqrt(labSd * labSd / nl + simSd * simSd / ns + discrepancySd * discrepancySd);
  if (g.sigma > 0.0) {
    g.standardised = g.gap / g.sigma;
  } else {
    g.standardised = g.gap == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), g.gap);
  }
  g.implausibility = std::abs(g.standardised);
  return g;
}

std::vector<std::vector<double>> latinHypercube(int n, int dims, std::uint64_t seed) {
  std::vector<std::vector<double>> pts(static_cast<std::size_t>(std::max(0, n)),
                                       std::vector<double>(static_cast<std::size_t>(std::max(0, dims))));
  if (n <= 0 || dims <= 0) return pts;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (int d = 0; d < dims; ++d) {
    std::iota(perm.begin(), perm.end(), 0);
    // Fisher-Yates with our own draws: std::shuffle's use of the engine is unspecified across
    // library versions, and designs must be the same bits everywhere.
    for (int i = n - 1; i > 0; --i) {
      const int j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
      std::swap(perm[static_cast<std::size_t>(i)], perm[static_cast<std::size_t>(j)]);
    }
    for (int i = 0; i < n; ++i)
      pts[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)] =
          (perm[static_cast<std::size_t>(i)] + u01(rng)) / static_cast<double>(n);
  }
  return pts;
}

namespace {

struct Wrapper {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;

  const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>* f = nullptr;
  Eigen::VectorXd lo, hi;
  int m = 0;              // residuals (padded to >= n)
  int* used = nullptr;    // evaluations so far (shared over starts)
  int budget = 0;
  Eigen::VectorXd* bestX = nullptr;
  double* bestCost = nullptr;
  mutable Eigen::VectorXd last;

  int inputs() const { return static_cast<int>(lo.size()); }
  int values() const { return m; }
  Eigen::VectorXd toX(const Eigen::VectorXd& u) const {
    return lo.array() + (hi - lo).array() * (1.0 + u.array().sin()) * 0.5;
  }
  int operator()(const Eigen::VectorXd& u, Eigen::VectorXd& fvec) const {
    if (*used >= budget) {
      fvec = last.size() == m ? last : Eigen::VectorXd::Zero(m);
      return -1;
    }
    ++*used;
    const Eigen::VectorXd x = toX(u);
    const Eigen::VectorXd r = (*f)(x);
    fvec = Eigen::VectorXd::Zero(m);
    fvec.head(r.size()) = r;
    for (int i = 0; i < m; ++i)
      if (!std::isfinite(fvec[i])) fvec[i] = 1e6;
    last = fvec;
    const double c = fvec.squaredNorm();
    if (c < *bestCost) {
      *bestCost = c;
      *bestX = x;
    }
    return 0;
  }
};

}  // namespace

BoundedFit boundedLeastSquares(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& residuals,
                               const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int budget, int starts,
                               std::uint64_t seed, const Eigen::VectorXd* start) {
  BoundedFit out;
  const int n = static_cast<int>(lo.size());
  out.x = (lo + hi) * 0.5;
  out.cost = std::numeric_limits<double>::infinity();
  if (budget <= 0) return out;
  if (n == 0) {
    const Eigen::VectorXd r = residuals(out.x);
    out.cost = r.squaredNorm();
    out.evaluations = 1;
    return out;
  }
  int used = 0;
  Eigen::VectorXd bestX = out.x;
  double bestCost = std::numeric_limits<double>::infinity();
  // Probe once to learn the residual count.
  const int m0 = static_cast<int>(residuals(out.x).size());
  used = 1;
  starts = std::max(1, starts);
  auto design = latinHypercube(starts, n, seed);
  for (int s = 0; s < starts && used < budget; ++s) {
    Eigen::VectorXd x0(n);
    for (int d = 0; d < n; ++d) {
      double u = s == 0 ? 0.5 : design[static_cast<std::size_t>(s)][static_cast<std::size_t>(d)];
      if (s == 0 && start) u = ((*start)[d] - lo[d]) / (hi[d] - lo[d]);
      x0[d] = lo[d] + (hi[d] - lo[d]) * std::clamp(u, 0.0, 1.0);
    }
    Wrapper w;
    w.f = &residuals;
    w.lo = lo;
    w.hi = hi;
    w.m = std::max(m0, n);
    w.used = &used;
    // Each start gets an equal share of what is left, the last one the rest.
    w.budget = used + (budget - used) / (starts - s);
    w.bestX = &bestX;
    w.bestCost = &bestCost;
    Eigen::VectorXd u(n);
    for (int d = 0; d < n; ++d) {
      const double t = std::clamp(2.0 * (x0[d] - lo[d]) / (hi[d] - lo[d]) - 1.0, -1.0, 1.0);
      u[d] = std::asin(t);
    }
    Eigen::NumericalDiff<Wrapper> nd(w, 1e-6);
    Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Wrapper>, double> lm(nd);
    lm.parameters.maxfev = std::max(1, w.budget - used);
    lm.parameters.xtol = 1e-8;
    lm.parameters.ftol = 1e-10;
    lm.minimize(u);
  }
  out.x = bestX;
  out.cost = bestCost;
  out.evaluations = used;
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  const double f = pos - static_cast<double>(i);
  return v[i] * (1.0 - f) + v[j] * f;
}

}  // namespace dem::gap
