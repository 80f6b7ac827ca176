// TiltingBox against closed forms. A block on a plane with Coulomb friction mu slides at
// tan(theta) = mu. Once it slides, a = g (sin - mu cos) grows as g (cos + mu sin) theta' t, so the
// box camera sees it cover the slip threshold s after t = (6 s / (g (cos + mu sin) theta'))^(1/3)
// (the instrument's lag). A sphere with no rolling resistance rolls at once: a = 5/7 g sin(theta'
// t), so it covers s after t = (42 s / (5 g theta'))^(1/3), and it rolls (no slip at the contact).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "rigs/params.hpp"
#include "rigs/progress.hpp"
#include "rig_test_helpers.hpp"
#include "rigs/tilting_box.hpp"

using namespace dem::rigs;

namespace {

std::expected<RigResult, std::string> runTilt(nlohmann::json overrides, const std::string& name) {
  return test::runRig<TiltingBox>(std::move(overrides), "tilting_box_" + name);
}

constexpr double cG = 9.81, cDeg = std::numbers::pi / 180.0;
constexpr double cMu = 0.5, cThreshold = 1e-3;

nlohmann::json flatClump(double rateDeg) {
  return {{"run.seed_kind", "sphere"},
          {"tilt.check_body", "flat_clump"},
          {"tilt.seeds", 1},
          {"tilt.start_deg", 24.0},  // settle below the slip angle, tilt slowly through it
          {"tilt.rate_deg_s", rateDeg},
          {"interaction.sphere-soil.static_friction", cMu},
          {"interaction.sphere-soil.rolling_friction", 0.0}};
}

/// Lag of the camera's 1 mm reading behind the onset of sliding (deg).
double slideLagDeg(double rateDeg) {
  const double th = std::atan(cMu), w = rateDeg * cDeg;
  return rateDeg * std::cbrt(6.0 * cThreshold / (cG * (std::cos(th) + cMu * std::sin(th)) * w));
}

}  // namespace

TEST_CASE("tilting box: a flat clump with mu = 0.5 on a plane slips at atan(0.5) = 26.6 +/- 0.7 deg",
          "[rig][tilting_box]") {
  const double rate = 1.0;
  auto r = runTilt(flatClump(rate), "clump");
  REQUIRE(r);
  const auto& rep = r->extra["replicates"][0];
  const double thetaInst = rep["theta_instrument_deg"].get<double>();
  const double thetaTruth = rep["theta_truth_deg"].get<double>();
  const double expected = std::atan(cMu) / cDeg;
  INFO("instrument " << thetaInst << " deg, truth (friction limit) " << thetaTruth << " deg, expected " << expected);
  CHECK(std::abs(thetaInst - expected) <= 0.7);
  CHECK(std::abs(thetaTruth - expected) <= 0.1);
  CHECK(rep["mode"] == "slid");
  // A block slides without turning: its contact points slip as far as it moves (ratio 1).
  CHECK(rep["slip_to_displacement_ratio"].get<double>() == Approx(1.0).epsilon(0.05));
  CHECK(std::abs(r->instrument.values[0] - cMu) <= std::tan((expected + 0.7) * cDeg) - cMu);
  // The instrument lags the truth by the time the sliding clump takes to cover 1 mm (plus at most
  // one camera frame and the inclinometer's half resolution).
  const double lag = slideLagDeg(rate);
  CHECK(std::abs((thetaInst - thetaTruth) - lag) <= rate / 50.0 + 0.05 + 0.05);
  WARN("tilting box flat clump, 1 deg/s: theta instrument = " << thetaInst << " deg (mu = " << r->instrument.values[0]
                                                              << "), truth = " << thetaTruth << " deg, predicted lag "
                                                              << lag << " deg");
  CHECK(std::filesystem::exists(test::runDir("tilting_box_clump") / "tilt.csv"));
}

TEST_CASE("tilting box: the friction-limit angle does not depend on the tilt rate; the reading's lag does, as "
          "predicted",
          "[rig][tilting_box]") {
  auto slow = runTilt(flatClump(1.0), "rate1");
  auto fast = runTilt(flatClump(4.0), "rate4");
  REQUIRE(slow);
  REQUIRE(fast);
  const auto& a = slow->extra["replicates"][0];
  const auto& b = fast->extra["replicates"][0];
  const double truthSlow = a["theta_truth_deg"].get<double>(), truthFast = b["theta_truth_deg"].get<double>();
  const double instSlow = a["theta_instrument_deg"].get<double>(), instFast = b["theta_instrument_deg"].get<double>();
  INFO("truth " << truthSlow << " / " << truthFast << " deg, instrument " << instSlow << " / " << instFast << " deg");
  CHECK(std::abs(truthSlow - truthFast) <= 0.1);
  const double lagDiff = slideLagDeg(4.0) - slideLagDeg(1.0);
  CHECK(std::abs((instFast - instSlow) - lagDiff) <= 4.0 / 50.0 + 0.15);
  WARN("tilting box rate check: truth " << truthSlow << " (1 deg/s) vs " << truthFast << " (4 deg/s); instrument "
                                        << instSlow << " vs " << instFast << " (predicted lag difference " << lagDiff
                                        << " deg)");
}

TEST_CASE("tilting box: a sphere with no rolling resistance rolls at once, and is reported as rolling",
          "[rig][tilting_box]") {
  const double rate = 1.0;
  auto r = runTilt({{"run.seed_kind", "sphere"},
                    {"tilt.seeds", 1},
                    {"tilt.rate_deg_s", rate},
                    {"tilt.start_deg", 0.0},
                    {"engine.rolling_model", "none"},
                    {"interaction.sphere-soil.static_friction", cMu},
                    {"interaction.sphere-soil.rolling_friction", 0.0}},
                   "sphere");
  REQUIRE(r);
  const auto& rep = r->extra["replicates"][0];
  CHECK(rep["mode"] == "rolled");
  // Rolling without slip: the contact point's slip distance is a vanishing share of the sphere's
  // displacement (exactly 0 for ideal rolling; a sliding block would read about 1).
  CHECK(rep["slip_to_displacement_ratio"].get<double>() < 0.01);
  const double thetaInst = rep["theta_instrument_deg"].get<double>();
  // Rolling from theta = 0: s = 5/7 g theta' t^3 / 6 reaches the threshold at
  const double tRoll = std::cbrt(42.0 * cThreshold / (5.0 * cG * rate * cDeg));
  const double expected = rate * tRoll;
  INFO("instrument " << thetaInst << " deg, rolling prediction " << expected << " deg");
  CHECK(std::abs(thetaInst - expected) <= rate / 50.0 + 0.1);
  CHECK(std::isnan(rep["theta_truth_deg"].is_number() ? rep["theta_truth_deg"].get<double>() : std::nan("")));
  WARN("tilting box sphere: read at " << thetaInst << " deg, rolling prediction " << expected << " deg, mode "
                                      << rep["mode"] << ", slip/displacement " << rep["slip_to_displacement_ratio"]);
}

TEST_CASE("tilting box: a frozen soil bed moves with the box and its roughness holds a sphere that rolls on a plane",
          "[rig][tilting_box]") {
  // On the plane a sphere with no rolling resistance rolls at once (the test above); nested in the
  // hollows of a frozen bed of 2.4-3 mm soil particles it must climb out, which takes a tilt of
  // the order of the hollow's lip angle. The bed spheres follow the box's rigid motion
  // (World::addKinematicGroup): if they did not, the sphere would be dragged by the box walls or
  // left behind at once.
  nlohmann::json o = {{"run.seed_kind", "sphere"},
                      {"tilt.seeds", 1},
                      {"tilt.rate_deg_s", 40.0},  // fast, so that the suite stays in budget under the sanitizers
                      {"tilt.start_deg", 0.0},
                      {"tilt.box_length_m", 0.04},
                      {"tilt.box_width_m", 0.03},
                      {"tilt.settle_s", 0.4},  // long enough to roll off any perch into a hollow
                      {"interaction.sphere-soil.rolling_friction", 0.0}};
  auto plane = runTilt(o, "bed_plane");
  REQUIRE(plane);
  o["run.bed"] = "frozen";
  auto frozen = runTilt(o, "bed_frozen");
  REQUIRE(frozen);
  const double onPlane = plane->extra["replicates"][0]["theta_instrument_deg"].get<double>();
  const double onBed = frozen->extra["replicates"][0]["theta_instrument_deg"].get<double>();
  WARN("tilting box, sphere with no rolling resistance: moves at " << onPlane << " deg on the plane, " << onBed
                                                                    << " deg on the frozen bed");
  CHECK(onBed > onPlane + 5.0);
  // A live bed is refused with the reason.
  o["run.bed"] = "live";
  auto live = runTilt(o, "bed_live");
  REQUIRE_FALSE(live);
  CHECK(live.error().find("frozen") != std::string::npos);
}
