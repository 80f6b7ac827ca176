#pragma once
/// `seedlab bench scaling`: how the cost per particle-step moves with the bed size and the thread
/// count. One process builds and settles the settle benchmark's bed (bench/settle_bench.hpp) for
/// every (lattice, threads) pair, then times one block of each in turn, round after round, so
/// that the host's drift (2-core VMs here drift by 20 % within minutes) falls on every pair alike.
/// Every ratio is taken within a round, between blocks run seconds apart, and the medians of the
/// rounds' ratios are the figures: the growth of the cost per particle-step from the first lattice
/// to each other one at each thread count, and the speed-up of each thread count over the first
/// at each lattice.
#include <string>
#include <vector>

namespace dem::bench {

/// Options of runScalingBench.
struct ScalingBenchOptions {
  std::vector<std::string> lattices;   ///< lattice_N*.xyz files (gen_lattice.py), one bed each (1-8)
  std::vector<int> threads{1};         ///< OpenMP thread counts, each bed run with each (1-256 each, 1-8 counts)
  int rounds = 7;                      ///< rounds of one block per pair (1-50)
  double blockParticleSteps = 2e7;     ///< particle-steps per block, the same for every bed (1e4-1e10)
  int settleSteps = 2500;              ///< settling steps before timing (0-1000000)
  std::string particle = "sphere";     ///< as bench settle's --particle
  std::string order = "cells";         ///< as bench settle's --order
  std::string plot;                    ///< if set, a PNG of every bed's cost per round (the host's drift in view)
};

/// Runs the benchmark, printing each round and the summary to stdout. Returns 0, 1 with a message
/// on stderr when a run fails (an unreadable lattice names the file), or 2 with a message naming
/// the option and its range for options out of range.
int runScalingBench(const ScalingBenchOptions& options);

}  // namespace dem::bench
