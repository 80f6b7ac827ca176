#pragma once
/// Rolling resistance, constant directional torque: EDEM "Standard Rolling Friction" = Ai et al.
/// (2011) type A (physics.md 1.4): tau_i = -mu_r F_n R_i omega_i/|omega_i| on each body separately.
#include <algorithm>
#include <cmath>

#include "models/contact_types.hpp"

namespace dem::models {

/// No rolling resistance (null object).
struct NoRolling {
  static void apply(const PairParams&, const ContactInput&, ContactHistory&, ContactOutput&) {}
};

struct CdtRolling {
  static constexpr double cOmegaEpsilon = 1e-12;  ///< |omega| below this: no torque (unit: rad/s)
  /// 1/|omega| from |omega|, 0 below cOmegaEpsilon (there omega / |omega| is not defined and no
  /// torque acts); SphereMotion::omegaInv holds it.
  static double inverseSpin(double omegaMag) { return omegaMag >= cOmegaEpsilon ? 1.0 / omegaMag : 0.0; }

  /// tau = -mu_r Fn R omega_hat, capped so that |tau| dt <= I |omega| when inertia > 0 (anti-chatter).
  /// omegaMag/omegaInv: |omega| and 1/|omega| if precomputed (omegaMag < 0: compute here);
  /// invDt: 1/dt if known (0: divide by dt here).
  static Vec3 torque(double muR, double fn, double lever, const Vec3& omega, double omegaMag, double inertia, double dt, bool cap,
                     double omegaInv = 0.0, double invDt = 0.0) {
    double w = omegaMag, inv = omegaInv;
    if (w < 0.0) {
      w = omega.norm();
      inv = inverseSpin(w);
    }
    if (w < cOmegaEpsilon || lever <= 0.0) return Vec3::Zero();
    double mag = muR * std::abs(fn) * lever;
    if (cap && inertia > 0.0) mag = std::min(mag, invDt > 0.0 ? inertia * w * invDt : inertia * w / dt);
    return omega * (-mag * inv);
  }

  [[gnu::always_inline]] static inline void apply(const PairParams& p, const ContactInput& in, ContactHistory&, ContactOutput& out) {
    // F_n = elastic normal force as in the EDEM example code (physics.md 1.4).
    out.torqueI = torque(p.muR, out.fnLimit, in.leverI, in.omegaI, in.omegaMagI, in.inertiaI, in.dt, p.torqueCap, in.omegaInvI, in.invDt);
    out.torqueJ = torque(p.muR, out.fnLimit, in.leverJ, in.omegaJ, in.omegaMagJ, in.inertiaJ, in.dt, p.torqueCap, in.omegaInvJ, in.invDt);
  }
};

}  // namespace dem::models
