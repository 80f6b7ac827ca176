// The engine verification cases (dem::verify, `seedlab verify`): every case passes, and the
// pass/fail judgement itself is checked so that a wrong result cannot be reported as a pass.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <set>

#include "dem/verification.hpp"

using namespace dem::verify;

namespace {

/// Runs one case by its exact name and checks every row it reports.
void checkCase(const CaseInfo& info) {
  RunOptions o;
  o.filter = info.name;
  std::size_t rows = 0;
  for (const CaseResult& r : runCases(o)) {
    if (r.name != info.name) continue;  // a longer name containing this one
    ++rows;
    INFO(r.name << ": " << r.quantity << ": expected " << r.expected << " " << r.unit << " (" << r.source << "), obtained "
                << r.obtained << ", rel. error " << r.relError << " > tolerance " << r.tolerance << "; " << r.detail);
    CHECK(r.pass);
  }
  REQUIRE(rows > 0);
}

}  // namespace

TEST_CASE("Every engine verification case passes", "[engine][verify]") {
  for (const CaseInfo& info : listCases()) {
    if (info.slow) continue;
    DYNAMIC_SECTION(info.name) { checkCase(info); }
  }
}

TEST_CASE("The slow engine verification cases pass (bisections, 2 threads)", "[engine][verify]") {
  for (const CaseInfo& info : listCases()) {
    if (!info.slow) continue;
    DYNAMIC_SECTION(info.name) { checkCase(info); }
  }
}

TEST_CASE("Verification rows judge pass and fail from the numbers", "[engine][verify]") {
  // A wrong expectation fails; relError is relative, or absolute when expected == 0.
  const CaseResult off = makeResult("c", "q", 1.0, 1.02, 0.01, "src", "-");
  CHECK_FALSE(off.pass);
  CHECK(off.relError == Approx(0.02));
  const CaseResult near = makeResult("c", "q", -2.0, -2.01, 0.01, "src", "-");
  CHECK(near.pass);
  CHECK(near.relError == Approx(0.005));
  CHECK_FALSE(makeResult("c", "q", 0.0, 1e-3, 1e-6, "src", "m").pass);
  CHECK(makeResult("c", "q", 0.0, 0.0, 0.0, "src", "m").pass);
  CHECK_FALSE(makeResult("c", "q", 1.0, std::numeric_limits<double>::quiet_NaN(), 1.0, "src", "-").pass);
  CHECK(relativeError(3.0, 0.0) == 3.0);

  // A real case with its tolerances tightened a trillion-fold fails on every measured quantity.
  RunOptions tight;
  tight.filter = "chung_ooi_1";
  tight.toleranceScale = 1e-12;
  const auto rows = runCases(tight);
  REQUIRE(rows.size() == 8);
  for (const auto& r : rows) {
    INFO(r.quantity << ": rel. error " << r.relError << ", tolerance " << r.tolerance);
    CHECK_FALSE(r.pass);
  }
}

TEST_CASE("Verification cases have unique names and the filter selects by substring", "[engine][verify]") {
  std::set<std::string> names;
  for (const auto& c : listCases()) {
    CHECK(names.insert(c.name).second);
    CHECK_FALSE(c.description.empty());
  }
  CHECK(names.size() >= 25);
  CHECK(matchesFilter("chung_ooi_3", ""));
  CHECK(matchesFilter("chung_ooi_3", "ooi"));
  CHECK(matchesFilter("bond_shear", "jkr,bond"));
  CHECK_FALSE(matchesFilter("bond_shear", "jkr,energy"));
  CHECK(runCases("no_such_case").empty());
}
