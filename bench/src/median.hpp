#pragma once
/// The median of the benchmarks' timed rounds (the mean of the middle two for an even count), and their spread.
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace dem::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// "median M, range LO-HI" of a non-empty set of rounds, two decimals.
inline std::string spread(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return fmt::format("median {:.2f}, range {:.2f}-{:.2f}", median(v), *lo, *hi);
}

}  // namespace dem::bench
