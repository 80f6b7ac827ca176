// Ramp45 against the closed forms of a sphere rolling without slip under a type-A (constant)
// rolling torque mu_r F_n R: on the incline a = 5/7 g (sin a - mu_r cos a), on the floor the
// deceleration 5/7 g mu_r (I = 2/5 m R^2); and the ruler against the exact rest position.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>

#include "rigs/params.hpp"
#include "rigs/progress.hpp"
#include "rig_test_helpers.hpp"
#include "rigs/ramp_45.hpp"

using namespace dem::rigs;

namespace {

std::expected<RigResult, std::string> runRamp(nlohmann::json overrides, const std::string& name) {
  return test::runRig<Ramp45>(std::move(overrides), "ramp_" + name);
}

}  // namespace

TEST_CASE("ramp: a sphere with type-A rolling resistance follows 5/7 g (sin - mu_r cos) and 5/7 g mu_r",
          "[rig][ramp]") {
  const double muR = 0.2, g = 9.81, a = std::numbers::pi / 4;
  auto r = runRamp({{"run.seed_kind", "sphere"},
                    {"run.bed", "plane"},
                    {"engine.rolling_model", "constant_torque"},
                    {"interaction.sphere-soil.rolling_friction", muR},
                    {"interaction.sphere-soil.static_friction", 1.0}},
                   "closed_form");
  if (!r) FAIL(r.error());
  REQUIRE(r->instrument.values.size() == 1);
  const auto& rep = r->extra["replicates"][0];
  REQUIRE(rep["incline_acceleration_m_s2"].is_number());
  REQUIRE(rep["floor_deceleration_m_s2"].is_number());
  const double aIncline = rep["incline_acceleration_m_s2"].get<double>();
  const double aFloor = rep["floor_deceleration_m_s2"].get<double>();
  const double expIncline = 5.0 / 7.0 * g * (std::sin(a) - muR * std::cos(a));
  const double expFloor = 5.0 / 7.0 * g * muR;
  INFO("incline " << aIncline << " vs " << expIncline << ", floor " << aFloor << " vs " << expFloor << ", S "
                  << r->instrument.values[0] << " mm (truth " << r->truth.values[0] << " mm)");
  std::cout << "[ramp] incline " << aIncline << " m/s^2 (closed form " << expIncline << "), floor " << aFloor
            << " m/s^2 (closed form " << expFloor << "), S ruler " << r->instrument.values[0] << " mm, truth "
            << r->truth.values[0] << " mm; " << rep.dump() << "\n";
  CHECK(std::abs(aIncline - expIncline) < 0.02 * expIncline);
  CHECK(std::abs(aFloor - expFloor) < 0.02 * expFloor);
  // The ruler reads the rest position within 0.5 mm of truth.
  CHECK(std::abs(r->instrument.values[0] - r->truth.values[0]) <= 0.5);
  // The rest position is on the floor, short of the no-loss bound v_foot^2 / (2 a_floor).
  const double bound = 2 * expIncline * 0.1 / (2 * expFloor) * 1e3;
  CHECK(r->truth.values[0] > 0.0);
  CHECK(r->truth.values[0] < bound);
}

TEST_CASE("ramp: a live bed is refused with a reason", "[rig][ramp]") {
  auto r = runRamp({{"run.bed", "live"}}, "live");
  REQUIRE_FALSE(r);
  CHECK(r.error().find("run.bed = live") != std::string::npos);
}
