// Design generators checked against their defining properties (run counts, balance,
// orthogonality, aliasing, rotatability), never against stored tables.
#include "calib/design_generators.hpp"
#include "calib/response_surface.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

using namespace dem::calib;

namespace {

std::vector<Factor> unitFactors(int k) {
  std::vector<Factor> f;
  for (int i = 0; i < k; ++i) f.push_back(Factor{"x" + std::to_string(i), -1.0, 1.0});
  return f;
}

// Model matrix of the full quadratic written out in the test (independent of modelMatrix()).
Eigen::MatrixXd quadraticColumns(const Eigen::MatrixXd& x) {
  const Eigen::Index k = x.cols();
  const Eigen::Index p = 1 + 2 * k + k * (k - 1) / 2;
  Eigen::MatrixXd m(x.rows(), p);
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    Eigen::Index c = 0;
    m(r, c++) = 1.0;
    for (Eigen::Index i = 0; i < k; ++i) m(r, c++) = x(r, i);
    for (Eigen::Index i = 0; i < k; ++i)
      for (Eigen::Index j = i + 1; j < k; ++j) m(r, c++) = x(r, i) * x(r, j);
    for (Eigen::Index i = 0; i < k; ++i) m(r, c++) = x(r, i) * x(r, i);
  }
  return m;
}

}  // namespace

TEST_CASE("Box-Behnken k = 3..7: run counts, three levels, balance, full quadratic estimable", "[model]") {
  const int expectedEdges[] = {12, 24, 40, 48, 56};
  for (int k = 3; k <= 7; ++k) {
    const int centre = 5;
    auto d = boxBehnken(unitFactors(k), centre);
    REQUIRE(d.has_value());
    INFO("k = " << k);
    CHECK(d->runCount() == expectedEdges[k - 3] + centre);
    CHECK(d->centrePointCount() == centre);
    const Eigen::MatrixXd& x = d->coded;
    for (Eigen::Index j = 0; j < k; ++j) {
      std::set<double> levels(x.col(j).data(), x.col(j).data() + x.rows());
      CHECK(levels == std::set<double>{-1.0, 0.0, 1.0});
      CHECK(x.col(j).sum() == Approx(0.0).margin(1e-12));
      const auto plus = (x.col(j).array() > 0.5).count();
      const auto minus = (x.col(j).array() < -0.5).count();
      CHECK(plus == minus);
      CHECK(plus > 0);
    }
    // Every edge run has exactly 2 (k <= 5) or 3 (k = 6, 7) factors away from the centre.
    for (Eigen::Index r = 0; r < expectedEdges[k - 3]; ++r) {
      CHECK((x.row(r).array().abs() > 0.5).count() == (k <= 5 ? 2 : 3));
    }
    // Main-effect columns mutually orthogonal, and X'X of the full quadratic nonsingular
    // (positive smallest eigenvalue, full column rank).
    for (Eigen::Index i = 0; i < k; ++i)
      for (Eigen::Index j = i + 1; j < k; ++j) CHECK(x.col(i).dot(x.col(j)) == Approx(0.0).margin(1e-12));
    const Eigen::MatrixXd m = quadraticColumns(x);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m.transpose() * m);
    CHECK(eig.eigenvalues().minCoeff() > 1e-6);
    CHECK(Eigen::FullPivLU<Eigen::MatrixXd>(m).rank() == m.cols());
  }
  CHECK_FALSE(boxBehnken(unitFactors(2), 3).has_value());
  CHECK_FALSE(boxBehnken(unitFactors(8), 3).has_value());
}

TEST_CASE("Plackett-Burman N = 8..24: columns orthogonal (X'X = N I) and balanced", "[model]") {
  for (int n : {8, 12, 16, 20, 24}) {
    INFO("N = " << n);
    auto d = plackettBurman(unitFactors(n - 1), n);
    REQUIRE(d.has_value());
    CHECK(d->runCount() == n);
    const Eigen::MatrixXd& x = d->coded;
    CHECK((x.array().abs() == 1.0).all());
    const Eigen::MatrixXd xtx = x.transpose() * x;
    CHECK((xtx - n * Eigen::MatrixXd::Identity(n - 1, n - 1)).cwiseAbs().maxCoeff() == 0.0);
    CHECK((x.colwise().sum().array() == 0.0).all());
  }
  auto few = plackettBurman(unitFactors(7), 12);
  REQUIRE(few.has_value());
  CHECK(few->factorCount() == 7);
  CHECK_FALSE(plackettBurman(unitFactors(3), 10).has_value());
  CHECK_FALSE(plackettBurman(unitFactors(12), 12).has_value());
}

TEST_CASE("Fractional factorial 2^(5-2): generators give the defining relation and aliases", "[model]") {
  // D = AB, E = -AC  =>  I = ABD = -ACE = (ABD)(-ACE) = -BCDE  (worked by hand).
  const std::vector<std::string> gens{"D=AB", "E = -A*C"};
  auto d = fractionalFactorial(unitFactors(5), gens);
  REQUIRE(d.has_value());
  CHECK(d->runCount() == 8);
  const Eigen::MatrixXd& x = d->coded;
  auto product = [&](const std::string& word) {
    Eigen::VectorXd v = Eigen::VectorXd::Ones(x.rows());
    for (char c : word) v = v.cwiseProduct(x.col(c - 'A'));
    return v;
  };
  CHECK((product("ABD").array() == 1.0).all());
  CHECK((product("ACE").array() == -1.0).all());
  CHECK((product("BCDE").array() == -1.0).all());
  // Aliases: A = BD = -CE; B = AD; the 8 runs are distinct.
  CHECK(x.col(0) == product("BD"));
  CHECK(x.col(0) == -product("CE"));
  CHECK(x.col(1) == product("AD"));
  std::set<std::vector<double>> distinct;
  for (Eigen::Index r = 0; r < x.rows(); ++r) distinct.insert({x(r, 0), x(r, 1), x(r, 2), x(r, 3), x(r, 4)});
  CHECK(distinct.size() == 8);
  auto rel = definingRelation(gens);
  REQUIRE(rel.has_value());
  std::set<std::pair<int, std::string>> got;
  for (const auto& w : *rel) got.insert({w.sign, w.letters});
  CHECK(got == std::set<std::pair<int, std::string>>{{1, "ABD"}, {-1, "ACE"}, {-1, "BCDE"}});
  // Every word of the reported relation really is constant (= its sign) over the runs.
  for (const auto& w : *rel) CHECK((product(w.letters).array() == static_cast<double>(w.sign)).all());
  std::set<std::pair<int, std::string>> aliasA;
  for (const auto& w : aliasesOf("A", *rel)) aliasA.insert({w.sign, w.letters});
  CHECK(aliasA == std::set<std::pair<int, std::string>>{{1, "BD"}, {-1, "CE"}, {-1, "ABCDE"}});
  CHECK_FALSE(fractionalFactorial(unitFactors(5), {"D=AB", "D=AC"}).has_value());
  CHECK_FALSE(fractionalFactorial(unitFactors(5), {"D=AE", "E=AC"}).has_value());
  CHECK_FALSE(fractionalFactorial(unitFactors(4), {"D=AB=C"}).has_value());
}

TEST_CASE("Full factorials: every combination exactly once", "[model]") {
  auto f2 = fullFactorial2(unitFactors(4), 2);
  REQUIRE(f2.has_value());
  CHECK(f2->runCount() == 18);
  CHECK(f2->centrePointCount() == 2);
  std::set<std::vector<double>> rows2;
  for (Eigen::Index r = 0; r < 16; ++r) rows2.insert({f2->coded(r, 0), f2->coded(r, 1), f2->coded(r, 2), f2->coded(r, 3)});
  CHECK(rows2.size() == 16);
  auto f3 = fullFactorial3(unitFactors(3));
  REQUIRE(f3.has_value());
  CHECK(f3->runCount() == 27);
  std::set<std::vector<double>> rows3;
  for (Eigen::Index r = 0; r < 27; ++r) rows3.insert({f3->coded(r, 0), f3->coded(r, 1), f3->coded(r, 2)});
  CHECK(rows3.size() == 27);
}

TEST_CASE("Central composite: rotatable alpha gives equal prediction variance on a sphere", "[model]") {
  for (int k = 2; k <= 4; ++k) {
    INFO("k = " << k);
    auto d = centralComposite(unitFactors(k), CcdOptions{CcdAlpha::Rotatable, 0.0, 4});
    REQUIRE(d.has_value());
    CHECK(d->runCount() == (1 << k) + 2 * k + 4);
    const double alpha = std::pow(2.0, k / 4.0);
    CHECK(d->coded.maxCoeff() == Approx(alpha));
    const Eigen::MatrixXd m = quadraticColumns(d->coded);
    const Eigen::MatrixXd inv = (m.transpose() * m).inverse();
    auto variance = [&](const Eigen::VectorXd& pt) {
      const Eigen::MatrixXd row = quadraticColumns(pt.transpose());
      return (row * inv * row.transpose())(0, 0);
    };
    // Points at radius 0.9 along an axis and along a diagonal.
    Eigen::VectorXd axis = Eigen::VectorXd::Zero(k);
    axis(0) = 0.9;
    Eigen::VectorXd diag = Eigen::VectorXd::Constant(k, 0.9 / std::sqrt(static_cast<double>(k)));
    CHECK(variance(axis) == Approx(variance(diag)).epsilon(1e-9));
  }
  auto face = centralComposite(unitFactors(3), CcdOptions{CcdAlpha::FaceCentred, 0.0, 2});
  REQUIRE(face.has_value());
  CHECK(face->coded.cwiseAbs().maxCoeff() == 1.0);
  CHECK_FALSE(centralComposite(unitFactors(3), CcdOptions{CcdAlpha::Custom, -1.0, 2}).has_value());
}

TEST_CASE("Steepest ascent path moves along the coefficient vector", "[model]") {
  const std::vector<double> b{2.0, -0.5, 1.0};
  auto d = steepestAscentPath({Factor{"a", 0, 10}, Factor{"b", 1, 3}, Factor{"c", -5, 5}}, b, 0.5, 4);
  REQUIRE(d.has_value());
  CHECK(d->runCount() == 5);
  for (Eigen::Index s = 0; s < 5; ++s) {
    // Largest coefficient (a) moves 0.5 coded per step; the others in proportion b_j / b_max.
    CHECK(d->coded(s, 0) == Approx(0.5 * s));
    CHECK(d->coded(s, 1) == Approx(-0.125 * s));
    CHECK(d->coded(s, 2) == Approx(0.25 * s));
  }
  CHECK(d->natural()(4, 0) == Approx(5.0 + 2.0 * 5.0));
  // The paper's Table 2 path: start 3.5 J/m^2, step 1 J/m^2 for gamma.
  auto p = explicitPath({"gamma_J_m2", "kn_N_m3"}, {3.5, 1e6}, {1.0, 1e6}, 5);
  REQUIRE(p.has_value());
  CHECK(p->natural()(4, 0) == Approx(7.5));
  CHECK(p->natural()(2, 1) == Approx(3e6));
  CHECK_FALSE(steepestAscentPath(unitFactors(2), {0.0, 0.0}, 1.0, 3).has_value());
}

TEST_CASE("Design: coded <-> natural, CSV round trip, seeded run order", "[model]") {
  const Factor f = Factor::fromCentreStep("sigma_c_Pa", 1800.0, 800.0);
  CHECK(f.low == 1000.0);
  CHECK(f.high == 2600.0);
  CHECK(f.toCoded(2600.0) == Approx(1.0));
  CHECK(f.toNatural(-0.5) == Approx(1400.0));
  auto d = boxBehnken({Factor{"gamma_J_m2", 3.5, 5.5}, Factor{"kn_N_m3", 1e6, 3e6}, Factor{"kt_N_m3", 7e5, 5e5}}, 3);
  REQUIRE(d.has_value());
  d->randomiseRunOrder(42);
  auto again = *d;
  again.randomiseRunOrder(42);
  CHECK(again.runOrder == d->runOrder);
  std::vector<int> sorted = d->runOrder;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < d->runCount(); ++i) CHECK(sorted[static_cast<std::size_t>(i)] == i);
  auto other = *d;
  other.randomiseRunOrder(43);
  CHECK(other.runOrder != d->runOrder);

  const std::string csv = d->toCsv();
  auto back = Design::fromCsv(csv);
  REQUIRE(back.has_value());
  CHECK(back->runOrder == d->runOrder);
  CHECK((back->coded - d->coded).cwiseAbs().maxCoeff() == 0.0);
  for (std::size_t j = 0; j < 3; ++j) {
    CHECK(back->factors[j].name == d->factors[j].name);
    CHECK(back->factors[j].low == Approx(d->factors[j].low));
    CHECK(back->factors[j].high == Approx(d->factors[j].high));
  }
  CHECK_FALSE(Design::fromCsv("run,std_order,a,b\n1,1,0,0\n").has_value());
  CHECK_FALSE(Design::fromCsv("run,std_order,a,a_coded\n1,1,5,0\n2,2,5,0\n").has_value());

  auto sweep = singleFactorSweep("restitution", {0.10, 0.15, 0.20, 0.25, 0.30, 0.35}, 2);
  REQUIRE(sweep.has_value());
  CHECK(sweep->runCount() == 12);
  CHECK(sweep->coded(0, 0) == Approx(-1.0));
  CHECK(sweep->coded(11, 0) == Approx(1.0));
  CHECK(sweep->natural()(6, 0) == Approx(0.25));
  CHECK_FALSE(singleFactorSweep("x", {1.0}).has_value());
}

TEST_CASE("Steepest ascent from a fitted first-order model follows its gradient", "[model]") {
  // y = 3 + 4 x0 - 2 x1 on a 2^2 factorial with centre points: path direction (1, -0.5).
  auto d = fullFactorial2(unitFactors(2), 3);
  REQUIRE(d.has_value());
  Eigen::VectorXd y(d->runCount());
  for (int r = 0; r < d->runCount(); ++r) y(r) = 3.0 + 4.0 * d->coded(r, 0) - 2.0 * d->coded(r, 1);
  auto s = fitResponseSurface(*d, y, ModelOrder::Linear);
  REQUIRE(s.has_value());
  auto path = steepestAscentPath(*s, 1.0, 3);
  REQUIRE(path.has_value());
  CHECK(path->coded(3, 0) == Approx(3.0));
  CHECK(path->coded(3, 1) == Approx(-1.5));
  // Each step raises the model's prediction by the same amount (linear model).
  const double rise = s->predict(path->coded.row(1).transpose()) - s->predict(path->coded.row(0).transpose());
  CHECK(rise == Approx(4.0 + 1.0).epsilon(1e-12));
}

TEST_CASE("Replicated design: whole copies, pure error from the replicates", "[model]") {
  auto d = fullFactorial2(unitFactors(2));
  REQUIRE(d.has_value());
  auto r = replicateDesign(*d, 3);
  REQUIRE(r.has_value());
  CHECK(r->runCount() == 12);
  CHECK(r->coded.middleRows(8, 4) == d->coded);
  CHECK(static_cast<int>(r->runOrder.size()) == 12);
  CHECK_FALSE(replicateDesign(*d, 0).has_value());
}

TEST_CASE("The paper's Table 2 path as an explicit natural-unit design", "[model]") {
  // Table 2 (shared/data/paper/shear_steepest_ascent.csv); the paper takes No. 1 and 3 as the
  // BBD's low and high and No. 2 as its centre. That holds for four factors; tau_c is uneven
  // (4000, 3400, 2600: midpoint 3300, which is the centre Table 4 actually uses), so No. 2 codes
  // to (3400 - 3300) / (-700) = -1/7.
  std::ifstream in(std::string(SEEDLAB_SOURCE_DIR) + "/data/paper/shear_steepest_ascent.csv");
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);
  Eigen::MatrixXd nat(5, 5);
  for (int r = 0; r < 5; ++r) {
    REQUIRE(std::getline(in, line));
    std::stringstream ss(line);
    std::string cell;
    std::getline(ss, cell, ',');
    for (int j = 0; j < 5; ++j) {
      std::getline(ss, cell, ',');
      nat(r, j) = std::stod(cell);
    }
  }
  std::vector<Factor> f;
  const char* names[] = {"gamma_J_m2", "kn_N_m3", "kt_N_m3", "sigma_c_Pa", "tau_c_Pa"};
  for (int j = 0; j < 5; ++j) f.push_back(Factor{names[j], nat(0, j), nat(2, j)});
  auto d = designFromNatural("Table 2", f, nat);
  REQUIRE(d.has_value());
  for (int j = 0; j < 5; ++j) {
    CHECK(d->coded(1, j) == Approx(j < 4 ? 0.0 : -1.0 / 7.0).margin(1e-12));
    CHECK(d->coded(0, j) == Approx(-1.0));
    CHECK(d->coded(2, j) == Approx(1.0));
  }
  CHECK((d->natural() - nat).cwiseAbs().maxCoeff() < 1e-6);
}
