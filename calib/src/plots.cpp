// SVG plots written as text: no plotting dependency for calib/, and the files diff cleanly.
// Axis ranges are padded by 5 % and ticked at "nice" 1-2-5 steps.
#include "calib/plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace dem::calib {

namespace {

struct Axis {
  double lo = 0.0;
  double hi = 1.0;
};

Axis paddedAxis(double lo, double hi) {
  if (!(hi > lo)) {
    const double d = std::max(1.0, std::abs(lo)) * 0.05;
    return {lo - d, hi + d};
  }
  const double pad = 0.05 * (hi - lo);
  return {lo - pad, hi + pad};
}

std::vector<double> niceTicks(const Axis& a) {
  const double raw = (a.hi - a.lo) / 6.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1.0 : norm < 3.5 ? 2.0 : norm < 7.5 ? 5.0 : 10.0) * mag;
  std::vector<double> ticks;
  for (double t = std::ceil(a.lo / step) * step; t <= a.hi + 1e-9 * step; t += step) ticks.push_back(t);
  return ticks;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

struct Frame {
  PlotSize size;
  Axis x;
  Axis y;
  double left = 70.0, right = 20.0, top = 30.0, bottom = 55.0;
  double px(double v) const { return left + (v - x.lo) / (x.hi - x.lo) * (size.width - left - right); }
  double py(double v) const { return size.height - bottom - (v - y.lo) / (y.hi - y.lo) * (size.height - top - bottom); }

  std::string open(const std::string& title, const std::string& xLabel, const std::string& yLabel) const {
    std::string s = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
        "font-family=\"DejaVu Sans, sans-serif\" font-size=\"12\">\n<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n",
        size.width, size.height);
    s += fmt::format("<text x=\"{:.1f}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
                     0.5 * size.width, escape(title));
    s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" stroke=\"black\"/>\n",
                     left, top, size.width - left - right, size.height - top - bottom);
    for (double t : niceTicks(x)) {
      s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"black\"/>"
                       "<text x=\"{0:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\">{4:.4g}</text>\n",
                       px(t), size.height - bottom, size.height - bottom + 5, size.height - bottom + 18, t);
    }
    for (double t : niceTicks(y)) {
      s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"black\"/>"
                       "<text x=\"{3:.1f}\" y=\"{4:.1f}\" text-anchor=\"end\">{5:.4g}</text>\n",
                       left, py(t), left - 5, left - 8, py(t) + 4, t);
    }
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
                     left + 0.5 * (size.width - left - right), size.height - 12.0, escape(xLabel));
    s += fmt::format("<text transform=\"translate(16 {:.1f}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                     top + 0.5 * (size.height - top - bottom), escape(yLabel));
    return s;
  }
};

}  // namespace

std::string predictedVsActualSvg(const ResponseSurfaceAnalysis& analysis, const std::string& responseName,
                                 PlotSize size) {
  const Eigen::VectorXd& actual = analysis.surface.response;
  const Eigen::VectorXd& predicted = analysis.surface.fit.fitted;
  const double lo = std::min(actual.minCoeff(), predicted.minCoeff());
  const double hi = std::max(actual.maxCoeff(), predicted.maxCoeff());
  Frame f{size, paddedAxis(lo, hi), paddedAxis(lo, hi)};
  std::string s = f.open(fmt::format("Predicted vs. actual: {} (R-squared {:.4g})", responseName,
                                     analysis.statistics.rSquared),
                         "Actual " + responseName, "Predicted " + responseName);
  s += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"gray\"/>\n", f.px(f.x.lo),
                   f.py(f.x.lo), f.px(f.x.hi), f.py(f.x.hi));
  for (Eigen::Index i = 0; i < actual.size(); ++i) {
    s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"4\" fill=\"steelblue\"/>\n", f.px(actual(i)),
                     f.py(predicted(i)));
  }
  return s + "</svg>\n";
}

std::string sweepMatchSvg(const std::vector<SweepLevel>& levels, const LabBand& lab, const SweepMatch& match,
                          const std::string& levelName, const std::string& responseName, PlotSize size) {
  double xlo = 0.0, xhi = 1.0, ylo = lab.mean - lab.band, yhi = lab.mean + lab.band;
  if (!levels.empty()) {
    xlo = xhi = levels.front().level;
    for (const auto& l : levels) {
      xlo = std::min(xlo, l.level);
      xhi = std::max(xhi, l.level);
      ylo = std::min(ylo, l.simMean - l.simSd);
      yhi = std::max(yhi, l.simMean + l.simSd);
    }
  }
  Frame f{size, paddedAxis(xlo, xhi), paddedAxis(ylo, yhi)};
  std::string s = f.open(fmt::format("Sweep of {}: lab {:.4g} +- {:.4g}", levelName, lab.mean, lab.band), levelName,
                         responseName);
  s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"orange\" "
                   "fill-opacity=\"0.25\"/>\n",
                   f.left, f.py(lab.mean + lab.band), size.width - f.left - f.right,
                   f.py(lab.mean - lab.band) - f.py(lab.mean + lab.band));
  s += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"darkorange\" "
                   "stroke-dasharray=\"6 4\"/>\n",
                   f.left, f.py(lab.mean), size.width - f.right, f.py(lab.mean));
  std::string path;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const auto& l = levels[i];
    path += fmt::format("{}{:.2f},{:.2f}", i == 0 ? "M" : " L", f.px(l.level), f.py(l.simMean));
  }
  if (!path.empty()) s += "<path d=\"" + path + "\" fill=\"none\" stroke=\"steelblue\"/>\n";
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const auto& l = levels[i];
    const bool in = i < match.inside.size() && match.inside[i];
    s += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"steelblue\"/>\n",
                     f.px(l.level), f.py(l.simMean - l.simSd), f.py(l.simMean + l.simSd));
    s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"4\" stroke=\"steelblue\" fill=\"{}\"/>\n", f.px(l.level),
                     f.py(l.simMean), in ? "steelblue" : "white");
  }
  if (match.crossingLevel) {
    s += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.1f}\" x2=\"{0:.2f}\" y2=\"{2:.1f}\" stroke=\"crimson\"/>"
                     "<text x=\"{0:.2f}\" y=\"{3:.1f}\" text-anchor=\"middle\" fill=\"crimson\">{4:.4g}</text>\n",
                     f.px(*match.crossingLevel), f.top, size.height - f.bottom, f.top + 14.0, *match.crossingLevel);
  }
  return s + "</svg>\n";
}

std::expected<void, std::string> writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary);
  if (!file) return std::unexpected(fmt::format("cannot open '{}' for writing", path));
  file << text;
  if (!file) return std::unexpected(fmt::format("write to '{}' failed", path));
  return {};
}

}  // namespace dem::calib
