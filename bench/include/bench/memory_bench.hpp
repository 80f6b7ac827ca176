#pragma once
/// Host memory benchmark (`seedlab bench memory`): the streaming bandwidth one core gets from
/// working sets of a few MiB (the caches) to a few hundred (main memory), as STREAM's triad
/// a = b + s c measures it. It shows where this host's last-level cache ends for one core, and
/// so where a bed's columns stop fitting in it: the settle beds of `seedlab bench settle` take
/// about 0.73 KB a particle, 7 MiB at 10k and 140 MiB at 200k (README, Engine, Speed).
#include <vector>

namespace dem::bench {

/// Options of runMemoryBench.
struct MemoryBenchOptions {
  std::vector<double> sizesMiB{4, 8, 12, 16, 24, 32, 64, 256};  ///< working sets: the three arrays together (unit: MiB)
  int repeats = 9;  ///< timed rounds per size, the median is reported (1-100)
  int threads = 1;  ///< OpenMP threads sharing each triad
};

/// Times the triad for every size, printing one line per size to stdout. Returns 0, or 2 with a
/// message on stderr for options out of range.
int runMemoryBench(const MemoryBenchOptions& options = {});

}  // namespace dem::bench
