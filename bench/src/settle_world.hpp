#pragma once
/// The settle benchmark's bed (../shared/bench/peers): shared by `bench settle` and `bench scaling`.
#include <string>
#include <vector>

#include "dem/world.hpp"

namespace dem::bench {

/// A lattice_N*.xyz file: header 'N Lx Ly Lz', then N rows 'x y z' (unit: m).
struct Lattice {
  std::vector<Vec3> points;
  Vec3 box = Vec3::Zero();
};

/// Reads a lattice; throws std::runtime_error naming `command` and the file on a bad one.
Lattice readLattice(const std::string& path, const std::string& command);

/// The peers' set-up on that lattice: R = 1.35 mm spheres (or 9-sphere clumps of the same size,
/// "clump9", or bonded lattice neighbours, "bonded") in a closed box of six planes, Hertz-Mindlin
/// with type A rolling, dt = 1e-5 s, `threads` OpenMP threads. Throws on an unknown particle.
/// The benchmarks' --order: "cells" sorts the bed (World::sortBodies), "file" keeps the lattice's order.
inline bool sortsCells(const std::string& order) { return order == "cells"; }
/// The order as the benchmarks' first line names it.
inline const char* orderName(const std::string& order) { return sortsCells(order) ? "cell (World::sortBodies)" : "the file's"; }
/// sortCells: World::sortBodies() once the bed is built (else the file's order).
World buildSettleWorld(const Lattice& lattice, const std::string& particle, int threads, bool sortCells);

/// w.steps(steps), or std::runtime_error("COMMAND: the step's error") (a NaN or runaway bed).
void stepOrThrow(World& w, int steps, const char* command);

/// "contact forces C, integration I, wall geometry G, rebuilds R": the world's phase times
/// between two readings, in ns per particle-step over `particleSteps`.
std::string phaseSplit(const PhaseTimes& before, const PhaseTimes& after, double particleSteps);

/// Round trip of one cache line between two threads (ns, median of 5 runs of 20 000 bounces): where
/// the host put the two cores (README, Engine, Speed). NaN when the calling thread may run on one
/// core only (a bound OpenMP initial thread), where the bounce would measure time slices.
double coreRoundTripNs();

/// "cores: ..." line of the probe before and after `span` ("the run"), or why it was not probed.
std::string coreProbeReport(double before, double after, const char* span);

}  // namespace dem::bench
