#include "bench/memory_bench.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <new>
#include <vector>

#include "median.hpp"

namespace dem::bench {
namespace {

/// A[i] = B[i] + s C[i] for i in [i0, i1), in the widest vectors the CPU has (as the engine's
/// kernels: the cache-level figures depend on the vector width).
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
[[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
void triadRange(double* A, const double* B, const double* C, double s, std::int64_t i0, std::int64_t i1) {
#pragma omp simd
  for (std::int64_t i = i0; i < i1; ++i) A[i] = B[i] + s * C[i];
}

/// a = b + s c over the whole arrays, `passes` times, each thread over its own equal range (one
/// parallel region for all passes: no fork and join per pass to weigh on the small sets);
/// returns the seconds of the whole.
double triad(std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& c, double s, int passes, int threads) {
  const auto n = static_cast<std::int64_t>(a.size());
  double* A = a.data();
  const double *B = b.data(), *C = c.data();
  const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads)
  {
    const std::int64_t t = omp_get_thread_num(), nt = omp_get_num_threads();
    for (int p = 0; p < passes; ++p) triadRange(A, B, C, s, n * t / nt, n * (t + 1) / nt);
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int runMemoryBench(const MemoryBenchOptions& o) {
  if (o.repeats < 1 || o.repeats > 100) {
    std::fprintf(stderr, "seedlab bench memory: --repeats %d is outside 1..100\n", o.repeats);
    return 2;
  }
  if (o.threads < 1 || o.threads > 256) {
    std::fprintf(stderr, "seedlab bench memory: --threads %d is outside 1..256\n", o.threads);
    return 2;
  }
  if (o.sizesMiB.empty()) {
    std::fprintf(stderr, "seedlab bench memory: --sizes needs at least one working set\n");
    return 2;
  }
  for (double mib : o.sizesMiB) {
    if (!(mib >= 0.0625 && mib <= 16384.0)) {
      std::fprintf(stderr, "seedlab bench memory: --sizes %g MiB is outside 0.0625..16384\n", mib);
      return 2;
    }
  }
  fmt::print("memory benchmark: STREAM triad a = b + s c, {} thread(s), 24 bytes counted per element, median of {} rounds\n",
             o.threads, o.repeats);
  std::vector<double> medians;
  double sink = 0.0;
  for (double mib : o.sizesMiB) {
    const auto n = static_cast<std::size_t>(mib * 1024.0 * 1024.0 / (3.0 * sizeof(double)));
    std::vector<double> a, b, c;
    try {
      a.assign(n, 0.0), b.assign(n, 1.0), c.assign(n, 2.0);
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "seedlab bench memory: --sizes %g MiB: cannot allocate the three arrays\n", mib);
      return 2;
    }
    // Each timed round moves at least 1 GiB, so that the clock's resolution and the loop's start
    // do not matter for the small sets.
    const double bytes = 3.0 * sizeof(double) * static_cast<double>(n);
    const int passes = std::max(1, static_cast<int>(1024.0 * 1024.0 * 1024.0 / bytes));
    triad(a, b, c, 0.5, 1, o.threads);  // first touch: page faults outside the timing
    std::vector<double> rate;
    for (int r = 0; r < o.repeats; ++r) rate.push_back(bytes * passes / triad(a, b, c, 0.5 + r, passes, o.threads) / 1e9);
    const auto [lo, hi] = std::minmax_element(rate.begin(), rate.end());
    sink += a[n / 2];
    medians.push_back(median(rate));
    fmt::print("  {:8.2f} MiB: {:7.1f} GB/s median ({:.1f} .. {:.1f})\n", mib, medians.back(), *lo, *hi);
  }
  // The cache these threads see: the largest working set within 20 % of the best bandwidth (the
  // smallest set is not always the fastest on a shared host).
  const double best = *std::max_element(medians.begin(), medians.end());
  double cached = 0.0;
  for (std::size_t k = 0; k < medians.size(); ++k)
    if (medians[k] >= 0.8 * best) cached = std::max(cached, o.sizesMiB[k]);
  fmt::print("largest working set within 20 % of the best bandwidth ({:.1f} GB/s): {:g} MiB (the cache these threads see)\n", best, cached);
  if (sink < 0.0) fmt::print("{}\n", sink);  // keeps the stores (never true: every element is positive)
  return 0;
}

}  // namespace dem::bench
