#pragma once
/// Hertz normal force with EDEM restitution damping (physics.md 1.2; EDEM help "Hertz-Mindlin
/// (no slip) Model"; LIGGGHTS normal_model_hertz.h).
#include <algorithm>
#include <cmath>

#include "models/contact_types.hpp"

namespace dem::models {

/// beta = ln e / sqrt(ln^2 e + pi^2) and the damping factor -2 sqrt(5/6) beta (physics.md 1.2).
inline double restitutionDampingFactor(double e) {
  if (e >= 1.0) return 0.0;
  const double le = std::log(e);
  const double beta = le / std::sqrt(le * le + M_PI * M_PI);
  return -2.0 * std::sqrt(5.0 / 6.0) * beta;
}

/// Hertz normal law.
struct HertzNormal {
  /// F_n^el = 4/3 E* sqrt(R*) delta^(3/2) (physics.md 1.2). sqrtRd = sqrt(R* delta).
  static double elasticForce(double eStar, double sqrtRd, double delta) { return (4.0 / 3.0) * eStar * sqrtRd * delta; }
  /// S_n = 2 E* sqrt(R* delta) (unit: N/m).
  static double stiffness(double eStar, double sqrtRd) { return 2.0 * eStar * sqrtRd; }
  /// Stored elastic energy 8/15 E* sqrt(R*) delta^(5/2) = 2/5 F_n^el delta (unit: J).
  static double energy(double fnElastic, double delta) { return 0.4 * fnElastic * delta; }

  /// Fills fnElastic, fn (with damping -c_n v_n), fnLimit, sn.
  [[gnu::always_inline]] static inline void apply(const PairParams& p, const ContactInput& in, double vn, ContactOutput& out) {
    const double d = std::max(in.delta, 0.0);
    const double sqrtRd = std::sqrt(in.rStar * d);
    out.fnElastic = in.forceScale * elasticForce(p.eStar, sqrtRd, d);
    const double sn = stiffness(p.eStar, sqrtRd);
    out.sn = in.forceScale * sn;
    // Multi-contact weights scale the damping force linearly (physics.md 4 option 1); the
    // damping-mass option divides m* only here (option 2).
    const double cn = in.forceScale * p.dampFactor * std::sqrt(sn * in.mStar * in.dampMassScale);
    out.cn = cn;
    out.fn = out.fnElastic - cn * vn;
    if (p.clip) out.fn = std::max(out.fn, 0.0);
    out.fnLimit = out.fnElastic;
    out.elasticEnergy = energy(out.fnElastic, d);
    out.st = in.forceScale * 8.0 * p.gStar * sqrtRd;
  }
};

}  // namespace dem::models
