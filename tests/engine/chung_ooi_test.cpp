// Chung & Ooi (2011) verification tests 1-3 (physics.md section 6), plus restitution of
// sphere-wall and sphere-sphere impacts for e = 0.1 ... 0.9. Expected values are the Hertz closed
// form and the published numbers quoted in physics.md; tolerance 1 % with dt <= t_c/100.
#include <catch2/catch.hpp>

#include "dem/timestep.hpp"
#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

struct ImpactResult {
  double deltaMax = 0.0, forceMax = 0.0, contactTime = 0.0, restitution = 0.0;
};

/// Two identical spheres approaching head-on at +-v (x axis), no gravity.
ImpactResult sphereSphereImpact(const Material& m, double R, double v, double e, double dtFraction = 1.0 / 400.0) {
  const double mass = sphereMass(m.density, R);
  const HertzImpact h = hertzImpact(0.5 * mass, 0.5 * R, 1.0 / (2.0 * (1.0 - m.poisson * m.poisson) / m.youngsModulus()), 2.0 * v);
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = h.contactTime * dtFraction;
  World w(s);
  const MaterialId id = w.addMaterial(m);
  InteractionParams ip;
  ip.restitution = e;
  ip.staticFriction = 0.0;
  ip.rollingFriction = 0.0;
  w.setInteraction(id, id, ip);
  const double gap = 0.2 * h.deltaMax;
  const BodyIndex a = w.addSphere(Vec3(-R - gap, 0, 0), R, id, Vec3(v, 0, 0));
  const BodyIndex b = w.addSphere(Vec3(R + gap, 0, 0), R, id, Vec3(-v, 0, 0));
  ImpactResult r;
  double tIn = -1.0, tOut = -1.0;
  for (int k = 0; k < 20000; ++k) {
    REQUIRE(w.step());
    const auto view = w.view();
    const double dist = (view.bodies.position[static_cast<std::size_t>(b)] - view.bodies.position[static_cast<std::size_t>(a)]).norm();
    const double delta = 2.0 * R - dist;
    if (delta > 0.0 && tIn < 0.0) tIn = w.time();
    if (delta > 0.0) {
      r.deltaMax = std::max(r.deltaMax, delta);
      r.forceMax = std::max(r.forceMax, w.bodyForce(a).norm());
    }
    if (tIn > 0.0 && delta <= 0.0 && tOut < 0.0) tOut = w.time();
    if (tOut > 0.0 && w.time() > tOut + 0.1 * h.contactTime) break;
  }
  REQUIRE(tOut > 0.0);
  r.contactTime = tOut - tIn;
  const auto view = w.view();
  const double vRel = view.bodies.velocity[static_cast<std::size_t>(b)].x() - view.bodies.velocity[static_cast<std::size_t>(a)].x();
  r.restitution = vRel / (2.0 * v);
  return r;
}

/// A sphere hitting a rigid plane z = 0 head-on at speed v.
ImpactResult sphereWallImpact(const Material& m, double R, double v, double e, const Material& wallMat, double dtFraction = 1.0 / 400.0) {
  const double mass = sphereMass(m.density, R);
  WorldSettings s;
  s.gravity = Vec3::Zero();
  World w(s);
  const MaterialId id = w.addMaterial(m);
  const MaterialId wm = w.addMaterial(wallMat);
  const double eStar = effectiveYoungs(m, wallMat);
  const HertzImpact h = hertzImpact(mass, R, eStar, v);
  REQUIRE(w.setTimeStep(h.contactTime * dtFraction));
  InteractionParams ip;
  ip.restitution = e;
  ip.staticFriction = 0.0;
  ip.rollingFriction = 0.0;
  w.setInteraction(id, wm, ip);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), wm, "floor"));
  const double gap = 0.2 * h.deltaMax;
  const BodyIndex a = w.addSphere(Vec3(0, 0, R + gap), R, id, Vec3(0, 0, -v));
  ImpactResult r;
  double tIn = -1.0, tOut = -1.0;
  for (int k = 0; k < 20000; ++k) {
    REQUIRE(w.step());
    const double z = w.view().bodies.position[static_cast<std::size_t>(a)].z();
    const double delta = R - z;
    if (delta > 0.0 && tIn < 0.0) tIn = w.time();
    if (delta > 0.0) {
      r.deltaMax = std::max(r.deltaMax, delta);
      r.forceMax = std::max(r.forceMax, w.wallLoad(0).force.norm());
    }
    if (tIn > 0.0 && delta <= 0.0 && tOut < 0.0) tOut = w.time();
    if (tOut > 0.0 && w.time() > tOut + 0.1 * h.contactTime) break;
  }
  REQUIRE(tOut > 0.0);
  r.contactTime = tOut - tIn;
  r.restitution = w.view().bodies.velocity[static_cast<std::size_t>(a)].z() / v;
  return r;
}

}  // namespace

TEST_CASE("Rayleigh time step of glass R = 10 mm is 12.93 us (physics.md 6)", "[engine]") {
  const Material glass = materialE("glass", 4.8e10, 0.20, 2800);
  CHECK(rayleighTimeStep(glass, 0.010) == Approx(12.93e-6).epsilon(0.002));
}

TEST_CASE("A time step above the stable fraction is refused with the stable value", "[engine]") {
  const Material glass = materialE("glass", 4.8e10, 0.20, 2800);
  auto bad = checkTimeStep(1e-4, glass, 0.01, 0.4);
  REQUIRE_FALSE(bad);
  CHECK(bad.error().find("use <=") != std::string::npos);
  CHECK(checkTimeStep(1e-6, glass, 0.01, 0.4));
  World w;
  const MaterialId id = w.addMaterial(glass);
  w.addSphere(Vec3::Zero(), 0.01, id);
  CHECK_FALSE(w.setTimeStep(1e-4));
  auto r = World(WorldSettings{.timeStep = 1e-4}).step();  // empty world: nothing to check
  CHECK(r);
}

TEST_CASE("Chung-Ooi test 1: elastic sphere-sphere impact matches Hertz", "[engine]") {
  struct Case { Material m; double deltaMax, forceMax, tc; };
  const Case cases[] = {{materialE("glass", 4.8e10, 0.20, 2800), 274.1e-6, 10.70e3, 40.3e-6},
                        {materialE("limestone", 2.0e10, 0.25, 2500), 368.3e-6, 7.108e3, 54.2e-6}};
  for (const auto& c : cases) {
    INFO(c.m.name);
    const ImpactResult r = sphereSphereImpact(c.m, 0.010, 10.0, 1.0);
    CHECK(r.deltaMax == Approx(c.deltaMax).epsilon(0.01));
    CHECK(r.forceMax == Approx(c.forceMax).epsilon(0.01));
    CHECK(r.contactTime == Approx(c.tc).epsilon(0.01));
    CHECK(r.restitution == Approx(1.0).epsilon(0.01));
  }
}

TEST_CASE("Chung-Ooi test 2: elastic sphere-wall impact matches Hertz", "[engine]") {
  struct Case { Material m; double deltaMax, forceMax, tc; };
  const Case cases[] = {{materialE("Al alloy", 7.0e10, 0.30, 2699), 49.72e-6, 11.37e3, 0.732e-3},
                        {materialE("Mg alloy", 4.0e10, 0.35, 1800), 52.12e-6, 7.233e3, 0.767e-3}};
  for (const auto& c : cases) {
    INFO(c.m.name);
    const ImpactResult r = sphereWallImpact(c.m, 0.10, 0.2, 1.0, rigidMaterial());
    CHECK(r.deltaMax == Approx(c.deltaMax).epsilon(0.01));
    CHECK(r.forceMax == Approx(c.forceMax).epsilon(0.01));
    CHECK(r.contactTime == Approx(c.tc).epsilon(0.01));
    CHECK(r.restitution == Approx(1.0).epsilon(0.01));
  }
}

TEST_CASE("Chung-Ooi test 3: restitution e_out = e_in on a wall (no clipping)", "[engine]") {
  const Material mats[] = {materialE("Al oxide", 3.8e11, 0.23, 4000), materialE("cast iron", 1.0e11, 0.25, 7000)};
  for (const auto& m : mats) {
    for (double e : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}) {
      INFO(m.name << " e = " << e);
      const ImpactResult r = sphereWallImpact(m, 2.5e-3, 3.9, e, rigidMaterial());
      CHECK(r.restitution == Approx(e).epsilon(0.01));
    }
  }
}

TEST_CASE("Restitution of a sphere-sphere impact for e = 0.1 ... 0.9", "[engine]") {
  const Material m = materialE("Al oxide", 3.8e11, 0.23, 4000);
  for (double e : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9}) {
    INFO("e = " << e);
    const ImpactResult r = sphereSphereImpact(m, 2.5e-3, 1.95, e);
    CHECK(r.restitution == Approx(e).epsilon(0.01));
  }
}

TEST_CASE("Sphere-wall restitution with a soft wall of the same material", "[engine]") {
  const Material m = materialE("seed", 2.6e7, 0.3, 1100);
  for (double e : {0.1, 0.5, 0.9}) {
    INFO("e = " << e);
    const ImpactResult r = sphereWallImpact(m, 3e-3, 1.0, e, m);
    CHECK(r.restitution == Approx(e).epsilon(0.01));
  }
}
