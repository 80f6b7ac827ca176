// Velocity Verlet (physics.md 5.2). Lone spheres (isotropic inertia) take the cheap path
// omega = L / I with a first-order normalised quaternion update: their orientation does not feed
// back into the dynamics. Clumps carry angular momentum L in the world frame, so the gyroscopic
// term omega x (I omega) is exact by construction, and q is advanced with Richardson
// extrapolation (one full step vs two half steps), as LAMMPS math_extra.cpp::richardson.
#include "integrate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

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

/// q + dt/2 (0, w) (x) q for a lone sphere (its orientation never feeds back into its dynamics).
/// The norm drifts by (w dt / 2)^2 per step; one Newton step for 1/|q| (no sqrt, no division)
/// takes it back to 1 within the square of that, and an exact normalisation catches large drifts.
Quat advanceSphereOrientation(const Quat& q, const Vec3& w, double dt) {
  const Quat wq(0.0, w.x(), w.y(), w.z());
  Quat d = wq * q;
  Quat r;
  r.coeffs() = q.coeffs() + (0.5 * dt) * d.coeffs();
  const double n2 = r.coeffs().squaredNorm();
  if (std::abs(n2 - 1.0) > 1e-6) [[unlikely]] {
    r.coeffs() /= std::sqrt(n2);
  } else {
    r.coeffs() *= 1.5 - 0.5 * n2;
  }
  return r;
}

}  // namespace

Vec3 angularVelocityFromMomentum(const Quat& q, const Vec3& inertia, const Vec3& L) {
  const Mat3 R = q.toRotationMatrix();
  const Vec3 lb = R.transpose() * L;
  return R * Vec3(lb.x() / inertia.x(), lb.y() / inertia.y(), lb.z() / inertia.z());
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

/// Element spheres of body k follow it.
inline void moveSpheres(const BodyStore& b, SphereStore& s, std::size_t k) {
  const auto first = static_cast<std::size_t>(b.firstSphere[k]);
  const double wmag = b.angularVelocity[k].norm();
  const double winv = wmag >= 1e-12 ? 1.0 / wmag : 0.0;
  if (b.simple[k]) {
    s.position[first] = b.position[k];
    s.velocity[first] = b.velocity[k];
    s.omega[first] = b.angularVelocity[k];
    s.omegaMag[first] = wmag;
    s.omegaInv[first] = winv;
    return;
  }
  const Mat3 R = b.orientation[k].toRotationMatrix();
  for (std::size_t e = first; e < first + static_cast<std::size_t>(b.sphereCount[k]); ++e) {
    const Vec3 off = R * s.localOffset[e];
    s.comOffset[e] = off;
    s.position[e] = b.position[k] + off;
    s.velocity[e] = b.velocity[k] + b.angularVelocity[k].cross(off);
    s.omega[e] = b.angularVelocity[k];
    s.omegaMag[e] = wmag;
    s.omegaInv[e] = winv;
  }
}

}  // namespace

void integrateFirstHalf(BodyStore& b, SphereStore& s, const Vec3& g, double dt, int threads) {
  const std::size_t n = b.size();
  const double h = 0.5 * dt;
#pragma omp parallel for schedule(static) num_threads(std::max(1, threads)) if (n > 4096)
  for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(n); ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    if (b.fixed[k]) continue;
    b.velocity[k] += h * (b.force[k] / b.mass[k] + g);
    b.position[k] += dt * b.velocity[k];
    b.angularMomentum[k] += h * b.torque[k];
    if (b.simple[k]) {
      const Vec3 w = b.angularMomentum[k] / b.inertia[k].x();
      if (w.squaredNorm() > 0.0) b.orientation[k] = advanceSphereOrientation(b.orientation[k], w, dt);
      b.angularVelocity[k] = w;
    } else {
      b.orientation[k] = richardsonUpdate(b.orientation[k], b.inertia[k], b.angularMomentum[k], dt);
      b.angularVelocity[k] = angularVelocityFromMomentum(b.orientation[k], b.inertia[k], b.angularMomentum[k]);
    }
    moveSpheres(b, s, k);
  }
}

bool integrateSecondHalf(BodyStore& b, const Vec3& g, double dt, int threads, double maxSpeed) {
  const std::size_t n = b.size();
  const double h = 0.5 * dt;
  const double v2max = maxSpeed * maxSpeed;
  int bad = 0;
#pragma omp parallel for schedule(static) num_threads(std::max(1, threads)) if (n > 4096) reduction(| : bad)
  for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(n); ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    if (b.fixed[k]) continue;
    b.velocity[k] += h * (b.force[k] / b.mass[k] + g);
    b.angularMomentum[k] += h * b.torque[k];
    if (b.simple[k]) {
      b.angularVelocity[k] = b.angularMomentum[k] / b.inertia[k].x();
    } else {
      b.angularVelocity[k] = angularVelocityFromMomentum(b.orientation[k], b.inertia[k], b.angularMomentum[k]);
    }
    // NaN fails every comparison, so !(x <= limit) also catches it.
    if (!(b.velocity[k].squaredNorm() <= v2max) || !(b.angularMomentum[k].squaredNorm() < 1e300) || !(b.position[k].squaredNorm() < 1e300)) bad = 1;
  }
  return bad == 0;
}

void moveBodySpheres(const BodyStore& b, SphereStore& s, std::size_t k) { moveSpheres(b, s, k); }

void updateSpheresFromBodies(const BodyStore& b, SphereStore& s, int threads) {
  const std::size_t n = b.size();
#pragma omp parallel for schedule(static) num_threads(std::max(1, threads)) if (n > 4096)
  for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(n); ++kk) moveSpheres(b, s, static_cast<std::size_t>(kk));
}

}  // namespace dem
