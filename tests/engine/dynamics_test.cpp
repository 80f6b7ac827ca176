// Clump dynamics, energy bookkeeping, rolling resistance scenarios.
#include <catch2/catch.hpp>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

TEST_CASE("A spinning asymmetric clump follows Euler's equations and conserves |L| and energy", "[engine]") {
  const Vec3 omega0(20.0, 3.0, -7.0);
  World w = verify::spinningClump(omega0);
  const BodyIndex b = 0;
  const Vec3 I = w.bodyInertia(b);
  REQUIRE((I.x() < I.y() && I.y() < I.z()));
  const Quat q0 = w.view().bodies.orientation[0];
  const Vec3 wb0 = q0.conjugate() * omega0;
  const double e0 = w.energy().rotational;
  const Vec3 L0 = w.bodyAngularMomentum(b);
  const int steps = 100000;
  for (int k = 0; k < steps; ++k) REQUIRE(w.step());
  const auto view = w.view();
  const Vec3 wBody = view.bodies.orientation[0].conjugate() * view.bodies.angularVelocity[0];
  const Vec3 wExpect = verify::eulerRk4(wb0, I, w.time(), 200000);
  CHECK((wBody - wExpect).norm() < 1e-4 * wExpect.norm());
  CHECK((wBody - wb0).norm() > 0.1 * wb0.norm());  // the motion is not trivial (the spin axis precesses)
  CHECK(w.energy().rotational == Approx(e0).epsilon(1e-6));
  CHECK(w.bodyAngularMomentum(b).norm() == Approx(L0.norm()).epsilon(1e-12));
  // L (world) is constant and omega = R I^-1 R^T L stays consistent with the orientation.
  const Vec3 Lw = view.bodies.orientation[0] * I.cwiseProduct(wBody);
  CHECK((Lw - L0).norm() < 1e-9 * L0.norm());
}

TEST_CASE("A flat clump on an incline slides exactly above tan(theta) = mu (within 0.5 deg)", "[engine][.slow]") {
  const double mu = 0.4;
  const double thetaC = std::atan(mu) * 180.0 / M_PI;
  const double below = verify::clumpSlide(thetaC - 0.5, mu, 0.2), above = verify::clumpSlide(thetaC + 0.5, mu, 0.2);
  const double th = (thetaC + 0.5) * M_PI / 180.0;
  const double expectAbove = 0.5 * 9.81 * (std::sin(th) - mu * std::cos(th)) * (0.25 * 0.25 - 0.05 * 0.05);
  CHECK(std::abs(below) < 1e-5);
  CHECK(above > 0.5 * expectAbove);
}

// Energy conserved to 0.1 % over 1e5 steps with e = 1 and no friction: covered by verify case energy.

TEST_CASE("Dissipated energy accounts for what damping removes", "[engine]") {
  WorldSettings s;
  s.timeStep = 1e-5;
  s.gravity = Vec3::Zero();
  World w(s);
  const MaterialId id = w.addMaterial(materialE("soft", 1e7, 0.3, 1000));
  w.setInteraction(id, id, interaction(0.5, 0.0));
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id));
  const BodyIndex b = w.addSphere(Vec3(0, 0, 0.0045), 0.004, id, Vec3(0, 0, -1.0));
  REQUIRE(w.step());
  const double e0 = w.energy().total();
  REQUIRE(w.advance(0.01));
  const double v = w.view().bodies.velocity[static_cast<std::size_t>(b)].z();
  REQUIRE(w.view().bodies.position[static_cast<std::size_t>(b)].z() > 0.004);
  // Rebound with e = 0.5 keeps e^2 of the kinetic energy; the rest is dissipated.
  CHECK(v == Approx(0.5).epsilon(0.01));
  CHECK(w.energy().dissipated == Approx(e0 * (1.0 - 0.25)).epsilon(0.02));
}

// Type A rolling resistance decelerates at 5/7 mu_r g on a plane: covered by verify case rolling_plane.

TEST_CASE("A sphere at rest on a slope shallower than atan(mu_r) stays put (types A and C)", "[engine]") {
  // Tighter than verify case rolling_rest (speed < 1e-5 m/s and the displacement too).
  const double muR = 0.1;
  const double theta = 0.8 * std::atan(muR) * 180.0 / M_PI;
  for (RollingModel model : {RollingModel::ConstantTorque, RollingModel::Epsd}) {
    INFO("model " << static_cast<int>(model));
    const verify::RollingRun r = verify::rollOnPlane(theta, 0.0, muR, model, 0.2);
    CHECK(std::abs(r.displacement) < 1e-6);
    CHECK(std::abs(r.v1) < 1e-5);
  }
  // Steeper than atan(mu_r) (type A: rolls for any theta with tan(theta) > mu_r).
  const verify::RollingRun r = verify::rollOnPlane(1.3 * std::atan(muR) * 180.0 / M_PI, 0.0, muR, RollingModel::ConstantTorque, 0.2);
  CHECK(r.displacement > 1e-4);
}

// Type C rolling resistance stops a rolling sphere without oscillating: covered by verify case rolling_type_c.

// A servo wall holds its target force within 1 % at steady state: covered by verify case wall_servo.
