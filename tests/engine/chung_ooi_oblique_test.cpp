// Chung & Ooi (2011) tests 4-8 (physics.md section 6): oblique impacts, spin, sphere-sphere with
// spin. Expectations are the rigid-body sliding-regime formulas of physics.md (impulse
// P_n = m*(1+e)v_n; tangential impulse mu P_n while sliding), tolerance 2 %.
#include <catch2/catch.hpp>

#include "dem/timestep.hpp"
#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

struct Rebound {
  Vec3 v, omega;
};

/// Sphere (material m, radius R) hits the plane z = 0 (material wm) with velocity v0 and spin w0.
Rebound wallImpact(const Material& m, const Material& wm, double R, const Vec3& v0, const Vec3& w0, double e, double mu) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  World w(s);
  const MaterialId id = w.addMaterial(m);
  const MaterialId wid = w.addMaterial(wm);
  InteractionParams ip;
  ip.restitution = e;
  ip.staticFriction = mu;
  ip.rollingFriction = 0.0;
  w.setInteraction(id, wid, ip);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), wid));
  const double vn = -v0.z();
  const HertzImpact h = hertzImpact(sphereMass(m.density, R), R, effectiveYoungs(m, wm), vn);
  REQUIRE(w.setTimeStep(h.contactTime / 500.0));
  const double gap = 0.2 * h.deltaMax;
  const BodyIndex b = w.addSphere(Vec3(0, 0, R + gap), R, id, v0);
  w.setBodyVelocity(b, v0, w0);
  REQUIRE(w.advance(gap / vn + 1.5 * h.contactTime));
  const auto view = w.view();
  REQUIRE(view.bodies.position[0].z() > R);  // separated
  return {view.bodies.velocity[0], view.bodies.angularVelocity[0]};
}

const Material cAlOxide = materialE("Al oxide", 3.8e11, 0.23, 4000);
const Material cAlAlloy = materialE("Al alloy", 7.0e10, 0.33, 2700);

}  // namespace

TEST_CASE("Chung-Ooi test 4: oblique impact, sliding regime (e_t and rebound spin)", "[engine]") {
  const double v = 3.9, e = 0.98, mu = 0.092, R = 2.5e-3;
  for (double thetaDeg : {40.0, 45.0, 60.0, 80.0}) {
    INFO("theta = " << thetaDeg);
    const double th = thetaDeg * M_PI / 180.0;
    const Rebound r = wallImpact(cAlOxide, cAlAlloy, R, Vec3(v * std::sin(th), 0, -v * std::cos(th)), Vec3::Zero(), e, mu);
    const double et = r.v.x() / (v * std::sin(th));
    CHECK(et == Approx(1.0 - mu * (1.0 + e) / std::tan(th)).epsilon(0.02));
    CHECK(std::abs(r.omega.y()) == Approx(2.5 * mu * (1.0 + e) * v * std::cos(th) / R).epsilon(0.02));
    CHECK(r.v.z() == Approx(e * v * std::cos(th)).epsilon(0.01));
  }
  // The published example: theta = 45 deg gives e_t = 0.818 and omega' = 502 rad/s.
  const double th = M_PI / 4.0;
  const Rebound r = wallImpact(cAlOxide, cAlAlloy, R, Vec3(v * std::sin(th), 0, -v * std::cos(th)), Vec3::Zero(), e, mu);
  CHECK(r.v.x() / (v * std::sin(th)) == Approx(0.818).epsilon(0.02));
  CHECK(std::abs(r.omega.y()) == Approx(502.0).epsilon(0.02));
}

TEST_CASE("Chung-Ooi test 5: impact with tangential velocity, Psi2 = Psi1 - 7 when sliding", "[engine]") {
  const double vn = 5.0, mu = 0.3, R = 10e-6;
  const Material mats[] = {materialE("steel", 2.08e11, 0.30, 7850), materialE("polyethylene", 1.0e9, 0.40, 1400)};
  for (const auto& m : mats) {
    for (double psi1 : {10.0, 14.0, 20.0}) {
      INFO(m.name << " Psi1 = " << psi1);
      const double vt = psi1 * mu * vn;
      const Rebound r = wallImpact(m, m, R, Vec3(vt, 0, -vn), Vec3::Zero(), 1.0, mu);
      const double vcp = r.v.x() - r.omega.y() * R;  // contact point (at -R z) velocity along x: v + omega x (-R z)
      // Psi2 is a difference of two O(Psi1) terms: 2 % of Psi1 (the soft polyethylene deforms by a
      // few % of R at 5 m/s, which shortens the lever arm R - delta/2 of the friction torque).
      CHECK(vcp / (mu * r.v.z()) == Approx(psi1 - 7.0).margin(0.02 * psi1));
      CHECK(std::abs(R * r.omega.y() / (mu * vn)) == Approx(5.0).epsilon(0.02));
    }
  }
}

TEST_CASE("Chung-Ooi test 6: spinning impact, beta = chi - 1 when sliding", "[engine]") {
  const double vn = 0.2, mu = 0.4, e = 0.5, R = 0.1;
  const Material mats[] = {cAlAlloy, materialE("nylon", 2.5e9, 0.40, 1000)};
  for (const auto& m : mats) {
    for (double w0 : {6.0, 10.0, 21.0}) {
      INFO(m.name << " omega0 = " << w0);
      const Rebound r = wallImpact(m, m, R, Vec3(0, 0, -vn), Vec3(0, w0, 0), e, mu);
      const double vcp0 = -w0 * R;  // contact point velocity along x: omega x (-R z) = -omega_y R x
      const double vcp1 = r.v.x() - r.omega.y() * R;
      const double chi = 3.5 * mu * (1.0 + e) * vn / std::abs(vcp0);
      CHECK(-vcp1 / vcp0 == Approx(chi - 1.0).epsilon(0.02));
      CHECK(r.v.z() == Approx(e * vn).epsilon(0.01));
    }
  }
}

TEST_CASE("Chung-Ooi test 7: spheres with opposite spins and no slip keep their spins", "[engine]") {
  const double v = 0.2, R = 0.1, e = 0.5, mu = 0.4;
  const Material mats[] = {cAlAlloy, materialE("copper", 1.2e11, 0.35, 8900)};
  for (const auto& m : mats) {
    for (double w0 : {0.175, 5.0, 22.0}) {
      INFO(m.name << " omega = " << w0);
      WorldSettings s;
      s.gravity = Vec3::Zero();
      World w(s);
      const MaterialId id = w.addMaterial(m);
      InteractionParams ip;
      ip.restitution = e;
      ip.staticFriction = mu;
      ip.rollingFriction = 0.0;
      w.setInteraction(id, id, ip);
      const double mass = sphereMass(m.density, R);
      const HertzImpact h = hertzImpact(0.5 * mass, 0.5 * R, 1.0 / (2.0 * (1 - m.poisson * m.poisson) / m.youngsModulus()), 2 * v);
      REQUIRE(w.setTimeStep(h.contactTime / 500.0));
      const double gap = 0.2 * h.deltaMax;
      const BodyIndex a = w.addSphere(Vec3(-R - gap, 0, 0), R, id);
      const BodyIndex b = w.addSphere(Vec3(R + gap, 0, 0), R, id);
      w.setBodyVelocity(a, Vec3(v, 0, 0), Vec3(0, 0, w0));
      w.setBodyVelocity(b, Vec3(-v, 0, 0), Vec3(0, 0, -w0));
      REQUIRE(w.advance(gap / v + 1.5 * h.contactTime));
      const auto view = w.view();
      CHECK(view.bodies.angularVelocity[0].z() == Approx(w0).epsilon(1e-6));
      CHECK(view.bodies.angularVelocity[1].z() == Approx(-w0).epsilon(1e-6));
      CHECK(std::abs(view.bodies.velocity[0].y()) < 1e-9);
      CHECK(view.bodies.velocity[1].x() - view.bodies.velocity[0].x() == Approx(2 * e * v).epsilon(0.01));
    }
  }
}

TEST_CASE("Chung-Ooi test 8: spinning sphere on a much larger fixed sphere, sliding regime", "[engine]") {
  const double vn = 0.2, mu = 0.4, e = 0.5, R = 0.1, R2 = 0.5;
  const Material mats[] = {cAlAlloy, materialE("nylon", 2.5e9, 0.40, 1000)};
  for (const auto& m : mats) {
    for (double w0 : {6.0, 21.0}) {
      INFO(m.name << " omega0 = " << w0);
      WorldSettings s;
      s.gravity = Vec3::Zero();
      World w(s);
      const MaterialId id = w.addMaterial(m);
      InteractionParams ip;
      ip.restitution = e;
      ip.staticFriction = mu;
      ip.rollingFriction = 0.0;
      w.setInteraction(id, id, ip);
      const double mass = sphereMass(m.density, R);
      const double rStar = R * R2 / (R + R2);
      const HertzImpact h = hertzImpact(mass, rStar, 1.0 / (2.0 * (1 - m.poisson * m.poisson) / m.youngsModulus()), vn);
      REQUIRE(w.setTimeStep(h.contactTime / 500.0));
      const double gap = 0.2 * h.deltaMax;
      w.addSphere(Vec3(0, 0, -R2), R2, id, Vec3::Zero(), true);
      const BodyIndex b = w.addSphere(Vec3(0, 0, R + gap), R, id);
      w.setBodyVelocity(b, Vec3(0, 0, -vn), Vec3(0, w0, 0));
      REQUIRE(w.advance(gap / vn + 1.5 * h.contactTime));
      const auto view = w.view();
      const Vec3 v1 = view.bodies.velocity[1], w1 = view.bodies.angularVelocity[1];
      const double vcp0 = -w0 * R, vcp1 = v1.x() - w1.y() * R;
      const double chi = 3.5 * mu * (1.0 + e) * vn / std::abs(vcp0);
      CHECK(-vcp1 / vcp0 == Approx(chi - 1.0).epsilon(0.02));
      CHECK(v1.z() == Approx(e * vn).epsilon(0.01));
    }
  }
}
