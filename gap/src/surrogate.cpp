// Quadratic response surfaces of the simulator (Box and Wilson 1951; Myers et al., Response
// Surface Methodology, ch. 6). Inputs are coded to [-1, 1] so that the least-squares system is
// well conditioned; it is solved with Eigen's column-pivoting Householder QR. A surrogate is only
// as good as its check: fitSurrogate() makes further real calls at held-out Latin hypercube
// points and reports the standardised and relative errors there.
#include "gap/surrogate.hpp"
#include "gap/statistics.hpp"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>

namespace dem::gap {

int QuadraticSurface::termCount(int k) { return (k + 1) * (k + 2) / 2; }

Eigen::VectorXd QuadraticSurface::terms(const Eigen::VectorXd& x) const {
  const int k = static_cast<int>(x.size());
  Eigen::VectorXd c(k);
  for (int i = 0; i < k; ++i) c[i] = mHi[i] > mLo[i] ? 2.0 * (x[i] - mLo[i]) / (mHi[i] - mLo[i]) - 1.0 : 0.0;
  Eigen::VectorXd t(termCount(k));
  int p = 0;
  t[p++] = 1.0;
  for (int i = 0; i < k; ++i) t[p++] = c[i];
  for (int i = 0; i < k; ++i) t[p++] = c[i] * c[i];
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) t[p++] = c[i] * c[j];
  return t;
}

void QuadraticSurface::fit(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& lo,
                           const Eigen::VectorXd& hi) {
  mLo = lo;
  mHi = hi;
  const int k = static_cast<int>(lo.size());
  Eigen::MatrixXd a(x.rows(), termCount(k));
  for (int r = 0; r < x.rows(); ++r) a.row(r) = terms(x.row(r).transpose()).transpose();
  mCoef = a.colPivHouseholderQr().solve(y);
}

double QuadraticSurface::predict(const Eigen::VectorXd& x) const { return terms(x).dot(mCoef); }

std::vector<SimResult> SimulatorSurrogate::predict(const Eigen::VectorXd& x) const {
  std::vector<SimResult> out(means.size());
  for (std::size_t q = 0; q < means.size(); ++q) {
    out[q].mean = means[q].predict(x);
    out[q].sd = std::max(0.0, sds[q].predict(x));
    out[q].n = n;
  }
  return out;
}

SimulatorSurrogate fitSurrogate(const Simulator& sim, const std::vector<Quantity>& quantities,
                                const std::vector<EffectParam>& params,
                                const std::function<Model(const Eigen::VectorXd&)>& toModel, int trainingCalls,
                                int validationCalls, std::uint64_t seed) {
  SimulatorSurrogate s;
  s.params = params;
  const int k = static_cast<int>(params.size());
  const int nTrain = std::max(2 * QuadraticSurface::termCount(k), trainingCalls);
  const int nVal = std::max(0, validationCalls);
  Eigen::VectorXd lo(k), hi(k);
  for (int i = 0; i < k; ++i) {
    lo[i] = params[static_cast<std::size_t>(i)].lo;
    hi[i] = params[static_cast<std::size_t>(i)].hi;
  }
  auto design = latinHypercube(nTrain + nVal, k, seed ^ 0x5eedULL);
  const std::size_t nq = quantities.size();
  Eigen::MatrixXd x(nTrain + nVal, k);
  Eigen::MatrixXd ym(nTrain + nVal, static_cast<Eigen::Index>(nq)), ys(nTrain + nVal, static_cast<Eigen::Index>(nq));
  for (int r = 0; r < nTrain + nVal; ++r) {
    for (int i = 0; i < k; ++i)
      x(r, i) = params[static_cast<std::size_t>(i)].fromUnit(design[static_cast<std::size_t>(r)][static_cast<std::size_t>(i)]);
    auto res = sim(toModel(x.row(r).transpose()), quantities, seed);
    for (std::size_t q = 0; q < nq; ++q) {
      ym(r, static_cast<Eigen::Index>(q)) = res[q].mean;
      ys(r, static_cast<Eigen::Index>(q)) = res[q].sd;
      s.n = std::max(1, res[q].n);
    }
  }
  s.trainingCalls = nTrain;
  s.validationCalls = nVal;
  s.means.resize(nq);
  s.sds.resize(nq);
  for (std::size_t q = 0; q < nq; ++q) {
    const auto c = static_cast<Eigen::Index>(q);
    s.means[q].fit(x.topRows(nTrain), ym.col(c).head(nTrain), lo, hi);
    s.sds[q].fit(x.topRows(nTrain), ys.col(c).head(nTrain), lo, hi);
  }
  double sum = 0.0;
  int cnt = 0;
  for (int r = nTrain; r < nTrain + nVal; ++r) {
    for (std::size_t q = 0; q < nq; ++q) {
      const auto c = static_cast<Eigen::Index>(q);
      const double pred = s.means[q].predict(x.row(r).transpose());
      const double real = ym(r, c);
      const double se = ys(r, c) / std::sqrt(static_cast<double>(s.n));
      if (se > 0.0) {
        sum += (pred - real) * (pred - real) / (se * se);
        ++cnt;
      }
      if (real != 0.0) s.validationMaxRelative = std::max(s.validationMaxRelative, std::abs(pred - real) / std::abs(real));
    }
  }
  s.validationRmsStandardised = cnt > 0 ? std::sqrt(sum / cnt) : 0.0;
  return s;
}

}  // namespace dem::gap
