#pragma once
/// The one thing the diagnosis needs from the outside world: a simulator that runs a model on
/// the rigs and returns, for each asked quantity, its replicate values. The real one runs the
/// rigs through the run store; the tests use analytic simulators.
#include <cstdint>
#include <functional>
#include <vector>

#include "gap/effects.hpp"
#include "gap/lab_data.hpp"

namespace dem::gap {

/// The simulated replicates of one quantity.
struct SimResult {
  std::vector<double> values;  ///< replicate values (unit: the quantity's unit)
  double mean = 0.0;           ///< mean of values (unit: the quantity's unit)
  double sd = 0.0;             ///< sample SD of values (unit: the quantity's unit)
  int n = 0;                   ///< number of replicates
  std::vector<Curve> curves;   ///< optional simulated curves (same kinds as the lab's)
  /// Fills mean, sd, n from values.
  void summarise();
};

/// Runs a model on the quantities (one SimResult per quantity, in order). `seed` is the random
/// seed of the replicates: the same seed gives the same replicates (common random numbers).
/// Throws std::runtime_error on failure (a rig that cannot run the model).
using Simulator = std::function<std::vector<SimResult>(const Model&, const std::vector<Quantity>&, std::uint64_t seed)>;

/// Makes a fresh, independent simulator (the blind test makes one for the generator and one for
/// the diagnoser, so that they share no state).
using SimulatorFactory = std::function<Simulator()>;

/// Mean and sample SD (n - 1; 0 for fewer than 2 values).
std::pair<double, double> meanAndSd(const std::vector<double>& values);

}  // namespace dem::gap
