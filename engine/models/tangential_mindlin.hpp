#pragma once
/// Mindlin (no slip) tangential spring with history, dashpot and Coulomb limit (physics.md 1.3;
/// EDEM help "Hertz-Mindlin (no slip) Model"; LIGGGHTS tangential_model_history.h; LAMMPS
/// gran_sub_mod_tangential_kernel.h for the rescale and variant C).
#include <cmath>

#include "models/contact_types.hpp"

namespace dem::models {

struct MindlinTangential {
  /// Rotates the spring into the tangent plane of n: xi <- xi - (xi.n)n, optionally rescaled to
  /// keep |xi| (physics.md 1.3 step 1).
  static void rotateSpring(Vec3& xi, const Vec3& n, bool rescale) {
    const double old2 = xi.squaredNorm();
    if (old2 == 0.0) return;
    const double along = xi.dot(n);
    xi -= along * n;
    if (rescale) {
      // Factor sqrt(old2/new2) = (1 - x)^(-1/2) with x = along^2/old2. For the tiny x of a slowly
      // turning contact the series 1 + x/2 + 3x^2/8 is exact to rounding (error < x^3) and saves
      // a sqrt and a division per contact and step.
      const double x = along * along / old2;
      if (x < 1e-6) {
        xi *= 1.0 + x * (0.5 + 0.375 * x);
      } else {
        const double new2 = xi.squaredNorm();
        if (new2 > 0.0) xi *= std::sqrt(old2 / new2);
      }
    }
  }

  /// Fills out.ft and updates h.xi. vt = tangential relative velocity (unit: m/s). Needs
  /// out.fn, out.fnElastic, out.fnLimit, out.st from the normal (and cohesion) models.
  [[gnu::always_inline]] static inline void apply(const PairParams& p, const ContactInput& in, const Vec3& vt, ContactHistory& h, ContactOutput& out) {
    rotateSpring(h.xi, in.n, p.rescale);
    h.xi += vt * in.dt;
    const double st = out.st;
    // c_t = -2 sqrt(5/6) beta sqrt(S_t m*) = c_n sqrt(S_t/S_n).
    const double ct = out.cn * p.tangentialDampRatio;
    const Vec3 fSpring = -st * h.xi;
    switch (p.coulomb) {
      case Coulomb::ElasticOnly:
      case Coulomb::TotalNormal: {
        const double limit = p.mu * std::abs(p.coulomb == Coulomb::ElasticOnly ? out.fnLimit : out.fn);
        const double fs2 = fSpring.squaredNorm();
        if (fs2 > limit * limit) {
          // Sliding (variant A/B): F_t = mu |F_n| (-xi/|xi|), xi = -F_t/S_t = xi mu |F_n| / |S_t xi|
          // (sliding implies S_t > 0), no tangential damping.
          const double scale = limit / std::sqrt(fs2);
          out.ft = fSpring * scale;
          h.xi *= scale;
        } else {
          out.ft = fSpring - ct * vt;
        }
        break;
      }
      case Coulomb::IncludeDamping: {
        const double limit = p.mu * std::abs(out.fn);
        const Vec3 trial = fSpring - ct * vt;
        const double ft2 = trial.squaredNorm();
        if (ft2 > limit * limit) {
          out.ft = trial * (limit / std::sqrt(ft2));
          h.xi = (st > 0.0) ? Vec3(-(out.ft + ct * vt) / st) : Vec3(Vec3::Zero());
        } else {
          out.ft = trial;
        }
        break;
      }
    }
    out.elasticEnergy += 0.5 * st * h.xi.squaredNorm();
  }
};

}  // namespace dem::models
