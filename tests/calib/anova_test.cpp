// ANOVA checked against an independent computation written here: normal equations solved by
// Gauss-Jordan elimination, p-values from the regularised incomplete beta function (continued
// fraction, Numerical Recipes 6.4), PRESS from explicit leave-one-out refits, VIF from
// auxiliary regressions; plus Montgomery's 2^2 factorial example (Design and Analysis of
// Experiments, Example 6.1) whose sums of squares are worked by hand below.
#include "calib/anova.hpp"
#include "calib/design_generators.hpp"
#include "calib/design_table.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

using namespace dem::calib;

namespace {

// Solves A x = b by Gauss-Jordan elimination with partial pivoting.
std::vector<double> gaussSolve(std::vector<std::vector<double>> a, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::abs(a[r][c]) > std::abs(a[piv][c])) piv = r;
    std::swap(a[c], a[piv]);
    std::swap(b[c], b[piv]);
    for (std::size_t r = 0; r < n; ++r) {
      if (r == c) continue;
      const double f = a[r][c] / a[c][c];
      for (std::size_t k = c; k < n; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  for (std::size_t c = 0; c < n; ++c) b[c] /= a[c][c];
  return b;
}

// Columns as vectors; fit y on the given columns by normal equations; returns (beta, SSE).
std::pair<std::vector<double>, double> normalEquationsFit(const std::vector<std::vector<double>>& cols,
                                                          const std::vector<double>& y) {
  const std::size_t p = cols.size();
  const std::size_t n = y.size();
  std::vector<std::vector<double>> xtx(p, std::vector<double>(p, 0.0));
  std::vector<double> xty(p, 0.0);
  for (std::size_t i = 0; i < p; ++i) {
    for (std::size_t j = 0; j < p; ++j)
      for (std::size_t r = 0; r < n; ++r) xtx[i][j] += cols[i][r] * cols[j][r];
    for (std::size_t r = 0; r < n; ++r) xty[i] += cols[i][r] * y[r];
  }
  const auto beta = gaussSolve(xtx, xty);
  double sse = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    double f = 0.0;
    for (std::size_t i = 0; i < p; ++i) f += beta[i] * cols[i][r];
    sse += (y[r] - f) * (y[r] - f);
  }
  return {beta, sse};
}

// Continued fraction of the incomplete beta (Lentz), Numerical Recipes betacf.
double betaContinuedFraction(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m < 10000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-15) break;
  }
  return h;
}

double regularisedBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                                b * std::log(1.0 - x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * betaContinuedFraction(a, b, x) / a;
  return 1.0 - front * betaContinuedFraction(b, a, 1.0 - x) / b;
}

// P(F(d1, d2) > f) = I_{d2/(d2 + d1 f)}(d2/2, d1/2).
double fTail(double f, double d1, double d2) { return regularisedBeta(0.5 * d2, 0.5 * d1, d2 / (d2 + d1 * f)); }

struct Table {
  std::vector<std::vector<double>> coded;  // runs x 5
  std::vector<double> y;
};

Table readShearBbd() {
  std::ifstream in(std::string(SEEDLAB_SOURCE_DIR) + "/data/paper/shear_bbd_runs.csv");
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> nat;
  Table t;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    nat.push_back({v[1], v[2], v[3], v[4], v[5]});
    t.y.push_back(v[6]);
  }
  for (const auto& r : nat) {
    std::vector<double> c;
    for (std::size_t j = 0; j < 5; ++j) {
      double lo = 1e300, hi = -1e300;
      for (const auto& q : nat) {
        lo = std::min(lo, q[j]);
        hi = std::max(hi, q[j]);
      }
      c.push_back((r[j] - 0.5 * (lo + hi)) / (0.5 * (hi - lo)));
    }
    t.coded.push_back(c);
  }
  return t;
}

// Quadratic model columns in the library's documented term order.
std::vector<std::vector<double>> quadraticCols(const std::vector<std::vector<double>>& x) {
  const std::size_t k = x[0].size();
  std::vector<std::vector<double>> cols;
  auto add = [&](auto f) {
    std::vector<double> c;
    for (const auto& r : x) c.push_back(f(r));
    cols.push_back(c);
  };
  add([](const std::vector<double>&) { return 1.0; });
  for (std::size_t i = 0; i < k; ++i) add([i](const std::vector<double>& r) { return r[i]; });
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = i + 1; j < k; ++j) add([i, j](const std::vector<double>& r) { return r[i] * r[j]; });
  for (std::size_t i = 0; i < k; ++i) add([i](const std::vector<double>& r) { return r[i] * r[i]; });
  return cols;
}

ResponseSurfaceAnalysis analyseTable(const Table& t, ModelOrder order) {
  Eigen::MatrixXd x(static_cast<Eigen::Index>(t.y.size()), 5);
  Eigen::VectorXd y(static_cast<Eigen::Index>(t.y.size()));
  for (std::size_t r = 0; r < t.y.size(); ++r) {
    for (std::size_t j = 0; j < 5; ++j) x(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(j)) = t.coded[r][j];
    y(static_cast<Eigen::Index>(r)) = t.y[r];
  }
  std::vector<Factor> f{{"gamma", 3.5, 5.5}, {"kn", 1, 3}, {"kt", 5, 7}, {"sigc", 1000, 2600}, {"tauc", 2600, 4000}};
  auto s = fitResponseSurface(f, x, y, order);
  REQUIRE(s.has_value());
  auto a = analyseResponseSurface(*s);
  REQUIRE(a.has_value());
  return *a;
}

}  // namespace

TEST_CASE("F upper tail matches the incomplete-beta series and a published value", "[model]") {
  // toolchain.md: F(2,10) CDF at 3.0 = 0.9046325684 (closed form for d1 = 2: (1 + 2F/10)^-5).
  CHECK(fUpperTail(3.0, 2, 10) == Approx(1.0 - 0.9046325684).epsilon(1e-9));
  CHECK(fUpperTail(3.0, 2, 10) == Approx(std::pow(1.0 + 2.0 * 3.0 / 10.0, -5.0)).epsilon(1e-12));
  for (double f : {0.3, 1.366, 5.1, 22.1, 264.0}) {
    for (auto [d1, d2] : {std::pair{1.0, 25.0}, {20.0, 25.0}, {20.0, 5.0}, {3.0, 8.0}}) {
      CHECK(fUpperTail(f, d1, d2) == Approx(fTail(f, d1, d2)).epsilon(1e-8));
    }
  }
  // Student t quantile: t(0.975, 25) = 2.0595 (standard tables), t(0.975, 8) = 2.3060.
  CHECK(studentTQuantile(0.05, 25) == Approx(2.0595).margin(1e-4));
  CHECK(studentTQuantile(0.05, 8) == Approx(2.3060).margin(1e-4));
}

TEST_CASE("ANOVA of the shear BBD agrees with an independent refit computation", "[model]") {
  const Table t = readShearBbd();
  REQUIRE(t.y.size() == 46);
  const auto a = analyseTable(t, ModelOrder::Quadratic);
  const auto cols = quadraticCols(t.coded);
  REQUIRE(cols.size() == 21);
  const auto [beta, sse] = normalEquationsFit(cols, t.y);
  double mean = 0.0;
  for (double v : t.y) mean += v;
  mean /= static_cast<double>(t.y.size());
  double sst = 0.0;
  for (double v : t.y) sst += (v - mean) * (v - mean);
  const int n = 46, p = 21, dfRes = n - p;
  const double mse = sse / dfRes;

  for (std::size_t j = 0; j < beta.size(); ++j) CHECK(a.surface.coefficients(static_cast<Eigen::Index>(j)) == Approx(beta[j]).epsilon(1e-9).margin(1e-12));

  // Partial SS of every term by refitting without it; F and p from the incomplete beta.
  std::vector<const AnovaRow*> termRows;
  for (const auto& r : a.anova) {
    if (r.df == 1 && r.hasTest && r.source != "Model" && r.source != "Lack of Fit") termRows.push_back(&r);
  }
  REQUIRE(termRows.size() == 20);
  for (std::size_t term = 1; term < cols.size(); ++term) {
    auto reduced = cols;
    reduced.erase(reduced.begin() + static_cast<long>(term));
    const double ssPartial = normalEquationsFit(reduced, t.y).second - sse;
    const AnovaRow& row = *termRows[term - 1];
    INFO(row.source);
    CHECK(row.sumOfSquares == Approx(ssPartial).epsilon(1e-8).margin(1e-10));
    CHECK(row.fValue == Approx(ssPartial / mse).epsilon(1e-8).margin(1e-10));
    CHECK(row.pValue == Approx(fTail(ssPartial / mse, 1, dfRes)).epsilon(1e-7));
    // Sequential SS: the term's gain when added after the terms before it.
    std::vector<std::vector<double>> before(cols.begin(), cols.begin() + static_cast<long>(term));
    std::vector<std::vector<double>> upTo(cols.begin(), cols.begin() + static_cast<long>(term) + 1);
    CHECK(row.sequentialSumOfSquares ==
          Approx(normalEquationsFit(before, t.y).second - normalEquationsFit(upTo, t.y).second).epsilon(1e-8).margin(1e-10));
  }
  // BBD squares are not orthogonal to the intercept: partial != sequential for A^2.
  CHECK(std::abs(a.row("A^2")->sumOfSquares - a.row("A^2")->sequentialSumOfSquares) > 1.0);

  const AnovaRow* model = a.row("Model");
  const AnovaRow* resid = a.row("Residual");
  const AnovaRow* lof = a.row("Lack of Fit");
  const AnovaRow* pure = a.row("Pure Error");
  const AnovaRow* total = a.row("Cor Total");
  REQUIRE(model != nullptr);
  REQUIRE(resid != nullptr);
  REQUIRE(lof != nullptr);
  REQUIRE(pure != nullptr);
  REQUIRE(total != nullptr);
  CHECK(model->df == 20);
  CHECK(resid->df == 25);
  CHECK(lof->df == 20);
  CHECK(pure->df == 5);
  CHECK(total->df == 45);
  CHECK(model->sumOfSquares + resid->sumOfSquares == Approx(total->sumOfSquares).epsilon(1e-12));
  CHECK(lof->sumOfSquares + pure->sumOfSquares == Approx(resid->sumOfSquares).epsilon(1e-12));
  CHECK(total->sumOfSquares == Approx(sst).epsilon(1e-12));
  CHECK(resid->sumOfSquares == Approx(sse).epsilon(1e-9));
  CHECK(model->pValue == Approx(fTail((sst - sse) / 20.0 / mse, 20, 25)).epsilon(1e-6));
  // Pure error: the 6 centre runs (41.8 .. 42.1) are the only replicates.
  {
    const double c[] = {41.8, 42.2, 42.8, 42.6, 42.4, 42.1};
    double m = 0.0;
    for (double v : c) m += v / 6.0;
    double ss = 0.0;
    for (double v : c) ss += (v - m) * (v - m);
    CHECK(pure->sumOfSquares == Approx(ss).epsilon(1e-9));
    CHECK(lof->pValue == Approx(fTail((sse - ss) / 20.0 / (ss / 5.0), 20, 5)).epsilon(1e-7));
  }

  // Fit statistics from their definitions; PRESS from 46 leave-one-out refits.
  const auto& st = a.statistics;
  CHECK(st.rSquared == Approx(1.0 - sse / sst).epsilon(1e-10));
  CHECK(st.adjustedRSquared == Approx(1.0 - (sse / dfRes) / (sst / (n - 1))).epsilon(1e-10));
  CHECK(st.stdDev == Approx(std::sqrt(mse)).epsilon(1e-10));
  CHECK(st.mean == Approx(mean).epsilon(1e-12));
  CHECK(st.cvPercent == Approx(100.0 * std::sqrt(mse) / mean).epsilon(1e-10));
  double press = 0.0;
  for (int i = 0; i < n; ++i) {
    std::vector<std::vector<double>> c2 = cols;
    std::vector<double> y2 = t.y;
    for (auto& c : c2) c.erase(c.begin() + i);
    y2.erase(y2.begin() + i);
    const auto b = normalEquationsFit(c2, y2).first;
    double pred = 0.0;
    for (std::size_t j = 0; j < cols.size(); ++j) pred += b[j] * cols[j][static_cast<std::size_t>(i)];
    press += (t.y[static_cast<std::size_t>(i)] - pred) * (t.y[static_cast<std::size_t>(i)] - pred);
  }
  CHECK(st.press == Approx(press).epsilon(1e-7));
  CHECK(st.predictedRSquared == Approx(1.0 - press / sst).epsilon(1e-7));
  // Adequate precision: signal range over sqrt(p MSE / n) (fitted values from the test's beta).
  double lo = 1e300, hi = -1e300;
  for (int i = 0; i < n; ++i) {
    double f = 0.0;
    for (std::size_t j = 0; j < cols.size(); ++j) f += beta[j] * cols[j][static_cast<std::size_t>(i)];
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  CHECK(st.adequatePrecision == Approx((hi - lo) / std::sqrt(p * mse / n)).epsilon(1e-8));

  // Standard errors from the inverse of X'X (columns of the identity solved one by one) and VIF
  // from the auxiliary regression of each column on all the others.
  const std::size_t pp = cols.size();
  std::vector<std::vector<double>> xtx(pp, std::vector<double>(pp, 0.0));
  for (std::size_t i = 0; i < pp; ++i)
    for (std::size_t j = 0; j < pp; ++j)
      for (int r = 0; r < n; ++r) xtx[i][j] += cols[i][static_cast<std::size_t>(r)] * cols[j][static_cast<std::size_t>(r)];
  const double tq = 2.059538552753294;  // t(0.975, 25)
  for (std::size_t j = 0; j < pp; ++j) {
    std::vector<double> e(pp, 0.0);
    e[j] = 1.0;
    const double cjj = gaussSolve(xtx, e)[j];
    const auto& row = a.coefficients[j];
    CHECK(row.standardError == Approx(std::sqrt(mse * cjj)).epsilon(1e-9));
    CHECK(row.ciLow == Approx(beta[j] - tq * std::sqrt(mse * cjj)).epsilon(1e-7));
    CHECK(row.ciHigh == Approx(beta[j] + tq * std::sqrt(mse * cjj)).epsilon(1e-7));
    if (j == 0) continue;
    std::vector<std::vector<double>> others;
    for (std::size_t q = 0; q < pp; ++q)
      if (q != j) others.push_back(cols[q]);
    const double sseAux = normalEquationsFit(others, cols[j]).second;
    double cm = 0.0;
    for (double v : cols[j]) cm += v / n;
    double sstAux = 0.0;
    for (double v : cols[j]) sstAux += (v - cm) * (v - cm);
    CHECK(row.vif == Approx(sstAux / sseAux).epsilon(1e-8));
  }
}

TEST_CASE("Natural-unit equation reproduces the coded prediction", "[model]") {
  const auto a = analyseTable(readShearBbd(), ModelOrder::Quadratic);
  const auto eq = naturalEquation(a.surface);
  for (int i = 0; i < 10; ++i) {
    Eigen::VectorXd x(5);
    for (int j = 0; j < 5; ++j) x(j) = std::sin(1.3 * i + 0.7 * j);
    Eigen::VectorXd nat(5);
    for (int j = 0; j < 5; ++j) nat(j) = a.surface.factors[static_cast<std::size_t>(j)].toNatural(x(j));
    CHECK(evaluateNatural(eq, nat) == Approx(a.surface.predict(x)).epsilon(1e-9));
  }
}

TEST_CASE("Montgomery Example 6.1 (2^2 factorial, 3 replicates): published ANOVA", "[model]") {
  // Chemical process yield; A = reactant concentration, B = catalyst amount.
  // Treatment totals (1) = 80, a = 100, b = 60, ab = 90, so SS_A = 50^2/12 = 208.33,
  // SS_B = (-30)^2/12 = 75.00, SS_AB = 10^2/12 = 8.33, SS_T = 9398 - 330^2/12 = 323.00,
  // SS_E = 31.33 with 8 df (Montgomery prints 208.33, 75.00, 8.33, 31.34, 323.00).
  auto d = fullFactorial2({Factor{"conc", 15, 25}, Factor{"catalyst", 1, 2}});
  REQUIRE(d.has_value());
  Eigen::MatrixXd x(12, 2);
  Eigen::VectorXd y(12);
  const double reps[4][3] = {{28, 25, 27}, {36, 32, 32}, {18, 19, 23}, {31, 30, 29}};  // (1), a, b, ab
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 3; ++k) {
      x.row(3 * r + k) = d->coded.row(r);
      y(3 * r + k) = reps[r][k];
    }
  CHECK(d->coded(1, 0) == 1.0);  // Yates order: row 1 is "a"
  CHECK(d->coded(2, 1) == 1.0);  // row 2 is "b"
  auto s = fitResponseSurface(d->factors, x, y, ModelOrder::TwoFactorInteraction);
  REQUIRE(s.has_value());
  auto a = analyseResponseSurface(*s);
  REQUIRE(a.has_value());
  CHECK(a->row("A-conc")->sumOfSquares == Approx(208.33).margin(0.005));
  CHECK(a->row("B-catalyst")->sumOfSquares == Approx(75.00).margin(0.005));
  CHECK(a->row("AB")->sumOfSquares == Approx(8.33).margin(0.005));
  CHECK(a->row("Residual")->sumOfSquares == Approx(31.33).margin(0.01));
  CHECK(a->row("Residual")->df == 8);
  CHECK(a->row("Cor Total")->sumOfSquares == Approx(323.00).margin(0.005));
  CHECK(a->row("A-conc")->fValue == Approx(53.15).margin(0.1));
  CHECK(a->row("B-catalyst")->fValue == Approx(19.13).margin(0.05));
  CHECK(a->row("AB")->fValue == Approx(2.13).margin(0.01));
  // Saturated in the design points: no lack of fit row, pure error = residual.
  CHECK(a->row("Lack of Fit") == nullptr);
  CHECK(a->row("Pure Error")->sumOfSquares == Approx(a->row("Residual")->sumOfSquares).epsilon(1e-12));
  // Coefficients are half the effects: A effect = 50 / 6 = 8.33, so b_A = 4.167.
  CHECK(a->coefficients[1].estimate == Approx(50.0 / 12.0).epsilon(1e-12));
}

TEST_CASE("Rank-deficient model gives an error naming the rank", "[model]") {
  auto d = plackettBurman({Factor{"a", 0, 1}, Factor{"b", 0, 1}, Factor{"c", 0, 1}}, 12);
  REQUIRE(d.has_value());
  Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(12, 1.0, 12.0);
  auto s = fitResponseSurface(*d, y, ModelOrder::Quadratic);
  REQUIRE_FALSE(s.has_value());
  // Two-level design: every x_i^2 = 1 duplicates the intercept column.
  CHECK(s.error().find("rank") != std::string::npos);
  auto tooFew = fitResponseSurface(d->factors, d->coded.topRows(5), y.head(5), ModelOrder::Quadratic);
  REQUIRE_FALSE(tooFew.has_value());
  CHECK(tooFew.error().find("cannot estimate") != std::string::npos);
}
