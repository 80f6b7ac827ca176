// Response-surface fitting. Least squares uses ColPivHouseholderQR: X = Q R P', so
// beta = P R^-1 Q' y, (X'X)^-1 = P R^-1 R^-T P' and the hat diagonal is the squared row norm of
// the thin Q. A relative pivot threshold of 1e-10 decides the rank.
#include "calib/response_surface.hpp"

#include <Eigen/QR>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

namespace dem::calib {

std::expected<ModelOrder, std::string> parseModelOrder(const std::string& text) {
  std::string s;
  for (char c : text) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s == "linear") return ModelOrder::Linear;
  if (s == "2fi" || s == "interaction" || s == "twofactorinteraction") return ModelOrder::TwoFactorInteraction;
  if (s == "quadratic") return ModelOrder::Quadratic;
  return std::unexpected(fmt::format("model '{}': allowed values are linear, 2fi, quadratic", text));
}

std::string modelOrderName(ModelOrder order) {
  switch (order) {
    case ModelOrder::Linear: return "Linear";
    case ModelOrder::TwoFactorInteraction: return "2FI";
    case ModelOrder::Quadratic: return "Quadratic";
  }
  return "?";
}

int ModelTerm::degree() const {
  int d = 0;
  for (int p : powers) d += p;
  return d;
}

std::string factorLetter(int index) { return std::string(1, static_cast<char>('A' + index)); }

std::vector<ModelTerm> modelTerms(int factorCount, ModelOrder order) {
  const auto k = static_cast<std::size_t>(factorCount);
  std::vector<ModelTerm> terms;
  terms.push_back(ModelTerm{std::vector<int>(k, 0), "Intercept"});
  for (int i = 0; i < factorCount; ++i) {
    ModelTerm t{std::vector<int>(k, 0), factorLetter(i)};
    t.powers[static_cast<std::size_t>(i)] = 1;
    terms.push_back(t);
  }
  if (order != ModelOrder::Linear) {
    for (int i = 0; i < factorCount; ++i) {
      for (int j = i + 1; j < factorCount; ++j) {
        ModelTerm t{std::vector<int>(k, 0), factorLetter(i) + factorLetter(j)};
        t.powers[static_cast<std::size_t>(i)] = 1;
        t.powers[static_cast<std::size_t>(j)] = 1;
        terms.push_back(t);
      }
    }
  }
  if (order == ModelOrder::Quadratic) {
    for (int i = 0; i < factorCount; ++i) {
      ModelTerm t{std::vector<int>(k, 0), factorLetter(i) + "^2"};
      t.powers[static_cast<std::size_t>(i)] = 2;
      terms.push_back(t);
    }
  }
  return terms;
}

namespace {

double monomial(const std::vector<int>& powers, const Eigen::VectorXd& x) {
  double v = 1.0;
  for (std::size_t i = 0; i < powers.size(); ++i) {
    for (int p = 0; p < powers[i]; ++p) v *= x(static_cast<Eigen::Index>(i));
  }
  return v;
}

}  // namespace

Eigen::MatrixXd modelMatrix(const Eigen::MatrixXd& coded, const std::vector<ModelTerm>& terms) {
  Eigen::MatrixXd x(coded.rows(), static_cast<Eigen::Index>(terms.size()));
  for (Eigen::Index r = 0; r < coded.rows(); ++r) {
    const Eigen::VectorXd row = coded.row(r).transpose();
    for (std::size_t t = 0; t < terms.size(); ++t) x(r, static_cast<Eigen::Index>(t)) = monomial(terms[t].powers, row);
  }
  return x;
}

std::expected<LeastSquaresFit, std::string> leastSquares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y) {
  const Eigen::Index n = x.rows();
  const Eigen::Index p = x.cols();
  if (y.size() != n) return std::unexpected(fmt::format("least squares: {} rows but {} responses", n, y.size()));
  if (n < p) {
    return std::unexpected(fmt::format("least squares: {} runs cannot estimate {} model terms", n, p));
  }
  if (!x.allFinite() || !y.allFinite()) return std::unexpected(std::string("least squares: non-finite input"));
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(x);
  qr.setThreshold(1e-10);
  LeastSquaresFit fit;
  fit.rank = static_cast<int>(qr.rank());
  if (fit.rank < p) {
    return std::unexpected(fmt::format("least squares: model matrix has rank {} < {} terms (the design cannot "
                                       "estimate this model)", fit.rank, p));
  }
  fit.coefficients = qr.solve(y);
  fit.fitted = x * fit.coefficients;
  fit.residuals = y - fit.fitted;
  fit.residualSumOfSquares = fit.residuals.squaredNorm();
  const Eigen::MatrixXd r = qr.matrixQR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd rInv =
      r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd covPermuted = rInv * rInv.transpose();
  const auto perm = qr.colsPermutation();
  fit.unscaledCovariance = perm * covPermuted * perm.transpose();
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, p);
  fit.leverage = q.rowwise().squaredNorm();
  return fit;
}

double ResponseSurface::predict(const Eigen::VectorXd& x) const {
  double y = 0.0;
  for (std::size_t t = 0; t < terms.size(); ++t) y += coefficients(static_cast<Eigen::Index>(t)) * monomial(terms[t].powers, x);
  return y;
}

Eigen::VectorXd ResponseSurface::gradient(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  for (std::size_t t = 0; t < terms.size(); ++t) {
    const auto& pw = terms[t].powers;
    for (std::size_t i = 0; i < pw.size(); ++i) {
      if (pw[i] == 0) continue;
      std::vector<int> d = pw;
      d[i] -= 1;
      g(static_cast<Eigen::Index>(i)) += coefficients(static_cast<Eigen::Index>(t)) * pw[i] * monomial(d, x);
    }
  }
  return g;
}

std::expected<ResponseSurface, std::string> fitResponseSurface(std::vector<Factor> factors, const Eigen::MatrixXd& coded,
                                                               const Eigen::VectorXd& response, ModelOrder order) {
  if (static_cast<Eigen::Index>(factors.size()) != coded.cols() || factors.empty()) {
    return std::unexpected(fmt::format("response surface: {} factors but {} coded columns", factors.size(), coded.cols()));
  }
  if (factors.size() > 26) return std::unexpected(std::string("response surface: at most 26 factors (letters A-Z)"));
  if (response.size() != coded.rows()) {
    return std::unexpected(fmt::format("response surface: {} runs but {} responses", coded.rows(), response.size()));
  }
  ResponseSurface s;
  s.factors = std::move(factors);
  s.order = order;
  s.terms = modelTerms(static_cast<int>(s.factors.size()), order);
  s.coded = coded;
  s.response = response;
  auto fit = leastSquares(modelMatrix(coded, s.terms), response);
  if (!fit) return std::unexpected(fmt::format("{} model: {}", modelOrderName(order), fit.error()));
  s.fit = std::move(*fit);
  s.coefficients = s.fit.coefficients;
  return s;
}

std::expected<ResponseSurface, std::string> fitResponseSurface(const Design& design, const Eigen::VectorXd& response,
                                                               ModelOrder order) {
  return fitResponseSurface(design.factors, design.coded, response, order);
}

std::vector<NaturalTerm> naturalEquation(const ResponseSurface& surface) {
  const std::size_t k = surface.factors.size();
  std::map<std::vector<int>, double> acc;
  for (std::size_t t = 0; t < surface.terms.size(); ++t) {
    // Expand b * prod_i ((X_i - c_i)/h_i)^p_i term by term (binomial theorem per factor).
    std::map<std::vector<int>, double> poly{{std::vector<int>(k, 0), surface.coefficients(static_cast<Eigen::Index>(t))}};
    for (std::size_t i = 0; i < k; ++i) {
      const int p = surface.terms[t].powers[i];
      if (p == 0) continue;
      const double h = surface.factors[i].halfRange();
      const double c = surface.factors[i].centre();
      std::map<std::vector<int>, double> next;
      for (const auto& [pw, coef] : poly) {
        double binom = 1.0;
        for (int m = 0; m <= p; ++m) {
          if (m > 0) binom = binom * (p - m + 1) / m;
          auto q = pw;
          q[i] += m;
          next[q] += coef * binom * std::pow(1.0 / h, m) * std::pow(-c / h, p - m);
        }
      }
      poly = std::move(next);
    }
    for (const auto& [pw, coef] : poly) acc[pw] += coef;
  }
  std::vector<NaturalTerm> out;
  for (const auto& term : surface.terms) {
    auto it = acc.find(term.powers);
    out.push_back(NaturalTerm{term.powers, it == acc.end() ? 0.0 : it->second});
  }
  return out;
}

double evaluateNatural(const std::vector<NaturalTerm>& terms, const Eigen::VectorXd& natural) {
  double y = 0.0;
  for (const auto& t : terms) y += t.coefficient * monomial(t.powers, natural);
  return y;
}

namespace {

std::string signedFigure(double v) { return fmt::format("{}{:.4g}", v < 0.0 ? "-" : "+", std::abs(v)); }

std::string monomialName(const std::vector<int>& powers, const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < powers.size(); ++i) {
    if (powers[i] == 0) continue;
    if (!s.empty()) s += " * ";
    s += names[i];
    if (powers[i] > 1) s += fmt::format("^{}", powers[i]);
  }
  return s;
}

}  // namespace

std::string codedEquationText(const ResponseSurface& surface, const std::string& responseName) {
  std::vector<std::string> letters;
  for (std::size_t i = 0; i < surface.factors.size(); ++i) letters.push_back(factorLetter(static_cast<int>(i)));
  std::string s = responseName + " =";
  for (std::size_t t = 0; t < surface.terms.size(); ++t) {
    const std::string m = monomialName(surface.terms[t].powers, letters);
    s += "\n  " + signedFigure(surface.coefficients(static_cast<Eigen::Index>(t))) + (m.empty() ? "" : " * " + m);
  }
  return s;
}

std::string naturalEquationText(const ResponseSurface& surface, const std::string& responseName) {
  std::vector<std::string> names;
  for (const auto& f : surface.factors) names.push_back(f.name);
  std::string s = responseName + " =";
  for (const auto& t : naturalEquation(surface)) {
    const std::string m = monomialName(t.powers, names);
    s += "\n  " + signedFigure(t.coefficient) + (m.empty() ? "" : " * " + m);
  }
  return s;
}

}  // namespace dem::calib
