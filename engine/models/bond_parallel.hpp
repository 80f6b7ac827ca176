#pragma once
/// Parallel bond (Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41:1329-1364; EDEM
/// "Hertz-Mindlin with bonding", "Bonding V2"), header-only.
///
/// Sub-model layout per style.md section 4: per-pair `dem::BondParams` (material.hpp),
/// per-bond `BondGeometry` (fixed at formation) and `BondState` (the bond's history), and pure
/// kernels tested alone. Equations of physics.md section 3 (vectors in the global frame, on body i,
/// n = (x_i - x_j)/|x_i - x_j|, vRel and omegaRel = omega_i - omega_j as in physics.md 0):
///   (3.1) A = pi R_B^2, J = pi R_B^4 / 2, I = J / 2 = pi R_B^4 / 4; V2: R_B = scale * min(R_i, R_j)
///   (3.2) dF_n = -S_n A (vRel.n) n dt        dF_t = -S_t A v_t dt,  v_t = vRel - (vRel.n) n
///         dM_n = -S_t J (omegaRel.n) n dt    dM_t = -S_n I [omegaRel - (omegaRel.n) n] dt
///         F_b += dF, M_b += dM; force F_b,n + F_b,t and moment M_b,n + M_b,t act on i (the
///         negatives on j). Approach (vRel.n < 0) pushes i away from j: compression.
///   (3.3) failure, tension positive, with F_n^b = F_b,n . n (> 0 in compression):
///         sigma_max = -F_n^b / A + |M_b,t| R_B / I,  tau_max = |F_b,t| / A + |M_b,n| R_B / J;
///         break permanently if sigma_max > sigma_c or tau_max > tau_c.
///         `EdemExampleAbs`: sigma = -|F_b,n| / A + |M_b,t| R_B / I, break if |sigma| > sigma_c
///         (EDEM API sample plugin CBonded; treats compression like tension).
///   (3.4) frame: by default (ours) the stored vectors are re-projected each step onto the new n
///         (normal parts) and the new tangent plane (shear/bending parts), rescaled to keep their
///         magnitudes (a first-order rigid rotation of the bond frame, as P&C rotate the shear
///         vectors; LAMMPS gk_rotate_rescale_vec does the same for tangential history).
///         `EdemRawVectors` keeps the raw global vectors, as the EDEM example does.
///   (3.5) stability (ours, rule of thumb): dt <= 0.1 * 2 pi sqrt(m* / k_b), k_b = S_n A.
#include <algorithm>
#include <cmath>
#include <expected>
#include <numbers>
#include <string>

#include "dem/material.hpp"
#include "dem/types.hpp"

namespace dem::models {

/// Cross-section of a bond disc (unit: SI), fixed when the bond forms.
struct BondGeometry {
  double radius;        ///< R_B, bond disc radius (unit: m)
  double area;          ///< A = pi R_B^2 (unit: m^2)
  double polarInertia;  ///< J = pi R_B^4 / 2, polar moment of area (unit: m^4)
  double inertia;       ///< I = pi R_B^4 / 4, second moment of area about a diameter (unit: m^4)
};

/// Accumulated bond loads (the bond's history), global frame, acting on body i (unit: SI).
struct BondState {
  Vec3 normalForce = Vec3::Zero();  ///< F_b,n, along n; along +n = compression (unit: N)
  Vec3 shearForce = Vec3::Zero();   ///< F_b,t, in the tangent plane (unit: N)
  Vec3 twistMoment = Vec3::Zero();  ///< M_b,n, along n (unit: N m)
  Vec3 bendMoment = Vec3::Zero();   ///< M_b,t, in the tangent plane (unit: N m)
  bool broken = false;              ///< set once the bond failed; a broken bond stays broken
};

/// How the stored bond vectors follow a rotating contact frame (physics.md 3, "Frame rotation").
enum class BondFrameMode {
  Reproject,      ///< default: re-project onto the new n / tangent plane, keeping magnitudes
  EdemRawVectors  ///< keep raw global vectors, as the EDEM API example (`edem_raw_vectors`)
};

/// Failure criterion (physics.md 3, "Failure").
enum class BondFailureRule {
  TensionPositive,  ///< default: sigma_max = -F_n^b/A + |M_t| R_B/I > sigma_c (compression never breaks)
  EdemExampleAbs    ///< EDEM example (`edem_example_abs`): |-|F_n|/A + |M_t| R_B/I| > sigma_c
};

/// Peak bond stresses (unit: Pa).
struct BondStresses {
  double sigmaMax = 0.0;  ///< normal stress, tension positive (unit: Pa)
  double tauMax = 0.0;    ///< shear stress, >= 0 (unit: Pa)
};

/// Result of one bond update: the load on body i (apply -force and -moment to body j).
struct BondLoad {
  Vec3 force = Vec3::Zero();   ///< F_b,n + F_b,t on body i, applied at the contact point (unit: N)
  Vec3 moment = Vec3::Zero();  ///< M_b,n + M_b,t on body i (unit: N m)
  BondStresses stresses;       ///< stresses evaluated this step, before any breakage (unit: Pa)
  bool brokeNow = false;       ///< the bond failed during this update (force and moment are 0)
};

/// Checks bond parameters: S_n, S_t, sigma_c, tau_c and radiusScale must be finite and > 0.
/// Returns an error message naming the bad field and the allowed range.
inline std::expected<void, std::string> checkBondParams(const BondParams& p) {
  const auto bad = [](const char* name, double v, const char* unit) {
    return std::unexpected("bond: " + std::string(name) + " = " + std::to_string(v) + " " + unit +
                           " is out of range (must be finite and > 0)");
  };
  const auto ok = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!ok(p.normalStiffnessPerArea)) return bad("normal stiffness per area S_n", p.normalStiffnessPerArea, "N/m^3");
  if (!ok(p.shearStiffnessPerArea)) return bad("shear stiffness per area S_t", p.shearStiffnessPerArea, "N/m^3");
  if (!ok(p.criticalNormalStress)) return bad("critical normal stress sigma_c", p.criticalNormalStress, "Pa");
  if (!ok(p.criticalShearStress)) return bad("critical shear stress tau_c", p.criticalShearStress, "Pa");
  if (!ok(p.radiusScale)) return bad("bond radius scale", p.radiusScale, "(dimensionless)");
  return {};
}

/// Bond cross-section from the disc radius R_B (unit: m, finite and > 0) (eq. 3.1).
inline std::expected<BondGeometry, std::string> makeBondGeometry(double bondRadius) {
  if (!(bondRadius > 0.0) || !std::isfinite(bondRadius)) {
    return std::unexpected("bond: disc radius R_B = " + std::to_string(bondRadius) +
                           " m is out of range (must be finite and > 0)");
  }
  const double r2 = bondRadius * bondRadius;
  const double j = std::numbers::pi * r2 * r2 / 2.0;
  return BondGeometry{bondRadius, std::numbers::pi * r2, j, j / 2.0};
}

/// EDEM Bonding V2 cross-section: R_B = radiusScale * min(R_i, R_j) (eq. 3.1), sphere radii
/// R_i, R_j (unit: m, > 0).
inline std::expected<BondGeometry, std::string> makeBondGeometry(const BondParams& p, double radiusI, double radiusJ) {
  if (!(radiusI > 0.0) || !(radiusJ > 0.0)) {
    return std::unexpected("bond: sphere radii " + std::to_string(radiusI) + " m and " + std::to_string(radiusJ) +
                           " m must both be > 0");
  }
  if (!(p.radiusScale > 0.0)) {
    return std::unexpected("bond: radius scale " + std::to_string(p.radiusScale) + " must be > 0");
  }
  return makeBondGeometry(p.radiusScale * std::min(radiusI, radiusJ));
}

/// Keeps v along the unit normal n with its magnitude (sign from v.n) (eq. 3.4).
inline Vec3 reprojectOntoNormal(const Vec3& v, const Vec3& n) {
  const double along = v.dot(n);
  return (along < 0.0 ? -v.norm() : v.norm()) * n;
}

/// Projects v onto the tangent plane of the unit normal n and rescales it to |v| (eq. 3.4).
inline Vec3 reprojectOntoTangentPlane(const Vec3& v, const Vec3& n) {
  const Vec3 t = v - v.dot(n) * n;
  const double tNorm = t.norm();
  if (!(tNorm > 0.0)) return Vec3::Zero();
  return (v.norm() / tNorm) * t;
}

/// Re-projects the stored bond vectors onto the frame of the unit normal n (eq. 3.4, default).
inline void reprojectBondFrame(BondState& s, const Vec3& n) {
  s.normalForce = reprojectOntoNormal(s.normalForce, n);
  s.twistMoment = reprojectOntoNormal(s.twistMoment, n);
  s.shearForce = reprojectOntoTangentPlane(s.shearForce, n);
  s.bendMoment = reprojectOntoTangentPlane(s.bendMoment, n);
}

/// Peak normal and shear stresses of the bond for unit normal n (eq. 3.3) (unit: Pa).
/// With `EdemExampleAbs` the normal stress is -|F_n|/A + |M_t| R_B/I (compare |sigma| with sigma_c).
inline BondStresses bondStresses(const BondState& s, const BondGeometry& g, const Vec3& n,
                                 BondFailureRule rule = BondFailureRule::TensionPositive) {
  const double normalCompression =
      rule == BondFailureRule::TensionPositive ? s.normalForce.dot(n) : s.normalForce.norm();
  BondStresses out;
  out.sigmaMax = -normalCompression / g.area + s.bendMoment.norm() * g.radius / g.inertia;
  out.tauMax = s.shearForce.norm() / g.area + s.twistMoment.norm() * g.radius / g.polarInertia;
  return out;
}

/// Whether the stresses exceed the strengths of p (eq. 3.3) for the given rule.
inline bool bondExceedsStrength(const BondStresses& st, const BondParams& p, BondFailureRule rule) {
  const double sigma = rule == BondFailureRule::TensionPositive ? st.sigmaMax : std::abs(st.sigmaMax);
  return sigma > p.criticalNormalStress || st.tauMax > p.criticalShearStress;
}

/// One incremental parallel-bond step (eqs. 3.2-3.4): re-projects the stored vectors (default
/// frame mode), adds the increments from the relative contact velocity vRel (unit: m/s, i minus j
/// at the contact point) and relative angular velocity omegaRel = omega_i - omega_j (unit: rad/s)
/// over dt (unit: s, > 0), with n the unit normal from j to i, then checks failure. A bond that
/// fails is zeroed and marked broken for good; a broken bond returns a zero load.
/// Returns the force and moment on body i.
inline BondLoad updateBond(BondState& s, const BondParams& p, const BondGeometry& g, const Vec3& n,
                           const Vec3& vRel, const Vec3& omegaRel, double dt,
                           BondFrameMode frameMode = BondFrameMode::Reproject,
                           BondFailureRule failureRule = BondFailureRule::TensionPositive) {
  BondLoad out;
  if (s.broken) return out;
  if (frameMode == BondFrameMode::Reproject) reprojectBondFrame(s, n);
  const double vn = vRel.dot(n);
  const Vec3 vt = vRel - vn * n;
  const double wn = omegaRel.dot(n);
  const Vec3 wt = omegaRel - wn * n;
  const double kn = p.normalStiffnessPerArea * g.area;  // k_b = S_n A (unit: N/m)
  const double kt = p.shearStiffnessPerArea * g.area;   // S_t A (unit: N/m)
  s.normalForce -= (kn * vn * dt) * n;
  s.shearForce -= (kt * dt) * vt;
  s.twistMoment -= (p.shearStiffnessPerArea * g.polarInertia * wn * dt) * n;
  s.bendMoment -= (p.normalStiffnessPerArea * g.inertia * dt) * wt;
  out.stresses = bondStresses(s, g, n, failureRule);
  if (bondExceedsStrength(out.stresses, p, failureRule)) {
    s = BondState{};
    s.broken = true;
    out.brokeNow = true;
    return out;
  }
  out.force = s.normalForce + s.shearForce;
  out.moment = s.twistMoment + s.bendMoment;
  return out;
}

/// Largest stable time step for a bond (eq. 3.5, ours): 0.1 * 2 pi sqrt(m* / (S_n A)), with the
/// pair's effective mass m* (unit: kg) (unit: s).
inline double bondMaxStableTimeStep(const BondParams& p, const BondGeometry& g, double effectiveMass) {
  return 0.1 * 2.0 * std::numbers::pi * std::sqrt(effectiveMass / (p.normalStiffnessPerArea * g.area));
}

}  // namespace dem::models
