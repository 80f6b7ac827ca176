#pragma once
/// Analysis of an external design table (`seedlab doe analyze FILE.csv --model quadratic
/// --response COL`): read a CSV, code every factor from its observed levels (min -> -1,
/// max -> +1), fit the model, and print the report.
#include "calib/anova.hpp"
#include "calib/optimiser.hpp"
#include "calib/response_surface.hpp"

#include <expected>
#include <optional>
#include <string>
#include <vector>

namespace dem::calib {

/// A numeric CSV table: column names and values (rows x columns).
struct NumericTable {
  std::vector<std::string> columns;  ///< header names, trimmed
  Eigen::MatrixXd values;            ///< rows x columns (NaN in non-numeric columns)
  std::vector<bool> numeric;         ///< per column: every cell parsed as a number
  /// Index of a column by exact name, or -1.
  int columnIndex(const std::string& name) const;
};

/// Parses CSV text with a header row; columns with a non-numeric cell are flagged in `numeric`.
/// Empty lines are skipped; fields may be quoted; CRLF line ends are accepted.
std::expected<NumericTable, std::string> parseNumericCsv(const std::string& text);
/// Reads and parses a CSV file; the error names the path.
std::expected<NumericTable, std::string> readNumericCsv(const std::string& path);

/// Options of analyzeDesignTable().
struct AnalyzeOptions {
  std::string response;                ///< response column (required)
  ModelOrder model = ModelOrder::Quadratic;  ///< polynomial order
  std::vector<std::string> factors;    ///< factor columns; empty = every other column except a
                                       ///< first column named run / no / std / order
  std::optional<double> target;        ///< also report the optimum for "target <value>"
  bool minimise = false;               ///< also report the optimum for "minimise"
  OptimisationRegion region = OptimisationRegion::Cube;  ///< optimisation region
};

/// The typed result behind analyzeDesignTable().
struct DesignTableAnalysis {
  Design design;                      ///< the coded table (factors from observed levels)
  std::vector<std::string> responseNames;  ///< {response column}
  ResponseSurfaceAnalysis analysis;   ///< ANOVA, statistics, coefficients
  OptimisationResult maximum;         ///< optimum for "maximise"
  std::optional<OptimisationResult> minimum;  ///< optimum for "minimise" if asked
  std::optional<OptimisationResult> target;   ///< optimum for "target" if asked
};

/// Codes a table's factor columns, fits and analyses the model, and finds the optima.
std::expected<DesignTableAnalysis, std::string> analyzeTable(const NumericTable& table, const AnalyzeOptions& options);

/// Reads the CSV at csvPath, analyses it and returns the full printed report (design summary,
/// ANOVA, fit statistics, coefficients, equations, optima). Errors name the file, column or option.
std::expected<std::string, std::string> analyzeDesignTable(const std::string& csvPath, const AnalyzeOptions& options);

}  // namespace dem::calib
