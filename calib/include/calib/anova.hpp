#pragma once
/// ANOVA of a fitted response surface, laid out like Design-Expert's.
///
/// Per-term sums of squares are partial (Type III, Design-Expert's default): the residual SS
/// of the model without the term minus that of the full model. In a Box-Behnken design the
/// squared terms are not orthogonal to each other or to the intercept, so partial SS differ
/// from sequential (Type I) SS, and the per-term SS need not add up to the model SS; both are
/// reported. p-values are the upper tail of the F distribution (Boost.Math fisher_f);
/// confidence intervals use Student's t (Boost.Math students_t).
#include "calib/response_surface.hpp"

#include <string>
#include <vector>

namespace dem::calib {

/// One row of the ANOVA table. F and p are NaN where undefined (no residual df, MS = 0).
struct AnovaRow {
  std::string source;        ///< "Model", "A-gamma", "AB", "Residual", "Lack of Fit" ...
  double sumOfSquares = 0.0; ///< SS (unit: response^2); partial SS for terms
  double sequentialSumOfSquares = 0.0;  ///< Type I SS for terms (= sumOfSquares for other rows)
  int df = 0;                ///< degrees of freedom
  double meanSquare = 0.0;   ///< SS / df (NaN when df = 0)
  double fValue = 0.0;       ///< F = MS / MS_residual (MS_lof / MS_pe for lack of fit)
  double pValue = 0.0;       ///< P(F(df, df_den) > F)
  bool hasTest = false;      ///< row carries an F test (Model, terms, Lack of Fit)
};

/// Fit statistics as Design-Expert prints them beside the ANOVA.
struct FitStatistics {
  double stdDev = 0.0;            ///< sqrt(MS_residual) (unit: response)
  double mean = 0.0;              ///< mean response (unit: response)
  double cvPercent = 0.0;         ///< 100 stdDev / mean
  double rSquared = 0.0;          ///< 1 - SS_res / SS_total
  double adjustedRSquared = 0.0;  ///< 1 - (SS_res/df_res) / (SS_total/(n-1))
  double predictedRSquared = 0.0; ///< 1 - PRESS / SS_total
  double press = 0.0;             ///< sum (e_i / (1 - h_ii))^2 (unit: response^2)
  double adequatePrecision = 0.0; ///< (max yhat - min yhat) / sqrt(p MS_res / n)
};

/// One coefficient in coded units.
struct CoefficientRow {
  std::string term;       ///< "Intercept", "A", "AB", "A^2" ...
  double estimate = 0.0;  ///< coefficient (unit: response)
  int df = 1;             ///< always 1
  double standardError = 0.0;  ///< sqrt(MS_res (X'X)^-1_jj)
  double ciLow = 0.0;     ///< 95 % CI low: estimate - t(0.975, df_res) SE
  double ciHigh = 0.0;    ///< 95 % CI high
  double vif = 0.0;       ///< variance inflation factor (NaN for the intercept)
};

/// Full analysis of one response surface.
struct ResponseSurfaceAnalysis {
  ResponseSurface surface;               ///< the fitted model
  std::vector<AnovaRow> anova;           ///< Model, terms..., Residual, [Lack of Fit, Pure Error], Cor Total
  FitStatistics statistics;              ///< fit statistics
  std::vector<CoefficientRow> coefficients;  ///< one per term, intercept first
  int pureErrorGroups = 0;               ///< distinct replicated design points
  /// The row with this source name, or nullptr.
  const AnovaRow* row(const std::string& source) const;
};

/// Upper-tail p-value of F with (df1, df2) degrees of freedom; NaN if F or a df is invalid.
double fUpperTail(double f, double df1, double df2);
/// Two-sided Student-t quantile t(1 - alpha/2, df).
double studentTQuantile(double alpha, double df);

/// ANOVA, fit statistics and coefficient table of a fitted surface. Row labels of main effects
/// are "A-<name>" with the factor's name; other terms use their letters ("AB", "A^2").
/// Pure error comes from groups of runs with identical coded settings (within 1e-9).
std::expected<ResponseSurfaceAnalysis, std::string> analyseResponseSurface(const ResponseSurface& surface);

}  // namespace dem::calib
