// DropTower against closed forms: a sphere of restitution e dropped from H1 rebounds to
// H2 = e^2 H1 (e = sqrt(H2/H1)); a camera with frame interval T sees the parabola's apex only at
// its frames, so it reads H2 low by g dt^2 / 2 where dt is the apex's distance from the nearest
// frame (sampling theory; the apex time follows from the fall time sqrt(2 H1 / g) and the
// rebound's rise time e sqrt(2 g H1) / g).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "rigs/drop_tower.hpp"
#include "rigs/params.hpp"
#include "rigs/progress.hpp"
#include "rig_test_helpers.hpp"

using namespace dem::rigs;

namespace {

std::expected<RigResult, std::string> runDrop(nlohmann::json overrides, const std::string& name) {
  return test::runRig<DropTower>(std::move(overrides), "drop_tower_" + name);
}

constexpr double cG = 9.81, cH1 = 0.2, cE = 0.5;

nlohmann::json sphereOnPlane() {
  return {{"run.seed_kind", "sphere"}, {"run.bed", "plane"}, {"interaction.sphere-soil.restitution", cE}};
}

/// Apex time of the first rebound (contact duration neglected: it is under a millisecond).
double apexTime(double e) {
  const double tFall = std::sqrt(2.0 * cH1 / cG);
  return tFall + e * cG * tFall / cG;
}

}  // namespace

TEST_CASE("drop tower: a sphere with e = 0.5 on a plane reads 0.50 +/- 0.02 at 500 frames/s", "[rig][drop_tower]") {
  auto r = runDrop(sphereOnPlane(), "e05_500fps");
  REQUIRE(r);
  REQUIRE(r->instrument.values.size() == 1);
  const double eCam = r->instrument.values[0], eTruth = r->truth.values[0];
  const auto& rep = r->extra["replicates"][0];
  INFO("instrument e = " << eCam << ", truth (from engine H2) e = " << eTruth << ", H2 camera = "
                         << rep["H2_instrument_mm"] << " mm, H2 truth = " << rep["H2_truth_mm"] << " mm");
  CHECK(std::abs(eCam - cE) <= 0.02);
  // The engine's own restitution, by the velocity ratio, is the input value.
  CHECK(std::abs(eTruth - cE) <= 0.02);
  // The camera's H2 agrees with the engine's H2 to within the sampling loss at 2 ms plus 2 pixels.
  const double px = r->extra["camera"]["pixel_size_m"].get<double>();
  const double t = 1.0 / 500.0;
  CHECK(std::abs(rep["H2_instrument_mm"].get<double>() - rep["H2_truth_mm"].get<double>()) * 1e-3 <=
        cG * t * t / 8.0 + 2.0 * px);
  CHECK(std::filesystem::exists(test::runDir("drop_tower_e05_500fps") / "trajectory.csv"));
  WARN("drop tower 500 fps: e camera = " << eCam << ", e truth = " << eTruth);
}

TEST_CASE("drop tower: at 60 frames/s the camera misses the apex and reads e low, as sampling theory predicts",
          "[rig][drop_tower]") {
  const double fps = 60.0, T = 1.0 / fps;
  // A fine image scale (0.05 mm/px over the rebound's 0..60 mm) so that the sampling loss of a few
  // tenths of a millimetre is seen above the pixel quantisation.
  nlohmann::json o = sphereOnPlane();
  o["camera.fps"] = fps;
  o["camera.width"] = 100;
  o["camera.height"] = 1400;
  o["camera.view_height_m"] = 0.07;
  o["camera.view_bottom_m"] = -0.005;

  // The sampling prediction: frames at phase + k T; the engine's apex time t_a (from its exact
  // trajectory) lies dt from the nearest frame; the camera reads H2 low by g dt^2 / 2.
  auto check = [&](const RigResult& r, double phase) {
    const auto& rep = r.extra["replicates"][0];
    const double h2Truth = rep["H2_truth_mm"].get<double>() * 1e-3;
    const double h2Cam = rep["H2_instrument_mm"].get<double>() * 1e-3;
    const double px = r.extra["camera"]["pixel_size_m"].get<double>();
    const double tApex = rep["apex_time_truth_s"].get<double>();
    const double dt = tApex - phase - std::round((tApex - phase) / T) * T;
    const double loss = cG * dt * dt / 2.0;
    const double eExpected = std::sqrt((h2Truth - loss) / cH1);
    const double eCam = r.instrument.values[0], eH2Truth = rep["e_from_H2_truth"].get<double>();
    INFO("apex " << dt * 1e3 << " ms from the nearest frame: predicted loss " << loss * 1e3 << " mm; measured "
                 << (h2Truth - h2Cam) * 1e3 << " mm (pixel " << px * 1e3 << " mm)");
    CHECK(std::abs((h2Truth - h2Cam) - loss) <= 1.5 * px);
    CHECK(std::abs(eCam - eExpected) <= 0.001);
    WARN("drop tower 60 fps, phase " << phase * 1e3 << " ms: e camera = " << eCam << ", e from engine H2 = "
                                     << eH2Truth << ", e truth (from engine H2) = " << r.truth.values[0]
                                     << ", sampling prediction " << eExpected << "; bias " << eCam - eH2Truth
                                     << " (predicted " << eExpected - eH2Truth << ")");
    return std::pair{h2Truth - h2Cam, loss};
  };
  SECTION("the apex falls near the middle between two frames") {
    // Phase chosen from the closed-form apex time of e = 0.5; the engine's own e moves the apex
    // by about a millisecond, which the prediction takes from the engine's trajectory.
    const double phase = std::fmod(apexTime(cE) + 0.5 * T, T);
    o["camera.phase_s"] = phase;
    auto r = runDrop(o, "e05_60fps_mid");
    REQUIRE(r);
    auto [measured, predicted] = check(*r, phase);
    CHECK(predicted > cG * T * T / 32.0);  // the apex is at least T/4 from a frame: a loss of > 0.1 mm
    CHECK(measured > 0.0);                 // biased low
    CHECK(r->instrument.values[0] < r->extra["replicates"][0]["e_from_H2_truth"].get<double>());
  }
  SECTION("frame clock started at the release") {
    auto r = runDrop(o, "e05_60fps_zero");
    REQUIRE(r);
    check(*r, 0.0);
  }
}

TEST_CASE("drop tower: from 2 m the run lasts until the seed rests, so the camera reads H2 from the rest height",
          "[rig][drop_tower]") {
  // The geometric series of rebounds of e = 0.5 from 2 m lasts t_f (1 + 2e/(1-e)) = 1.9 s, more
  // than the 1 s a 0.2 m drop needs. The camera (0.6 m of view above the bed, centroid) must see
  // the seed at rest; its H2 then agrees with the engine's within the sampling loss and 2 pixels.
  nlohmann::json o = sphereOnPlane();
  o["drop.height_m"] = 2.0;
  o["camera.reference"] = "centroid";
  o["camera.view_height_m"] = 0.6;
  o["camera.view_bottom_m"] = -0.01;
  auto r = runDrop(o, "e05_2m");
  REQUIRE(r);
  const auto& rep = r->extra["replicates"][0];
  const double px = r->extra["camera"]["pixel_size_m"].get<double>(), t = 1.0 / 500.0;
  INFO("end " << rep["end_time_s"] << " s, at rest " << rep["at_rest"] << ", H2 camera " << rep["H2_instrument_mm"]
              << " mm, truth " << rep["H2_truth_mm"] << " mm, pixel " << px * 1e3 << " mm");
  CHECK(rep["at_rest"].get<bool>());
  CHECK(rep["end_time_s"].get<double>() > std::sqrt(2.0 * 2.0 / cG) * (1.0 + 2.0 * 0.45 / 0.55));
  CHECK(std::abs(rep["H2_instrument_mm"].get<double>() - rep["H2_truth_mm"].get<double>()) * 1e-3 <=
        cG * t * t / 8.0 + 2.0 * px);
  CHECK(std::abs(rep["rest_height_instrument_mm"].get<double>() - rep["rest_height_truth_mm"].get<double>()) * 1e-3 <=
        2.0 * px);
}

TEST_CASE("drop tower: bad settings give clear errors", "[rig][drop_tower]") {
  auto live = runDrop({{"run.bed", "live"}}, "live");
  REQUIRE_FALSE(live);
  CHECK(live.error().find("live") != std::string::npos);
  auto bad = runDrop({{"camera.reference", "middle"}}, "badref");
  REQUIRE_FALSE(bad);
}

TEST_CASE("drop tower: a seed out of the camera's view is a set-up error; a rebound below its resolution is a reading",
          "[rig][drop_tower]") {
  SECTION("the view starts a metre above the bed: the camera never sees the seed come to rest") {
    auto o = sphereOnPlane();
    o["camera.view_bottom_m"] = 1.0;
    o["camera.view_height_m"] = 0.1;
    auto r = runDrop(o, "out_of_view");
    REQUIRE_FALSE(r);
    CHECK_THAT(r.error(), Catch::Contains("does not see the seed") && Catch::Contains("camera.view_"));
    CHECK_THAT(r.error(), !Catch::Contains("saw no rebound"));
  }
  SECTION("e = 0.01 from 200 mm: H2 = e^2 H1 = 0.02 mm, under half of a 0.25 mm pixel") {
    auto o = sphereOnPlane();
    o["interaction.sphere-soil.restitution"] = 0.01;
    auto r = runDrop(o, "below_resolution");
    REQUIRE_FALSE(r);
    CHECK_THAT(r.error(), Catch::Contains("saw no rebound") && Catch::Contains("stayed in view"));
  }
}
