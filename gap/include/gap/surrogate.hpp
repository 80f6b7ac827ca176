#pragma once
/// Quadratic response surfaces of the simulator in a few parameters (Box and Wilson 1951):
/// y(x) = b0 + sum bi xi + sum bii xi^2 + sum_{i<j} bij xi xj, fitted by least squares on a
/// small Latin hypercube design of real simulator calls, validated on held-out real calls.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gap/effects.hpp"
#include "gap/simulator.hpp"

namespace dem::gap {

/// A quadratic surface of one output in k inputs, inputs coded to [-1, 1] from [lo, hi].
class QuadraticSurface {
 public:
  /// Number of coefficients of a full quadratic in k inputs: (k + 1)(k + 2) / 2.
  static int termCount(int k);
  /// Fits the surface to points X (rows, natural units) and outputs y; needs rows >= termCount.
  void fit(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);
  /// Prediction at x (natural units).
  double predict(const Eigen::VectorXd& x) const;
  /// Coefficients in the order of the terms (coded units).
  const Eigen::VectorXd& coefficients() const { return mCoef; }

 private:
  Eigen::VectorXd terms(const Eigen::VectorXd& x) const;
  Eigen::VectorXd mCoef;
  Eigen::VectorXd mLo, mHi;
};

/// Surrogates of every asked quantity's mean and SD in a set of parameters (an effect's, maybe
/// plus the baseline's refitted ones).
struct SimulatorSurrogate {
  std::vector<EffectParam> params;        ///< the inputs
  std::vector<QuadraticSurface> means;    ///< one per quantity
  std::vector<QuadraticSurface> sds;      ///< one per quantity
  int n = 1;                              ///< replicates of the real runs it was fitted on
  int trainingCalls = 0;                  ///< real simulator calls used to fit
  int validationCalls = 0;                ///< real simulator calls held out for validation
  double validationRmsStandardised = 0.0; ///< RMS over validation calls and quantities of (surrogate - real) / (real SD / sqrt(n)) (unit: 1)
  double validationMaxRelative = 0.0;     ///< max |surrogate - real| / |real| over validation (unit: 1)
  /// Predicted results (values empty; mean, sd, n set).
  std::vector<SimResult> predict(const Eigen::VectorXd& x) const;
};

/// Builds a surrogate: `toModel` maps a parameter vector to a model; the design has
/// max(2 termCount, trainingCalls) points; `validationCalls` further real calls check it.
SimulatorSurrogate fitSurrogate(const Simulator& sim, const std::vector<Quantity>& quantities,
                                const std::vector<EffectParam>& params,
                                const std::function<Model(const Eigen::VectorXd&)>& toModel, int trainingCalls,
                                int validationCalls, std::uint64_t seed);

}  // namespace dem::gap
