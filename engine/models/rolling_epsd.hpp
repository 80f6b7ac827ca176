#pragma once
/// Rolling resistance type C, elastic-plastic spring-dashpot (Ai, Chen, Rotter & Ooi 2011,
/// Powder Technol. 206:269-282; EDEM help "Type C Rolling Friction"; LIGGGHTS rolling_model_epsd.h;
/// physics.md 1.4).
#include <cmath>

#include "models/contact_types.hpp"

namespace dem::models {

struct EpsdRolling {
  [[gnu::always_inline]] static inline void apply(const PairParams& p, const ContactInput& in, ContactHistory& h, ContactOutput& out) {
    const Vec3& n = in.n;
    // Keep the spring torque in the tangent plane.
    h.rolling -= h.rolling.dot(n) * n;
    Vec3 wRel = in.omegaI - in.omegaJ;
    wRel -= wRel.dot(n) * n;
    const double rr = in.rStar;
    // k_r = 2.25 k_n mu_r^2 R_r^2 with the secant stiffness k_n = F_n^el / delta.
    const double kn = in.delta > 0.0 ? out.fnElastic / in.delta : 0.0;
    const double kr = 2.25 * kn * p.muR * p.muR * rr * rr;
    h.rolling -= kr * wRel * in.dt;
    const double mMax = p.muR * rr * std::abs(out.fn);
    const double m2 = h.rolling.squaredNorm();
    bool full = false;
    if (m2 > mMax * mMax) {
      h.rolling *= mMax / std::sqrt(m2);
      full = true;
    }
    Vec3 torque = h.rolling;
    if (!full && in.rollInertia > 0.0) {
      const double cr = p.etaR * 2.0 * std::sqrt(in.rollInertia * kr);
      torque -= cr * wRel;
    }
    out.torqueI = torque;
    out.torqueJ = -torque;
    if (kr > 0.0) out.elasticEnergy += 0.5 * h.rolling.squaredNorm() / kr;
  }
};

}  // namespace dem::models
