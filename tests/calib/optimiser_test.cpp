// Optimiser on surfaces whose optimum is known in closed form: the data are exact values of a
// quadratic at a 3^k factorial, so the fitted surface is that quadratic.
#include "calib/design_generators.hpp"
#include "calib/optimiser.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>

using namespace dem::calib;

namespace {

ResponseSurface surfaceOf(int k, const std::function<double(const Eigen::VectorXd&)>& f,
                          ModelOrder order = ModelOrder::Quadratic) {
  std::vector<Factor> factors;
  for (int i = 0; i < k; ++i) factors.push_back(Factor{"x" + std::to_string(i), 10.0 * i, 10.0 * i + 4.0});
  auto d = fullFactorial3(factors);
  REQUIRE(d.has_value());
  Eigen::VectorXd y(d->runCount());
  for (int r = 0; r < d->runCount(); ++r) y(r) = f(d->coded.row(r).transpose());
  auto s = fitResponseSurface(*d, y, order);
  REQUIRE(s.has_value());
  return *s;
}

}  // namespace

TEST_CASE("Optimiser finds an interior maximum", "[model]") {
  auto f = [](const Eigen::VectorXd& x) {
    const double u = x(0) - 0.3, v = x(1) + 0.4, w = x(2) - 0.1;
    return 10.0 - u * u - 2.0 * v * v - 1.5 * w * w + 0.5 * u * v;
  };
  const auto s = surfaceOf(3, f);
  auto r = optimiseSurface(s, OptimisationOptions{});
  REQUIRE(r.has_value());
  CHECK(r->coded(0) == Approx(0.3).margin(1e-6));
  CHECK(r->coded(1) == Approx(-0.4).margin(1e-6));
  CHECK(r->coded(2) == Approx(0.1).margin(1e-6));
  CHECK(r->predicted == Approx(10.0).epsilon(1e-10));
  // Natural units: factor 1 spans 10..14, coded -0.4 -> 11.2.
  CHECK(r->natural(1) == Approx(11.2).margin(1e-5));
  CHECK(r->desirability == Approx(1.0));
}

TEST_CASE("Optimiser: maximum outside the box lands on the right corner or edge", "[model]") {
  // Corner: increasing in x0, decreasing in x1 everywhere in the cube.
  {
    const auto s = surfaceOf(2, [](const Eigen::VectorXd& x) { return 5.0 + 2.0 * x(0) - x(1) - 0.5 * x(0) * x(0); });
    auto r = optimiseSurface(s, OptimisationOptions{});
    REQUIRE(r.has_value());
    CHECK(r->coded(0) == Approx(1.0).margin(1e-9));
    CHECK(r->coded(1) == Approx(-1.0).margin(1e-9));
    CHECK(r->predicted == Approx(7.5));
  }
  // Edge: unconstrained maximum at (2, 0.2); in the cube x0 = 1, x1 = 0.2 (separable).
  {
    const auto s = surfaceOf(2, [](const Eigen::VectorXd& x) {
      return -(x(0) - 2.0) * (x(0) - 2.0) - (x(1) - 0.2) * (x(1) - 0.2);
    });
    auto r = optimiseSurface(s, OptimisationOptions{});
    REQUIRE(r.has_value());
    CHECK(r->coded(0) == Approx(1.0).margin(1e-9));
    CHECK(r->coded(1) == Approx(0.2).margin(1e-7));
    CHECK(r->predicted == Approx(-1.0).epsilon(1e-9));
  }
  // Minimise a saddle: y = x0^2 - x1^2 has minima at (0, +-1), value -1.
  {
    const auto s = surfaceOf(2, [](const Eigen::VectorXd& x) { return x(0) * x(0) - x(1) * x(1); });
    OptimisationOptions o;
    o.goal = OptimisationGoal::Minimise;
    auto r = optimiseSurface(s, o);
    REQUIRE(r.has_value());
    CHECK(r->predicted == Approx(-1.0).epsilon(1e-9));
    CHECK(std::abs(r->coded(1)) == Approx(1.0).margin(1e-9));
    CHECK(r->coded(0) == Approx(0.0).margin(1e-7));
  }
  // Sphere region: linear y = x0 + x1 on |x| <= sqrt(2) peaks at (1, 1); on a radius-1 sphere at
  // (1, 1)/sqrt(2).
  {
    const auto s = surfaceOf(2, [](const Eigen::VectorXd& x) { return x(0) + x(1); }, ModelOrder::Linear);
    OptimisationOptions o;
    o.region = OptimisationRegion::Sphere;
    o.sphereRadius = 1.0;
    auto r = optimiseSurface(s, o);
    REQUIRE(r.has_value());
    CHECK(r->coded(0) == Approx(1.0 / std::sqrt(2.0)).margin(1e-7));
    CHECK(r->coded(1) == Approx(1.0 / std::sqrt(2.0)).margin(1e-7));
  }
}

TEST_CASE("Optimiser: target hits T and an unreachable target gives the nearest extreme", "[model]") {
  const auto s = surfaceOf(2, [](const Eigen::VectorXd& x) { return 40.0 + 2.0 * x(0) + x(1) - x(0) * x(0); });
  OptimisationOptions o;
  o.goal = OptimisationGoal::Target;
  o.target = 41.3;
  auto r = optimiseSurface(s, o);
  REQUIRE(r.has_value());
  CHECK(r->predicted == Approx(41.3).margin(1e-8));
  CHECK(r->desirability == Approx(1.0).margin(1e-6));
  // Maximum in the cube is 42 at (1, 1); a target of 45 returns that point.
  o.target = 45.0;
  auto high = optimiseSurface(s, o);
  REQUIRE(high.has_value());
  CHECK(high->predicted == Approx(42.0).epsilon(1e-9));
  CHECK_FALSE(optimiseSurface(s, OptimisationOptions{OptimisationGoal::Target, std::nan(""), OptimisationRegion::Cube,
                                                     0.0, 1.0, 500, 1e-12}).has_value());
}

TEST_CASE("Derringer-Suich desirability: closed forms", "[model]") {
  CHECK(desirability(5.0, OptimisationGoal::Maximise, 0.0, 10.0, 0.0) == Approx(0.5));
  CHECK(desirability(5.0, OptimisationGoal::Maximise, 0.0, 10.0, 0.0, 2.0) == Approx(0.25));
  CHECK(desirability(12.0, OptimisationGoal::Maximise, 0.0, 10.0, 0.0) == 1.0);
  CHECK(desirability(2.0, OptimisationGoal::Minimise, 0.0, 10.0, 0.0) == Approx(0.8));
  CHECK(desirability(4.0, OptimisationGoal::Target, 0.0, 10.0, 8.0) == Approx(0.5));
  CHECK(desirability(9.0, OptimisationGoal::Target, 0.0, 10.0, 8.0) == Approx(0.5));
  CHECK(desirability(8.0, OptimisationGoal::Target, 0.0, 10.0, 8.0) == Approx(1.0));
  CHECK(desirability(-1.0, OptimisationGoal::Target, 0.0, 10.0, 8.0) == 0.0);
}
