// `seedlab bench scaling` (bench/scaling_bench.hpp): settled beds timed in interleaved blocks.
#include "bench/scaling_bench.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "media/plot.hpp"
#include "median.hpp"
#include "settle_world.hpp"

namespace dem::bench {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int cWarmupSteps = 200;  // as bench settle (the peers' phase B)

/// One (lattice, threads) pair, settled.
struct Bed {
  std::string lattice;
  int threads = 1;
  World world;
  int steps = 1;                ///< per block
  PhaseTimes before;            ///< the world's phase times when timing began
  std::vector<double> ns;       ///< per round (unit: ns per particle-step)
  std::size_t bodies() const { return world.bodyCount(); }
};

/// The first option out of range as "--name: ...", or empty.
std::string optionError(const ScalingBenchOptions& o) {
  if (o.lattices.empty() || o.lattices.size() > 8)
    return fmt::format("--lattice: give 1 to 8 lattice files (got {})", o.lattices.size());
  if (o.threads.empty() || o.threads.size() > 8) return fmt::format("--threads: give 1 to 8 thread counts (got {})", o.threads.size());
  for (int t : o.threads)
    if (t < 1 || t > 256) return fmt::format("--threads {} is out of range (1-256)", t);
  if (o.rounds < 1 || o.rounds > 50) return fmt::format("--rounds {} is out of range (1-50)", o.rounds);
  if (!(o.blockParticleSteps >= 1e4 && o.blockParticleSteps <= 1e10))
    return fmt::format("--block-particle-steps {:g} is out of range (1e4-1e10)", o.blockParticleSteps);
  if (o.settleSteps < 0 || o.settleSteps > 1000000) return fmt::format("--settle-steps {} is out of range (0-1000000)", o.settleSteps);
  return {};
}

std::string label(const Bed& b) {
  return fmt::format("{}, {} bodies, {} thread(s)", std::filesystem::path(b.lattice).filename().string(), b.bodies(), b.threads);
}

/// The per-round ratios of bed b's cost to bed a's.
std::vector<double> costRatios(const Bed& a, const Bed& b) {
  std::vector<double> r;
  for (std::size_t k = 0; k < a.ns.size(); ++k) r.push_back(b.ns[k] / a.ns[k]);
  return r;
}

}  // namespace

int runScalingBench(const ScalingBenchOptions& o) {
  if (const std::string e = optionError(o); !e.empty()) {
    std::fprintf(stderr, "seedlab bench scaling: %s\n", e.c_str());
    return 2;
  }
  try {
    std::cout << fmt::format("scaling benchmark: {} lattice(s) x {} thread count(s) = {} beds, {} rounds, {:g} particle-steps per block, "
                             "particle '{}', bodies in {} order\n",
                             o.lattices.size(), o.threads.size(), o.lattices.size() * o.threads.size(), o.rounds, o.blockParticleSteps, o.particle,
                             orderName(o.order));
    std::vector<Bed> beds;
    for (const std::string& path : o.lattices) {
      const Lattice lattice = readLattice(path, "bench scaling: --lattice");
      for (int t : o.threads) {
        const auto t0 = Clock::now();
        Bed b{path, t, buildSettleWorld(lattice, o.particle, t, sortsCells(o.order)), 1, {}, {}};
        stepOrThrow(b.world, o.settleSteps, "bench scaling");
        stepOrThrow(b.world, cWarmupSteps, "bench scaling");
        b.steps = std::max(1, static_cast<int>(std::lround(o.blockParticleSteps / static_cast<double>(b.bodies()))));
        b.before = b.world.phaseTimes();
        std::cout << fmt::format("  settled {}: {} + {} steps in {:.1f} s; blocks of {} steps\n", label(b), o.settleSteps, cWarmupSteps,
                                 std::chrono::duration<double>(Clock::now() - t0).count(), b.steps);
        std::cout.flush();
        beds.push_back(std::move(b));
      }
    }
    const std::size_t n = beds.size();
    for (std::size_t k = 0; k < n; ++k) std::cout << fmt::format("  bed {}: {}\n", k + 1, label(beds[k]));
    std::cout.flush();
    const bool probe = std::any_of(o.threads.begin(), o.threads.end(), [](int t) { return t > 1; }) && std::thread::hardware_concurrency() > 1;
    const double tripBefore = probe ? coreRoundTripNs() : 0.0;
    for (int r = 0; r < o.rounds; ++r) {
      // The order turns by one bed a round, so that no bed always follows the same one.
      for (std::size_t q = 0; q < n; ++q) {
        Bed& b = beds[(q + static_cast<std::size_t>(r)) % n];
        const auto t0 = Clock::now();
        stepOrThrow(b.world, b.steps, "bench scaling");
        const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
        b.ns.push_back(1e9 * sec / (static_cast<double>(b.steps) * static_cast<double>(b.bodies())));
      }
      std::string line = fmt::format("round {} of {}, ns per particle-step of beds 1-{}:", r + 1, o.rounds, n);
      for (const Bed& b : beds) line += fmt::format(" {:.1f}", b.ns.back());
      std::cout << line << "\n";
      std::cout.flush();
    }
    std::cout << fmt::format("summary of {} rounds (ns per particle-step, wall clock):\n", o.rounds);
    for (std::size_t k = 0; k < n; ++k) {
      const Bed& b = beds[k];
      const PhaseTimes& ph = b.world.phaseTimes();
      std::string shares;
      for (double x : b.world.threadShares()) shares += fmt::format("{}{:.2f}", shares.empty() ? "; the threads' shares of the work " : "/", x);
      std::cout << fmt::format("  bed {}: {}; {} rebuilds in the timed blocks, {:.0f} B/particle; phases over the blocks (ns per particle-step): {}{}\n",
                               k + 1, spread(b.ns), ph.rebuilds - b.before.rebuilds,
                               static_cast<double>(b.world.memoryBytes()) / static_cast<double>(b.bodies()),
                               phaseSplit(b.before, ph, static_cast<double>(o.rounds) * b.steps * static_cast<double>(b.bodies())), shares);
    }
    // Ratios within each round, then their median: beds i * T + j (lattice i, thread count j).
    const std::size_t nt = o.threads.size();
    for (std::size_t i = 1; i < o.lattices.size(); ++i)
      for (std::size_t j = 0; j < nt; ++j) {
        const Bed &a = beds[j], &b = beds[i * nt + j];
        const std::vector<double> c = costRatios(a, b);
        std::cout << fmt::format("size: {} -> {} bodies on {} thread(s): cost per particle-step {:+.1f} % (ratio {}; target: "
                                 "within 20 %)\n",
                                 a.bodies(), b.bodies(), a.threads, 100.0 * (median(c) - 1.0), spread(c));
      }
    for (std::size_t i = 0; i < o.lattices.size(); ++i)
      for (std::size_t j = 1; j < nt; ++j) {
        const Bed &a = beds[i * nt], &b = beds[i * nt + j];
        std::vector<double> up = costRatios(b, a);  // a's cost over b's: the speed-up
        std::cout << fmt::format("threads: {} bodies, {} thread(s) over {}: speed-up {} (target for 2 over 1: at least 1.8)\n",
                                 a.bodies(), b.threads, a.threads, spread(up));
      }
    if (probe) std::cout << coreProbeReport(tripBefore, coreRoundTripNs(), "the rounds");
    if (!o.plot.empty()) {
      media::Plot p;
      p.title = "bench scaling: cost per particle-step, round by round";
      p.xLabel = "round";
      p.yLabel = "wall clock per particle-step (ns)";
      p.yMin = 0.0;
      double top = 0.0;
      for (const Bed& b : beds) top = std::max(top, *std::max_element(b.ns.begin(), b.ns.end()));
      p.yMax = (1.25 + 0.06 * static_cast<double>(n)) * top;  // room above the data for the legend
      for (std::size_t k = 0; k < n; ++k) {
        std::vector<double> x;
        for (int r = 0; r < o.rounds; ++r) x.push_back(static_cast<double>(r + 1));
        p.add(fmt::format("bed {}: {}", k + 1, label(beds[k])), x, beds[k].ns);
      }
      if (auto ok = p.savePng(o.plot); !ok) {
        std::cerr << "seedlab bench scaling: --plot " << o.plot << ": " << ok.error() << "\n";
        return 1;
      }
      std::cout << "plot: " << o.plot << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "seedlab " << e.what() << "\n";
    return 1;
  }
}

}  // namespace dem::bench
