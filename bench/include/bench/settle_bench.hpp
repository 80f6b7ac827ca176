#pragma once
/// The "settle" throughput benchmark of ../shared/bench/peers (README there): a loose lattice of
/// mono-sized spheres settling in a closed box, Hertz-Mindlin + type A rolling, dt = 1e-5 s.
#include <iosfwd>
#include <string>

namespace dem::bench {

/// Options of `seedlab bench settle`.
struct SettleBenchOptions {
  std::string lattice;        ///< lattice_N*.xyz from gen_lattice.py (header 'N Lx Ly Lz', then 'x y z' rows, m)
  int threads = 1;            ///< OpenMP threads of our engine
  int settleSteps = 5000;     ///< phase A (untimed in the peers; we time it as the "flowing" figure)
  int warmupSteps = 200;      ///< phase B warm-up
  int steps = 0;              ///< steps per timed block; 0 = as the peers: 2000 (N <= 20k), 1000 (<= 100k), else 500
  int blocks = 3;             ///< timed blocks (the median is reported)
  int repeats = 1;            ///< rounds of (ours, peer), alternating, for medians on a noisy machine (1-20)
  bool runPeer = true;        ///< also run LIGGGHTS (if installed) on the same lattice, same invocation
  int peerRanks = 1;          ///< MPI ranks for the peer (1 = serial `liggghts`)
  std::string peerDir;        ///< folder with ligg_*.in; empty = $SEEDLAB_SHARED_DIR/bench/peers or ../shared/bench/peers
  std::string workDir = "/tmp/seedlab_bench";  ///< scratch for the peer's restart and logs
  std::string particle = "sphere";  ///< "sphere", "clump9" (each sphere a 9-sphere clump of the same size) or "bonded" (bonded soil)
  std::string order = "cells";      ///< "cells": World::sortBodies() after loading; "file": the lattice file's order
};

/// Result of our engine's run.
struct SettleBenchResult {
  std::size_t particles = 0;         ///< bodies
  std::size_t spheres = 0;           ///< element spheres
  double settleRate = 0.0;           ///< particle-steps/s during settling (neighbour rebuilds included)
  double settledRate = 0.0;          ///< particle-steps/s, median block on the settled bed
  double blockSecondsPerStep[8] = {};///< per block (unit: s/step)
  std::size_t contacts = 0;          ///< particle-particle + particle-wall contacts at the end
  double memoryPerParticle = 0.0;    ///< engine heap bytes per particle
  double kineticEnergy = 0.0;        ///< at the end (unit: J)
  long rebuildsSettled = 0;          ///< neighbour rebuilds during the timed blocks
  std::size_t bonds = 0;             ///< bonds formed ("bonded" particles)
  std::size_t brokenBonds = 0;       ///< of which broken
};

/// Runs our engine on the lattice; throws std::runtime_error with a message on bad input.
SettleBenchResult measureSettle(const SettleBenchOptions& o, std::ostream& log);

/// Runs the peer (LIGGGHTS) settle + time decks on the same lattice; returns particle-steps/s or
/// a negative value if the peer is not available (the reason is written to log). With
/// `reuseSettled`, a settled restart left by an earlier call for the same lattice is timed again
/// instead of settling anew (the settling is untimed for the peer).
double measurePeerSettle(const SettleBenchOptions& o, std::ostream& log, bool reuseSettled = false);

/// The whole benchmark: ours, the peer, the ratio, printed to stdout; with o.repeats > 1 the pair
/// runs that many times, alternating, and the medians and the median of the paired ratios are
/// printed last. Returns 0 on success.
int runSettleBench(const SettleBenchOptions& o);

}  // namespace dem::bench
