#pragma once
/// Eight doubles as one vector, and the 8 x 8 transpose that turns eight records of eight
/// doubles into eight field vectors (and back). GCC's generic vectors: one AVX-512 register, two
/// AVX2 or four SSE2 ones, whichever target_clones clone compiles the caller. The transpose only
/// moves data, so the bits do not depend on the clone.

namespace dem::simd {

using V8 = double __attribute__((vector_size(64)));
using M8 = long long __attribute__((vector_size(64)));

/// out[k] = (in[0][k], in[1][k], ..., in[7][k]), in three rounds of two-vector shuffles.
[[gnu::always_inline]] inline void transpose8(const V8* in, V8* out) {
  V8 t[8], u[8];
  for (int k = 0; k < 8; k += 2) {
    t[k] = __builtin_shuffle(in[k], in[k + 1], M8{0, 8, 2, 10, 4, 12, 6, 14});
    t[k + 1] = __builtin_shuffle(in[k], in[k + 1], M8{1, 9, 3, 11, 5, 13, 7, 15});
  }
  for (int k = 0; k < 8; k += 4) {
    u[k] = __builtin_shuffle(t[k], t[k + 2], M8{0, 1, 8, 9, 4, 5, 12, 13});
    u[k + 1] = __builtin_shuffle(t[k], t[k + 2], M8{2, 3, 10, 11, 6, 7, 14, 15});
    u[k + 2] = __builtin_shuffle(t[k + 1], t[k + 3], M8{0, 1, 8, 9, 4, 5, 12, 13});
    u[k + 3] = __builtin_shuffle(t[k + 1], t[k + 3], M8{2, 3, 10, 11, 6, 7, 14, 15});
  }
  // u[0] holds elements 0 and 4 of in[0..3], u[1] elements 2 and 6, u[2] 1 and 5, u[3] 3 and 7;
  // u[4..7] the same of in[4..7].
  constexpr int cColumn[4][2] = {{0, 4}, {2, 6}, {1, 5}, {3, 7}};
  for (int k = 0; k < 4; ++k) {
    out[cColumn[k][0]] = __builtin_shuffle(u[k], u[k + 4], M8{0, 1, 2, 3, 8, 9, 10, 11});
    out[cColumn[k][1]] = __builtin_shuffle(u[k], u[k + 4], M8{4, 5, 6, 7, 12, 13, 14, 15});
  }
}

}  // namespace dem::simd
