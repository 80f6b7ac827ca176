#pragma once
/// The median of the benchmarks' timed rounds (the mean of the middle two for an even count).
#include <algorithm>
#include <cstddef>
#include <vector>

namespace dem::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace dem::bench
