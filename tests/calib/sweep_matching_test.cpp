// Sweep matching against hand-worked cases.
#include "calib/sweep_matching.hpp"

#include <catch2/catch.hpp>

using namespace dem::calib;

TEST_CASE("Sweep matching: levels inside the band and the interpolated crossing", "[model]") {
  // Static-friction sweep 0.40..0.65; simulated angle rises 2 deg per 0.05 from 20 deg.
  std::vector<SweepLevel> levels;
  for (int i = 0; i < 6; ++i) levels.push_back({0.40 + 0.05 * i, 20.0 + 2.0 * i, 0.5});
  // Lab 25 +- 1.5 deg: 24 (0.50) and 26 (0.55) inside; crossing at 0.50 + 0.05 * (1/2) = 0.525.
  auto m = matchSweep(levels, LabBand{25.0, 1.5});
  REQUIRE(m.has_value());
  CHECK(m->inside == std::vector<bool>{false, false, true, true, false, false});
  REQUIRE(m->matchingLevels.size() == 2);
  CHECK(m->matchingLevels[0] == Approx(0.50));
  CHECK(m->matchingLevels[1] == Approx(0.55));
  REQUIRE(m->crossingLevel.has_value());
  CHECK(*m->crossingLevel == Approx(0.525));
  CHECK(m->crossings.size() == 1);
  // Lab 24.5: crossing at 0.5 + 0.05 * 0.25; closest level 0.50.
  auto m2 = matchSweep(levels, LabBand{24.5, 0.2});
  REQUIRE(m2.has_value());
  CHECK(*m2->crossingLevel == Approx(0.5125));
  CHECK(m2->matchingLevels.empty());
  CHECK(m2->closestLevel == Approx(0.50));
}

TEST_CASE("Sweep matching: non-monotone curve crosses twice - no crossing - bad input", "[model]") {
  std::vector<SweepLevel> levels{{0.1, 10.0, 0.0}, {0.2, 14.0, 0.0}, {0.3, 12.0, 0.0}, {0.4, 8.0, 0.0}};
  auto m = matchSweep(levels, LabBand{11.0, 0.5});
  REQUIRE(m.has_value());
  REQUIRE(m->crossings.size() == 2);
  CHECK(m->crossings[0] == Approx(0.125));   // 10 -> 14: 1/4 of the way
  CHECK(m->crossings[1] == Approx(0.325));   // 12 -> 8: 1/4 of the way
  auto none = matchSweep(levels, LabBand{20.0, 1.0});
  REQUIRE(none.has_value());
  CHECK_FALSE(none->crossingLevel.has_value());
  CHECK(none->closestIndex == 1);
  CHECK_FALSE(matchSweep({}, LabBand{1.0, 0.1}).has_value());
  CHECK_FALSE(matchSweep(levels, LabBand{1.0, -0.1}).has_value());
}
