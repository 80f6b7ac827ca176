// ANOVA of a response surface (Design-Expert layout).
//
// Partial (Type III) SS of a term = SSE(model without the term) - SSE(full model): each reduced
// model is refitted by QR rather than derived from the full fit, which keeps the code obviously
// equal to the definition. Sequential (Type I) SS refit the nested models in term order.
// Lack of fit splits the residual into pure error (scatter within groups of runs at identical
// settings) and the rest (Montgomery, Design and Analysis of Experiments, 11.2).
// VIF_j = C_jj * sum_i (x_ij - mean_j)^2 with C = (X'X)^-1: the diagonal of the inverse
// correlation matrix of the model columns, i.e. 1 / (1 - R_j^2) (valid with an intercept).
// Adequate precision = (max yhat - min yhat) / sqrt(mean V(yhat)), mean V(yhat) = p MSE / n.
#include "calib/anova.hpp"

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace dem::calib {

namespace {

constexpr double cNaN = std::numeric_limits<double>::quiet_NaN();

std::expected<double, std::string> residualSS(const Eigen::MatrixXd& x, const Eigen::VectorXd& y) {
  if (x.cols() == 0) return y.squaredNorm();
  auto fit = leastSquares(x, y);
  if (!fit) return std::unexpected(fit.error());
  return fit->residualSumOfSquares;
}

Eigen::MatrixXd selectColumns(const Eigen::MatrixXd& x, const std::vector<Eigen::Index>& cols) {
  Eigen::MatrixXd out(x.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c) out.col(static_cast<Eigen::Index>(c)) = x.col(cols[c]);
  return out;
}

AnovaRow testedRow(std::string source, double ss, int df, double msDen, int dfDen) {
  AnovaRow row;
  row.source = std::move(source);
  row.sumOfSquares = ss;
  row.sequentialSumOfSquares = ss;
  row.df = df;
  row.meanSquare = df > 0 ? ss / df : cNaN;
  row.hasTest = true;
  if (df > 0 && dfDen > 0 && msDen > 0.0) {
    row.fValue = row.meanSquare / msDen;
    row.pValue = fUpperTail(row.fValue, df, dfDen);
  } else {
    row.fValue = cNaN;
    row.pValue = cNaN;
  }
  return row;
}

AnovaRow plainRow(std::string source, double ss, int df) {
  AnovaRow row;
  row.source = std::move(source);
  row.sumOfSquares = ss;
  row.sequentialSumOfSquares = ss;
  row.df = df;
  row.meanSquare = df > 0 ? ss / df : cNaN;
  row.fValue = cNaN;
  row.pValue = cNaN;
  return row;
}

}  // namespace

double fUpperTail(double f, double df1, double df2) {
  if (!(df1 > 0.0) || !(df2 > 0.0) || std::isnan(f)) return cNaN;
  if (f <= 0.0) return 1.0;
  if (std::isinf(f)) return 0.0;
  const boost::math::fisher_f dist(df1, df2);
  return boost::math::cdf(boost::math::complement(dist, f));
}

double studentTQuantile(double alpha, double df) {
  if (!(df > 0.0) || !(alpha > 0.0 && alpha < 1.0)) return cNaN;
  const boost::math::students_t dist(df);
  return boost::math::quantile(dist, 1.0 - 0.5 * alpha);
}

const AnovaRow* ResponseSurfaceAnalysis::row(const std::string& source) const {
  for (const auto& r : anova) {
    if (r.source == source) return &r;
  }
  return nullptr;
}

std::expected<ResponseSurfaceAnalysis, std::string> analyseResponseSurface(const ResponseSurface& surface) {
  ResponseSurfaceAnalysis out;
  out.surface = surface;
  const Eigen::VectorXd& y = surface.response;
  const Eigen::Index n = y.size();
  const auto p = static_cast<Eigen::Index>(surface.terms.size());
  if (n < 2) return std::unexpected(std::string("ANOVA: need at least 2 runs"));
  const Eigen::MatrixXd x = modelMatrix(surface.coded, surface.terms);
  const double mean = y.mean();
  const double ssTotal = (y.array() - mean).square().sum();
  const double sse = surface.fit.residualSumOfSquares;
  const int dfTotal = static_cast<int>(n) - 1;
  const int dfResidual = static_cast<int>(n - p);
  const int dfModel = static_cast<int>(p) - 1;
  const double mse = dfResidual > 0 ? sse / dfResidual : cNaN;

  out.anova.push_back(testedRow("Model", ssTotal - sse, dfModel, mse, dfResidual));

  // Per-term partial and sequential SS by refitting.
  for (Eigen::Index t = 1; t < p; ++t) {
    std::vector<Eigen::Index> without;
    for (Eigen::Index c = 0; c < p; ++c) {
      if (c != t) without.push_back(c);
    }
    auto reduced = residualSS(selectColumns(x, without), y);
    if (!reduced) return std::unexpected(reduced.error());
    auto before = residualSS(x.leftCols(t), y);
    auto upTo = residualSS(x.leftCols(t + 1), y);
    if (!before || !upTo) return std::unexpected(std::string("ANOVA: nested model not estimable"));
    const auto& term = surface.terms[static_cast<std::size_t>(t)];
    std::string label = term.name;
    if (term.degree() == 1) {
      for (std::size_t i = 0; i < term.powers.size(); ++i) {
        if (term.powers[i] == 1) label += "-" + surface.factors[i].name;
      }
    }
    AnovaRow row = testedRow(label, *reduced - sse, 1, mse, dfResidual);
    row.sequentialSumOfSquares = *before - *upTo;
    out.anova.push_back(row);
  }
  out.anova.push_back(plainRow("Residual", sse, dfResidual));

  // Pure error from groups of identical settings.
  std::vector<int> group(static_cast<std::size_t>(n), -1);
  int groups = 0;
  double ssPure = 0.0;
  int dfPure = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (group[static_cast<std::size_t>(i)] >= 0) continue;
    std::vector<Eigen::Index> members{i};
    for (Eigen::Index j = i + 1; j < n; ++j) {
      if (group[static_cast<std::size_t>(j)] < 0 &&
          (surface.coded.row(i) - surface.coded.row(j)).cwiseAbs().maxCoeff() <= 1e-9) {
        members.push_back(j);
      }
    }
    for (auto m : members) group[static_cast<std::size_t>(m)] = groups;
    ++groups;
    if (members.size() > 1) {
      ++out.pureErrorGroups;
      double gm = 0.0;
      for (auto m : members) gm += y(m);
      gm /= static_cast<double>(members.size());
      for (auto m : members) ssPure += (y(m) - gm) * (y(m) - gm);
      dfPure += static_cast<int>(members.size()) - 1;
    }
  }
  if (dfPure > 0) {
    const int dfLof = dfResidual - dfPure;
    const double msPure = ssPure / dfPure;
    if (dfLof > 0) out.anova.push_back(testedRow("Lack of Fit", sse - ssPure, dfLof, msPure, dfPure));
    out.anova.push_back(plainRow("Pure Error", ssPure, dfPure));
  }
  out.anova.push_back(plainRow("Cor Total", ssTotal, dfTotal));

  // Fit statistics.
  FitStatistics& st = out.statistics;
  st.stdDev = std::sqrt(mse);
  st.mean = mean;
  st.cvPercent = 100.0 * st.stdDev / mean;
  st.rSquared = 1.0 - sse / ssTotal;
  st.adjustedRSquared = dfResidual > 0 ? 1.0 - mse / (ssTotal / dfTotal) : cNaN;
  double press = 0.0;
  bool pressDefined = true;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double denom = 1.0 - surface.fit.leverage(i);
    if (denom <= 1e-12) {
      pressDefined = false;
      break;
    }
    const double e = surface.fit.residuals(i) / denom;
    press += e * e;
  }
  st.press = pressDefined ? press : cNaN;
  st.predictedRSquared = pressDefined ? 1.0 - press / ssTotal : cNaN;
  const double yhatRange = surface.fit.fitted.maxCoeff() - surface.fit.fitted.minCoeff();
  st.adequatePrecision = yhatRange / std::sqrt(static_cast<double>(p) * mse / static_cast<double>(n));

  // Coefficients.
  const double t975 = studentTQuantile(0.05, dfResidual);
  for (Eigen::Index t = 0; t < p; ++t) {
    CoefficientRow c;
    c.term = surface.terms[static_cast<std::size_t>(t)].name;
    c.estimate = surface.coefficients(t);
    c.standardError = std::sqrt(mse * surface.fit.unscaledCovariance(t, t));
    c.ciLow = c.estimate - t975 * c.standardError;
    c.ciHigh = c.estimate + t975 * c.standardError;
    if (t == 0) {
      c.vif = cNaN;
    } else {
      const double colMean = x.col(t).mean();
      c.vif = surface.fit.unscaledCovariance(t, t) * (x.col(t).array() - colMean).square().sum();
    }
    out.coefficients.push_back(c);
  }
  return out;
}

}  // namespace dem::calib
