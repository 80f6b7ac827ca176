// The shipped effect catalogue (gap/effects.json) on the real rigs: every effect maps onto real
// rig settings of the rigs it declares, and each changes the physics in the expected direction
// and size (against closed forms where there is one). Quick presets; the frozen-bed run is
// [.slow] (it settles a soil layer, about 40 s).
#include <unistd.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

#include "gap/blind_test.hpp"
#include "gap/diagnose.hpp"
#include "gap/effects.hpp"
#include "gap/rig_simulator.hpp"
#include "rigs/params.hpp"
#include "rigs/rig.hpp"

using namespace dem;
using namespace dem::gap;

namespace {

EffectCatalogue realCatalogue() {
  auto c = loadEffectCatalogue(defaultEffectCataloguePath(SEEDLAB_SOURCE_DIR));
  if (!c) throw std::runtime_error(c.error());
  return *c;
}

RigSimulatorOptions simOptions(bool truth = false) {
  RigSimulatorOptions o;
  o.dataDir = std::filesystem::path(SEEDLAB_SOURCE_DIR) / "data";
  o.jobs = 2;
  o.defaultReps = 1;
  o.truth = truth;
  return o;
}

/// One rig run with the settings a model gives a quantity (through the catalogue).
rigs::RigResult runModel(const EffectCatalogue& cat, const Model& m, const Quantity& q) {
  auto cfg = composeConfig(m, cat);
  REQUIRE(cfg.has_value());
  auto over = rigOverrides(*cfg, q);
  REQUIRE(over.has_value());
  (*over)["data.materials"] = std::string(SEEDLAB_SOURCE_DIR) + "/data/paper/materials.json";
  const rigs::RigInfo* info = rigs::findRig(q.rig);
  REQUIRE(info);
  auto params = rigs::resolveParams(info->make()->schema(), *over, "test");
  REQUIRE(params.has_value());
  // A folder of its own per call: ctest runs the cases of this file in parallel processes.
  static int calls = 0;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("seedlab-gap-rig-effects-" + q.rig + "-" + std::to_string(::getpid()) + "-" + std::to_string(calls++));
  std::filesystem::create_directories(dir);
  auto silent = rigs::Progress::silent();
  rigs::RunContext ctx{.params = *params, .outDir = dir, .dataDir = std::filesystem::path(SEEDLAB_SOURCE_DIR) / "data",
                       .progress = &silent, .stop = nullptr};
  auto r = info->make()->run(ctx);
  std::filesystem::remove_all(dir);
  INFO((r ? std::string() : r.error()));
  REQUIRE(r.has_value());
  return *r;
}

double mean(const Simulator& sim, const Model& m, const Quantity& q) { return sim(m, {q}, 1).front().mean; }

}  // namespace

TEST_CASE("shipped catalogue: at least seven effects, each set on real settings of every rig it declares", "[gap][rigs]") {
  const auto cat = realCatalogue();
  CHECK(cat.effects.size() >= 7);
  CHECK(cat.find("bed_plasticity") == nullptr);  // needs a hysteretic contact law the engine lacks
  for (const auto& e : cat.effects) {
    INFO(e.name);
    Model m;
    std::vector<double> mid;
    for (const auto& p : e.params) mid.push_back(p.fromUnit(0.5));
    m.effects.emplace_back(e.name, mid);
    auto cfg = composeConfig(m, cat);
    REQUIRE(cfg.has_value());
    for (const auto& rig : e.rigs) {
      INFO(rig);
      const Quantity q = canonicalQuantity(rig, "soybean");
      auto with = rigOverrides(*cfg, q);
      auto without = rigOverrides(nlohmann::json::object(), q);
      REQUIRE(with.has_value());
      REQUIRE(without.has_value());
      CHECK(*with != *without);  // the effect changes this rig's settings
      auto params = rigs::resolveParams(rigs::findRig(rig)->make()->schema(), *with, "effect " + e.name);
      INFO((params ? std::string() : params.error()));
      CHECK(params.has_value());
    }
  }
  SECTION("a key no rig has is refused, naming it") {
    auto r = rigOverrides({{"engine.warp_drive", true}}, canonicalQuantity("drop_tower", "soybean"));
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().find("engine.warp_drive") != std::string::npos);
  }
  SECTION("{seed}, RIG:key and conditions") {
    auto r = rigOverrides({{"interaction.{seed}-soil.restitution", 0.3}, {"tilting_box:camera.fps", 25.0}},
                          {"drop_tower", "red_bean", "drop_height=400mm", "restitution", "1"});
    REQUIRE(r.has_value());
    CHECK((*r)["interaction.red_bean-soil.restitution"] == 0.3);
    CHECK_FALSE(r->contains("camera.fps"));
    CHECK((*r)["drop.height_m"].get<double>() == Approx(0.4));
    CHECK((*r)["run.seed_kind"] == "red_bean");
    // A lab design's camera settings ride in the condition, ';'-separated like the blind test's --condition.
    auto cam = rigOverrides(nlohmann::json::object(),
                            {"drop_tower", "sphere", "drop_height=2000mm;camera.reference=centroid;camera.view_height_m=0.3",
                             "restitution", "1"});
    REQUIRE(cam.has_value());
    CHECK((*cam)["drop.height_m"].get<double>() == Approx(2.0));
    CHECK((*cam)["camera.reference"] == "centroid");
    CHECK((*cam)["camera.view_height_m"].get<double>() == Approx(0.3));
    auto bad = rigOverrides(nlohmann::json::object(), {"drop_tower", "sphere", "ramp.length_m=0.1", "restitution", "1"});
    REQUIRE_FALSE(bad.has_value());
    CHECK(bad.error().find("'ramp.length_m' is not a setting of drop_tower") != std::string::npos);
  }
  SECTION("the shear box runs its report load alone unless the model lists the loads") {
    const auto q = canonicalQuantity("direct_shear", "soil");
    const auto& schema = rigs::findRig("direct_shear")->make()->schema();
    auto plain = rigOverrides(nlohmann::json::object(), q);
    REQUIRE(plain.has_value());
    CHECK((*plain)["shear.normal_loads_kPa"] == nlohmann::json::array({schema.find("shear.report_load_kPa")->defaultValue}));
    auto report = rigOverrides({{"shear.report_load_kPa", 150.0}}, q);
    REQUIRE(report.has_value());
    CHECK((*report)["shear.normal_loads_kPa"] == nlohmann::json::array({150.0}));
    auto listed = rigOverrides({{"shear.normal_loads_kPa", {50.0, 100.0}}}, q);
    REQUIRE(listed.has_value());
    CHECK((*listed)["shear.normal_loads_kPa"] == nlohmann::json::array({50.0, 100.0}));
    // Any other rig is left alone.
    CHECK_FALSE(rigOverrides(nlohmann::json::object(), canonicalQuantity("drop_tower", "soybean"))->contains("shear.normal_loads_kPa"));
  }
}

TEST_CASE("air drag: the drop's impact speed and rebound apex follow the closed forms of quadratic drag", "[gap][rigs]") {
  // A 6 mm sphere (soybean's material, 1370 kg/m^3) from H1 = 0.5 m with Cd = 1.5: k = rho_air Cd A / (2 m).
  // Fall: v1^2 = g/k (1 - exp(-2 k H1)); rise from u: h2 = ln(1 + k u^2 / g) / (2 k).
  const auto cat = realCatalogue();
  const Quantity q{"drop_tower", "sphere", "drop_height=500mm", "restitution", "1"};
  Model dragged;
  dragged.effects.push_back({"air_drag", {1.5}});
  const auto r0 = runModel(cat, Model{}, q);
  const auto r1 = runModel(cat, dragged, q);
  const double g = 9.81, h1 = 0.5, r = 0.003, rhoS = 1370.0, rhoAir = 1.204, cd = 1.5;
  const double area = std::numbers::pi * r * r, mass = rhoS * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double k = rhoAir * cd * area / (2.0 * mass);
  const auto& x0 = r0.extra["replicates"][0];
  const auto& x1 = r1.extra["replicates"][0];
  const double v0 = -x0["vz_before_m_s"].get<double>(), v1 = -x1["vz_before_m_s"].get<double>();
  CHECK(v0 == Approx(std::sqrt(2.0 * g * h1)).epsilon(0.003));
  CHECK(v1 == Approx(std::sqrt(g / k * (1.0 - std::exp(-2.0 * k * h1)))).epsilon(0.003));
  // The apex: the contact's own velocity ratio e (from the engine) launches u = e v1; drag lowers
  // the apex below the drag-free flight e^2 v1^2 / (2 g) by the closed-form amount within 5 %.
  const double e = x1["e_truth_velocity_ratio"].get<double>();
  const double u = e * v1;
  const double free = u * u / (2.0 * g);
  const double closed = std::log(1.0 + k * u * u / g) / (2.0 * k);
  const double h2 = x1["H2_truth_mm"].get<double>() * 1e-3;
  CHECK((free - h2) == Approx(free - closed).epsilon(0.05));
  // And against the drag-free run: the apex is lower by several percent.
  CHECK(h2 < 0.95 * x0["H2_truth_mm"].get<double>() * 1e-3);
}

TEST_CASE("instrument: a lower camera frame rate reads H2 low by g tau^2 / 2, tau the apex's offset from the nearest frame",
          "[gap][rigs]") {
  // The effect as the catalogue sets it (100 frames/s), at four frame phases a quarter frame
  // apart. Sampling theory: the apex falls tau from the nearest frame, the camera reads
  // H2 - g tau^2 / 2; averaged over a uniform phase that is g dt^2 / 24 low, at most g dt^2 / 8.
  // At 100 frames/s that is 0.04 to 0.12 mm, so the camera's image scale is made fine
  // (0.019 mm/px over 0..70 mm) for the loss to be seen above the pixel quantisation.
  const auto cat = realCatalogue();
  const Quantity q{"drop_tower", "sphere", "", "restitution", "1"};
  const double g = 9.81, fps = 100.0, T = 1.0 / fps;
  const int phases = 4;
  double predictedMean = 0.0, measuredMean = 0.0, pxMax = 0.0;
  for (int k = 0; k < phases; ++k) {
    const double phase = (k + 0.5) * T / phases;
    Model slow;
    slow.baseParams["drop_tower:camera.phase_s"] = phase;
    slow.baseParams["drop_tower:camera.width"] = 100;
    slow.baseParams["drop_tower:camera.height"] = 4000;
    slow.baseParams["drop_tower:camera.view_height_m"] = 0.07;
    slow.baseParams["drop_tower:camera.view_bottom_m"] = -0.005;
    slow.effects.push_back({"instrument", {fps, 0.001}});
    const auto r = runModel(cat, slow, q);
    REQUIRE(r.extra["camera"]["fps"].get<double>() == fps);
    const auto& rep = r.extra["replicates"][0];
    const double px = r.extra["camera"]["pixel_size_m"].get<double>();
    const double tApex = rep["apex_time_truth_s"].get<double>();
    const double tau = tApex - phase - std::round((tApex - phase) / T) * T;
    const double predicted = g * tau * tau / 2.0;
    const double measured = (rep["H2_truth_mm"].get<double>() - rep["H2_instrument_mm"].get<double>()) * 1e-3;
    INFO("phase " << phase * 1e3 << " ms: apex " << tau * 1e3 << " ms from a frame, predicted loss " << predicted * 1e3
                  << " mm, measured " << measured * 1e3 << " mm (pixel " << px * 1e3 << " mm)");
    REQUIRE(px < 0.02e-3);
    CHECK(std::abs(tau) <= T / 2.0 + 1e-12);
    CHECK(std::abs(measured - predicted) <= 1.5 * px);
    predictedMean += predicted / phases;
    measuredMean += measured / phases;
    pxMax = std::max(pxMax, px);
  }
  // Four phases a quarter frame apart: with u in [0, T/4) the smallest offset, the mean of tau^2 is
  // 3 T^2 / 32 - u (T/4 - u), which lies within T^2 / 96 of the uniform T^2 / 12. So the mean
  // loss is within g T^2 / 192 of g T^2 / 24, and the camera's mean within a pixel more.
  CHECK(std::abs(predictedMean - g * T * T / 24.0) <= g * T * T / 192.0 + 1e-12);
  CHECK(std::abs(measuredMean - g * T * T / 24.0) <= g * T * T / 192.0 + 1.5 * pxMax);
}

TEST_CASE("multi-contact correction brings a 9-sphere seed's rebound towards the single sphere's", "[gap][rigs]") {
  // The soybean (9 spheres) laid flat (fixed orientation), so that several of its spheres hit the
  // bed at once; the check sphere has the same seed-soil restitution 0.25 as a single contact.
  const auto cat = realCatalogue();
  auto sim = makeRigSimulator(cat, simOptions(true));
  Model flat;
  flat.baseParams["seed.orientation"] = "fixed";
  Model corrected = flat;
  corrected.effects.push_back({"multi_contact_correction", {}});
  const double single = mean(sim, flat, {"drop_tower", "sphere", "", "restitution", "1"});
  const double none = mean(sim, flat, {"drop_tower", "soybean", "", "restitution", "1"});
  const double avg = mean(sim, corrected, {"drop_tower", "soybean", "", "restitution", "1"});
  INFO("single " << single << ", 9 spheres " << none << ", corrected " << avg);
  CHECK(std::abs(avg - single) < std::abs(none - single));
}

TEST_CASE("size and shape spread: identical flat drops scatter, centred on the Table 1 seed", "[gap][rigs]") {
  // Released lying flat, every replicate of the Table 1 soybean is the same drop: no scatter at
  // all. With the spread each replicate draws a variant of other length-to-width ratio (T and
  // L x W kept, centred on Table 1), so the rebound scatters while its mean stays near the
  // baseline's (measured: 0.0390 +/- 0 against 0.0413 +/- 0.0046 over 6 replicates).
  const auto cat = realCatalogue();
  auto truth = makeRigSimulator(cat, simOptions(true));
  Model flat;
  flat.baseParams["seed.orientation"] = "fixed";
  flat.baseParams["run.reps"] = 6;
  Model spread = flat;
  spread.effects.push_back({"size_shape_spread", {}});
  const Quantity q{"drop_tower", "soybean", "", "restitution", "1"};
  const auto r0 = truth(flat, {q}, 1).front(), r1 = truth(spread, {q}, 1).front();
  INFO("Table 1 seed " << r0.mean << " +/- " << r0.sd << " (n " << r0.n << "), spread " << r1.mean << " +/- " << r1.sd
                       << " (n " << r1.n << ")");
  REQUIRE(r1.n == 6);
  CHECK(r0.sd < 1e-9 * r0.mean);
  CHECK(r1.sd > 0.05 * r0.mean);
  CHECK(std::abs(r1.mean - r0.mean) < 0.15 * r0.mean);
}

TEST_CASE("moist adhesion lowers the rebound and raises the tilt friction", "[gap][rigs][.slow]") {
  // The drop's change is below one camera pixel of H2 at this surface energy: compared on the
  // engine-state truth.
  const auto cat = realCatalogue();
  auto sim = makeRigSimulator(cat, simOptions());
  auto truth = makeRigSimulator(cat, simOptions(true));
  Model wet;
  wet.effects.push_back({"moist_adhesion", {0.002}});
  CHECK(mean(truth, wet, {"drop_tower", "sphere", "", "restitution", "1"}) <
        mean(truth, Model{}, {"drop_tower", "sphere", "", "restitution", "1"}));
  CHECK(mean(sim, wet, {"tilting_box", "soybean", "", "static_friction", "1"}) >
        mean(sim, Model{}, {"tilting_box", "soybean", "", "static_friction", "1"}));
}

TEST_CASE("rolling model and shape fidelity change how far a seed rolls off the ramp", "[gap][rigs]") {
  // EPSD rolling (type C) adds a viscous rolling damper to the same plastic torque limit: the
  // seed loses more energy per revolution and stops sooner. More spheres per seed smooth the
  // lobed surface of the 9-sphere fill: fewer lobe impacts per revolution, a longer roll.
  const auto cat = realCatalogue();
  auto sim = makeRigSimulator(cat, simOptions());
  const Quantity q{"ramp_45", "soybean", "", "distance", "mm"};
  Model base;
  base.baseParams["run.reps"] = 3;
  Model epsd = base, smooth = base;
  epsd.effects.push_back({"rolling_model", {0.7}});
  smooth.effects.push_back({"shape_fidelity", {30.0}});
  const double s0 = mean(sim, base, q), sE = mean(sim, epsd, q), sS = mean(sim, smooth, q);
  INFO("constant torque " << s0 << " mm, epsd " << sE << " mm, 30 spheres " << sS << " mm");
  CHECK(sE < 0.8 * s0);
  CHECK(sS > s0);
}

TEST_CASE("tilting box at its stop with no slip reads the end of its range, tan(tilt.max_deg)", "[gap][rigs]") {
  // A flat 4-sphere clump (it cannot roll) with mu_s = 2 (slides at atan 2 = 63.4 deg) on a box
  // that stops at 55 deg: the operator writes down mu >= tan 55 deg; the fit must not stop.
  const auto cat = realCatalogue();
  auto stats = std::make_shared<RigSimulatorStats>();
  auto sim = makeRigSimulator(cat, simOptions(), stats);
  const Quantity q{"tilting_box", "soybean", "", "static_friction", "1"};
  Model m;
  m.baseParams["run.reps"] = 1;
  m.baseParams["tilt.check_body"] = "flat_clump";
  m.baseParams["tilt.seeds"] = 1;
  m.baseParams["tilt.start_deg"] = 50.0;
  m.baseParams["tilt.max_deg"] = 55.0;
  m.baseParams["tilt.rate_deg_s"] = 20.0;
  m.baseParams["interaction.soybean-soil.static_friction"] = 2.0;
  CHECK(mean(sim, m, q) == Approx(std::tan(55.0 * std::numbers::pi / 180.0)).epsilon(1e-12));
  CHECK(stats->noSlip == 1);
  // Below the stop the same clump slides and is read as usual: atan 0.9 = 42.0 deg plus the
  // detection lag of a 1 mm threshold at 2 deg/s (0.47 deg, tiltDetectionTheory).
  m.baseParams["tilt.start_deg"] = 40.0;
  m.baseParams["tilt.rate_deg_s"] = 2.0;
  m.baseParams["interaction.soybean-soil.static_friction"] = 0.9;
  CHECK(mean(sim, m, q) == Approx(std::tan((std::atan(0.9) * 180.0 / std::numbers::pi + 0.47) * std::numbers::pi / 180.0)).epsilon(0.01));
  CHECK(stats->noSlip == 1);
}

TEST_CASE("bed roughness: a frozen particle bed shortens the roll", "[gap][rigs][.slow]") {
  const auto cat = realCatalogue();
  auto sim = makeRigSimulator(cat, simOptions());
  const Quantity q{"ramp_45", "soybean", "", "distance", "mm"};
  Model base;
  base.baseParams["run.reps"] = 3;
  Model rough = base;
  rough.effects.push_back({"bed_roughness", {}});
  CHECK(mean(sim, rough, q) < 0.8 * mean(sim, base, q));
}

TEST_CASE("blind test on the real drop tower: hidden air drag or frame rate, named from the lab file", "[gap][rigs]") {
  const auto cat = realCatalogue();
  BlindTestOptions o;
  o.quantities = {{"drop_tower", "sphere", "", "restitution", "1"},
                  {"drop_tower", "sphere", "drop_height=500mm", "restitution", "1"}};
  o.replicates = 3;
  o.measurementCv = 0.01;  // the camera's reading noise of the README's blind campaign
  o.effects = {"air_drag", "instrument"};
  o.diagnosis.fitBudget = 6;
  o.diagnosis.fitStarts = 1;
  o.diagnosis.historySamples = 0;
  o.diagnosis.bootstrap = 0;
  o.diagnosis.parameterErrors = false;
  o.diagnosis.refitBaseline = false;
  o.diagnosis.useSurrogates = true;
  o.diagnosis.surrogateValidationCalls = 1;
  o.diagnosis.simReplicates = 1;
  o.workDir = std::filesystem::temp_directory_path() / "seedlab-gap-blind-rig-test";
  auto stats = std::make_shared<RigSimulatorStats>();
  // Four draws, both effects among them: guessing names all four with probability 1/16.
  auto r = blindTest(rigSimulatorFactory(cat, simOptions(), stats, true), cat, 4, 5, o);
  REQUIRE(r.has_value());
  INFO(r->text());
  REQUIRE(r->draws.size() == 4);
  std::set<std::string> hidden;
  for (const auto& d : r->draws) hidden.insert(d.hidden);
  CHECK(hidden.size() == 2);
  CHECK(r->top1Accuracy == 1.0);
  CHECK(r->text().find("top-1 accuracy: ") != std::string::npos);
  std::filesystem::remove_all(o.workDir);
}

TEST_CASE("an effect acts only on the rigs it declares: another rig reuses the baseline's runs", "[gap][rigs]") {
  const auto cat = realCatalogue();
  const EffectSpec* drag = cat.find("air_drag");
  REQUIRE(drag);
  REQUIRE(drag->touches("drop_tower"));
  REQUIRE_FALSE(drag->touches("tilting_box"));
  auto stats = std::make_shared<RigSimulatorStats>();
  auto sim = makeRigSimulator(cat, simOptions(), stats);
  Model base;
  Model dragged = base;
  dragged.effects.push_back({"air_drag", {drag->params.front().hi}});
  const Quantity tilt = canonicalQuantity("tilting_box", "soybean");
  const double t0 = mean(sim, base, tilt);
  const long runs = stats->runs;
  CHECK(mean(sim, dragged, tilt) == t0);  // the same run: served from the cache
  CHECK(stats->runs == runs);
  // On the rig it declares, it runs and slows the fall (a lower rebound reading or none at all).
  const Quantity drop = canonicalQuantity("drop_tower", "soybean");
  const double e0 = mean(sim, base, drop);
  const long runs2 = stats->runs;
  const double e1 = mean(sim, dragged, drop);
  INFO("rebound reading without drag " << e0 << ", with drag " << e1);
  CHECK((std::isnan(e1) || e1 < e0));
  CHECK(stats->runs > runs2);
}

TEST_CASE("rig simulator cache file: a second simulator resumes the finished runs, also those of a call that failed",
          "[gap][rigs]") {
  const auto cat = realCatalogue();
  const auto dir = std::filesystem::temp_directory_path() / ("seedlab-gap-cache-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto opt = simOptions();
  opt.cacheFile = dir / "rig_runs.json";
  opt.codeVersion = "test build";
  const Quantity drop{"drop_tower", "sphere", "", "restitution", "1"};
  const Quantity ramp = canonicalQuantity("ramp_45", "sphere");
  // The drop camera looks a metre above the bed: its runs fail; the ramp's finish.
  Model blind;
  blind.baseParams["drop_tower:camera.view_bottom_m"] = 1.0;
  blind.baseParams["drop_tower:camera.view_height_m"] = 0.1;
  auto s1 = std::make_shared<RigSimulatorStats>();
  {
    auto sim = makeRigSimulator(cat, opt, s1);
    CHECK_THROWS_WITH(sim(blind, {ramp, drop}, 1), Catch::Contains("does not see the seed"));
  }
  REQUIRE(std::filesystem::exists(opt.cacheFile));
  const long rampRuns = s1->runs - 1;  // one replicate run of the drop failed (after the ramp's ran)
  REQUIRE(s1->runs >= 2);
  // A new simulator on the same file runs nothing for the ramp, and gives the same numbers as a
  // fresh simulator without the file.
  auto s2 = std::make_shared<RigSimulatorStats>();
  auto resumed = makeRigSimulator(cat, opt, s2)(blind, {ramp}, 1);
  CHECK(s2->runs == 0);
  CHECK(s2->cacheHits >= rampRuns);
  auto plain = simOptions();
  auto fresh = makeRigSimulator(cat, plain)(blind, {ramp}, 1);
  CHECK(resumed.front().values == fresh.front().values);
  // Another build does not use the file.
  auto s3 = std::make_shared<RigSimulatorStats>();
  opt.codeVersion = "another build";
  (void)makeRigSimulator(cat, opt, s3)(blind, {ramp}, 1);
  CHECK(s3->runs > 0);
  // A damaged file is named, with the entry that is wrong.
  {
    std::ifstream in(opt.cacheFile);
    auto j = nlohmann::json::parse(in);
    in.close();
    REQUIRE(!j["runs"].empty());
    j["runs"][0].erase("values");
    std::ofstream(opt.cacheFile) << j.dump();
  }
  CHECK_THROWS_WITH(makeRigSimulator(cat, opt), Catch::Contains(opt.cacheFile.string()) && Catch::Contains("runs[0]"));
  std::filesystem::remove_all(dir);
}
