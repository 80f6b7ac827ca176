// Scenario tests against closed forms: free fall, sliding down an incline.
#include <catch2/catch.hpp>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

TEST_CASE("Free fall matches x0 + v0 t + g t^2 / 2", "[engine]") {
  WorldSettings s;
  s.timeStep = 1e-5;
  s.gravity = Vec3(0.3, -0.2, -9.81);
  World w(s);
  const MaterialId id = w.addMaterial(materialE("seed", 2.6e8, 0.3, 1100));
  const Vec3 x0(0.1, 0.2, 5.0), v0(1.0, 0.5, 2.0);
  const BodyIndex b = w.addSphere(x0, 0.003, id, v0);
  REQUIRE(w.advance(0.5));
  const double t = w.time();
  CHECK(t == Approx(0.5).epsilon(1e-12));
  const Vec3 expect = x0 + v0 * t + 0.5 * s.gravity * t * t;
  const Vec3 got = w.view().bodies.position[static_cast<std::size_t>(b)];
  CHECK((got - expect).norm() < 1e-10);
  const Vec3 vExpect = v0 + s.gravity * t;
  CHECK((w.view().bodies.velocity[static_cast<std::size_t>(b)] - vExpect).norm() < 1e-10);
}

namespace {

/// Sphere on a plane inclined by theta (gravity tilted instead of the plane, verify::sphereOnIncline)
/// with friction mu and rolling resistance muR of `model`; returns the measured downhill
/// acceleration of the centre between 0.02 s and 0.07 s.
double inclineAcceleration(double thetaDeg, double muR, RollingModel model, double mu = 0.9) {
  InteractionParams ip = interaction(0.3, mu, muR);
  ip.rolling = model;
  World w = verify::sphereOnIncline(thetaDeg, ip);
  REQUIRE(w.advance(0.02));
  const double v1 = w.view().bodies.velocity[0].x(), t1 = w.time();
  REQUIRE(w.advance(0.05));
  const double v2 = w.view().bodies.velocity[0].x(), t2 = w.time();
  return (v2 - v1) / (t2 - t1);
}

}  // namespace

// Sphere on a 45 deg incline with type A rolling accelerates at 5/7 g (sin - mu_r cos), mu_r = 0,
// 0.1, 0.3: covered by verify case rolling_incline.

TEST_CASE("Sphere slides at g (sin - mu cos) when friction cannot hold rolling", "[engine]") {
  // mu < 2/7 tan(theta): sliding with kinetic friction mu N (Coulomb limit).
  const double th = M_PI / 4.0, mu = 0.1;
  const double expect = 9.81 * (std::sin(th) - mu * std::cos(th));
  CHECK(inclineAcceleration(45.0, 0.0, RollingModel::None, mu) == Approx(expect).epsilon(0.01));
}
