// External design tables: CSV -> coded design -> response surface -> report.
// Factors are coded from their observed levels (min -> -1, max -> +1), which is how a
// Design-Expert table of a Box-Behnken or factorial design maps back to coded units.
#include "calib/design_table.hpp"

#include "calib/report.hpp"
#include "csv_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <limits>
#include <sstream>

namespace dem::calib {

int NumericTable::columnIndex(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<int>(i);
  }
  return -1;
}

std::expected<NumericTable, std::string> parseNumericCsv(const std::string& text) {
  auto csv = detail::parseCsv(text);
  if (!csv) return std::unexpected(csv.error());
  NumericTable t;
  t.columns = csv->header;
  const auto nc = static_cast<Eigen::Index>(t.columns.size());
  const auto nr = static_cast<Eigen::Index>(csv->rows.size());
  t.values.resize(nr, nc);
  t.numeric.assign(t.columns.size(), true);
  for (Eigen::Index i = 0; i < nr; ++i) {
    const auto& row = csv->rows[static_cast<std::size_t>(i)];
    if (static_cast<Eigen::Index>(row.size()) != nc) {
      return std::unexpected(fmt::format("CSV data row {}: {} fields, header has {}", i + 1, row.size(), nc));
    }
    for (Eigen::Index j = 0; j < nc; ++j) {
      auto v = detail::parseNumber(row[static_cast<std::size_t>(j)]);
      if (v) {
        t.values(i, j) = *v;
      } else {
        t.values(i, j) = std::numeric_limits<double>::quiet_NaN();
        t.numeric[static_cast<std::size_t>(j)] = false;
      }
    }
  }
  return t;
}

std::expected<NumericTable, std::string> readNumericCsv(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::unexpected(fmt::format("cannot open '{}'", path));
  std::stringstream buffer;
  buffer << file.rdbuf();
  auto t = parseNumericCsv(buffer.str());
  if (!t) return std::unexpected(fmt::format("{}: {}", path, t.error()));
  return t;
}

namespace {

bool isRunColumnName(const std::string& name) {
  std::string s;
  for (char c : name) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s == "run" || s == "no" || s == "no." || s == "std" || s == "order" || s == "run_order" ||
         s == "std_order" || s == "runorder" || s == "stdorder" || s == "run_number";
}

}  // namespace

std::expected<DesignTableAnalysis, std::string> analyzeTable(const NumericTable& table, const AnalyzeOptions& options) {
  if (options.response.empty()) return std::unexpected(std::string("analyze: a response column is required"));
  const int yCol = table.columnIndex(options.response);
  if (yCol < 0) {
    std::string names;
    for (const auto& c : table.columns) names += (names.empty() ? "" : ", ") + c;
    return std::unexpected(fmt::format("analyze: response column '{}' not found (columns: {})", options.response, names));
  }
  if (!table.numeric[static_cast<std::size_t>(yCol)]) {
    return std::unexpected(fmt::format("analyze: response column '{}' is not numeric", options.response));
  }
  std::vector<int> fCols;
  if (options.factors.empty()) {
    for (std::size_t j = 0; j < table.columns.size(); ++j) {
      if (static_cast<int>(j) == yCol) continue;
      if (j == 0 && isRunColumnName(table.columns[j])) continue;
      if (!table.numeric[j]) continue;
      fCols.push_back(static_cast<int>(j));
    }
  } else {
    for (const auto& name : options.factors) {
      const int c = table.columnIndex(name);
      if (c < 0) return std::unexpected(fmt::format("analyze: factor column '{}' not found", name));
      if (c == yCol) return std::unexpected(fmt::format("analyze: column '{}' is both factor and response", name));
      if (!table.numeric[static_cast<std::size_t>(c)]) {
        return std::unexpected(fmt::format("analyze: factor column '{}' is not numeric", name));
      }
      fCols.push_back(c);
    }
  }
  if (fCols.empty()) return std::unexpected(std::string("analyze: no factor columns"));
  if (fCols.size() > 26) return std::unexpected(fmt::format("analyze: {} factors; at most 26", fCols.size()));
  std::vector<Factor> factors;
  Eigen::MatrixXd natural(table.values.rows(), static_cast<Eigen::Index>(fCols.size()));
  for (std::size_t j = 0; j < fCols.size(); ++j) {
    const auto col = table.values.col(fCols[j]);
    const double lo = col.minCoeff();
    const double hi = col.maxCoeff();
    if (!(hi > lo)) {
      return std::unexpected(fmt::format("analyze: factor column '{}' has a single level ({}); it cannot be coded",
                                         table.columns[static_cast<std::size_t>(fCols[j])], lo));
    }
    factors.push_back(Factor{table.columns[static_cast<std::size_t>(fCols[j])], lo, hi});
    natural.col(static_cast<Eigen::Index>(j)) = col;
  }
  auto design = designFromNatural("design table", factors, natural);
  if (!design) return std::unexpected(design.error());
  const Eigen::VectorXd y = table.values.col(yCol);
  auto surface = fitResponseSurface(*design, y, options.model);
  if (!surface) return std::unexpected(fmt::format("analyze: {}", surface.error()));
  auto analysis = analyseResponseSurface(*surface);
  if (!analysis) return std::unexpected(fmt::format("analyze: {}", analysis.error()));
  DesignTableAnalysis out;
  out.design = std::move(*design);
  out.responseNames = {options.response};
  out.analysis = std::move(*analysis);
  OptimisationOptions opt;
  opt.region = options.region;
  opt.goal = OptimisationGoal::Maximise;
  auto maxi = optimiseSurface(*surface, opt);
  if (!maxi) return std::unexpected(maxi.error());
  out.maximum = *maxi;
  if (options.minimise) {
    opt.goal = OptimisationGoal::Minimise;
    auto mini = optimiseSurface(*surface, opt);
    if (!mini) return std::unexpected(mini.error());
    out.minimum = *mini;
  }
  if (options.target) {
    opt.goal = OptimisationGoal::Target;
    opt.target = *options.target;
    auto tgt = optimiseSurface(*surface, opt);
    if (!tgt) return std::unexpected(tgt.error());
    out.target = *tgt;
  }
  return out;
}

std::expected<std::string, std::string> analyzeDesignTable(const std::string& csvPath, const AnalyzeOptions& options) {
  auto table = readNumericCsv(csvPath);
  if (!table) return std::unexpected(table.error());
  auto result = analyzeTable(*table, options);
  if (!result) return std::unexpected(fmt::format("{}: {}", csvPath, result.error()));
  ReportContent content;
  content.title = fmt::format("Design table analysis: {}", csvPath);
  content.responseName = options.response;
  const std::string region = options.region == OptimisationRegion::Cube ? "coded cube [-1, 1]^k" : "design sphere";
  content.optima.push_back({fmt::format("maximise {} within the {}", options.response, region), result->maximum});
  if (result->minimum) {
    content.optima.push_back({fmt::format("minimise {} within the {}", options.response, region), *result->minimum});
  }
  if (result->target) {
    content.optima.push_back({fmt::format("target {} = {} within the {}", options.response, formatFigure(*options.target),
                                          region),
                              *result->target});
  }
  return formatTextReport(result->analysis, content);
}

}  // namespace dem::calib
