#pragma once
/// DirectShearBox: the ZJ strain-controlled direct shear apparatus of the paper (rigs.md
/// section 4), the soil shear strength test. A cylindrical soil sample in an upper ring (held by
/// the proving ring) and a lower ring (pushed at constant speed), under a servo-controlled top
/// platen that holds the normal stress; the load cell on the upper ring gives the shear stress
/// against the lower ring's displacement; the peak is the maximum shear strength; a
/// Mohr-Coulomb line (cohesion c, friction angle phi, with 95 % intervals) is fitted to the
/// peaks over the normal loads.
#include "rigs/rig.hpp"

#include <optional>
#include <vector>

namespace dem::rigs {

/// Least-squares Mohr-Coulomb line tau = c + sigma tan(phi) through (sigma, tau) points.
struct MohrCoulombFit {
  double cohesion = 0.0;          ///< c (unit: kPa)
  double slope = 0.0;             ///< tan(phi) (dimensionless)
  double frictionAngleDeg = 0.0;  ///< phi (unit: deg)
  /// 95 % confidence half-widths (Student t with n - 2 degrees of freedom); empty for n < 3.
  std::optional<double> cohesionHalfWidth;  ///< (unit: kPa)
  std::optional<double> slopeHalfWidth;     ///< (dimensionless)
  double r2 = 0.0;                          ///< coefficient of determination
  int points = 0;                           ///< number of (sigma, tau) points
};

/// Fits the Mohr-Coulomb line; normal stresses and strengths in kPa. Errors for fewer than 2
/// points, mismatched sizes or a single distinct normal stress.
std::expected<MohrCoulombFit, std::string> fitMohrCoulomb(const std::vector<double>& normalStressKPa,
                                                          const std::vector<double>& strengthKPa);

/// The direct shear box rig (registry name "direct_shear"). Quantity: "max_shear_strength" in
/// kPa at shear.report_load_kPa; every load's peaks and the fit go into `extra`.
class DirectShearBox final : public Rig {
 public:
  /// rigBaseSchema() plus shear.* (sample geometry, loads, speed, displacement, servo, load cell).
  ParamSchema schema() const override;
  /// Runs run.reps replicates at every normal load; writes shear_curves.csv, shear_peaks.csv,
  /// shear_curves.png, mohr_coulomb.png and, when video.enabled, direct_shear.mp4/.png.
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
};

}  // namespace dem::rigs
