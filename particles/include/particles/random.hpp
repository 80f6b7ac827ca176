#pragma once
/// Portable random numbers for particle generation: the engine of record is std::mt19937_64,
/// whose output sequence is fixed by the C++ standard, and every distribution below is written
/// out here (no std::*_distribution, whose algorithms differ between standard libraries), so a
/// given seed gives the same particles on every platform and compiler.
#include <cstdint>
#include <random>

#include "dem/types.hpp"

namespace dem::particles {

/// The random engine used by everything in dem::particles.
using Rng = std::mt19937_64;

/// Uniform double in the open interval (0, 1) from the top 53 bits of one draw
/// ((k + 0.5) / 2^53, k in [0, 2^53)), so 0 and 1 never occur (safe for quantile functions).
double uniform01(Rng& rng);

/// Uniform double in [lo, hi) (one draw).
double uniformIn(Rng& rng, double lo, double hi);

/// Uniform integer in [0, n) for n >= 1 (threshold rejection, unbiased; usually one draw).
std::uint64_t uniformIndex(Rng& rng, std::uint64_t n);

/// A rotation drawn uniformly from SO(3) (Haar measure) by Shoemake's method (Graphics Gems
/// III, 1992): from three uniforms u1, u2, u3 the unit quaternion
/// (sqrt(1-u1) sin 2pi u2, sqrt(1-u1) cos 2pi u2, sqrt(u1) sin 2pi u3, sqrt(u1) cos 2pi u3)
/// is uniform on S^3, hence its rotation is uniform on SO(3). Three draws.
Quat uniformRotation(Rng& rng);

}  // namespace dem::particles
