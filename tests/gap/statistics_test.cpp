// Statistics: implausibility by hand, Latin hypercube strata, the bounded fit, quadratic surfaces.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "gap/statistics.hpp"
#include "gap/surrogate.hpp"

using namespace dem::gap;

TEST_CASE("implausibility: |sim - lab| / sqrt(sd_lab^2/n_lab + sd_sim^2/n_sim + disc^2), by hand", "[gap]") {
  // sigma^2 = 0.03^2/5 + 0.02^2/5 + 0.01^2 = 0.00018 + 0.00008 + 0.0001 = 0.00036, sigma = 0.018974
  const auto g = computeGap(0.25, 0.02, 5, 0.193, 0.03, 5, 0.01);
  CHECK(g.sigma == Approx(std::sqrt(0.00036)));
  CHECK(g.gap == Approx(0.057));
  CHECK(g.relative == Approx(0.057 / 0.193));
  CHECK(g.implausibility == Approx(0.057 / std::sqrt(0.00036)));
  CHECK(g.implausibility == Approx(3.0042).epsilon(1e-4));
  CHECK(g.standardised > 0.0);
  const auto h = computeGap(0.1, 0.0, 1, 0.2, 0.05, 4, 0.0);  // sigma = 0.025
  CHECK(h.standardised == Approx(-4.0));
  CHECK(h.implausibility == Approx(4.0));
  CHECK(std::isinf(computeGap(1.0, 0.0, 1, 0.0, 0.0, 1).implausibility));
  CHECK(computeGap(1.0, 0.0, 1, 1.0, 0.0, 1).implausibility == 0.0);
}

TEST_CASE("Latin hypercube: one point per stratum in every dimension, seeded", "[gap]") {
  const int n = 17, d = 4;
  auto a = latinHypercube(n, d, 42);
  auto b = latinHypercube(n, d, 42);
  auto c = latinHypercube(n, d, 43);
  CHECK(a == b);
  CHECK(a != c);
  for (int k = 0; k < d; ++k) {
    std::set<int> strata;
    for (const auto& p : a) {
      CHECK(p[static_cast<std::size_t>(k)] >= 0.0);
      CHECK(p[static_cast<std::size_t>(k)] < 1.0);
      strata.insert(static_cast<int>(std::floor(p[static_cast<std::size_t>(k)] * n)));
    }
    CHECK(static_cast<int>(strata.size()) == n);
  }
}

TEST_CASE("bounded least squares: interior optimum, optimum on a bound, budget kept", "[gap]") {
  int calls = 0;
  // Residuals of (x - 0.3, 2 (y - 0.7)): interior minimum at (0.3, 0.7).
  auto f = [&](const Eigen::VectorXd& x) {
    ++calls;
    Eigen::VectorXd r(2);
    r << x[0] - 0.3, 2.0 * (x[1] - 0.7);
    return r;
  };
  Eigen::VectorXd lo(2), hi(2);
  lo << 0.0, 0.0;
  hi << 1.0, 1.0;
  auto fit = boundedLeastSquares(f, lo, hi, 120, 2, 1);
  CHECK(fit.x[0] == Approx(0.3).margin(1e-4));
  CHECK(fit.x[1] == Approx(0.7).margin(1e-4));
  CHECK(fit.evaluations <= 120);
  CHECK(calls == fit.evaluations);
  // Unconstrained minimum at x = 2 lies outside [0, 1]: the fit ends at the bound.
  calls = 0;
  auto g = [&](const Eigen::VectorXd& x) {
    ++calls;
    Eigen::VectorXd r(1);
    r << x[0] - 2.0;
    return r;
  };
  Eigen::VectorXd l1(1), h1(1);
  l1 << 0.0;
  h1 << 1.0;
  auto fb = boundedLeastSquares(g, l1, h1, 40, 1, 1);
  CHECK(fb.x[0] == Approx(1.0).margin(1e-3));
  CHECK(fb.x[0] <= 1.0);
  CHECK(calls <= 40);
}

TEST_CASE("quadratic surface reproduces a quadratic exactly", "[gap]") {
  auto truth = [](double a, double b) { return 1.0 + 2.0 * a - b + 0.5 * a * a + 3.0 * a * b - 2.0 * b * b; };
  auto pts = latinHypercube(12, 2, 5);
  Eigen::MatrixXd x(12, 2);
  Eigen::VectorXd y(12);
  for (int i = 0; i < 12; ++i) {
    x(i, 0) = 10.0 + 5.0 * pts[static_cast<std::size_t>(i)][0];
    x(i, 1) = -1.0 + 2.0 * pts[static_cast<std::size_t>(i)][1];
    y[i] = truth(x(i, 0), x(i, 1));
  }
  QuadraticSurface s;
  Eigen::VectorXd lo(2), hi(2);
  lo << 10.0, -1.0;
  hi << 15.0, 1.0;
  s.fit(x, y, lo, hi);
  Eigen::VectorXd at(2);
  at << 12.3, 0.4;
  CHECK(s.predict(at) == Approx(truth(12.3, 0.4)).epsilon(1e-9));
  CHECK(QuadraticSurface::termCount(2) == 6);
}

TEST_CASE("quantile interpolates between order statistics", "[gap]") {
  CHECK(quantile({3.0, 1.0, 2.0, 4.0}, 0.5) == Approx(2.5));
  CHECK(quantile({1.0, 2.0, 3.0}, 0.0) == 1.0);
  CHECK(quantile({1.0, 2.0, 3.0}, 1.0) == 3.0);
}
