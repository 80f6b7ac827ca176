#pragma once
/// Plain data shared by the header-only contact sub-models (style.md 4): the mixed parameters of
/// one material pair, the per-contact kinematic input, history and output. SI units throughout.
#include <cmath>
#include <cstdint>

#include "dem/types.hpp"

namespace dem::models {

/// Law selector stored in the pair table (runtime choice, style.md 4).
enum class LawId : std::uint8_t { HertzNoRolling, HertzCdt, HertzEpsd, HertzJkrNoRolling, HertzJkrCdt, HertzJkrEpsd };

/// Coulomb variants of physics.md 1.3 (mirrors dem::CoulombVariant).
enum class Coulomb : std::uint8_t { ElasticOnly, TotalNormal, IncludeDamping };

/// Parameters of one material pair, mixed once (physics.md 1.1).
struct PairParams {
  double eStar = 0.0;        ///< effective Young's modulus E* (unit: Pa)
  double gStar = 0.0;        ///< effective shear modulus G* (unit: Pa)
  double dampFactor = 0.0;   ///< -2 sqrt(5/6) beta, beta = ln e / sqrt(ln^2 e + pi^2) (dimensionless, >= 0)
  double tangentialDampRatio = 0.0;  ///< c_t / c_n = sqrt(S_t / S_n) = sqrt(4 G* / E*) (physics.md 1.3)
  double mu = 0.0;           ///< sliding friction mu_s
  double muR = 0.0;          ///< rolling friction mu_r
  double etaR = 0.0;         ///< type C rolling damping ratio eta_r
  double gamma = 0.0;        ///< JKR surface energy (unit: J/m^2)
  bool jkrV2 = false;        ///< JKR version 2 (hysteretic)
  LawId law = LawId::HertzCdt;
  Coulomb coulomb = Coulomb::ElasticOnly;
  bool clip = false;         ///< tensile clipping F_n >= 0
  bool rescale = true;       ///< rescale xi after projection
  bool torqueCap = true;     ///< type A anti-chatter cap
};

/// Kinematics of one contact, computed by the narrow phase (physics.md 0 conventions).
struct ContactInput {
  Vec3 n;                    ///< unit normal from j to i
  double delta = 0.0;        ///< overlap (unit: m), > 0 in contact
  double rStar = 0.0;        ///< effective radius (unit: m)
  double mStar = 0.0;        ///< effective mass (unit: kg), body masses
  Vec3 vRel;                 ///< relative velocity of the contact points, i minus j (unit: m/s)
  Vec3 omegaI;               ///< angular velocity of body i (unit: rad/s)
  Vec3 omegaJ;               ///< angular velocity of body j (zero vector for a fixed wall)
  double omegaMagI = -1.0;   ///< |omega_i| if known (unit: rad/s), < 0 = compute
  double omegaMagJ = -1.0;   ///< |omega_j| if known
  double omegaInvI = 0.0;    ///< 1/|omega_i| when omegaMagI is known (0 below the threshold)
  double omegaInvJ = 0.0;
  double invDt = 0.0;        ///< 1/dt when known (unit: 1/s), 0 = compute
  double leverI = 0.0;       ///< |x_c - X_i| (unit: m)
  double leverJ = 0.0;       ///< |x_c - X_j| (unit: m); 0 = no rolling torque on j (walls)
  double inertiaI = 0.0;     ///< scalar moment of inertia of body i for the type A cap (unit: kg m^2); 0 = no cap
  double inertiaJ = 0.0;     ///< same for j
  double rollInertia = 0.0;  ///< I_r of type C (unit: kg m^2)
  double dt = 0.0;           ///< time step (unit: s)
  double forceScale = 1.0;   ///< multi-contact weight w_k (physics.md 4 option 1)
  double dampMassScale = 1.0;///< multi-contact damping mass factor 1/N (physics.md 4 option 2)
};

/// Per-contact history (survives neighbour rebuilds).
struct ContactHistory {
  Vec3 xi = Vec3::Zero();        ///< tangential spring overlap (unit: m)
  Vec3 rolling = Vec3::Zero();   ///< type C spring torque M^k (unit: N m)
  double jkrRadius = 0.0;        ///< JKR: contact radius a of the last evaluation, 0 = none (unit: m)
  std::uint8_t active = 0;       ///< 1 = contact was active in the last force pass
  std::uint8_t touched = 0;      ///< JKR: 1 once the pair has physically touched (V2) / is attached
  void clear() { xi.setZero(); rolling.setZero(); jkrRadius = 0.0; active = 0; touched = 0; }
};

/// Result of one contact law evaluation: force on i (= -force on j) and extra torques.
struct ContactOutput {
  double fnElastic = 0.0;        ///< elastic normal force (unit: N)
  double fn = 0.0;               ///< total normal force along n, > 0 repulsive (unit: N)
  double fnLimit = 0.0;          ///< normal force entering the Coulomb limit (unit: N)
  double sn = 0.0;               ///< normal tangent stiffness (unit: N/m)
  double st = 0.0;               ///< tangential stiffness (unit: N/m)
  double cn = 0.0;               ///< normal damping coefficient c_n (unit: N s/m)
  Vec3 ft = Vec3::Zero();        ///< tangential force on i (unit: N)
  Vec3 torqueI = Vec3::Zero();   ///< extra torque on body i (rolling) (unit: N m)
  Vec3 torqueJ = Vec3::Zero();   ///< extra torque on body j (unit: N m)
  double elasticEnergy = 0.0;    ///< energy stored in this contact after the step (unit: J)
};

}  // namespace dem::models
