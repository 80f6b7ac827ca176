#pragma once
/// Eight doubles as one vector, and the 8 x 8 transpose that turns eight records of eight
/// doubles into eight field vectors (and back). GCC's generic vectors: one AVX-512 register, two
/// AVX2 or four SSE2 ones, whichever target_clones clone compiles the caller. The transpose only
/// moves data, so the bits do not depend on the clone.

#include <cstddef>
#include <cstdint>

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

/// row[k][l] = field k of record idx[l], for lanes [0, n) (n <= Lanes), the records being eight
/// doubles each, 64-byte aligned (models::SphereMotion): eight records are loaded whole and
/// transposed into eight field rows (a lane loop's own gathers would load every field of every
/// lane on its own, and GCC builds those from scalar loads and inserts).
template <int Lanes>
[[gnu::always_inline]] inline void loadRecordRows(const double* records, const std::int32_t* idx, int n, double (*row)[Lanes]) {
  int l = 0;
  for (; l + 8 <= n; l += 8) {
    V8 r[8], c[8];
    for (int k = 0; k < 8; ++k) r[k] = *reinterpret_cast<const V8*>(records + 8 * static_cast<std::ptrdiff_t>(idx[l + k]));
    transpose8(r, c);
    for (int k = 0; k < 8; ++k) *reinterpret_cast<V8*>(&row[k][l]) = c[k];
  }
  for (; l < n; ++l)
    for (int k = 0; k < 8; ++k) row[k][l] = records[8 * static_cast<std::ptrdiff_t>(idx[l]) + k];
}

}  // namespace dem::simd
