#pragma once
/// Text and Markdown renderings of a response-surface analysis. Every figure is printed to 4
/// significant digits ("{:.4g}"), p-values included; degrees of freedom as integers.
#include "calib/anova.hpp"
#include "calib/optimiser.hpp"

#include <nlohmann/json.hpp>

#include <expected>
#include <string>
#include <vector>

namespace dem::calib {

/// One optimum to list in a report.
struct ReportOptimum {
  std::string label;           ///< e.g. "maximise" or "target 42.6"
  OptimisationResult result;   ///< the optimum
};

/// What a report shows besides the analysis.
struct ReportContent {
  std::string title = "Response surface analysis";  ///< heading
  std::string responseName = "y";                    ///< response column name
  std::vector<ReportOptimum> optima;                 ///< optima to list (may be empty)
};

/// Formats a number to 4 significant digits ("nan" for NaN).
std::string formatFigure(double value);

/// Plain-text report: design summary, ANOVA table, fit statistics, coefficients, equations
/// (coded and natural) and optima, in fixed-width columns.
std::string formatTextReport(const ResponseSurfaceAnalysis& analysis, const ReportContent& content);

/// The same content as Markdown (pipe tables), for campaign reports.
std::string writeMarkdownReport(const ResponseSurfaceAnalysis& analysis, const ReportContent& content);
/// Writes writeMarkdownReport() to a file; the error names the path.
std::expected<void, std::string> writeMarkdownReport(const ResponseSurfaceAnalysis& analysis,
                                                     const ReportContent& content, const std::string& path);

/// Machine-readable analysis: factors, terms, ANOVA rows, fit statistics, coefficients (NaN
/// figures become null). Keys: "factors", "model", "anova", "statistics", "coefficients".
nlohmann::json toJson(const ResponseSurfaceAnalysis& analysis);
/// An optimum with its factor names: {"coded", "natural", "factors", "predicted", "desirability"}.
nlohmann::json toJson(const OptimisationResult& result, const std::vector<Factor>& factors);

}  // namespace dem::calib
