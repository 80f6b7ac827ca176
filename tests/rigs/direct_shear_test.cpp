// DirectShearBox. Fast cases: the Mohr-Coulomb fit against textbook numbers; the engine's
// dead-weight platen (ServoMode::DeadWeight) against Newton's second law (free fall under its
// load: z = z0 - W t^2 / 2m) and against force balance (on a column of spheres its load cell
// reads W, the floor W + the spheres' weight). Simulation cases on the quick preset's sample
// (30 mm x 12 mm, a few hundred particles, 0.02 m/s over 6 mm; a 20 mm sample sheared at 0.1 m/s
// was too small and too fast to be quasi-static) are [.slow] (4 to 11 minutes each on this
// machine): the dead weight holds each normal load within 2 % over the shear stage; a
// cohesionless assembly has a Mohr-Coulomb intercept indistinguishable from zero (Coulomb
// friction alone gives tau proportional to sigma); cohesion (JKR + bonds) lifts the intercept;
// halving the shear speed changes the peak by less than 5 % (quasi-static).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <btBulletCollisionCommon.h>

#include "dem/world.hpp"
#include "rigs/direct_shear_box.hpp"
#include "rigs/params.hpp"
#include "rigs/progress.hpp"

using namespace dem::rigs;

namespace {

std::filesystem::path tempDir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("seedlab_shear_test_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// The quick preset's sample and shear travel, as the README's figures were measured.
nlohmann::json quickSample() { return {{"run.preset", "quick"}}; }

std::expected<RigResult, std::string> runShear(nlohmann::json overrides, const std::string& name) {
  DirectShearBox rig;
  overrides["data.materials"] = SEEDLAB_SOURCE_DIR "/data/paper/materials.json";
  overrides["video.enabled"] = false;
  overrides["run.threads"] = 2;
  auto params = resolveParams(rig.schema(), overrides, "test");
  if (!params) return std::unexpected(params.error());
  Progress progress = std::getenv("SEEDLAB_TEST_VERBOSE") ? Progress(stderr, false) : Progress::silent();
  RunContext ctx;
  ctx.params = *params;
  ctx.outDir = tempDir(name);
  ctx.dataDir = SEEDLAB_SOURCE_DIR "/data";
  ctx.progress = &progress;
  return rig.run(ctx);
}

}  // namespace

TEST_CASE("Mohr-Coulomb fit recovers a known line and its interval", "[rig][shear]") {
  // tau = 5 + 0.6 sigma exactly: c = 5, phi = atan 0.6, zero-width interval.
  auto f = fitMohrCoulomb({50, 100, 150, 200}, {35, 65, 95, 125});
  REQUIRE(f);
  CHECK(f->cohesion == Approx(5.0).margin(1e-9));
  CHECK(f->frictionAngleDeg == Approx(std::atan(0.6) * 180 / M_PI));
  REQUIRE(f->cohesionHalfWidth);
  CHECK(*f->cohesionHalfWidth == Approx(0.0).margin(1e-9));
  // Scatter +-1 about the line: the textbook interval t(0.975, 2) * se = 4.303 * se.
  auto g = fitMohrCoulomb({50, 100, 150, 200}, {36, 64, 94, 126});
  REQUIRE(g);
  double sxx = 12500, sse = 0;
  for (auto [s, t] : {std::pair{50., 36.}, {100., 64.}, {150., 94.}, {200., 126.}}) {
    double e = t - (g->cohesion + g->slope * s);
    sse += e * e;
  }
  double se = std::sqrt(sse / 2 * (0.25 + 125.0 * 125.0 / sxx));
  CHECK(*g->cohesionHalfWidth == Approx(4.302653 * se).epsilon(1e-5));
  CHECK_FALSE(fitMohrCoulomb({100, 100}, {1, 2}));
}

TEST_CASE("A dead-weight platen falls freely at W / m and rests on a sphere column with its load cell at W",
          "[rig][shear][engine]") {
  using namespace dem;
  auto plane = [](const Vec3& n, double z, MaterialId m, const char* name) {
    WallDef d;
    d.shape = std::make_shared<btStaticPlaneShape>(btVector3(n.x(), n.y(), n.z()), 0.0);
    d.pose.translation() = Vec3(0, 0, z);
    d.material = m;
    d.name = name;
    return d;
  };
  Material mat;
  mat.name = "seed";
  mat.density = 1100.0;
  mat.poisson = 0.3;
  mat.shearModulus = 1e8 / 2.6;
  ServoSettings dw;
  dw.mode = ServoMode::DeadWeight;
  dw.axis = Vec3::UnitZ();  // the particles push the platen along +z
  dw.targetForce = 2.0;
  dw.mass = 0.01;
  {
    // No particle in reach: z(t) = z0 - W t^2 / (2 m) (symplectic Euler: t^2 -> t (t + dt)).
    WorldSettings s;
    s.timeStep = 1e-5;
    World w(s);
    const MaterialId id = w.addMaterial(mat);
    w.addSphere(Vec3(0, 0, 0.005), 0.004, id);
    w.addWall(plane(Vec3::UnitZ(), 0.0, id, "floor"));
    const WallIndex li = w.addWall(plane(-Vec3::UnitZ(), 1.0, id, "platen"));
    w.setWallServo(li, dw);
    if (auto ok = w.advance(0.02); !ok) FAIL(ok.error().message);
    const double t = w.time();
    const double fall = 1.0 - w.wallState(li).pose.translation().z();
    CHECK(fall == Approx(dw.targetForce * t * t / (2 * dw.mass)).epsilon(0.01));
    CHECK(-w.wallState(li).velocity.z() == Approx(dw.targetForce * t / dw.mass).epsilon(1e-6));
    ServoSettings bad = dw;
    bad.mass = 0.0;
    CHECK_THROWS_AS(w.setWallServo(li, bad), std::invalid_argument);
  }
  {
    // On two columns of three spheres: the mean load cell force over 5000 steps is W, and the
    // floor carries W plus the spheres' weight (the contact damping stills the platen).
    WorldSettings s;
    s.timeStep = 2e-6;
    s.gravity = Vec3(0, 0, -9.81);
    World w(s);
    const MaterialId id = w.addMaterial(mat);
    w.addWall(plane(Vec3::UnitZ(), 0.0, id, "floor"));
    const double R = 0.004;
    for (int c = 0; c < 2; ++c)
      for (int k = 0; k < 3; ++k) w.addSphere(Vec3(0.01 * c, 0, R + 2 * R * k), R, id);
    const WallIndex li = w.addWall(plane(-Vec3::UnitZ(), 6 * R + 0.0002, id, "platen"));
    w.setWallServo(li, dw);
    if (auto ok = w.advance(0.3); !ok) FAIL(ok.error().message);
    double sum = 0.0, floorSum = 0.0;
    const int n = 5000;
    for (int k = 0; k < n; ++k) {
      REQUIRE(w.step());
      sum += w.wallLoad(li).force.z();
      floorSum -= w.wallLoad(0).force.z();
    }
    const double weight = 6 * mat.density * 4.0 / 3.0 * M_PI * R * R * R * 9.81;
    CHECK(sum / n == Approx(dw.targetForce).epsilon(0.005));
    CHECK(floorSum / n == Approx(dw.targetForce + weight).epsilon(0.005));
    CHECK(std::abs(w.wallState(li).velocity.z()) < 1e-4);
  }
}

TEST_CASE("direct shear: servo holds the load, cohesionless intercept is zero within its 95 % interval",
          "[rig][shear][.slow]") {
  auto o = quickSample();
  o["shear.normal_loads_kPa"] = {50.0, 100.0, 200.0};
  o["interaction.soil-soil.jkr_surface_energy_J_m2"] = 0.0;
  o["shear.bonds"] = false;
  // Ten times Table 6's soil shear modulus: the soft soil (G = 2.73 MPa) is compressed by up to 21 %
  // at 200 kPa, and its envelope curves so much that even without JKR and bonds the straight-line
  // fit has an intercept of 27 kPa (README, direct shear). A Coulomb material must not.
  o["material.soil.shear_modulus_Pa"] = 2.73e7;
  auto r = runShear(o, "cohesionless");
  if (!r) FAIL(r.error());
  // The dead weight holds sigma within 2 % in every 0.1 mm (1 ms) window after the first 0.3 mm.
  for (const auto& run : r->extra["runs"]) {
    INFO(run.dump());
    WARN("[shear servo] " << run["normal_load_kPa"].get<double>() << " kPa: max |sigma/target - 1| = "
                          << run["servo_max_error"].get<double>() << ", mean error "
                          << run["normal_stress_error_pct"].get<double>() << " %");
    CHECK(run["servo_max_error"].get<double>() < 0.02);
    CHECK(std::abs(run["normal_stress_error_pct"].get<double>()) < 0.5);
  }
  const auto& mc = r->extra["mohr_coulomb"];
  INFO(mc.dump());
  std::cout << "[shear cohesionless] " << mc.dump() << "\n";
  REQUIRE(mc.contains("cohesion_95ci_kPa"));
  CHECK(mc["cohesion_95ci_kPa"][0].get<double>() <= 0.0);
  CHECK(mc["cohesion_95ci_kPa"][1].get<double>() >= 0.0);
  CHECK(mc["friction_angle_deg"].get<double>() > 5.0);
}

TEST_CASE("direct shear: JKR and bonds give a clearly positive intercept", "[rig][shear][.slow]") {
  auto o = quickSample();  // the four loads 50-200 kPa: three leave the intercept's interval too wide
  o["shear.bonds"] = true;
  // Two packings per load. One leaves the interval too wide as well: a sheared sample is chaotic.
  // A change in the last bits of the JKR contact radius alone moved one packing's peaks by up to
  // 11 % and its interval from [-13.8, 74.0] to [-9.0, 49.4] kPa (README, direct shear).
  o["run.reps"] = 2;
  auto r = runShear(o, "cohesive");
  if (!r) FAIL(r.error());
  const auto& mc = r->extra["mohr_coulomb"];
  std::cout << "[shear cohesive] " << mc.dump() << "\n";
  REQUIRE(mc.contains("cohesion_95ci_kPa"));
  CHECK(mc["cohesion_95ci_kPa"][0].get<double>() > 0.0);
}

TEST_CASE("direct shear: one load (diagnostic)", "[.diag]") {
  auto o = quickSample();
  o["shear.normal_loads_kPa"] = {100.0};
  o["interaction.soil-soil.jkr_surface_energy_J_m2"] = 0.0;
  o["shear.bonds"] = false;
  auto r = runShear(o, "diag");
  if (!r) FAIL(r.error());
  std::cout << r->extra["runs"].dump(1) << "\n";
}

TEST_CASE("direct shear: halving the shear speed changes the peak by less than 5 %", "[rig][shear][.slow]") {
  auto o = quickSample();
  o["shear.normal_loads_kPa"] = {100.0};
  o["interaction.soil-soil.jkr_surface_energy_J_m2"] = 0.0;
  o["shear.bonds"] = false;
  // Three packings per speed, compared by their mean peaks. One packing each gave 65.09 against
  // 61.40 kPa (5.7 %): a sheared sample is chaotic, and one packing's peak moves by several per
  // cent with the last bits of the contact law (README, direct shear), as much as the effect tested.
  o["run.reps"] = 3;
  o["shear.speed_m_s"] = 0.02;
  auto fast = runShear(o, "fast");
  o["shear.speed_m_s"] = 0.01;
  auto slow = runShear(o, "slow");
  if (!fast) FAIL(fast.error());
  if (!slow) FAIL(slow.error());
  REQUIRE(fast->instrument.values.size() == 3);
  REQUIRE(slow->instrument.values.size() == 3);
  const double pf = fast->instrument.mean(), ps = slow->instrument.mean();
  const double change = std::abs(ps - pf) / pf;
  WARN("[shear speed] mean peak at 0.02 m/s " << pf << " kPa, at 0.01 m/s " << ps << " kPa, change " << 100 * change
                                              << " %");
  CHECK(change < 0.05);
}
