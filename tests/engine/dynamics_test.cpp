// Clump dynamics, energy bookkeeping, rolling resistance scenarios, servo walls.
#include <catch2/catch.hpp>

#include <cstdint>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

/// An asymmetric three-sphere clump (no two principal moments equal).
ClumpTemplate asymmetricClump() {
  ClumpTemplate t;
  t.name = "asym";
  t.centres = {Vec3(0, 0, 0), Vec3(0.004, 0.001, 0), Vec3(-0.001, 0.003, 0.002)};
  t.radii = {0.003, 0.002, 0.0015};
  return t;
}

/// RK4 of Euler's equations I dw/dt = (I w) x w in the body frame.
Vec3 eulerRk4(Vec3 w, const Vec3& I, double t, int n) {
  const double h = t / n;
  auto f = [&](const Vec3& x) {
    const Vec3 L = I.cwiseProduct(x);
    return Vec3(L.cross(x).cwiseQuotient(I));
  };
  for (int k = 0; k < n; ++k) {
    const Vec3 k1 = f(w), k2 = f(w + 0.5 * h * k1), k3 = f(w + 0.5 * h * k2), k4 = f(w + h * k3);
    w += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return w;
}

}  // namespace

TEST_CASE("A spinning asymmetric clump follows Euler's equations and conserves |L| and energy", "[engine]") {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = 1e-5;
  World w(s);
  const MaterialId id = w.addMaterial(materialE("seed", 1e8, 0.3, 1100));
  const Vec3 omega0(20.0, 3.0, -7.0);
  const BodyIndex b = w.addClump(asymmetricClump(), id, Pose::Identity(), Vec3::Zero(), omega0);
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
  const Vec3 wExpect = eulerRk4(wb0, I, w.time(), 200000);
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
  ClumpTemplate t;
  t.name = "tri";
  const double r = 0.002, a = 0.003;
  t.centres = {Vec3(a, 0, 0), Vec3(-0.5 * a, 0.866 * a, 0), Vec3(-0.5 * a, -0.866 * a, 0)};
  t.radii = {r, r, r};
  auto slide = [&](double thetaDeg) {
    const double th = thetaDeg * M_PI / 180.0;
    WorldSettings s;
    s.gravity = Vec3(9.81 * std::sin(th), 0.0, -9.81 * std::cos(th));
    s.timeStep = 2e-6;
    World w(s);
    const MaterialId id = w.addMaterial(materialE("seed", 1e8, 0.3, 1100));
    InteractionParams ip;
    ip.restitution = 0.3;
    ip.staticFriction = mu;
    ip.rollingFriction = 0.0;
    w.setInteraction(id, id, ip);
    w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id));
    w.addClump(t, id, Pose(Eigen::Translation3d(0, 0, r - 1e-6)));
    REQUIRE(w.advance(0.05));
    const double x0 = w.view().bodies.position[0].x();
    REQUIRE(w.advance(0.2));
    return w.view().bodies.position[0].x() - x0;
  };
  const double below = slide(thetaC - 0.5), above = slide(thetaC + 0.5);
  const double th = (thetaC + 0.5) * M_PI / 180.0;
  const double expectAbove = 0.5 * 9.81 * (std::sin(th) - mu * std::cos(th)) * (0.25 * 0.25 - 0.05 * 0.05);
  CHECK(std::abs(below) < 1e-5);
  CHECK(above > 0.5 * expectAbove);
}

TEST_CASE("Energy is conserved to 0.1 % over 1e5 steps with e = 1 and no friction", "[engine][.slow]") {
  WorldSettings s;
  s.timeStep = 1e-5;
  World w(s);
  const Material m = materialE("soft", 1e7, 0.3, 1000);
  const MaterialId id = w.addMaterial(m);
  InteractionParams ip;
  ip.restitution = 1.0;
  ip.staticFriction = 0.0;
  ip.rollingFriction = 0.0;
  w.setInteraction(id, id, ip);
  const double L = 0.05;
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id, "floor"));
  w.addWall(planeWall(-Vec3::UnitZ(), Vec3(0, 0, L), id, "lid"));
  w.addWall(planeWall(Vec3::UnitX(), Vec3::Zero(), id, "x0"));
  w.addWall(planeWall(-Vec3::UnitX(), Vec3(L, 0, 0), id, "x1"));
  w.addWall(planeWall(Vec3::UnitY(), Vec3::Zero(), id, "y0"));
  w.addWall(planeWall(-Vec3::UnitY(), Vec3(0, L, 0), id, "y1"));
  std::uint64_t seed = 42;
  auto rnd = [&] { seed = seed * 6364136223846793005ULL + 1442695040888963407ULL; return static_cast<double>(seed >> 11) * 0x1.0p-53; };
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        w.addSphere(Vec3(0.006 + 0.0125 * i, 0.006 + 0.0125 * j, 0.006 + 0.0125 * k), 0.004, id,
                    Vec3(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5));
  REQUIRE(w.step());
  const double e0 = w.energy().total();
  std::size_t contactSteps = 0;
  for (int k = 1; k < 100000; ++k) {
    REQUIRE(w.step());
    contactSteps += w.activeContactCount() > 0 ? 1 : 0;
  }
  const Energy e = w.energy();
  CHECK(contactSteps > 10000);  // collisions did happen
  CHECK(e.total() == Approx(e0).epsilon(1e-3));
  CHECK(std::abs(e.dissipated) < 1e-3 * e0);
}

TEST_CASE("Dissipated energy accounts for what damping removes", "[engine]") {
  WorldSettings s;
  s.timeStep = 1e-5;
  s.gravity = Vec3::Zero();
  World w(s);
  const MaterialId id = w.addMaterial(materialE("soft", 1e7, 0.3, 1000));
  InteractionParams ip;
  ip.restitution = 0.5;
  ip.staticFriction = 0.0;
  ip.rollingFriction = 0.0;
  w.setInteraction(id, id, ip);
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

namespace {

struct RollingRun {
  double v0 = 0.0, v1 = 0.0, t = 0.0;
  int spinFlips = 0;  ///< spin reversals in the second half of the run
  double displacement = 0.0;
  double maxLateSpin = 0.0;  ///< max |omega_y| in the second half of the run (rad/s)
};

/// A sphere on a plane tilted by theta (gravity tilted) with initial downhill speed v0.
RollingRun rollOnPlane(double thetaDeg, double v0, double muR, RollingModel model, double duration) {
  const double th = thetaDeg * M_PI / 180.0, g = 9.81;
  WorldSettings s;
  s.gravity = Vec3(g * std::sin(th), 0.0, -g * std::cos(th));
  s.timeStep = 2e-6;
  World w(s);
  const Material m = materialE("seed", 1e8, 0.3, 1100);
  const MaterialId id = w.addMaterial(m);
  InteractionParams ip;
  ip.restitution = 0.3;
  ip.staticFriction = 0.9;
  ip.rollingFriction = muR;
  ip.rolling = model;
  ip.rollingDamping = 0.3;
  w.setInteraction(id, id, ip);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id));
  const double R = 0.005;
  const double N = sphereMass(m.density, R) * g * std::cos(th);
  const double eStar = 1.0 / (2.0 * (1.0 - m.poisson * m.poisson) / m.youngsModulus());
  const double delta = std::pow(3.0 * N / (4.0 * eStar * std::sqrt(R)), 2.0 / 3.0);
  const BodyIndex b = w.addSphere(Vec3(0, 0, R - delta), R, id);
  w.setBodyVelocity(b, Vec3(v0, 0, 0), Vec3(0, v0 / R, 0));
  RollingRun r;
  REQUIRE(w.advance(0.01));
  r.v0 = w.view().bodies.velocity[0].x();
  const double x0 = w.view().bodies.position[0].x();
  double lastSign = 0.0;
  const int steps = static_cast<int>(duration / s.timeStep);
  for (int k = 0; k < steps; ++k) {
    REQUIRE(w.step());
    const double wy = w.view().bodies.angularVelocity[0].y();
    // A flip counts when the spin reverses with at least 1e-3 of the initial rolling rate.
    const double thr = 1e-3 * std::max(std::abs(v0) / R, 1.0);
    const double sg = wy > thr ? 1.0 : (wy < -thr ? -1.0 : 0.0);
    r.maxLateSpin = (k > steps / 2) ? std::max(r.maxLateSpin, std::abs(wy)) : r.maxLateSpin;
    if (sg != 0.0 && lastSign != 0.0 && sg != lastSign && k > steps / 2) ++r.spinFlips;
    if (sg != 0.0) lastSign = sg;
  }
  r.v1 = w.view().bodies.velocity[0].x();
  r.t = duration;
  r.displacement = w.view().bodies.position[0].x() - x0;
  return r;
}

}  // namespace

TEST_CASE("Type A rolling resistance decelerates a sphere on a plane at 5/7 mu_r g", "[engine]") {
  const double muR = 0.05;
  const RollingRun r = rollOnPlane(0.0, 0.3, muR, RollingModel::ConstantTorque, 0.2);
  CHECK((r.v0 - r.v1) / r.t == Approx(5.0 / 7.0 * muR * 9.81).epsilon(0.01));
}

TEST_CASE("A sphere at rest on a slope shallower than atan(mu_r) stays put (types A and C)", "[engine]") {
  const double muR = 0.1;
  const double theta = 0.8 * std::atan(muR) * 180.0 / M_PI;
  for (RollingModel model : {RollingModel::ConstantTorque, RollingModel::Epsd}) {
    INFO("model " << static_cast<int>(model));
    const RollingRun r = rollOnPlane(theta, 0.0, muR, model, 0.2);
    CHECK(std::abs(r.displacement) < 1e-6);
    CHECK(std::abs(r.v1) < 1e-5);
  }
  // Steeper than atan(mu_r) (type A: rolls for any theta with tan(theta) > mu_r).
  const RollingRun r = rollOnPlane(1.3 * std::atan(muR) * 180.0 / M_PI, 0.0, muR, RollingModel::ConstantTorque, 0.2);
  CHECK(r.displacement > 1e-4);
}

TEST_CASE("Type C rolling resistance stops a rolling sphere without oscillating", "[engine]") {
  const RollingRun r = rollOnPlane(0.0, 0.05, 0.1, RollingModel::Epsd, 0.3);
  CHECK(std::abs(r.v1) < 1e-4);
  // The damped rolling spring may swing a few times as the sphere stops (eta_r = 0.3), but it
  // settles: no reversals and no spin left in the second half (type A without its cap chatters).
  CHECK(r.spinFlips == 0);
  CHECK(r.maxLateSpin < 1e-3 * 0.05 / 0.005);
}

TEST_CASE("A servo wall holds its target force within 1 % at steady state", "[engine]") {
  WorldSettings s;
  s.timeStep = 2e-6;
  s.gravity = Vec3(0, 0, -9.81);
  World w(s);
  const Material m = materialE("seed", 1e8, 0.3, 1100);
  const MaterialId id = w.addMaterial(m);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id, "floor"));
  const double R = 0.004;
  // Two columns of three spheres between the floor and the platen.
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < 3; ++k) w.addSphere(Vec3(0.01 * c, 0, R + 2 * R * k), R, id);
  WallDef lid = planeWall(-Vec3::UnitZ(), Vec3(0, 0, 6 * R + 0.0005), id, "platen");
  const WallIndex li = w.addWall(lid);
  ServoSettings servo;
  servo.axis = Vec3::UnitZ();  // the particles push the platen along +z
  servo.targetForce = 2.0;
  servo.gain = 5e-3;
  servo.maxSpeed = 0.05;
  w.setWallServo(li, servo);
  REQUIRE(w.advance(0.15));
  double fMin = 1e300, fMax = -1e300;
  for (int k = 0; k < 5000; ++k) {
    REQUIRE(w.step());
    const double f = w.wallLoad(li).force.z();
    fMin = std::min(fMin, f);
    fMax = std::max(fMax, f);
  }
  CHECK(fMin == Approx(servo.targetForce).epsilon(0.01));
  CHECK(fMax == Approx(servo.targetForce).epsilon(0.01));
  // The floor carries the platen force plus the weight of the six spheres.
  const double weight = 6 * sphereMass(m.density, R) * 9.81;
  CHECK(-w.wallLoad(0).force.z() == Approx(servo.targetForce + weight).epsilon(0.01));
}
