// Hand-written distributions over std::mt19937_64 so that results do not depend on the
// standard library (see random.hpp).
#include "particles/random.hpp"

#include <cmath>
#include <numbers>

namespace dem::particles {

double uniform01(Rng& rng) {
  const std::uint64_t k = rng() >> 11;  // 53 bits
  return (static_cast<double>(k) + 0.5) * 0x1.0p-53;
}

double uniformIn(Rng& rng, double lo, double hi) {
  const std::uint64_t k = rng() >> 11;
  return lo + (hi - lo) * (static_cast<double>(k) * 0x1.0p-53);
}

std::uint64_t uniformIndex(Rng& rng, std::uint64_t n) {
  if (n <= 1) return 0;
  // Reject the first 2^64 mod n values, leaving a multiple of n consecutive integers.
  const std::uint64_t reject = (std::uint64_t{0} - n) % n;
  for (;;) {
    const std::uint64_t x = rng();
    if (x >= reject) return x % n;
  }
}

Quat uniformRotation(Rng& rng) {
  const double u1 = uniformIn(rng, 0.0, 1.0);
  const double u2 = uniformIn(rng, 0.0, 1.0);
  const double u3 = uniformIn(rng, 0.0, 1.0);
  const double s1 = std::sqrt(1.0 - u1), s2 = std::sqrt(u1);
  const double t1 = 2.0 * std::numbers::pi * u2, t2 = 2.0 * std::numbers::pi * u3;
  // Eigen's constructor order is (w, x, y, z).
  Quat q(s2 * std::cos(t2), s1 * std::sin(t1), s1 * std::cos(t1), s2 * std::sin(t2));
  q.normalize();
  return q;
}

}  // namespace dem::particles
