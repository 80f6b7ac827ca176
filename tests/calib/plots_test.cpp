// SVG plots: one marker per run / level, markers placed monotonically with their values.
#include "calib/design_generators.hpp"
#include "calib/plots.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <regex>

using namespace dem::calib;

namespace {

std::vector<std::pair<double, double>> circles(const std::string& svg) {
  std::vector<std::pair<double, double>> out;
  const std::regex re("<circle cx=\"([0-9.]+)\" cy=\"([0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it) {
    out.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
  }
  return out;
}

}  // namespace

TEST_CASE("Predicted-vs-actual SVG: one point per run, on the diagonal for an exact fit", "[model]") {
  auto d = fullFactorial2({Factor{"a", 0, 1}, Factor{"b", 0, 1}}, 1);
  REQUIRE(d.has_value());
  Eigen::VectorXd y(5);
  y << 1.0, 3.0, 2.0, 4.0, 2.5;  // exactly linear: 2.5 + x0 + 0.5 x1
  auto s = fitResponseSurface(*d, y, ModelOrder::Linear);
  REQUIRE(s.has_value());
  auto a = analyseResponseSurface(*s);
  REQUIRE(a.has_value());
  const std::string svg = predictedVsActualSvg(*a, "y");
  const auto pts = circles(svg);
  REQUIRE(pts.size() == 5);
  // An exact fit puts every point on the drawn y = x line (zero cross product with it).
  std::smatch line;
  REQUIRE(std::regex_search(svg, line, std::regex("<line x1=\"([0-9.]+)\" y1=\"([0-9.]+)\" x2=\"([0-9.]+)\" "
                                                    "y2=\"([0-9.]+)\" stroke=\"gray\"")));
  const double x1 = std::stod(line[1]), y1 = std::stod(line[2]), x2 = std::stod(line[3]), y2 = std::stod(line[4]);
  for (const auto& p : pts) {
    const double cross = (x2 - x1) * (p.second - y1) - (y2 - y1) * (p.first - x1);
    CHECK(std::abs(cross) / std::hypot(x2 - x1, y2 - y1) < 0.05);  // within 0.05 px of the line
  }
  CHECK(svg.find("</svg>") != std::string::npos);
}

TEST_CASE("Sweep SVG: levels left to right, filled where inside the band", "[model]") {
  std::vector<SweepLevel> levels{{0.1, 1.0, 0.1}, {0.2, 2.0, 0.1}, {0.3, 3.0, 0.1}};
  auto m = matchSweep(levels, LabBand{2.1, 0.2});
  REQUIRE(m.has_value());
  const std::string svg = sweepMatchSvg(levels, LabBand{2.1, 0.2}, *m, "mu_s", "angle_deg");
  const auto pts = circles(svg);
  REQUIRE(pts.size() == 3);
  CHECK(pts[0].first < pts[1].first);
  CHECK(pts[1].first < pts[2].first);
  CHECK(pts[0].second > pts[1].second);  // higher value = smaller SVG y
  CHECK(svg.find("fill=\"steelblue\"/>") != std::string::npos);
  CHECK(svg.find("crimson") != std::string::npos);
}
