#pragma once
/// Polynomial response surfaces in coded factors fitted by least squares.
///
/// Terms are named as Design-Expert names them: A, B, ... for main effects, AB for two-factor
/// interactions, A^2 for pure quadratics, in the order intercept, mains, interactions (AB, AC,
/// ..., BC, ...), squares. The fit uses Eigen's column-pivoting Householder QR, so it is stable
/// for coded designs and reports rank deficiency instead of returning garbage.
#include "calib/design.hpp"

#include <Eigen/Core>

#include <expected>
#include <string>
#include <vector>

namespace dem::calib {

/// Polynomial order of a response-surface model.
enum class ModelOrder {
  Linear,                ///< b0 + sum b_i x_i
  TwoFactorInteraction,  ///< linear + sum b_ij x_i x_j (i < j)
  Quadratic              ///< 2FI + sum b_ii x_i^2
};

/// Parses "linear", "2fi" (or "interaction"), "quadratic" (case-insensitive).
std::expected<ModelOrder, std::string> parseModelOrder(const std::string& text);
/// Design-Expert name of an order: "Linear", "2FI", "Quadratic".
std::string modelOrderName(ModelOrder order);

/// One monomial of a model: the power of each coded factor.
struct ModelTerm {
  std::vector<int> powers;  ///< exponent per factor (all 0 = intercept)
  std::string name;         ///< "Intercept", "A", "AB", "A^2" ...
  /// Total degree (0 for the intercept).
  int degree() const;
};

/// Letter of factor i (0-based): "A" .. "Z"; models have at most 26 factors.
std::string factorLetter(int index);
/// The terms of a model of the given order in k factors (intercept first).
std::vector<ModelTerm> modelTerms(int factorCount, ModelOrder order);
/// Model matrix: one row per run (coded), one column per term.
Eigen::MatrixXd modelMatrix(const Eigen::MatrixXd& coded, const std::vector<ModelTerm>& terms);

/// Result of a least-squares fit of y on the model matrix of `terms`.
struct LeastSquaresFit {
  Eigen::VectorXd coefficients;   ///< one per term (unit: the response's)
  Eigen::VectorXd fitted;         ///< predicted response at each run
  Eigen::VectorXd residuals;      ///< y - fitted
  Eigen::VectorXd leverage;       ///< hat-matrix diagonal h_ii = x_i (X'X)^-1 x_i'
  Eigen::MatrixXd unscaledCovariance;  ///< (X'X)^-1 (multiply by MSE for the covariance)
  double residualSumOfSquares = 0.0;   ///< sum of squared residuals
  int rank = 0;                        ///< numerical rank of X
};
/// Least squares by column-pivoting QR; error if X has fewer rows than columns or is rank
/// deficient (the message names the rank and the number of terms).
std::expected<LeastSquaresFit, std::string> leastSquares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y);

/// A fitted polynomial response surface over coded factors.
struct ResponseSurface {
  std::vector<Factor> factors;      ///< the design's factors (coding to natural units)
  ModelOrder order = ModelOrder::Quadratic;  ///< polynomial order
  std::vector<ModelTerm> terms;     ///< model terms, intercept first
  Eigen::VectorXd coefficients;     ///< coefficient per term, coded units (unit: the response's)
  Eigen::MatrixXd coded;            ///< the runs used in the fit (runs x factors, coded)
  Eigen::VectorXd response;         ///< observed response per run
  LeastSquaresFit fit;              ///< the full least-squares result

  /// Predicted response at a point in coded units (size = factors).
  double predict(const Eigen::VectorXd& coded) const;
  /// Gradient of the prediction with respect to the coded factors.
  Eigen::VectorXd gradient(const Eigen::VectorXd& coded) const;
};

/// Fits a model of the given order to coded runs and a response (one value per run).
std::expected<ResponseSurface, std::string> fitResponseSurface(std::vector<Factor> factors,
                                                               const Eigen::MatrixXd& coded,
                                                               const Eigen::VectorXd& response,
                                                               ModelOrder order);
/// Same, from a Design.
std::expected<ResponseSurface, std::string> fitResponseSurface(const Design& design, const Eigen::VectorXd& response,
                                                               ModelOrder order);

/// One term of a polynomial in natural units: coefficient and the power of each factor.
struct NaturalTerm {
  std::vector<int> powers;  ///< exponent per factor
  double coefficient = 0.0; ///< coefficient (unit: response / product of factor units)
};
/// The fitted polynomial re-expressed in natural factor values (x = (X - centre)/halfRange
/// substituted and expanded), terms ordered as the coded model's.
std::vector<NaturalTerm> naturalEquation(const ResponseSurface& surface);
/// Evaluates a natural-unit polynomial at natural factor values.
double evaluateNatural(const std::vector<NaturalTerm>& terms, const Eigen::VectorXd& natural);
/// "y = +b0 +b1 * A +b2 * AB ..." in coded factors, coefficients to 4 significant digits.
std::string codedEquationText(const ResponseSurface& surface, const std::string& responseName);
/// The same equation in natural units with factor names, e.g. "+0.5 * gamma * kn".
std::string naturalEquationText(const ResponseSurface& surface, const std::string& responseName);

}  // namespace dem::calib
