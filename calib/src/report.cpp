// Text and Markdown reports of a response-surface analysis. Both render the same rows; every
// figure goes through formatFigure() so the 4-significant-digit rule holds in one place.
#include "calib/report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <set>

namespace dem::calib {

std::string formatFigure(double value) {
  if (std::isnan(value)) return "nan";
  if (value == 0.0) return "0";
  return fmt::format("{:.4g}", value);
}

namespace {

struct Section {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::vector<Section> buildSections(const ResponseSurfaceAnalysis& a, const ReportContent& content) {
  const auto& s = a.surface;
  std::vector<Section> out;
  const auto n = s.coded.rows();
  int centre = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (s.coded.row(i).cwiseAbs().maxCoeff() < 1e-12) ++centre;
  }
  Section summary{fmt::format("Design summary: {} runs, {} factors, {} centre points, response {}, {} model", n,
                              s.factors.size(), centre, content.responseName, modelOrderName(s.order)),
                  {"Factor", "Name", "Low (-1)", "High (+1)", "Levels"},
                  {}};
  for (std::size_t j = 0; j < s.factors.size(); ++j) {
    std::set<double> levels;
    for (Eigen::Index i = 0; i < n; ++i) levels.insert(std::round(s.coded(i, static_cast<Eigen::Index>(j)) * 1e9) / 1e9);
    summary.rows.push_back({factorLetter(static_cast<int>(j)), s.factors[j].name, formatFigure(s.factors[j].low),
                            formatFigure(s.factors[j].high), fmt::format("{}", levels.size())});
  }
  out.push_back(summary);

  Section anova{fmt::format("ANOVA for {} model (partial sum of squares - Type III)", modelOrderName(s.order)),
                {"Source", "Sum of Squares", "df", "Mean Square", "F-value", "p-value", ""},
                {}};
  for (const auto& r : a.anova) {
    std::string flag;
    if (r.hasTest && !std::isnan(r.pValue)) {
      if (r.source == "Lack of Fit") flag = r.pValue < 0.05 ? "significant" : "not significant";
      else if (r.source == "Model") flag = r.pValue < 0.05 ? "significant" : "not significant";
    }
    anova.rows.push_back({r.source, formatFigure(r.sumOfSquares), fmt::format("{}", r.df),
                          r.df > 0 ? formatFigure(r.meanSquare) : "", r.hasTest ? formatFigure(r.fValue) : "",
                          r.hasTest ? formatFigure(r.pValue) : "", flag});
  }
  out.push_back(anova);

  Section seq{"Sequential (Type I) sum of squares, terms in model order", {"Term", "Sequential SS", "Partial SS"}, {}};
  for (const auto& r : a.anova) {
    if (r.df == 1 && r.hasTest && r.source != "Model" && r.source != "Lack of Fit") {
      seq.rows.push_back({r.source, formatFigure(r.sequentialSumOfSquares), formatFigure(r.sumOfSquares)});
    }
  }
  out.push_back(seq);

  const auto& st = a.statistics;
  out.push_back(Section{"Fit statistics",
                        {"Statistic", "Value"},
                        {{"Std. Dev.", formatFigure(st.stdDev)},
                         {"Mean", formatFigure(st.mean)},
                         {"C.V. %", formatFigure(st.cvPercent)},
                         {"R-squared", formatFigure(st.rSquared)},
                         {"Adjusted R-squared", formatFigure(st.adjustedRSquared)},
                         {"Predicted R-squared", formatFigure(st.predictedRSquared)},
                         {"PRESS", formatFigure(st.press)},
                         {"Adeq Precision", formatFigure(st.adequatePrecision)}}});

  Section coef{"Coefficients in terms of coded factors",
               {"Factor", "Coefficient Estimate", "df", "Standard Error", "95% CI Low", "95% CI High", "VIF"},
               {}};
  for (const auto& c : a.coefficients) {
    coef.rows.push_back({c.term, formatFigure(c.estimate), fmt::format("{}", c.df), formatFigure(c.standardError),
                         formatFigure(c.ciLow), formatFigure(c.ciHigh), std::isnan(c.vif) ? "" : formatFigure(c.vif)});
  }
  out.push_back(coef);

  for (const auto& o : content.optima) {
    Section opt{fmt::format("Optimum: {} (predicted {} = {}, desirability {})", o.label, content.responseName,
                            formatFigure(o.result.predicted), formatFigure(o.result.desirability)),
                {"Factor", "Name", "Natural", "Coded"},
                {}};
    for (std::size_t j = 0; j < s.factors.size(); ++j) {
      opt.rows.push_back({factorLetter(static_cast<int>(j)), s.factors[j].name,
                          formatFigure(o.result.natural(static_cast<Eigen::Index>(j))),
                          formatFigure(o.result.coded(static_cast<Eigen::Index>(j)))});
    }
    out.push_back(opt);
  }
  return out;
}

std::string textTable(const Section& s) {
  std::vector<std::size_t> width(s.header.size(), 0);
  for (std::size_t c = 0; c < s.header.size(); ++c) width[c] = s.header[c].size();
  for (const auto& r : s.rows) {
    for (std::size_t c = 0; c < r.size() && c < width.size(); ++c) width[c] = std::max(width[c], r[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string l;
    for (std::size_t c = 0; c < width.size(); ++c) {
      const std::string cell = c < cells.size() ? cells[c] : "";
      l += c == 0 ? fmt::format("{:<{}}", cell, width[c]) : fmt::format("  {:>{}}", cell, width[c]);
    }
    while (!l.empty() && l.back() == ' ') l.pop_back();
    return l + "\n";
  };
  std::string out = s.title + "\n" + line(s.header);
  std::size_t total = 0;
  for (auto w : width) total += w + 2;
  out += std::string(total - 2, '-') + "\n";
  for (const auto& r : s.rows) out += line(r);
  return out;
}

std::string markdownTable(const Section& s) {
  std::string out = "## " + s.title + "\n\n|";
  for (const auto& h : s.header) out += " " + h + " |";
  out += "\n|";
  for (std::size_t c = 0; c < s.header.size(); ++c) out += c == 0 ? " --- |" : " ---: |";
  out += "\n";
  for (const auto& r : s.rows) {
    out += "|";
    for (std::size_t c = 0; c < s.header.size(); ++c) out += " " + (c < r.size() ? r[c] : std::string()) + " |";
    out += "\n";
  }
  return out;
}

}  // namespace

std::string formatTextReport(const ResponseSurfaceAnalysis& analysis, const ReportContent& content) {
  const auto sections = buildSections(analysis, content);
  std::string out = content.title + "\n" + std::string(content.title.size(), '=') + "\n\n";
  // Design summary, ANOVA, Type I SS, fit statistics, coefficients; then equations; then optima.
  for (std::size_t i = 0; i < 5 && i < sections.size(); ++i) out += textTable(sections[i]) + "\n";
  out += "Final equation in terms of coded factors\n" + codedEquationText(analysis.surface, content.responseName) + "\n\n";
  out += "Final equation in terms of actual factors\n" + naturalEquationText(analysis.surface, content.responseName) +
         "\n\n";
  for (std::size_t i = 5; i < sections.size(); ++i) out += textTable(sections[i]) + "\n";
  return out;
}

std::string writeMarkdownReport(const ResponseSurfaceAnalysis& analysis, const ReportContent& content) {
  const auto sections = buildSections(analysis, content);
  std::string out = "# " + content.title + "\n\n";
  for (std::size_t i = 0; i < 5 && i < sections.size(); ++i) out += markdownTable(sections[i]) + "\n";
  out += "## Final equation in terms of coded factors\n\n```\n" +
         codedEquationText(analysis.surface, content.responseName) + "\n```\n\n";
  out += "## Final equation in terms of actual factors\n\n```\n" +
         naturalEquationText(analysis.surface, content.responseName) + "\n```\n\n";
  for (std::size_t i = 5; i < sections.size(); ++i) out += markdownTable(sections[i]) + "\n";
  return out;
}

std::expected<void, std::string> writeMarkdownReport(const ResponseSurfaceAnalysis& analysis,
                                                     const ReportContent& content, const std::string& path) {
  std::ofstream file(path, std::ios::binary);
  if (!file) return std::unexpected(fmt::format("markdown report: cannot open '{}' for writing", path));
  file << writeMarkdownReport(analysis, content);
  if (!file) return std::unexpected(fmt::format("markdown report: write to '{}' failed", path));
  return {};
}

namespace {
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json toJson(const ResponseSurfaceAnalysis& analysis) {
  nlohmann::json j;
  for (const auto& f : analysis.surface.factors) j["factors"].push_back({{"name", f.name}, {"low", f.low}, {"high", f.high}});
  j["model"] = modelOrderName(analysis.surface.order);
  for (const auto& r : analysis.anova) {
    j["anova"].push_back({{"source", r.source}, {"sumOfSquares", number(r.sumOfSquares)},
                          {"sequentialSumOfSquares", number(r.sequentialSumOfSquares)}, {"df", r.df},
                          {"meanSquare", number(r.meanSquare)}, {"fValue", r.hasTest ? number(r.fValue) : nullptr},
                          {"pValue", r.hasTest ? number(r.pValue) : nullptr}});
  }
  const auto& st = analysis.statistics;
  j["statistics"] = {{"stdDev", number(st.stdDev)}, {"mean", number(st.mean)}, {"cvPercent", number(st.cvPercent)},
                     {"rSquared", number(st.rSquared)}, {"adjustedRSquared", number(st.adjustedRSquared)},
                     {"predictedRSquared", number(st.predictedRSquared)}, {"press", number(st.press)},
                     {"adequatePrecision", number(st.adequatePrecision)}};
  for (const auto& c : analysis.coefficients) {
    j["coefficients"].push_back({{"term", c.term}, {"estimate", number(c.estimate)},
                                 {"standardError", number(c.standardError)}, {"ciLow", number(c.ciLow)},
                                 {"ciHigh", number(c.ciHigh)}, {"vif", number(c.vif)}});
  }
  return j;
}

nlohmann::json toJson(const OptimisationResult& result, const std::vector<Factor>& factors) {
  nlohmann::json j;
  for (std::size_t i = 0; i < factors.size() && static_cast<Eigen::Index>(i) < result.coded.size(); ++i) {
    j["factors"].push_back(factors[i].name);
    j["coded"].push_back(result.coded(static_cast<Eigen::Index>(i)));
    j["natural"].push_back(result.natural(static_cast<Eigen::Index>(i)));
  }
  j["predicted"] = number(result.predicted);
  j["desirability"] = number(result.desirability);
  return j;
}

}  // namespace dem::calib
