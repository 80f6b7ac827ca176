#pragma once
/// Dependency-free SVG plots for calibration reports: predicted against actual response of a
/// fitted surface, and a single-factor sweep with the lab's error band.
#include "calib/anova.hpp"
#include "calib/sweep_matching.hpp"

#include <expected>
#include <string>
#include <vector>

namespace dem::calib {

/// Size of a plot (unit: SVG px).
struct PlotSize {
  int width = 640;   ///< (unit: px)
  int height = 480;  ///< (unit: px)
};

/// Predicted (y axis) against actual (x axis) response, one circle per run, with the line y = x.
std::string predictedVsActualSvg(const ResponseSurfaceAnalysis& analysis, const std::string& responseName,
                                 PlotSize size = {});
/// Simulated mean +- SD per level (circles with error bars, joined), the lab mean (dashed) and
/// band (shaded), matching levels filled, and the interpolated crossing marked.
std::string sweepMatchSvg(const std::vector<SweepLevel>& levels, const LabBand& lab, const SweepMatch& match,
                          const std::string& levelName, const std::string& responseName, PlotSize size = {});
/// Writes text to a file; the error names the path.
std::expected<void, std::string> writeTextFile(const std::string& path, const std::string& text);

}  // namespace dem::calib
