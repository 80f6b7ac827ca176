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

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include <btBulletCollisionCommon.h>

#include "dem/world.hpp"
#include "rigs/direct_shear_box.hpp"
#include "rigs/params.hpp"
#include "rigs/progress.hpp"
#include "rig_test_helpers.hpp"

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

namespace {

/// A sample small enough for a few seconds a load (14 x 8 mm, about 70 particles, 1 mm of travel).
dem::rigs::ParamSet tinyShear(std::uint64_t randomSeed) {
  DirectShearBox rig;
  nlohmann::json o = {{"data.materials", SEEDLAB_SOURCE_DIR "/data/paper/materials.json"},
                      {"video.enabled", false},
                      {"run.threads", 1},
                      {"run.random_seed", randomSeed},
                      {"shear.diameter_m", 0.014},
                      {"shear.height_m", 0.008},
                      {"shear.displacement_m", 0.001},
                      {"shear.speed_m_s", 0.05},
                      {"shear.normal_loads_kPa", {10, 20}},
                      {"shear.report_load_kPa", 10},
                      {"shear.start_ramp_m", 0.0002},
                      {"shear.normal_stress_settle_m", 0.0005}};
  auto params = resolveParams(rig.schema(), o, "test");
  REQUIRE(params);
  return *params;
}

nlohmann::json readJsonFile(const std::filesystem::path& f) {
  std::ifstream in(f);
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("An interrupted shear run goes on from its finished loads and reads what an uninterrupted one reads",
          "[rig][shear]") {
  const auto params = tinyShear(7);
  const auto whole = tempDir("resume_whole"), cut = tempDir("resume_cut");
  const RunOutcome a = test::executeInto("direct_shear", whole, params);
  REQUIRE(a.status == dem::store::RunStatus::Done);
  CHECK_FALSE(std::filesystem::exists(whole / ".resume"));  // a finished run keeps nothing to resume

  // Interrupted (as by Ctrl-C) once the first load is finished and kept.
  const auto kept = cut / ".resume" / "direct_shear-load0-rep0.json";
  std::atomic<bool> stop{false};
  std::thread watcher([&] {
    for (int i = 0; i < 60000 && !std::filesystem::exists(kept); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stop = true;
  });
  const RunOutcome b1 = test::executeInto("direct_shear", cut, params, nullptr, &stop);
  watcher.join();
  REQUIRE(b1.status == dem::store::RunStatus::Interrupted);
  REQUIRE(std::filesystem::exists(kept));
  CHECK_FALSE(std::filesystem::exists(cut / "result.json"));
  CHECK_FALSE(std::filesystem::exists(cut / ".resume" / "direct_shear-load1-rep0.json"));
  const double keptWallSeconds = readJsonFile(kept).at("wall_seconds").get<double>();

  // Started again: the first load comes from the kept record (its wall time, not a new one), the
  // second is run, and every reading is the uninterrupted run's to the bit.
  const RunOutcome b2 = test::executeInto("direct_shear", cut, params);
  REQUIRE(b2.status == dem::store::RunStatus::Done);
  REQUIRE(a.result);
  REQUIRE(b2.result);
  CHECK(b2.result->instrument.values == a.result->instrument.values);
  CHECK(b2.result->truth.values == a.result->truth.values);
  const auto& runsA = a.result->extra.at("runs");
  const auto& runsB = b2.result->extra.at("runs");
  REQUIRE(runsA.size() == 2);
  REQUIRE(runsB.size() == 2);
  CHECK(runsB[0].at("wall_seconds").get<double>() == keptWallSeconds);
  for (std::size_t k = 0; k < 2; ++k)
    for (const char* key : {"peak_kPa", "peak_truth_kPa", "peak_displacement_mm", "normal_stress_mean_kPa", "steps", "particles"})
      CHECK(runsB[k].at(key) == runsA[k].at(key));
  CHECK(b2.result->extra.at("mohr_coulomb") == a.result->extra.at("mohr_coulomb"));
  CHECK_FALSE(std::filesystem::exists(cut / ".resume"));
}

TEST_CASE("Kept shear loads of other settings are not used", "[rig][shear]") {
  // A kept record of the first load with an absurd peak, under the stamp of another random seed:
  // the run clears it and measures the load itself.
  const auto dir = tempDir("resume_stale");
  std::filesystem::create_directories(dir / ".resume");
  const nlohmann::json stamp = {{"rig", "direct_shear"}, {"code_version", "test"}, {"config", tinyShear(8).json()}};
  std::ofstream(dir / ".resume" / "stamp.json") << stamp.dump();
  std::ofstream(dir / ".resume" / "direct_shear-load0-rep0.json")
      << R"({"load": 10000, "replicate": 0, "curve": [], "peak_instrument": 9.99e8, "peak_truth": 9.99e8,
            "peak_displacement": 0, "sigma_mean": 10000, "sigma_rms_deviation": 0, "sigma_max_deviation": 0,
            "sigma_max_settled_deviation": 0, "particles": 1, "sample_mass": 0, "settle_time": 0,
            "consolidation_time": 0, "sample_height": 0, "wall_seconds": 0, "steps": 0, "escaped": 0})";
  const RunOutcome r = test::executeInto("direct_shear", dir, tinyShear(7));
  REQUIRE(r.status == dem::store::RunStatus::Done);
  REQUIRE(r.result);
  REQUIRE(r.result->instrument.values.size() == 1);
  CHECK(r.result->instrument.values[0] < 1e3);  // kPa: measured, not the kept 999 999 kPa
  CHECK(r.result->extra.at("runs")[0].at("steps").get<long long>() > 0);
}
