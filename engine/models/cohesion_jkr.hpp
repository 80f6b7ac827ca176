#pragma once
/// JKR cohesion: the EDEM "Hertz-Mindlin with JKR" normal force (V1 and V2), header-only.
///
/// Sub-model layout per style.md section 4: `JkrParams` (per material pair, mixed once),
/// `JkrHistory` (one bool per contact) and pure kernels tested alone.
///
/// Equations (physics.md section 2; EDEM help "Hertz-Mindlin with JKR Model"):
///   (2.1a) F_JKR(a) = -4 sqrt(pi gamma E*) a^{3/2} + (4 E* / (3 R*)) a^3
///   (2.1b) delta(a) = a^2 / R* - sqrt(4 pi gamma a / E*)
///   (2.2)  with x = sqrt(a): f(x) = x^4 / R* - c x - delta = 0, c = sqrt(4 pi gamma / E*);
///          largest positive root by Newton from a0 = sqrt(R* max(delta, 0)) + h,
///          h = (4 pi gamma R*^2 / E*)^{1/3} (contact radius at delta = 0).
///   (2.3)  L = (pi gamma R*^2 / E*)^{1/3}, u = a / L:
///          delta = (L^2 / R*)(u^2 - 2 sqrt(u)),  F = pi gamma R* ((4/3) u^3 - 4 u^{3/2});
///          touch u^3 = 4, max attraction u^3 = 9/4 (F = -3 pi gamma R*),
///          turning point of delta(a) u^3 = 1/4,
///          EDEM break point a_c = [(9 pi gamma R*^2 / (2 E*)) (3/4 - 1/sqrt 2)]^{1/3},
///          delta_c = delta(a_c) < 0, F(a_c) = -1.5 pi gamma R* (a_c lies on the unstable branch;
///          the force just before detachment is the stable-branch value at delta_c).
///   (2.4)  V1: the same curve on loading and unloading, attraction once delta >= delta_c.
///          V2: zero force until delta >= 0, then the curve, detach at delta < delta_c, forget.
///   (2.5)  Coulomb limit (and, by default, rolling friction) use F_rep = 4 E* a^3 / (3 R*).
/// gamma = 0 gives Hertz exactly: a = sqrt(R* delta), F = (4/3) E* sqrt(R*) delta^{3/2}.
#include <algorithm>
#include <cmath>
#include <expected>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dem::models {

/// JKR parameters of one material pair (unit: SI), mixed once per pair.
struct JkrParams {
  double surfaceEnergy;     ///< gamma, EDEM "surface energy" (unit: J/m^2), >= 0; = w/2 of Dupre's work
  double effectiveModulus;  ///< E*, 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j (unit: Pa), > 0
  double effectiveRadius;   ///< R*, 1/R* = 1/R_i + 1/R_j (unit: m), > 0
};

/// Builds checked JKR parameters from E* (unit: Pa, > 0), R* (unit: m, > 0) and gamma
/// (unit: J/m^2, >= 0). Returns an error message naming the bad value and the allowed range.
inline std::expected<JkrParams, std::string> makeJkrParams(double effectiveModulus, double effectiveRadius,
                                                           double surfaceEnergy) {
  if (!(effectiveModulus > 0.0) || !std::isfinite(effectiveModulus)) {
    return std::unexpected("JKR: effective modulus E* = " + std::to_string(effectiveModulus) +
                           " Pa is out of range (must be finite and > 0)");
  }
  if (!(effectiveRadius > 0.0) || !std::isfinite(effectiveRadius)) {
    return std::unexpected("JKR: effective radius R* = " + std::to_string(effectiveRadius) +
                           " m is out of range (must be finite and > 0)");
  }
  if (!(surfaceEnergy >= 0.0) || !std::isfinite(surfaceEnergy)) {
    return std::unexpected("JKR: surface energy gamma = " + std::to_string(surfaceEnergy) +
                           " J/m^2 is out of range (must be finite and >= 0)");
  }
  return JkrParams{surfaceEnergy, effectiveModulus, effectiveRadius};
}

/// EDEM JKR model version (physics.md 2.4).
enum class JkrVersion {
  V1,  ///< "Hertz-Mindlin with JKR Cohesion": one curve, attracts on approach once delta >= delta_c
  V2   ///< "JKR Version 2": hysteretic, zero until touch (delta >= 0), detach at delta_c and forget
};

/// Per-contact JKR history.
struct JkrHistory {
  bool touched = false;  ///< V2: physical touch happened and the pair has not detached since;
                         ///< V1: the pair was within interaction range (delta >= delta_c) last call
};

/// Result of `jkrNormalForce` (unit: SI).
struct JkrNormalResult {
  double force = 0.0;           ///< elastic-cohesive normal force F_JKR, repulsive positive (unit: N)
  double contactRadius = 0.0;   ///< JKR contact radius a, 0 when not interacting (unit: m)
  double repulsiveForce = 0.0;  ///< F_rep = 4 E* a^3 / (3 R*) >= 0, for the Coulomb limit and rolling (unit: N)
  bool touching = false;        ///< the pair interacts this call (keep the contact and its history)
  bool broke = false;           ///< the pair stopped interacting this call (delta fell below delta_c)
};

/// c = sqrt(4 pi gamma / E*) of eq. 2.2 (unit: m^{1/2}).
inline double jkrCoefficient(const JkrParams& p) {
  return std::sqrt(4.0 * std::numbers::pi * p.surfaceEnergy / p.effectiveModulus);
}

/// Length scale L = (pi gamma R*^2 / E*)^{1/3} of eq. 2.3 (unit: m).
inline double jkrLengthScale(const JkrParams& p) {
  return std::cbrt(std::numbers::pi * p.surfaceEnergy * p.effectiveRadius * p.effectiveRadius /
                   p.effectiveModulus);
}

/// Contact radius at first touch, h = (4 pi gamma R*^2 / E*)^{1/3} = 4^{1/3} L (eq. 2.2) (unit: m).
inline double jkrTouchRadius(const JkrParams& p) {
  return std::cbrt(4.0 * std::numbers::pi * p.surfaceEnergy * p.effectiveRadius * p.effectiveRadius /
                   p.effectiveModulus);
}

/// Overlap at contact radius a (unit: m, a >= 0): delta(a) = a^2/R* - sqrt(4 pi gamma a / E*)
/// (eq. 2.1b) (unit: m).
inline double jkrOverlapFromRadius(double a, const JkrParams& p) {
  return a * a / p.effectiveRadius - std::sqrt(4.0 * std::numbers::pi * p.surfaceEnergy * a / p.effectiveModulus);
}

/// JKR force at contact radius a (unit: m, a >= 0), repulsive positive (eq. 2.1a):
/// F = -4 sqrt(pi gamma E*) a^{3/2} + 4 E* a^3 / (3 R*) (unit: N).
inline double jkrForceFromRadius(double a, const JkrParams& p) {
  const double a3 = a * a * a;
  return -4.0 * std::sqrt(std::numbers::pi * p.surfaceEnergy * p.effectiveModulus * a3) +
         4.0 * p.effectiveModulus * a3 / (3.0 * p.effectiveRadius);
}

/// Repulsive (Hertz) part F_rep = 4 E* a^3 / (3 R*) at contact radius a (unit: m) (eq. 2.5) (unit: N).
inline double jkrRepulsiveForce(double a, const JkrParams& p) {
  return 4.0 * p.effectiveModulus * a * a * a / (3.0 * p.effectiveRadius);
}

/// EDEM break contact radius a_c = [(9 pi gamma R*^2 / (2 E*)) (3/4 - 1/sqrt 2)]^{1/3} (eq. 2.3),
/// on the unstable branch, u^3 = 0.19302 (unit: m).
inline double jkrBreakRadius(const JkrParams& p) {
  const double r = p.effectiveRadius;
  return std::cbrt(9.0 * std::numbers::pi * p.surfaceEnergy * r * r / (2.0 * p.effectiveModulus) *
                   (0.75 - 1.0 / std::numbers::sqrt2));
}

/// EDEM break overlap delta_c = delta(a_c) <= 0 (eq. 2.3): no force for delta < delta_c;
/// delta_c = -2.5449 (gamma^2 R* / E*^2)^{1/3} (unit: m). 0 when gamma = 0.
inline double jkrBreakOverlap(const JkrParams& p) {
  return jkrOverlapFromRadius(jkrBreakRadius(p), p);
}

/// Overlap at the turning point of delta(a) (u^3 = 1/4, eq. 2.3): the smallest overlap for which a
/// contact radius exists, delta_t = -2.5538 (gamma^2 R* / E*^2)^{1/3} < delta_c (unit: m).
inline double jkrTurningOverlap(const JkrParams& p) {
  return jkrOverlapFromRadius(jkrLengthScale(p) * std::cbrt(0.25), p);
}

/// Deepest attraction of the curve, F_min = -3 pi gamma R* (u^3 = 9/4, eq. 2.3): the classical
/// JKR pull-off force under load control, as a (negative) force (unit: N).
inline double jkrMaxAttractionForce(const JkrParams& p) {
  return -3.0 * std::numbers::pi * p.surfaceEnergy * p.effectiveRadius;
}

/// Contact radius at the deepest attraction, a = (9/4)^{1/3} L (eq. 2.3) (unit: m).
inline double jkrMaxAttractionRadius(const JkrParams& p) {
  return jkrLengthScale(p) * std::cbrt(2.25);
}

/// Overlap at the deepest attraction, delta = -1.2277 (gamma^2 R* / E*^2)^{1/3} (eq. 2.3) (unit: m).
inline double jkrMaxAttractionOverlap(const JkrParams& p) {
  return jkrOverlapFromRadius(jkrMaxAttractionRadius(p), p);
}

/// Reach beyond touch that the broad phase must add to keep the pair tracked while
/// delta >= delta_c: |delta_c| >= 0 (physics.md 2.3; MDPM getInteractionDistance) (unit: m).
inline double jkrInteractionReach(const JkrParams& p) {
  return -jkrBreakOverlap(p);
}

/// The starts of jkrContactRadius's Newton iteration on x = sqrt(a), in its R* f form
/// f(x) = x^4 - cr x - rd with cr = c R*, rd = R* delta (the batch kernel's lanes use them too).
/// Warm: from x = sqrt(start), start > 0 the last step's radius, one Newton step if f(x) < 0;
/// 0 if x is not on the stable branch (f'(x) <= 0).
[[gnu::always_inline]] inline double jkrWarmStart(double start, double cr, double rd) {
  const double x = std::sqrt(start), x2 = x * x;
  const double fx = x2 * x2 - cr * x - rd, dx = 4.0 * x * x * x - cr;
  return !(dx > 0.0) ? 0.0 : (fx < 0.0 ? x - fx / dx : x);
}
/// Cold: sqrt(a0), a0 = sqrt(R* max(delta, 0)) + h (h the touch radius), above the root.
inline double jkrColdStart(double delta, const JkrParams& p) {
  return std::sqrt(std::sqrt(p.effectiveRadius * std::max(delta, 0.0)) + jkrTouchRadius(p));
}

/// Contact radius a (unit: m) at overlap delta (unit: m): the largest root of eq. 2.2,
/// f(x) = x^4/R* - c x - delta, x = sqrt(a), by Newton from above (f is convex for x > 0, so the
/// iterates decrease monotonically to the root). Valid for delta >= jkrTurningOverlap (which covers
/// delta >= delta_c); throws std::domain_error below it (no contact radius exists there: the
/// iterates pass the turning point).
/// gamma = 0 returns the Hertz radius sqrt(R* max(delta, 0)) exactly.
/// start > 0: the contact radius of the same contact one step earlier (ContactHistory::jkrRadius),
/// a root of the stable branch close to this one. From below it, one Newton step lands above the
/// root (the tangent of a convex f lies below it); from there the iteration is the one above.
/// Within 1 % of the root that takes about 3 evaluations of f instead of 6 from the cold start
/// a0 = sqrt(R* max(delta, 0)) + h. The iteration stops at rounding, or once a step is below
/// 1e-9 x: Newton's next error, about the step squared over x (times x f''/2f', large only near
/// the turning point), is then at rounding too. The cold and warm starts agree within a few ulp
/// (tests/engine/models/cohesion_jkr_test.cpp).
inline double jkrContactRadius(double delta, const JkrParams& p, double start = 0.0) {
  const double r = p.effectiveRadius;
  if (p.surfaceEnergy == 0.0) return std::sqrt(r * std::max(delta, 0.0));
  // R* f and R* f' (the same signs and Newton steps as f, f'; one division per step).
  const double cr = jkrCoefficient(p) * r, rd = r * delta;
  auto f = [&](double x) { const double x2 = x * x; return x2 * x2 - cr * x - rd; };
  auto fPrime = [&](double x) { return 4.0 * x * x * x - cr; };
  double x = start > 0.0 ? jkrWarmStart(start, cr, rd) : 0.0;
  if (!(x > 0.0)) x = jkrColdStart(delta, p);  // no start, or not on the stable branch
  // Quadratic convergence away from the turning point; linear at the double root itself. Both
  // starts lie above the turning point x_t (f'(x_t) = 0): the cold one at the touch radius or
  // beyond. Below delta_t, f > 0 everywhere and the iterates pass x_t: no root.
  constexpr int cMaxIterations = 200;
  for (int it = 0; it < cMaxIterations; ++it) {
    const double fx = f(x), dx = fPrime(x);
    if (!(fx > 0.0)) break;
    if (!(dx > 0.0)) {
      throw std::domain_error("jkrContactRadius: overlap " + std::to_string(delta) +
                              " m is below the JKR turning point " + std::to_string(jkrTurningOverlap(p)) +
                              " m (allowed: delta >= -2.5538 (gamma^2 R*/E*^2)^(1/3))");
    }
    const double xNext = x - fx / dx;
    if (!(xNext < x)) break;  // monotone from above: no further decrease = converged to rounding
    const bool small = x - xNext < 1e-9 * x;
    x = xNext;
    if (small) break;
  }
  return x * x;
}

/// EDEM JKR elastic-cohesive normal force at overlap delta (unit: m; negative = gap) for the
/// given version, updating the per-contact history (physics.md 2.1-2.4):
///  - V1: F = F_JKR(a(delta)) for delta >= delta_c, else 0 (attracts on approach within reach).
///  - V2: 0 until delta >= 0 (touch), then F_JKR(a(delta)) while delta >= delta_c; below delta_c
///    the contact detaches (broke = true) and forgets: it needs delta >= 0 again.
/// Damping, tangential and rolling terms are not included (see physics.md 2.5).
inline JkrNormalResult jkrNormalForce(double delta, const JkrParams& p, JkrVersion version, JkrHistory& history) {
  JkrNormalResult out;
  const double deltaC = jkrBreakOverlap(p);
  const bool inReach = delta >= deltaC;
  bool active = false;
  if (version == JkrVersion::V1) {
    active = inReach;
    out.broke = history.touched && !inReach;
    history.touched = inReach;
  } else {
    if (history.touched) {
      active = inReach;
      out.broke = !inReach;
      history.touched = inReach;
    } else {
      active = delta >= 0.0;
      history.touched = active;
    }
  }
  out.touching = active;
  if (active) {
    out.contactRadius = jkrContactRadius(delta, p);
    out.force = jkrForceFromRadius(out.contactRadius, p);
    out.repulsiveForce = jkrRepulsiveForce(out.contactRadius, p);
  }
  return out;
}

}  // namespace dem::models
