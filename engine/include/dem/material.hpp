#pragma once
/// Materials and per-pair interaction parameters (SI units; names follow Table 6 of the paper).
#include <optional>
#include <string>

namespace dem {

/// A bulk material (unit: SI).
struct Material {
  std::string name;
  double density = 1000.0;       ///< (unit: kg/m^3)
  double shearModulus = 1e7;     ///< G (unit: Pa)
  double poisson = 0.3;          ///< nu (dimensionless, [0, 0.5))
  double youngsModulus() const { return 2.0 * shearModulus * (1.0 + poisson); }  ///< E = 2G(1+nu) (unit: Pa)
};

/// Rolling resistance law (physics.md 1.4).
enum class RollingModel {
  None,            ///< no rolling resistance
  ConstantTorque,  ///< EDEM "Standard" = Ai et al. 2011 type A (default)
  Epsd             ///< elastic-plastic spring-dashpot, Ai et al. 2011 type C
};

/// Parallel-bond parameters (physics.md 3; Potyondy & Cundall 2004, EDEM bonding).
struct BondParams {
  double normalStiffnessPerArea = 0.0;  ///< S_n (unit: N/m^3)
  double shearStiffnessPerArea = 0.0;   ///< S_t (unit: N/m^3)
  double criticalNormalStress = 0.0;    ///< sigma_c (unit: Pa)
  double criticalShearStress = 0.0;     ///< tau_c (unit: Pa)
  double radiusScale = 1.0;             ///< bond disc radius R_B = radiusScale * min(R_i, R_j) (EDEM V2)
  double contactRadiusScale = 1.1;      ///< pairs with |x_i - x_j| < scale * (R_i + R_j) bond
  double formationTime = 0.0;           ///< t_B: bonds form at the first step with t >= t_B (unit: s)
};

/// Interaction parameters of one material pair.
struct InteractionParams {
  double restitution = 0.5;         ///< e in (0, 1]
  double staticFriction = 0.5;      ///< mu_s >= 0
  double rollingFriction = 0.0;     ///< mu_r >= 0
  RollingModel rolling = RollingModel::ConstantTorque;
  double rollingDamping = 0.3;      ///< eta_r of type C (dimensionless)
  double surfaceEnergy = 0.0;       ///< JKR gamma (unit: J/m^2); 0 = pure Hertz-Mindlin
  std::optional<BondParams> bond;   ///< set = pairs of this material pair bond at t_B
};

}  // namespace dem
