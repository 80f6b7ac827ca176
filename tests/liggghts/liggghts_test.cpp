// The LIGGGHTS backend: case pieces (STL, model mapping and its refusals), the dump reader and
// the rigid fit on synthetic data, and the drop tower end to end through LIGGGHTS against the
// closed form (a sphere of restitution e rebounds to e^2 H1; Hertz with EDEM damping gives back
// the input e, physics.md 1.2) and against our engine's run with the same inputs; the 45 degree
// ramp end to end against the closed forms of a sphere rolling without slip under a type-A
// rolling torque and against our engine's run; the tilting box's flat clump against atan(mu) and
// against our engine's run.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "liggghts/case.hpp"
#include "liggghts/rigs.hpp"
#include "liggghts/run.hpp"
#include "rigs/drop_tower.hpp"
#include "rigs/params.hpp"
#include "rigs/piling_box.hpp"
#include "rigs/ramp_45.hpp"
#include "rigs/tilting_box.hpp"
#include "rigs/progress.hpp"
#include "../rigs/rig_test_helpers.hpp"

using namespace dem;
using namespace dem::liggghts;
namespace fs = std::filesystem;

namespace {

fs::path tempDir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("seedlab_liggghts_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

rigs::ParamSet dropParams(nlohmann::json overrides) {
  overrides["data.materials"] = SEEDLAB_SOURCE_DIR "/data/paper/materials.json";
  overrides["video.enabled"] = false;
  overrides["run.threads"] = 1;
  auto p = rigs::resolveParams(rigs::DropTower().schema(), overrides, "test");
  REQUIRE(p);
  return *p;
}

rigs::ParamSet rampParams(nlohmann::json overrides) {
  overrides["data.materials"] = SEEDLAB_SOURCE_DIR "/data/paper/materials.json";
  overrides["video.enabled"] = false;
  overrides["run.threads"] = 1;
  auto p = rigs::resolveParams(rigs::Ramp45().schema(), overrides, "test");
  REQUIRE(p);
  return *p;
}

std::expected<rigs::RigResult, std::string> runIn(rigs::Rig& rig, const rigs::ParamSet& params, const std::string& name) {
  rigs::Progress progress = rigs::Progress::silent();
  rigs::RunContext ctx;
  ctx.params = params;
  ctx.outDir = tempDir(name);
  ctx.dataDir = SEEDLAB_SOURCE_DIR "/data";
  ctx.progress = &progress;
  return rig.run(ctx);
}

/// Whether the peer engine can run. Without it a case fails: scripts/install-deps.sh installs
/// liggghts and openmpi-bin, so a missing engine is a broken set-up, not a pass. Setting
/// SEEDLAB_ALLOW_NO_LIGGGHTS=1 turns that into a warning, for machines without the peer.
bool haveLiggghts() {
  if (!findExecutable("liggghts").empty() && !findExecutable("mpirun").empty()) return true;
  const char* allow = std::getenv("SEEDLAB_ALLOW_NO_LIGGGHTS");
  if (allow != nullptr && std::string(allow) == "1") {
    WARN("SKIPPED (SEEDLAB_ALLOW_NO_LIGGGHTS=1): liggghts or mpirun is not on PATH");
    return false;
  }
  FAIL("liggghts or mpirun is not on PATH (scripts/install-deps.sh installs liggghts openmpi-bin; "
       "SEEDLAB_ALLOW_NO_LIGGGHTS=1 skips the peer-engine cases)");
  return false;
}

}  // namespace

TEST_CASE("liggghts: STL box faces point outward and a quad has two facets", "[liggghts]") {
  const auto q = quad(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 0.5, 0.25);
  REQUIRE(q.size() == 2);
  for (const auto& t : q) CHECK((t.b - t.a).cross(t.c - t.a).normalized().z() == Approx(1.0));
  const Vec3 c(1.0, 2.0, 3.0);
  const auto b = box(c, Vec3(0.1, 0.2, 0.3));
  REQUIRE(b.size() == 12);
  double area = 0.0;
  for (const auto& t : b) {
    const Vec3 n = (t.b - t.a).cross(t.c - t.a);
    area += 0.5 * n.norm();
    CHECK(n.dot((t.a + t.b + t.c) / 3.0 - c) > 0.0);  // outward
  }
  CHECK(area == Approx(2.0 * (0.2 * 0.4 + 0.2 * 0.6 + 0.4 * 0.6)));
  const auto dir = tempDir("stl");
  REQUIRE(writeStl(dir / "b.stl", "b", b));
  std::ifstream f(dir / "b.stl");
  std::string all((std::istreambuf_iterator<char>(f)), {});
  CHECK(all.rfind("solid b", 0) == 0);
}

TEST_CASE("liggghts: model mapping refuses JKR, bonds and the multi-contact correction", "[liggghts]") {
  const std::vector<AtomType> types = {{"soybean", Material{"soybean", 1370, 1.768e7, 0.4}},
                                       {"soil", Material{"soil", 1950, 2.73e6, 0.2}}};
  InteractionParams plain;
  plain.restitution = 0.25;
  plain.rollingFriction = 0.1;
  InteractionParams jkr = plain;
  jkr.surfaceEnergy = 4.436;
  InteractionParams bonded = plain;
  bonded.bond = BondParams{};
  const auto p = dropParams({});
  SECTION("plain Hertz-Mindlin + constant torque maps exactly onto hertz/history/cdt") {
    auto m = mapContactModel(p, types, {{1, 2, plain, true}}, false, 3e-3);
    REQUIRE(m);
    CHECK(m->pairStyle == "model hertz tangential history rolling_friction cdt");
    CHECK_FALSE(m->approximate);
    const std::string block = materialBlock(types, {{1, 2, plain, true}}, *m);
    CHECK(block.find("coefficientRestitution peratomtypepair 2 0.5 0.25 0.25 0.5") != std::string::npos);
  }
  SECTION("JKR is refused, or mapped to sjkr and marked approximate with --allow-approx") {
    auto refused = mapContactModel(p, types, {{1, 2, jkr, true}}, false, 3e-3);
    REQUIRE_FALSE(refused);
    CHECK(refused.error().find("jkr_surface_energy") != std::string::npos);
    CHECK(refused.error().find("--allow-approx") != std::string::npos);
    auto approx = mapContactModel(p, types, {{1, 2, jkr, true}}, true, 3e-3);
    REQUIRE(approx);
    CHECK(approx->approximate);
    CHECK(approx->pairStyle.find("cohesion sjkr") != std::string::npos);
    // Equal force 1.5 pi gamma R* at the JKR break-point contact radius a_c: k pi a_c^2 = 1.5 pi gamma R*.
    const double k = approx->cohesionEnergyDensity[1];
    const double es = 1.0 / ((1 - 0.16) / types[0].material.youngsModulus() + (1 - 0.04) / types[1].material.youngsModulus());
    const double ac = std::cbrt(9.0 * M_PI * 4.436 * 9e-6 / (2.0 * es) * (0.75 - 1.0 / std::sqrt(2.0)));
    CHECK(k * M_PI * ac * ac == Approx(1.5 * M_PI * 4.436 * 3e-3).epsilon(1e-9));
    // A JKR pair that never touches (soil-soil under a lone seed) is not refused.
    CHECK(mapContactModel(p, types, {{1, 2, plain, true}, {2, 2, jkr, false}}, false, 3e-3));
  }
  SECTION("bonds and the multi-contact correction are refused") {
    auto b = mapContactModel(p, types, {{1, 2, bonded, true}}, true, 3e-3);
    REQUIRE_FALSE(b);
    CHECK(b.error().find("bond") != std::string::npos);
    auto p2 = p;
    p2.set("engine.multi_contact", "average");
    auto mc = mapContactModel(p2, types, {{1, 2, plain, true}}, true, 3e-3);
    REQUIRE_FALSE(mc);
    CHECK(mc.error().find("engine.multi_contact") != std::string::npos);
  }
}

TEST_CASE("liggghts: dump reader and rigid fit recover a moving, spinning clump", "[liggghts]") {
  const std::vector<Vec3> body = {{0.002, 0, 0}, {-0.001, 0.001, 0}, {-0.001, -0.001, 0.0005}};
  const Quat q(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  const Vec3 X(0.01, -0.02, 0.15), V(0.1, 0.2, -1.5), w(3.0, -2.0, 5.0);
  const auto dir = tempDir("dump");
  {
    std::ofstream f(dir / "d.dump");
    f << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z vx vy vz radius\n";
    f << "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
         "ITEM: ATOMS id type x y z vx vy vz radius \n";
    for (int i : {2, 0, 1}) {  // out of id order: the reader sorts
      const Vec3 x = X + q * body[static_cast<std::size_t>(i)], v = V + w.cross(x - X);
      f << fmt::format("{} 1 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 0.001\n", i + 1, x.x(), x.y(), x.z(), v.x(),
                       v.y(), v.z());
    }
  }
  auto snaps = readDump(dir / "d.dump");
  REQUIRE(snaps);
  REQUIRE(snaps->size() == 1);  // the empty snapshot is skipped
  const auto& s = snaps->front();
  CHECK(s.step == 7);
  REQUIRE(s.atoms.size() == 3);
  std::vector<Vec3> x, v;
  for (const auto& a : s.atoms) x.push_back(a.x), v.push_back(a.v);
  CHECK(s.atoms[0].id == 1);
  const RigidFit fit = fitRigid(body, x, v);
  CHECK(fit.residual < 1e-12);
  CHECK((fit.position - X).norm() < 1e-12);
  CHECK(fit.orientation.angularDistance(q) < 1e-9);
  CHECK((fit.velocity - V).norm() < 1e-9);
  CHECK((fit.angularVelocity - w).norm() < 1e-6);
  CHECK_FALSE(readDump(dir / "missing.dump"));
}

TEST_CASE("liggghts: the drop tower with a sphere (e = 0.5) end to end agrees with the closed form and our engine",
          "[liggghts][drop_tower]") {
  if (!haveLiggghts()) return;
  constexpr double cE = 0.5;
  const auto params = dropParams({{"run.seed_kind", "sphere"},
                                  {"run.bed", "plane"},
                                  {"interaction.sphere-soil.restitution", cE},
                                  {"drop.height_m", 0.1},
                                  {"drop.max_time_s", 0.5}});
  DropTowerLiggghts ligg(LaunchOptions{});
  auto rl = runIn(ligg, params, "drop_sphere_liggghts");
  if (!rl) FAIL(rl.error());
  rigs::DropTower ours;
  auto ro = runIn(ours, params, "drop_sphere_ours");
  if (!ro) FAIL(ro.error());
  const double eL = rl->instrument.values.at(0), eO = ro->instrument.values.at(0);
  const double tL = rl->truth.values.at(0), tO = ro->truth.values.at(0);
  INFO("liggghts: e camera = " << eL << ", e truth (H2) = " << tL << "; ours: e camera = " << eO << ", e truth = " << tO);
  CHECK(rl->engine == "liggghts 3.8");
  CHECK(std::abs(eL - cE) <= 0.03 * cE);
  CHECK(std::abs(tL - cE) <= 0.03 * cE);
  CHECK(std::abs(eL - eO) <= 0.03 * eO);
  CHECK(std::abs(tL - tO) <= 0.03 * tO);
  const auto& rep = rl->extra["replicates"][0];
  CHECK(std::abs(rep["H1_actual_m"].get<double>() - 0.1) < 1e-9);
  CHECK(fs::exists(fs::temp_directory_path() / "seedlab_liggghts_test_drop_sphere_liggghts" / "liggghts/rep0/in.seedlab"));
  WARN("drop tower sphere e = 0.5: liggghts camera " << eL << " truth " << tL << "; seedlab camera " << eO << " truth "
                                                     << tO);
}

// A clump released in its template orientation lands the same way on both engines, so its rebound
// is deterministic and the engines can be compared replicate by replicate. (In a random
// orientation the tumbling rebound is chaotic: single replicates differ by up to 2x between the
// engines and a mean over a few replicates is no test; see liggghts/README.md.)
TEST_CASE("liggghts: each seed clump dropped in its template orientation rebounds alike on both engines",
          "[liggghts][drop_tower][.slow]") {
  if (!haveLiggghts()) return;
  for (const char* kind : {"soybean", "red_bean", "kidney_bean"}) {
    const auto params = dropParams({{"run.seed_kind", kind}, {"run.bed", "plane"}, {"engine.coulomb", "total_normal"},
                                    {"seed.orientation", "fixed"}, {"drop.max_time_s", 1.0}});
    DropTowerLiggghts ligg(LaunchOptions{});
    auto rl = runIn(ligg, params, std::string("drop_fixed_") + kind + "_liggghts");
    if (!rl) FAIL(rl.error());
    rigs::DropTower ours;
    auto ro = runIn(ours, params, std::string("drop_fixed_") + kind + "_ours");
    if (!ro) FAIL(ro.error());
    WARN(kind << " fixed orientation: liggghts camera " << rl->instrument.values[0] << " truth " << rl->truth.values[0]
              << " v-ratio " << rl->extra["replicates"][0]["e_truth_velocity_ratio"] << "; seedlab camera "
              << ro->instrument.values[0] << " truth " << ro->truth.values[0] << " v-ratio "
              << ro->extra["replicates"][0]["e_truth_velocity_ratio"]);
    CHECK(std::abs(rl->instrument.mean() - ro->instrument.mean()) <= 0.03 * ro->instrument.mean());
  }
}

TEST_CASE("liggghts: the ramp backend is registered and refuses a frozen bed with a reason", "[liggghts][ramp]") {
  auto rig = makeLiggghtsRig("ramp_45", LaunchOptions{});
  REQUIRE(rig);
  auto unknown = makeLiggghtsRig("direct_shear_box", LaunchOptions{});
  REQUIRE_FALSE(unknown);
  CHECK(unknown.error().find("ramp_45") != std::string::npos);
  // The shear box's bonded JKR soil is what LIGGGHTS cannot express: the refusal says so.
  auto shear = makeLiggghtsRig("direct_shear", LaunchOptions{});
  REQUIRE_FALSE(shear);
  CHECK(shear.error().find("bonds") != std::string::npos);
  RampLiggghts ligg(LaunchOptions{});
  auto r = runIn(ligg, rampParams({{"run.bed", "frozen"}}), "ramp_frozen");
  REQUIRE_FALSE(r);
  CHECK(r.error().find("run.bed = frozen") != std::string::npos);
}

// A sphere with type-A rolling resistance mu_r (no slip, I = 2/5 m R^2) accelerates down the
// incline at 5/7 g (sin a - mu_r cos a) and decelerates on the floor at 5/7 g mu_r; it stops
// short of the no-loss distance v_foot^2 / (2 x 5/7 g mu_r) (it loses energy at the foot, which
// has no closed form). The cdt rolling torque is the same as ours for a body on a fixed wall, so
// the rest distance must agree with our engine's.
TEST_CASE("liggghts: a sphere with type-A rolling resistance rolls down the ramp as on our engine and as the closed "
          "forms say",
          "[liggghts][ramp]") {
  if (!haveLiggghts()) return;
  const double muR = 0.2, g = 9.81, a = M_PI / 4;
  const auto params = rampParams({{"run.seed_kind", "sphere"},
                                  {"run.bed", "plane"},
                                  {"engine.rolling_model", "constant_torque"},
                                  {"interaction.sphere-soil.rolling_friction", muR},
                                  {"interaction.sphere-soil.static_friction", 1.0}});
  RampLiggghts ligg(LaunchOptions{});
  auto rl = runIn(ligg, params, "ramp_sphere_liggghts");
  if (!rl) FAIL(rl.error());
  rigs::Ramp45 ours;
  auto ro = runIn(ours, params, "ramp_sphere_ours");
  if (!ro) FAIL(ro.error());
  CHECK(rl->engine == "liggghts 3.8");
  const double sL = rl->truth.values.at(0), sO = ro->truth.values.at(0);
  const auto& repL = rl->extra["replicates"][0];
  const auto& repO = ro->extra["replicates"][0];
  REQUIRE(repL["incline_acceleration_m_s2"].is_number());
  REQUIRE(repL["floor_deceleration_m_s2"].is_number());
  const double expIncline = 5.0 / 7.0 * g * (std::sin(a) - muR * std::cos(a));
  const double expFloor = 5.0 / 7.0 * g * muR;
  const double incL = repL["incline_acceleration_m_s2"].get<double>(), floorL = repL["floor_deceleration_m_s2"].get<double>();
  const double incO = repO["incline_acceleration_m_s2"].get<double>(), floorO = repO["floor_deceleration_m_s2"].get<double>();
  WARN("ramp sphere mu_r = " << muR << ": liggghts S = " << sL << " mm (ruler " << rl->instrument.values.at(0)
                             << "), incline " << incL << ", floor " << floorL << " m/s^2; seedlab S = " << sO
                             << " mm (ruler " << ro->instrument.values.at(0) << "), incline " << incO << ", floor "
                             << floorO << "; closed forms " << expIncline << ", " << expFloor);
  CHECK(std::abs(sL - sO) <= 0.05 * sO);
  CHECK(std::abs(rl->instrument.values.at(0) - ro->instrument.values.at(0)) <= 0.05 * ro->instrument.values.at(0));
  CHECK(std::abs(incL - expIncline) < 0.02 * expIncline);
  CHECK(std::abs(floorL - expFloor) < 0.02 * expFloor);
  CHECK(std::abs(incO - expIncline) < 0.02 * expIncline);
  CHECK(std::abs(floorO - expFloor) < 0.02 * expFloor);
  // The ruler reads the rest position within half a millimetre; it lies on the floor, short of
  // the no-loss bound (the whole incline at the closed-form acceleration, then the floor).
  CHECK(std::abs(rl->instrument.values.at(0) - sL) <= 0.5);
  const double bound = 2 * expIncline * 0.1 / (2 * expFloor) * 1e3;
  CHECK(sL > 0.0);
  CHECK(sL < bound);
  CHECK(std::abs(repL["release_offset_m"].get<double>()) < 1e-9);
  const auto dir = fs::temp_directory_path() / "seedlab_liggghts_test_ramp_sphere_liggghts";
  CHECK(fs::exists(dir / "ramp_path.csv"));
  CHECK(fs::exists(dir / "liggghts/rep0/in.seedlab"));
  CHECK(fs::exists(dir / "liggghts/rep0/incline.stl"));
}

// The flat clump (4 spheres in a square, rolling locked out by its shape) on a plane bed with
// Coulomb friction mu slides at tan(theta) = mu on both engines; the box camera reads it once it
// has slid the threshold s, which takes t = (6 s / (g (cos + mu sin) theta'))^(1/3) after the
// onset (the same lag on both). The same settings, poses and instrument on both engines: the
// readings must agree within 1 degree (issue #9) and lie near atan(mu) + lag.
TEST_CASE("liggghts: the flat clump slips at the same tilt angle as on our engine, near atan(mu)", "[liggghts][tilt]") {
  if (!haveLiggghts()) return;
  constexpr double cMu = 0.5, cRate = 2.0, cG = 9.81, cDeg = M_PI / 180.0;
  nlohmann::json o = {{"run.seed_kind", "sphere"},
                      {"run.bed", "plane"},
                      {"tilt.check_body", "flat_clump"},
                      {"tilt.seeds", 1},
                      {"tilt.start_deg", 24.0},
                      {"tilt.rate_deg_s", cRate},
                      {"interaction.sphere-soil.static_friction", cMu},
                      {"interaction.sphere-soil.rolling_friction", 0.0}};
  o["data.materials"] = SEEDLAB_SOURCE_DIR "/data/paper/materials.json";
  o["video.enabled"] = false;
  o["run.threads"] = 1;
  auto params = rigs::resolveParams(rigs::TiltingBox().schema(), o, "test");
  REQUIRE(params);
  TiltLiggghts ligg(LaunchOptions{});
  auto rl = runIn(ligg, *params, "tilt_flat_liggghts");
  if (!rl) FAIL(rl.error());
  rigs::TiltingBox ours;
  auto ro = runIn(ours, *params, "tilt_flat_ours");
  if (!ro) FAIL(ro.error());
  CHECK(rl->engine == "liggghts 3.8");
  const auto& repL = rl->extra["replicates"][0];
  const auto& repO = ro->extra["replicates"][0];
  const double thL = repL["theta_instrument_deg"].get<double>(), thO = repO["theta_instrument_deg"].get<double>();
  const double th = std::atan(cMu), w = cRate * cDeg;
  const double lag = cRate * std::cbrt(6.0 * 1e-3 / (cG * (std::cos(th) + cMu * std::sin(th)) * w));
  const double expected = th / cDeg + lag;
  WARN("tilting box flat clump, mu = 0.5, 2 deg/s: liggghts " << thL << " deg (mode " << repL["mode"] << "), seedlab "
                                                              << thO << " deg (truth " << repO["theta_truth_deg"]
                                                              << "); atan(mu) + lag = " << expected);
  CHECK(std::abs(thL - thO) <= 1.0);
  // Within one camera frame (0.04 deg), the inclinometer's half resolution and 0.3 deg of the
  // closed form (the onset is not a perfect step on a spring contact).
  CHECK(std::abs(thL - expected) <= 0.4);
  CHECK(std::abs(thO - expected) <= 0.4);
  CHECK(repL["mode"] == "slid");
  CHECK(std::abs(repL["placement_offset_m"].get<double>()) < 1e-7);  // a 20 nm insertion cube
  CHECK(rl->instrument.values.at(0) == Approx(std::tan(thL * cDeg)));
  CHECK(std::isnan(rl->truth.values.at(0)));
  const auto dir = fs::temp_directory_path() / "seedlab_liggghts_test_tilt_flat_liggghts";
  CHECK(fs::exists(dir / "tilt.csv"));
  CHECK(fs::exists(dir / "liggghts/rep0/in.seedlab"));
  CHECK(fs::exists(dir / "liggghts/rep0/walls.stl"));
}

TEST_CASE("liggghts: a small piling case on a frozen bed runs end to end, the bed does not move", "[liggghts][piling]") {
  if (!haveLiggghts()) return;
  // ~160 spheres of 6 mm on a one-layer frozen bed (~1700 soil spheres) of a 140 x 18 mm box.
  nlohmann::json o = rigs::test::pilingSmallCase();
  o["run.bed"] = "frozen";
  o["piling.max_time_s"] = 1.0;
  auto params = rigs::resolveParams(rigs::PilingBox().schema(), o, "test");
  REQUIRE(params);
  auto made = makeLiggghtsRig("piling_box", LaunchOptions{});
  REQUIRE(made);
  auto rl = runIn(**made, *params, "piling_liggghts");
  if (!rl) FAIL(rl.error());
  rigs::PilingBox ours;
  auto ro = runIn(ours, *params, "piling_ours");
  if (!ro) FAIL(ro.error());
  CHECK(rl->engine == "liggghts 3.8");
  const auto& repL = rl->extra["replicates"][0];
  const auto& repO = ro->extra["replicates"][0];
  const double aL = rl->instrument.values.at(0), tL = rl->truth.values.at(0);
  WARN("piling, 6 mm spheres, mu_r = 0.3, frozen bed: liggghts " << aL << " deg (truth " << tL << "), seedlab "
                                                                  << ro->instrument.values.at(0) << " deg (truth "
                                                                  << ro->truth.values.at(0) << "); bed moved "
                                                                  << repL["bed_max_displacement_m"] << " m");
  // The same bed and the same seeds on both engines.
  CHECK(rl->extra["bed"]["spheres"] == ro->extra["bed"]["spheres"]);
  CHECK(rl->extra["bed"]["spheres"].get<std::size_t>() > 1000);
  CHECK(repL["seeds"] == repO["seeds"]);
  CHECK(rl->extra["time_step_s"].get<double>() == ro->extra["time_step_s"].get<double>());
  // The frozen bed's atoms are in no integrator: none moved beyond the dump's 15 significant
  // digits (an integrated atom would fall g dt^2 ~ 2.5e-9 m in its first step alone).
  CHECK(repL["bed_max_displacement_m"].get<double>() < 1e-12);
  // The plate was lifted after the rest (within a step of ours) and a heap was read.
  const double dt = rl->extra["time_step_s"].get<double>();
  CHECK(std::abs(repL["lift_time_s"].get<double>() - repO["lift_time_s"].get<double>()) <= 1.5 * dt);
  CHECK(std::isfinite(aL));
  CHECK(std::abs(aL - tL) <= 1.0);
  CHECK(tL > 5.0);
  CHECK(tL < 70.0);
  const auto dir = fs::temp_directory_path() / "seedlab_liggghts_test_piling_liggghts";
  for (const char* f : {"heap_photo_r0.png", "heap_profile.csv", "piling_replicates.csv", "liggghts/rep0/in.seedlab",
                        "liggghts/rep0/plate.stl"})
    CHECK(fs::exists(dir / f));
}
