// analyzeDesignTable on the paper's Box-Behnken shear table (Table 4): the report runs and
// carries every section; structural figures follow from the design (46 runs, 5 factors, 6
// centre points; df Model 20 = 21 terms - 1, Residual 25 = 46 - 21, Pure error 5 = 6 - 1).
#include "calib/design_table.hpp"
#include "calib/report.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace dem::calib;

namespace {
const std::string cShearCsv = std::string(SEEDLAB_SOURCE_DIR) + "/data/paper/shear_bbd_runs.csv";

/// The shear BBD table; the test stops (rather than dereferencing an error) if it cannot be read.
NumericTable shearTable() {
  auto t = readNumericCsv(cShearCsv);
  REQUIRE(t.has_value());
  return *t;
}
}

TEST_CASE("analyzeTable on the shear BBD: design structure and degrees of freedom", "[model]") {
  auto table = readNumericCsv(cShearCsv);
  REQUIRE(table.has_value());
  AnalyzeOptions o;
  o.response = "tau_max_kPa";
  o.target = 42.6;
  auto r = analyzeTable(*table, o);
  REQUIRE(r.has_value());
  CHECK(r->design.runCount() == 46);
  CHECK(r->design.factorCount() == 5);
  CHECK(r->design.centrePointCount() == 6);
  CHECK(r->design.factors[0].name == "A_gamma");
  CHECK(r->design.factors[4].name == "E_tauc");
  CHECK(r->design.factors[3].low == 1000.0);
  CHECK(r->design.factors[3].high == 2600.0);
  const auto& a = r->analysis;
  CHECK(a.row("Model")->df == 20);
  CHECK(a.row("Residual")->df == 25);
  CHECK(a.row("Lack of Fit")->df == 20);
  CHECK(a.row("Pure Error")->df == 5);
  CHECK(a.row("Cor Total")->df == 45);
  CHECK(a.pureErrorGroups == 1);
  // The paper reports a significant model (p < 0.0001).
  CHECK(a.row("Model")->pValue < 1e-4);
  // The maximum is no lower than every fitted value at a design point and lies in the cube.
  CHECK(r->maximum.predicted >= a.surface.fit.fitted.maxCoeff() - 1e-12);
  CHECK(r->maximum.coded.cwiseAbs().maxCoeff() <= 1.0 + 1e-12);
  REQUIRE(r->target.has_value());
  // Target 42.6 is above the surface maximum, so the target optimum is the maximum.
  REQUIRE(r->maximum.predicted < 42.6);
  CHECK(r->target->predicted == Approx(r->maximum.predicted).epsilon(1e-9));
}

TEST_CASE("analyzeDesignTable prints every section with numbers to 4 significant digits", "[model]") {
  AnalyzeOptions o;
  o.response = "tau_max_kPa";
  o.target = 42.6;
  auto text = analyzeDesignTable(cShearCsv, o);
  REQUIRE(text.has_value());
  for (const char* s : {"Design summary: 46 runs, 5 factors, 6 centre points", "ANOVA for Quadratic model", "Model",
                        "A-A_gamma", "B-B_kn_1e6", "C-C_kt_1e5", "D-D_sigc", "E-E_tauc", "A^2", "Residual",
                        "Lack of Fit", "Pure Error", "Cor Total", "Std. Dev.", "C.V. %", "Adjusted R-squared",
                        "Predicted R-squared", "Adeq Precision", "Coefficients in terms of coded factors",
                        "Final equation in terms of coded factors", "Final equation in terms of actual factors",
                        "Optimum: maximise", "Optimum: target tau_max_kPa = 42.6"}) {
    INFO(s);
    CHECK(text->find(s) != std::string::npos);
  }
  CHECK(text->find("< 0.0001") == std::string::npos);
  CHECK(formatFigure(3.0821e-11) == "3.082e-11");
  CHECK(formatFigure(74.1523) == "74.15");
  CHECK(formatFigure(0.0071191) == "0.007119");
  auto again = analyzeTable(shearTable(), o);
  REQUIRE(again.has_value());
  const std::string md = writeMarkdownReport(again->analysis, ReportContent{"Shear BBD", "tau_max_kPa", {}});
  CHECK(md.find("| Source | Sum of Squares | df |") != std::string::npos);
  CHECK(md.find("| Lack of Fit |") != std::string::npos);
}

TEST_CASE("analyzeDesignTable: bad input gives errors that name the problem", "[model]") {
  AnalyzeOptions o;
  o.response = "no_such_column";
  auto missing = analyzeDesignTable(cShearCsv, o);
  REQUIRE_FALSE(missing.has_value());
  CHECK(missing.error().find("no_such_column") != std::string::npos);
  o.response = "tau_max_kPa";
  auto nofile = analyzeDesignTable("/nonexistent/table.csv", o);
  REQUIRE_FALSE(nofile.has_value());
  CHECK(nofile.error().find("/nonexistent/table.csv") != std::string::npos);
  auto flat = parseNumericCsv("run,a,b,y\n1,1,5,2\n2,2,5,3\n3,3,5,4\n");
  REQUIRE(flat.has_value());
  o.response = "y";
  o.model = ModelOrder::Linear;
  auto single = analyzeTable(*flat, o);
  REQUIRE_FALSE(single.has_value());
  CHECK(single.error().find("'b'") != std::string::npos);
  CHECK_FALSE(parseModelOrder("cubic").has_value());
  CHECK(parseModelOrder("Quadratic").value() == ModelOrder::Quadratic);
}

TEST_CASE("JSON export carries the ANOVA rows and statistics", "[model]") {
  AnalyzeOptions o;
  o.response = "tau_max_kPa";
  auto r = analyzeTable(shearTable(), o);
  REQUIRE(r.has_value());
  const auto j = toJson(r->analysis);
  REQUIRE(j["anova"].size() == r->analysis.anova.size());
  CHECK(j["anova"][0]["source"] == "Model");
  CHECK(j["anova"][0]["df"] == 20);
  CHECK(j["anova"].back()["source"] == "Cor Total");
  CHECK(j["anova"].back()["pValue"].is_null());
  CHECK(j["statistics"]["rSquared"].get<double>() == Approx(r->analysis.statistics.rSquared));
  CHECK(j["coefficients"][0]["vif"].is_null());
  const auto jo = toJson(r->maximum, r->design.factors);
  CHECK(jo["natural"].size() == 5);
  CHECK(jo["factors"][2] == "C_kt_1e5");
}
