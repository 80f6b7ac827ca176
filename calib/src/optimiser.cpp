// Multi-start projected-gradient optimisation of a response surface (see optimiser.hpp for the
// choice of objectives). Each local search: projected gradient with Armijo backtracking
// (Bertsekas, Nonlinear Programming, 2.3), then a few projected Newton steps on the free
// coordinates to finish an interior or face optimum to machine precision; a Newton step is
// kept only if it lowers the objective, so it can never make a result worse.
#include "calib/optimiser.hpp"

#include <Eigen/LU>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace dem::calib {

double desirability(double y, OptimisationGoal goal, double low, double high, double target, double s) {
  auto clamp01 = [](double v) { return std::clamp(v, 0.0, 1.0); };
  if (!(high > low)) return y == target || goal != OptimisationGoal::Target ? 1.0 : 0.0;
  switch (goal) {
    case OptimisationGoal::Maximise: return std::pow(clamp01((y - low) / (high - low)), s);
    case OptimisationGoal::Minimise: return std::pow(clamp01((high - y) / (high - low)), s);
    case OptimisationGoal::Target:
      if (y <= target) return target > low ? std::pow(clamp01((y - low) / (target - low)), s) : (y == target ? 1.0 : 0.0);
      return high > target ? std::pow(clamp01((high - y) / (high - target)), s) : 0.0;
  }
  return 0.0;
}

namespace {

struct Problem {
  const ResponseSurface& surface;
  OptimisationGoal goal;
  double target;
  bool sphere;
  double radius;

  double value(const Eigen::VectorXd& x) const {
    const double y = surface.predict(x);
    switch (goal) {
      case OptimisationGoal::Maximise: return -y;
      case OptimisationGoal::Minimise: return y;
      case OptimisationGoal::Target: return (y - target) * (y - target);
    }
    return y;
  }
  Eigen::VectorXd gradient(const Eigen::VectorXd& x) const {
    const Eigen::VectorXd g = surface.gradient(x);
    switch (goal) {
      case OptimisationGoal::Maximise: return -g;
      case OptimisationGoal::Minimise: return g;
      case OptimisationGoal::Target: return 2.0 * (surface.predict(x) - target) * g;
    }
    return g;
  }
  Eigen::VectorXd project(const Eigen::VectorXd& x) const {
    if (sphere) {
      const double r = x.norm();
      return r > radius ? Eigen::VectorXd(x * (radius / r)) : x;
    }
    return x.cwiseMax(-1.0).cwiseMin(1.0);
  }
  // Hessian by central differences of the analytic gradient (exact for quadratics up to rounding).
  Eigen::MatrixXd hessian(const Eigen::VectorXd& x) const {
    const Eigen::Index k = x.size();
    Eigen::MatrixXd h(k, k);
    const double eps = 1e-4;
    for (Eigen::Index i = 0; i < k; ++i) {
      Eigen::VectorXd a = x;
      Eigen::VectorXd b = x;
      a(i) += eps;
      b(i) -= eps;
      h.col(i) = (gradient(a) - gradient(b)) / (2.0 * eps);
    }
    return 0.5 * (h + h.transpose());
  }
};

Eigen::VectorXd localSearch(const Problem& pb, Eigen::VectorXd x, int maxIterations, double tolerance) {
  x = pb.project(x);
  double f = pb.value(x);
  double step = 1.0;
  for (int it = 0; it < maxIterations; ++it) {
    const Eigen::VectorXd g = pb.gradient(x);
    step = std::min(1.0, step * 2.0);
    Eigen::VectorXd xn;
    double fn = f;
    bool accepted = false;
    while (step > 1e-14) {
      xn = pb.project(x - step * g);
      fn = pb.value(xn);
      if (fn <= f - 1e-4 * g.dot(x - xn)) {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) break;
    const double change = f - fn;
    const double move = (xn - x).norm();
    x = xn;
    f = fn;
    if (change <= tolerance * (1.0 + std::abs(f)) && move < 1e-10) break;
  }
  // Projected Newton polish on the coordinates not held at a bound (cube) / full space (sphere,
  // interior only).
  for (int it = 0; it < 20; ++it) {
    const Eigen::VectorXd g = pb.gradient(x);
    const Eigen::Index k = x.size();
    std::vector<Eigen::Index> freeIdx;
    for (Eigen::Index i = 0; i < k; ++i) {
      const bool atLow = !pb.sphere && x(i) <= -1.0 + 1e-12 && g(i) > 0.0;
      const bool atHigh = !pb.sphere && x(i) >= 1.0 - 1e-12 && g(i) < 0.0;
      if (!atLow && !atHigh) freeIdx.push_back(i);
    }
    if (freeIdx.empty()) break;
    if (pb.sphere && x.norm() >= pb.radius - 1e-12) break;
    const Eigen::MatrixXd h = pb.hessian(x);
    const auto m = static_cast<Eigen::Index>(freeIdx.size());
    Eigen::MatrixXd hf(m, m);
    Eigen::VectorXd gf(m);
    for (Eigen::Index a = 0; a < m; ++a) {
      gf(a) = g(freeIdx[static_cast<std::size_t>(a)]);
      for (Eigen::Index b = 0; b < m; ++b) hf(a, b) = h(freeIdx[static_cast<std::size_t>(a)], freeIdx[static_cast<std::size_t>(b)]);
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(hf);
    if (!lu.isInvertible()) break;
    const Eigen::VectorXd d = lu.solve(gf);
    Eigen::VectorXd xn = x;
    for (Eigen::Index a = 0; a < m; ++a) xn(freeIdx[static_cast<std::size_t>(a)]) -= d(a);
    xn = pb.project(xn);
    const double fn = pb.value(xn);
    if (!(fn < pb.value(x))) break;
    x = xn;
  }
  return x;
}

}  // namespace

std::expected<OptimisationResult, std::string> optimiseSurface(const ResponseSurface& surface,
                                                               const OptimisationOptions& options) {
  const auto k = static_cast<Eigen::Index>(surface.factors.size());
  if (k == 0 || surface.coefficients.size() != static_cast<Eigen::Index>(surface.terms.size())) {
    return std::unexpected(std::string("optimise: the surface is not fitted"));
  }
  if (!(options.weight > 0.0)) return std::unexpected(fmt::format("optimise: weight must be > 0, got {}", options.weight));
  if (options.maxIterations < 1) {
    return std::unexpected(fmt::format("optimise: maxIterations must be >= 1, got {}", options.maxIterations));
  }
  if (options.goal == OptimisationGoal::Target && !std::isfinite(options.target)) {
    return std::unexpected(std::string("optimise: target must be finite"));
  }
  double radius = options.sphereRadius;
  const bool sphere = options.region == OptimisationRegion::Sphere;
  if (sphere && radius <= 0.0) {
    for (Eigen::Index i = 0; i < surface.coded.rows(); ++i) radius = std::max(radius, surface.coded.row(i).norm());
    if (!(radius > 0.0)) return std::unexpected(std::string("optimise: sphere radius from the design points is 0"));
  }
  const Problem pb{surface, options.goal, options.target, sphere, radius};

  // Deterministic starts: a grid, the design points, the stationary point.
  std::vector<Eigen::VectorXd> starts;
  const bool threeLevel = k <= 8;
  const int levels = threeLevel ? 3 : 2;
  Eigen::Index gridSize = 1;
  for (Eigen::Index i = 0; i < k; ++i) gridSize *= levels;
  for (Eigen::Index r = 0; r < gridSize; ++r) {
    Eigen::VectorXd x(k);
    Eigen::Index rest = r;
    for (Eigen::Index i = 0; i < k; ++i) {
      x(i) = threeLevel ? static_cast<double>(rest % 3) - 1.0 : (rest % 2 == 0 ? -1.0 : 1.0);
      rest /= levels;
    }
    starts.push_back(x);
  }
  for (Eigen::Index i = 0; i < surface.coded.rows(); ++i) starts.push_back(surface.coded.row(i).transpose());
  {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(k);
    const Eigen::VectorXd g0 = surface.gradient(zero);
    Eigen::MatrixXd h(k, k);
    for (Eigen::Index i = 0; i < k; ++i) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(k);
      e(i) = 1.0;
      h.col(i) = surface.gradient(e) - g0;  // exact for a quadratic surface
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(h);
    if (lu.isInvertible()) starts.push_back(-lu.solve(g0));
  }

  std::vector<std::pair<Eigen::VectorXd, double>> results;
  for (const auto& s : starts) {
    Eigen::VectorXd x = localSearch(pb, s, options.maxIterations, options.tolerance);
    results.emplace_back(x, pb.value(x));
  }
  double best = std::numeric_limits<double>::infinity();
  for (const auto& r : results) best = std::min(best, r.second);
  const double scale = options.goal == OptimisationGoal::Target ? 1e-12 * (1.0 + options.target * options.target)
                                                                : 1e-10 * (1.0 + std::abs(best));
  const Eigen::VectorXd* chosen = nullptr;
  for (const auto& r : results) {
    if (r.second <= best + scale && (chosen == nullptr || r.first.norm() < chosen->norm() - 1e-12)) chosen = &r.first;
  }
  OptimisationResult out;
  out.coded = *chosen;
  out.natural.resize(k);
  for (Eigen::Index i = 0; i < k; ++i) out.natural(i) = surface.factors[static_cast<std::size_t>(i)].toNatural(out.coded(i));
  out.predicted = surface.predict(out.coded);
  out.desirability = desirability(out.predicted, options.goal, surface.response.minCoeff(), surface.response.maxCoeff(),
                                  options.target, options.weight);
  out.starts = static_cast<int>(starts.size());
  return out;
}

}  // namespace dem::calib
