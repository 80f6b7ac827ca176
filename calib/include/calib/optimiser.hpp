#pragma once
/// Numerical optimisation of a response surface within the design region.
///
/// Goals follow Derringer & Suich (1980): maximise, minimise, or hit a target T. Maximise and
/// minimise optimise the prediction itself (their desirability, clamped to the observed range,
/// is flat beyond it and would stop short of the true optimum); target minimises (yhat - T)^2,
/// whose minimisers are exactly the points of desirability 1. The search is multi-start and
/// deterministic: the 3^k grid {-1, 0, +1}^k (a 2^k corner grid for k > 8), every design point,
/// and the stationary point of the surface (when it exists), each refined by projected gradient
/// descent with Armijo backtracking onto the region (clamp to the cube, or radial projection
/// onto the sphere). Ties (a target reached on a whole contour) go to the local-search result
/// nearest the design centre; that is deterministic, but only the nearest of the points found,
/// not the exact nearest point of the contour.
#include "calib/response_surface.hpp"

#include <Eigen/Core>

#include <expected>
#include <string>

namespace dem::calib {

/// What to optimise.
enum class OptimisationGoal {
  Maximise,  ///< largest prediction
  Minimise,  ///< smallest prediction
  Target     ///< prediction equal to OptimisationOptions::target
};

/// Feasible region in coded units.
enum class OptimisationRegion {
  Cube,   ///< [-1, 1]^k
  Sphere  ///< |x| <= radius (default: the largest |x| of a design point, sqrt(2) for Box-Behnken)
};

/// Options of optimiseSurface().
struct OptimisationOptions {
  OptimisationGoal goal = OptimisationGoal::Maximise;  ///< what to optimise
  double target = 0.0;      ///< T for Target (unit: response)
  OptimisationRegion region = OptimisationRegion::Cube;  ///< feasible region
  double sphereRadius = 0.0;  ///< Sphere radius in coded units; <= 0: from the design points
  double weight = 1.0;      ///< desirability exponent s (> 0) used for the reported desirability
  int maxIterations = 500;  ///< per local search
  double tolerance = 1e-12; ///< stop when a step changes the objective by less than this
};

/// The optimum found.
struct OptimisationResult {
  Eigen::VectorXd coded;     ///< factor settings, coded units
  Eigen::VectorXd natural;   ///< factor settings, natural units (unit: each factor's)
  double predicted = 0.0;    ///< predicted response there (unit: response)
  double desirability = 0.0; ///< Derringer-Suich d in [0, 1] over the observed response range
  int starts = 0;            ///< number of local searches run
};

/// Derringer-Suich desirability of a value y for a goal, with the response range [low, high]
/// (the observed min and max) and exponent s: maximise ((y-L)/(U-L))^s, minimise
/// ((U-y)/(U-L))^s, target ((y-L)/(T-L))^s below T and ((U-y)/(U-T))^s above; clamped to [0, 1].
double desirability(double y, OptimisationGoal goal, double low, double high, double target, double s = 1.0);

/// Optimises a fitted surface within the region; errors on bad options (names the option).
std::expected<OptimisationResult, std::string> optimiseSurface(const ResponseSurface& surface,
                                                               const OptimisationOptions& options);

}  // namespace dem::calib
