// Velocity Verlet (physics.md 5.2). Lone spheres (isotropic inertia) take the cheap path
// omega = L / I with a first-order normalised quaternion update: their orientation does not feed
// back into the dynamics. Clumps carry angular momentum L in the world frame, so the gyroscopic
// term omega x (I omega) is exact by construction, and q is advanced with Richardson
// extrapolation (one full step vs two half steps), as LAMMPS math_extra.cpp::richardson.
#include "integrate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "models/rolling_cdt.hpp"
#include "simd8.hpp"

namespace dem {
namespace {

Quat addScaled(const Quat& q, const Vec3& w, double h) {
  // q + h * 1/2 (0, w) (x) q
  const Quat wq(0.0, w.x(), w.y(), w.z());
  Quat d = wq * q;
  Quat r;
  r.coeffs() = q.coeffs() + (0.5 * h) * d.coeffs();
  r.normalize();
  return r;
}

}  // namespace

namespace {

/// omega = R I^-1 R^T L, R the body's rotation matrix (principal frame -> world).
Vec3 angularVelocityFromMomentum(const Mat3& R, const Vec3& inertia, const Vec3& L) {
  const Vec3 lb = R.transpose() * L;
  return R * Vec3(lb.x() / inertia.x(), lb.y() / inertia.y(), lb.z() / inertia.z());
}

}  // namespace

Vec3 angularVelocityFromMomentum(const Quat& q, const Vec3& inertia, const Vec3& L) {
  return angularVelocityFromMomentum(q.toRotationMatrix(), inertia, L);
}

Quat richardsonUpdate(const Quat& q, const Vec3& inertia, const Vec3& L, double dt) {
  const Vec3 w = angularVelocityFromMomentum(q, inertia, L);
  const Quat full = addScaled(q, w, dt);
  Quat half = addScaled(q, w, 0.5 * dt);
  const Vec3 wh = angularVelocityFromMomentum(half, inertia, L);
  half = addScaled(half, wh, 0.5 * dt);
  Quat r;
  r.coeffs() = 2.0 * half.coeffs() - full.coeffs();
  r.normalize();
  return r;
}

namespace {

/// Element spheres of body k follow it; R: its orientation's rotation matrix (not read for a
/// simple body).
inline void moveSpheres(const BodyStore& b, SphereStore& s, std::size_t k, const Mat3& R) {
  const auto first = static_cast<std::size_t>(b.firstSphere[k]);
  const double wmag = b.angularVelocity[k].norm();
  const double winv = models::CdtRolling::inverseSpin(wmag);
  if (b.simple[k]) {
    s.position[first] = b.position[k];
    s.motion[first] = {b.velocity[k], b.angularVelocity[k], wmag, winv};
    return;
  }
  for (std::size_t e = first; e < first + static_cast<std::size_t>(b.sphereCount[k]); ++e) {
    const Vec3 off = R * s.localOffset[e];
    s.comOffset[e] = off;
    s.position[e] = b.position[k] + off;
    s.motion[e] = {b.velocity[k] + b.angularVelocity[k].cross(off), b.angularVelocity[k], wmag, winv};
  }
}

inline void moveSpheres(const BodyStore& b, SphereStore& s, std::size_t k) {
  moveSpheres(b, s, k, b.simple[k] ? Mat3(Mat3::Identity()) : Mat3(b.orientation[k].toRotationMatrix()));
}

// Lone spheres, the bulk of every bed, go through vectorised chunk kernels: doubles only in the
// loop (a byte-wide load would set the vector length to 64 lanes), every branch a select, the
// same IEEE operations in the same order as the scalar code, so the bits do not depend on the
// clone or on the lane. Clumps and fixed bodies keep the scalar path.
constexpr int cLoneChunk = 256;

/// What the chunk kernels overwrite of a body that is not a lone moving sphere, kept to be put
/// back.
struct Kept {
  std::size_t body = 0;
  Vec3 x = Vec3::Zero(), v = Vec3::Zero(), l = Vec3::Zero(), w = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 sx = Vec3::Zero();  // its first sphere
  models::SphereMotion sm;
};

/// Bodies [k0, k0 + n): lone[m] = 1 for the lone moving spheres; the others are kept. Returns
/// false, with lone and kept untouched, for a chunk without lone moving spheres: the chunk kernels
/// then do not run, and nothing needs keeping (a frozen bed's bodies, a chunk of clumps).
bool keepOthers(const BodyStore& b, const SphereStore& s, std::size_t k0, int n, double* lone, std::vector<Kept>& kept) {
  bool any = false;
  for (int m = 0; m < n && !any; ++m) {
    const std::size_t k = k0 + static_cast<std::size_t>(m);
    any = !b.fixed[k] && b.simple[k];
  }
  if (!any) return false;
  kept.clear();
  for (int m = 0; m < n; ++m) {
    const std::size_t k = k0 + static_cast<std::size_t>(m);
    const bool isLone = !b.fixed[k] && b.simple[k];
    lone[m] = isLone ? 1.0 : 0.0;
    if (isLone) continue;
    const auto f = static_cast<std::size_t>(b.firstSphere[k]);
    kept.push_back({k, b.position[k], b.velocity[k], b.angularMomentum[k], b.angularVelocity[k], b.orientation[k], s.position[f], s.motion[f]});
  }
  return true;
}

/// The moving bodies of [k0, k0 + n) that are not lone spheres (a chunk the kernels skip).
void listOthers(const BodyStore& b, std::size_t k0, int n, std::vector<Kept>& kept) {
  kept.clear();
  for (int m = 0; m < n; ++m) {
    const std::size_t k = k0 + static_cast<std::size_t>(m);
    if (b.fixed[k]) continue;
    Kept o;
    o.body = k;  // no saved state: nothing overwrites it
    kept.push_back(o);
  }
}

void putBack(BodyStore& b, SphereStore& s, const std::vector<Kept>& kept) {
  for (const Kept& c : kept) {
    b.position[c.body] = c.x, b.velocity[c.body] = c.v, b.angularMomentum[c.body] = c.l, b.angularVelocity[c.body] = c.w;
    b.orientation[c.body] = c.q;
    const auto f = static_cast<std::size_t>(b.firstSphere[c.body]);
    s.position[f] = c.sx, s.motion[f] = c.sm;
  }
}

using simd::V8;
/// Rows of the motion buffer: a chunk plus one line, so that the rows do not lie a multiple of
/// 4 KiB apart (loads and stores at such distances stall on false dependencies).
constexpr int cRowStride = cLoneChunk + 8;

/// Contiguous: body k0 + m owns sphere first[0] + m (a chunk of lone spheres only), so the
/// sphere columns are written like the body columns instead of scattered.
/// Returns whether every lone sphere's new position is finite (the second half checks the rest).
/// Pending: the previous step's second half kick comes first (V += dt/2 (F/m + g), L += dt/2 T,
/// with its checks; integrateFirstHalf()).
/// Stream: the records are written with non-temporal stores (integrateFirstHalf()).
template <bool Contiguous, bool Pending>
[[gnu::always_inline]] inline bool firstHalfLoneT(BodyStore& b, SphereStore& s, std::size_t k0, int n, const double* lone, const Vec3& g, double dt,
                                                  double v2max, bool stream, const Vec3* force, const Vec3* torque) {
  double *X = b.position.data()->data() + 3 * k0, *V = b.velocity.data()->data() + 3 * k0;
  double* L = b.angularMomentum.data()->data() + 3 * k0;
  double* Q = b.orientation.data()->coeffs().data() + 4 * k0;  // x, y, z, w
  const double *F = force->data() + 3 * k0, *T = torque->data() + 3 * k0;
  const double *M = b.mass.data() + k0, *I = b.inertia.data()->data() + 3 * k0;
  const std::int32_t* first = b.firstSphere.data() + k0;
  // A contiguous chunk reads the moment from the sphere column (the same value, 8 bytes a body
  // instead of the body's 24).
  const double* SI = Contiguous ? s.inertia.data() + first[0] : nullptr;
  double* SX = s.position.data()->data();
  double* SM = s.motion.data()->velocity.data();  // SphereMotion as 8 doubles: v, omega, |omega|, 1/|omega|
  const double h = 0.5 * dt, gx = g.x(), gy = g.y(), gz = g.z();
  // The spheres' motion records, one row per field: the vector loop stores whole rows, and
  // simd::transpose8() turns eight rows into eight records (the vector loop would otherwise store
  // each field with a scatter, eight per eight spheres).
  alignas(64) double mo[8][cRowStride];
  double bad = 0.0;
#pragma omp simd reduction(+ : bad)
  for (int m = 0; m < n; ++m) {
    const int m3 = 3 * m, m4 = 4 * m;
    const double ax = F[m3] / M[m] + gx, ay = F[m3 + 1] / M[m] + gy, az = F[m3 + 2] / M[m] + gz;
    double vx = V[m3], vy = V[m3 + 1], vz = V[m3 + 2];
    double lx = L[m3], ly = L[m3 + 1], lz = L[m3 + 2];
    if constexpr (Pending) {
      // The same operations, in the same order, as secondHalfLone().
      vx = vx + h * ax, vy = vy + h * ay, vz = vz + h * az;
      lx = lx + h * T[m3], ly = ly + h * T[m3 + 1], lz = lz + h * T[m3 + 2];
      const double v2 = vx * vx + vy * vy + vz * vz, l2 = lx * lx + ly * ly + lz * lz;
      bad += !(v2 <= v2max) || !(l2 < 1e300) ? lone[m] : 0.0;
    }
    vx = vx + h * ax, vy = vy + h * ay, vz = vz + h * az;
    const double px = X[m3] + dt * vx, py = X[m3 + 1] + dt * vy, pz = X[m3 + 2] + dt * vz;
    // NaN fails every comparison, so !(x < limit) also catches it.
    bad += !(px * px + py * py + pz * pz < 1e300) ? lone[m] : 0.0;
    lx = lx + h * T[m3], ly = ly + h * T[m3 + 1], lz = lz + h * T[m3 + 2];
    const double ii = Contiguous ? SI[m] : I[m3];
    const double wx = lx / ii, wy = ly / ii, wz = lz / ii;
    // q + dt/2 (0, w) (x) q; one Newton step for 1/|q| takes the norm back to 1 (no sqrt, no
    // division), an exact normalisation catches a drift above 1e-6.
    const double qx = Q[m4], qy = Q[m4 + 1], qz = Q[m4 + 2], qw = Q[m4 + 3];
    const double dw = -wx * qx - wy * qy - wz * qz;
    const double dx = wx * qw + wy * qz - wz * qy;
    const double dy = wy * qw + wz * qx - wx * qz;
    const double dz = wz * qw + wx * qy - wy * qx;
    double rx = qx + (0.5 * dt) * dx, ry = qy + (0.5 * dt) * dy, rz = qz + (0.5 * dt) * dz, rw = qw + (0.5 * dt) * dw;
    const double n2 = rx * rx + ry * ry + rz * rz + rw * rw;
    const bool far = std::abs(n2 - 1.0) > 1e-6;
    const double scale = far ? 1.0 / std::sqrt(n2) : 1.5 - 0.5 * n2;
    rx *= scale;
    ry *= scale;
    rz *= scale;
    rw *= scale;
    const double w2 = wx * wx + wy * wy + wz * wz;
    const bool spin = w2 > 0.0;
    const double wmag = std::sqrt(w2);
    const double winv = models::CdtRolling::inverseSpin(wmag);
    // Every body of the chunk is written (selects of loaded values or masked stores keep GCC 12
    // from vectorising the strided groups); the caller puts the other bodies back. The body's
    // omega is not: nothing reads it before the second half sets it from L (the spheres carry
    // the half-step omega for the contacts).
    V[m3] = vx, V[m3 + 1] = vy, V[m3 + 2] = vz;
    X[m3] = px, X[m3 + 1] = py, X[m3 + 2] = pz;
    L[m3] = lx, L[m3 + 1] = ly, L[m3 + 2] = lz;
    Q[m4] = spin ? rx : qx, Q[m4 + 1] = spin ? ry : qy, Q[m4 + 2] = spin ? rz : qz, Q[m4 + 3] = spin ? rw : qw;
    const int f = Contiguous ? first[0] + m : first[m], f3 = 3 * f;
    SX[f3] = px, SX[f3 + 1] = py, SX[f3 + 2] = pz;
    mo[0][m] = vx, mo[1][m] = vy, mo[2][m] = vz, mo[3][m] = wx, mo[4][m] = wy, mo[5][m] = wz, mo[6][m] = wmag, mo[7][m] = winv;
  }
  auto record = [&](int m) { return SM + 8 * (Contiguous ? first[0] + m : first[m]); };
  int m = 0;
  for (; m + 8 <= n; m += 8) {
    V8 r[8], c[8];
    for (int k = 0; k < 8; ++k) r[k] = *reinterpret_cast<const V8*>(&mo[k][m]);
    simd::transpose8(r, c);  // c[k]: the record of sphere m + k
#if defined(__SSE2__)
    if (stream) {
      // SSE2's streaming store, in every clone (SphereMotion is 64-byte aligned: each record
      // fills one line of the write-combining buffer).
      for (int k = 0; k < 8; ++k)
        for (int q = 0; q < 8; q += 2) _mm_stream_pd(record(m + k) + q, _mm_set_pd(c[k][q + 1], c[k][q]));
      continue;
    }
#endif
    for (int k = 0; k < 8; ++k) *reinterpret_cast<V8*>(record(m + k)) = c[k];
  }
#if defined(__SSE2__)
  if (stream) _mm_sfence();  // the streamed records are visible before anything reads them
#else
  (void)stream;  // plain stores only
#endif
  for (; m < n; ++m)
    for (int k = 0; k < 8; ++k) record(m)[k] = mo[k][m];
  return bad == 0.0;
}

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
[[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
bool firstHalfLone(BodyStore& b, SphereStore& s, std::size_t k0, int n, bool contiguous, bool pending, const double* lone, const Vec3& g, double dt,
                   double v2max, bool stream, const Vec3* force, const Vec3* torque) {
  if (pending) {
    if (contiguous) return firstHalfLoneT<true, true>(b, s, k0, n, lone, g, dt, v2max, stream, force, torque);
    return firstHalfLoneT<false, true>(b, s, k0, n, lone, g, dt, v2max, stream, force, torque);
  }
  if (contiguous) return firstHalfLoneT<true, false>(b, s, k0, n, lone, g, dt, v2max, stream, force, torque);
  return firstHalfLoneT<false, false>(b, s, k0, n, lone, g, dt, v2max, stream, force, torque);
}

/// SI: the chunk's moments in the sphere column (a contiguous chunk), else null.
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
[[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
bool secondHalfLone(BodyStore& b, const double* SI, std::size_t k0, int n, const double* lone, const Vec3& g, double dt, double v2max) {
  double *V = b.velocity.data()->data() + 3 * k0, *L = b.angularMomentum.data()->data() + 3 * k0;
  double* W = b.angularVelocity.data()->data() + 3 * k0;
  const double *F = b.force.data()->data() + 3 * k0, *T = b.torque.data()->data() + 3 * k0;
  const double *M = b.mass.data() + k0, *I = b.inertia.data()->data() + 3 * k0;
  const double h = 0.5 * dt, gx = g.x(), gy = g.y(), gz = g.z();
  double bad = 0.0;
#pragma omp simd reduction(+ : bad)
  for (int m = 0; m < n; ++m) {
    const int m3 = 3 * m;
    const double vx = V[m3] + h * (F[m3] / M[m] + gx), vy = V[m3 + 1] + h * (F[m3 + 1] / M[m] + gy), vz = V[m3 + 2] + h * (F[m3 + 2] / M[m] + gz);
    const double lx = L[m3] + h * T[m3], ly = L[m3 + 1] + h * T[m3 + 1], lz = L[m3 + 2] + h * T[m3 + 2];
    const double ii = SI ? SI[m] : I[m3];
    const double wx = lx / ii, wy = ly / ii, wz = lz / ii;
    // NaN fails every comparison, so !(x <= limit) also catches it. The position, which this
    // half does not change, was checked in the first.
    const double v2 = vx * vx + vy * vy + vz * vz, l2 = lx * lx + ly * ly + lz * lz;
    const bool wrong = !(v2 <= v2max) || !(l2 < 1e300);
    V[m3] = vx, V[m3 + 1] = vy, V[m3 + 2] = vz;  // every body; the caller puts the others back
    L[m3] = lx, L[m3 + 1] = ly, L[m3 + 2] = lz;
    W[m3] = wx, W[m3 + 1] = wy, W[m3 + 2] = wz;
    bad += wrong ? lone[m] : 0.0;
  }
  return bad == 0.0;
}

/// The chunk [k0, k0 + m) is lone moving spheres only (kept as keepOthers() leaves it), body
/// k0 + i owning sphere firstSphere[k0] + i.
bool isContiguous(const BodyStore& b, std::size_t k0, int m, const std::vector<Kept>& kept) {
  return kept.empty() && b.firstSphere[k0 + static_cast<std::size_t>(m) - 1] - b.firstSphere[k0] == m - 1;
}

// Clumps go through lanes too: the kicks, the drift, Richardson's rotation update and omega, for
// up to cClumpLanes bodies at once. The arithmetic is Eigen's, written out in its order (the SSE2
// quaternion product, Vector4d's pairwise squared norm, the coefficient order of its 3x3 products),
// so the lanes give the bits of kick(), richardsonUpdate() and angularVelocityFromMomentum();
// tests/engine/integrate_test.cpp checks them against those functions.
namespace lanes {

/// A quaternion as its coefficients x, y, z, w; a vector; a matrix R_ij at a[3 i + j]. Plain
/// members, no indexed loops: the lane loop keeps them in registers.
struct Q {
  double x, y, z, w;
};
struct V {
  double x, y, z;
};
struct M {
  double a0, a1, a2, a3, a4, a5, a6, a7, a8;
};

/// Quaternion::toRotationMatrix().
[[gnu::always_inline]] inline M rotation(const Q& q) {
  const double tx = 2.0 * q.x, ty = 2.0 * q.y, tz = 2.0 * q.z;
  const double twx = tx * q.w, twy = ty * q.w, twz = tz * q.w;
  const double txx = tx * q.x, txy = ty * q.x, txz = tz * q.x, tyy = ty * q.y, tyz = tz * q.y, tzz = tz * q.z;
  return M{1.0 - (tyy + tzz), txy - twz, txz + twy, txy + twz, 1.0 - (txx + tzz), tyz - twx, txz - twy, tyz + twx, 1.0 - (txx + tyy)};
}

/// a * b as Eigen's SSE2 quat_product sums it.
[[gnu::always_inline]] inline Q product(const Q& a, const Q& b) {
  return Q{(a.w * b.x + a.y * b.z) - (a.z * b.y - a.x * b.w), (a.w * b.y + a.y * b.w) + (a.z * b.x - a.x * b.z),
           (a.w * b.z - a.y * b.x) + (a.z * b.w + a.x * b.y), (a.w * b.w - a.y * b.y) - (a.z * b.z + a.x * b.x)};
}

/// Quaternion::normalize(): the squared norm in packets (x, y) + (z, w), then a division by the norm.
[[gnu::always_inline]] inline Q normalized(const Q& q) {
  const double n2 = (q.x * q.x + q.z * q.z) + (q.y * q.y + q.w * q.w);
  const bool positive = n2 > 0.0;
  const double n = std::sqrt(positive ? n2 : 1.0);
  return Q{positive ? q.x / n : q.x, positive ? q.y / n : q.y, positive ? q.z / n : q.z, positive ? q.w / n : q.w};
}

/// addScaled(): q + h/2 (0, w) (x) q, normalised.
[[gnu::always_inline]] inline Q addScaled(const Q& q, const V& w, double h) {
  const Q d = product(Q{w.x, w.y, w.z, 0.0}, q);
  const double c = 0.5 * h;
  return normalized(Q{q.x + c * d.x, q.y + c * d.y, q.z + c * d.z, q.w + c * d.w});
}

/// angularVelocityFromMomentum() with R = rotation(q): R^T L summed in order; R u with rows 0 and 1
/// in order and row 2 as a0 + (a1 + a2), as Eigen's product evaluates a Vector3d.
[[gnu::always_inline]] inline V omega(const M& R, const V& I, const V& L) {
  const double ux = ((R.a0 * L.x + R.a3 * L.y) + R.a6 * L.z) / I.x;
  const double uy = ((R.a1 * L.x + R.a4 * L.y) + R.a7 * L.z) / I.y;
  const double uz = ((R.a2 * L.x + R.a5 * L.y) + R.a8 * L.z) / I.z;
  return V{(R.a0 * ux + R.a1 * uy) + R.a2 * uz, (R.a3 * ux + R.a4 * uy) + R.a5 * uz, R.a6 * ux + (R.a7 * uy + R.a8 * uz)};
}

/// richardsonUpdate().
[[gnu::always_inline]] inline Q richardson(const Q& q, const V& I, const V& L, double dt) {
  const V w = omega(rotation(q), I, L);
  const Q full = addScaled(q, w, dt);
  Q half = addScaled(q, w, 0.5 * dt);
  const V wh = omega(rotation(half), I, L);
  half = addScaled(half, wh, 0.5 * dt);
  return normalized(Q{2.0 * half.x - full.x, 2.0 * half.y - full.y, 2.0 * half.z - full.z, 2.0 * half.w - full.w});
}

}  // namespace lanes

constexpr int cClumpLanes = 32;

/// The clump bodies of one lane batch, one row per component.
struct ClumpLanes {
  alignas(64) double x[3][cClumpLanes], v[3][cClumpLanes], l[3][cClumpLanes], f[3][cClumpLanes], t[3][cClumpLanes];
  alignas(64) double q[4][cClumpLanes], in[3][cClumpLanes], m[cClumpLanes];
  alignas(64) double w[3][cClumpLanes], r[9][cClumpLanes];  ///< out: omega, the rotation matrix (R_ij at 3 i + j)
};

/// The first half for lanes [0, n) of c (Pending: the previous step's second half kick first, as
/// integrateFirstHalf() does for a clump). Returns whether every lane's kicked velocity and angular
/// momentum are finite, its speed at most sqrt(v2max), and its new position finite.
template <bool Pending>
[[gnu::always_inline]] inline bool clumpFirstHalfT(ClumpLanes& c, int n, const Vec3& g, double dt, double v2max) {
  const double h = 0.5 * dt, gx = g.x(), gy = g.y(), gz = g.z();
  double bad = 0.0;
#pragma omp simd reduction(+ : bad)
  for (int k = 0; k < n; ++k) {
    double vx = c.v[0][k], vy = c.v[1][k], vz = c.v[2][k], lx = c.l[0][k], ly = c.l[1][k], lz = c.l[2][k];
    const double m = c.m[k];
    const double ax = c.f[0][k] / m + gx, ay = c.f[1][k] / m + gy, az = c.f[2][k] / m + gz;
    if constexpr (Pending) {
      vx = vx + h * ax, vy = vy + h * ay, vz = vz + h * az;
      lx = lx + h * c.t[0][k], ly = ly + h * c.t[1][k], lz = lz + h * c.t[2][k];
      const double v2 = vx * vx + vy * vy + vz * vz, l2 = lx * lx + ly * ly + lz * lz;
      bad += (!(v2 <= v2max) || !(l2 < 1e300)) ? 1.0 : 0.0;
    }
    vx = vx + h * ax, vy = vy + h * ay, vz = vz + h * az;
    lx = lx + h * c.t[0][k], ly = ly + h * c.t[1][k], lz = lz + h * c.t[2][k];
    const double px = c.x[0][k] + dt * vx, py = c.x[1][k] + dt * vy, pz = c.x[2][k] + dt * vz;
    bad += !(px * px + py * py + pz * pz < 1e300) ? 1.0 : 0.0;
    const lanes::V I{c.in[0][k], c.in[1][k], c.in[2][k]}, L{lx, ly, lz};
    const lanes::Q q = lanes::richardson(lanes::Q{c.q[0][k], c.q[1][k], c.q[2][k], c.q[3][k]}, I, L, dt);
    const lanes::M R = lanes::rotation(q);
    const lanes::V w = lanes::omega(R, I, L);
    c.v[0][k] = vx, c.v[1][k] = vy, c.v[2][k] = vz;
    c.l[0][k] = lx, c.l[1][k] = ly, c.l[2][k] = lz;
    c.x[0][k] = px, c.x[1][k] = py, c.x[2][k] = pz;
    c.q[0][k] = q.x, c.q[1][k] = q.y, c.q[2][k] = q.z, c.q[3][k] = q.w;
    c.w[0][k] = w.x, c.w[1][k] = w.y, c.w[2][k] = w.z;
    c.r[0][k] = R.a0, c.r[1][k] = R.a1, c.r[2][k] = R.a2, c.r[3][k] = R.a3, c.r[4][k] = R.a4;
    c.r[5][k] = R.a5, c.r[6][k] = R.a6, c.r[7][k] = R.a7, c.r[8][k] = R.a8;
  }
  return bad == 0.0;
}

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
[[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
bool clumpFirstHalf(ClumpLanes& c, int n, bool pending, const Vec3& g, double dt, double v2max) {
  return pending ? clumpFirstHalfT<true>(c, n, g, dt, v2max) : clumpFirstHalfT<false>(c, n, g, dt, v2max);
}

/// The second half for lanes [0, n) of c: the kick V += h (F/m + g), L += h T, and omega from L
/// (c.x, c.q and c.r are not written). Returns whether every lane's velocity and angular momentum
/// are finite and its speed at most sqrt(v2max).
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
[[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
bool clumpSecondHalf(ClumpLanes& c, int n, const Vec3& g, double dt, double v2max) {
  const double h = 0.5 * dt, gx = g.x(), gy = g.y(), gz = g.z();
  double bad = 0.0;
#pragma omp simd reduction(+ : bad)
  for (int k = 0; k < n; ++k) {
    const double m = c.m[k];
    const double vx = c.v[0][k] + h * (c.f[0][k] / m + gx), vy = c.v[1][k] + h * (c.f[1][k] / m + gy), vz = c.v[2][k] + h * (c.f[2][k] / m + gz);
    const double lx = c.l[0][k] + h * c.t[0][k], ly = c.l[1][k] + h * c.t[1][k], lz = c.l[2][k] + h * c.t[2][k];
    const double v2 = vx * vx + vy * vy + vz * vz, l2 = lx * lx + ly * ly + lz * lz;
    bad += (!(v2 <= v2max) || !(l2 < 1e300)) ? 1.0 : 0.0;
    const lanes::V w = lanes::omega(lanes::rotation(lanes::Q{c.q[0][k], c.q[1][k], c.q[2][k], c.q[3][k]}), lanes::V{c.in[0][k], c.in[1][k], c.in[2][k]},
                                    lanes::V{lx, ly, lz});
    c.v[0][k] = vx, c.v[1][k] = vy, c.v[2][k] = vz;
    c.l[0][k] = lx, c.l[1][k] = ly, c.l[2][k] = lz;
    c.w[0][k] = w.x, c.w[1][k] = w.y, c.w[2][k] = w.z;
  }
  return bad == 0.0;
}

/// Runs `kernel` over the moving bodies of `kept` in lane batches of ClumpLanes: gathers each
/// batch, calls kernel(c, n) (false: a check failed), then store(c, e, body) for every lane.
/// Returns whether every kernel call returned true.
template <class Kernel, class Store>
bool forClumpLanes(const BodyStore& b, const std::vector<Kept>& kept, Kernel&& kernel, Store&& store) {
  thread_local ClumpLanes c;
  std::size_t bodies[cClumpLanes];
  int n = 0;
  bool ok = true;
  auto run = [&] {
    if (!kernel(c, n)) ok = false;
    for (int e = 0; e < n; ++e) store(c, e, bodies[e]);
    n = 0;
  };
  for (const Kept& o : kept) {
    const std::size_t k = o.body;
    if (b.fixed[k]) continue;
    bodies[n] = k;
    for (int d = 0; d < 3; ++d) {
      c.x[d][n] = b.position[k][d], c.v[d][n] = b.velocity[k][d], c.l[d][n] = b.angularMomentum[k][d];
      c.f[d][n] = b.force[k][d], c.t[d][n] = b.torque[k][d], c.in[d][n] = b.inertia[k][d];
    }
    for (int d = 0; d < 4; ++d) c.q[d][n] = b.orientation[k].coeffs()[d];
    c.m[n] = b.mass[k];
    if (++n == cClumpLanes) run();
  }
  if (n > 0) run();
  return ok;
}

/// Runs f(k0, m, lone, kept) for every chunk of bodies [k0, k0 + m), the chunks spread over the
/// threads; lone and kept as keepOthers() leaves them, or lone null and kept the moving bodies
/// (listOthers()) for a chunk without lone moving spheres. Returns whether every call returned true.
/// bodyCut: as integrateFirstHalf().
template <class F>
bool runChunk(const BodyStore& b, const SphereStore& s, std::size_t k0, int m, F&& f) {
  alignas(64) double lone[cLoneChunk];
  thread_local std::vector<Kept> kept;
  const bool kernels = keepOthers(b, s, k0, m, lone, kept);
  if (!kernels) listOthers(b, k0, m, kept);
  return f(k0, m, kernels ? lone : nullptr, kept);
}

template <class F>
bool forChunks(const BodyStore& b, const SphereStore& s, int threads, const std::int32_t* bodyCut, F&& f) {
  const std::size_t n = b.size();
  const auto chunks = static_cast<std::int64_t>((n + cLoneChunk - 1) / cLoneChunk);
  auto chunk = [&](std::int64_t c) {
    const std::size_t k0 = static_cast<std::size_t>(c) * cLoneChunk;
    return runChunk(b, s, k0, static_cast<int>(std::min<std::size_t>(cLoneChunk, n - k0)), f);
  };
  int bad = 0;
  const int nt = std::max(1, threads);
  if (bodyCut && nt > 1 && n > 4096) {
    // Each chunk goes to the thread whose range holds the chunk's first body.
    auto startChunk = [&](int t) {
      return t == 0 ? std::int64_t{0} : t == nt ? chunks : std::min<std::int64_t>(chunks, (bodyCut[t] + cLoneChunk - 1) / cLoneChunk);
    };
#pragma omp parallel for schedule(static, 1) num_threads(nt) reduction(| : bad)
    for (int t = 0; t < nt; ++t)
      for (std::int64_t c = startChunk(t); c < std::max(startChunk(t), startChunk(t + 1)); ++c)
        if (!chunk(c)) bad = 1;
    return bad == 0;
  }
#pragma omp parallel for schedule(static) num_threads(nt) if (n > 4096) reduction(| : bad)
  for (std::int64_t c = 0; c < chunks; ++c)
    if (!chunk(c)) bad = 1;
  return bad == 0;
}

/// The first half of one chunk (integrateFirstHalf()), the lone spheres' forces from force and
/// torque (indexed by body; the clumps' from the body columns).
auto firstHalfChunk(BodyStore& b, SphereStore& s, const Vec3& g, double dt, bool pendingKick, double v2max, bool streamRecords, const Vec3* force,
                    const Vec3* torque) {
  return [&b, &s, &g, dt, pendingKick, v2max, streamRecords, force, torque](std::size_t k0, int m, const double* lone, const std::vector<Kept>& kept) {
    bool ok = true;
    if (lone) {
      const bool contiguous = isContiguous(b, k0, m, kept);
      ok = firstHalfLone(b, s, k0, m, contiguous, pendingKick, lone, g, dt, v2max, streamRecords, force, torque);
      putBack(b, s, kept);
    }
    // The moving clumps (pending: the second half without omega, which the first half sets again
    // before anything reads it), in lane batches; then their element spheres.
    const bool clumpsOk = forClumpLanes(
        b, kept, [&](ClumpLanes& c, int n) { return clumpFirstHalf(c, n, pendingKick, g, dt, v2max); },
        [&](const ClumpLanes& c, int e, std::size_t k) {
          b.position[k] = Vec3(c.x[0][e], c.x[1][e], c.x[2][e]);
          b.velocity[k] = Vec3(c.v[0][e], c.v[1][e], c.v[2][e]);
          b.angularMomentum[k] = Vec3(c.l[0][e], c.l[1][e], c.l[2][e]);
          b.orientation[k].coeffs() = Eigen::Vector4d(c.q[0][e], c.q[1][e], c.q[2][e], c.q[3][e]);
          b.angularVelocity[k] = Vec3(c.w[0][e], c.w[1][e], c.w[2][e]);
          Mat3 R;
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) R(i, j) = c.r[3 * i + j][e];
          moveSpheres(b, s, k, R);
        });
    return ok && clumpsOk;
  };
}

}  // namespace

bool integrateFirstHalf(BodyStore& b, SphereStore& s, const Vec3& g, double dt, int threads, bool pendingKick, double maxSpeed, bool streamRecords,
                        const std::int32_t* bodyCut) {
  return forChunks(b, s, threads, bodyCut,
                   firstHalfChunk(b, s, g, dt, pendingKick, maxSpeed * maxSpeed, streamRecords, b.force.data(), b.torque.data()));
}

bool integrateFirstHalfBodies(BodyStore& b, SphereStore& s, const Vec3& g, double dt, bool pendingKick, double maxSpeed, bool streamRecords,
                              std::size_t k0, std::size_t k1, const Vec3* force, const Vec3* torque) {
  auto f = firstHalfChunk(b, s, g, dt, pendingKick, maxSpeed * maxSpeed, streamRecords, force, torque);
  bool ok = true;
  for (std::size_t c = k0; c < k1; c += cLoneChunk)
    if (!runChunk(b, s, c, static_cast<int>(std::min<std::size_t>(cLoneChunk, k1 - c)), f)) ok = false;
  return ok;
}

bool integrateSecondHalf(BodyStore& b, SphereStore& s, const Vec3& g, double dt, int threads, double maxSpeed, const std::int32_t* bodyCut) {
  const double v2max = maxSpeed * maxSpeed;
  return forChunks(b, s, threads, bodyCut, [&](std::size_t k0, int m, const double* lone, const std::vector<Kept>& kept) {
    bool ok = true;
    if (lone) {
      const double* SI = isContiguous(b, k0, m, kept) ? s.inertia.data() + b.firstSphere[k0] : nullptr;
      ok = secondHalfLone(b, SI, k0, m, lone, g, dt, v2max);
      putBack(b, s, kept);
    }
    const bool clumpsOk = forClumpLanes(
        b, kept, [&](ClumpLanes& c, int n) { return clumpSecondHalf(c, n, g, dt, v2max); },
        [&](const ClumpLanes& c, int e, std::size_t k) {
          b.velocity[k] = Vec3(c.v[0][e], c.v[1][e], c.v[2][e]);
          b.angularMomentum[k] = Vec3(c.l[0][e], c.l[1][e], c.l[2][e]);
          b.angularVelocity[k] = Vec3(c.w[0][e], c.w[1][e], c.w[2][e]);
        });
    return ok && clumpsOk;
  });
}

void moveBodySpheres(const BodyStore& b, SphereStore& s, std::size_t k) { moveSpheres(b, s, k); }

void updateSpheresFromBodies(const BodyStore& b, SphereStore& s, int threads) {
  const std::size_t n = b.size();
#pragma omp parallel for schedule(static) num_threads(std::max(1, threads)) if (n > 4096)
  for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(n); ++kk) moveSpheres(b, s, static_cast<std::size_t>(kk));
}

}  // namespace dem
