#pragma once
/// Rigid multi-sphere body templates and their mass properties (physics.md section 5.1).
#include <string>
#include <vector>

#include "dem/types.hpp"

namespace dem {

/// A rigid multi-sphere shape in its own template frame (unit: m). Spheres may overlap.
struct ClumpTemplate {
  std::string name;               ///< e.g. "soybean", "soil_pyramid"
  std::vector<Vec3> centres;      ///< element sphere centres, template frame (unit: m)
  std::vector<double> radii;      ///< element sphere radii (unit: m)
  std::size_t size() const { return radii.size(); }
};

/// Mass properties of the union of a template's spheres (overlaps counted once).
struct MassProperties {
  double volume = 0.0;               ///< union volume (unit: m^3)
  double mass = 0.0;                 ///< density * volume (unit: kg)
  Vec3 centreOfMass = Vec3::Zero();  ///< in the template frame (unit: m)
  Mat3 inertia = Mat3::Zero();       ///< inertia tensor about the centre of mass, template axes (unit: kg m^2)
  Vec3 principalMoments = Vec3::Zero();  ///< eigenvalues of `inertia`, ascending (unit: kg m^2)
  Mat3 principalAxes = Mat3::Identity(); ///< columns: principal axes in the template frame (right-handed)
};

/// Union mass properties by a deterministic voxel integration with cell size
/// min(radius) / cellsPerMinRadius (physics.md 5.1 asks for cell <= R_min/40).
/// A one-sphere template is integrated in closed form.
MassProperties computeMassProperties(const ClumpTemplate& t, double density, int cellsPerMinRadius = 40);

/// Returns the template moved to its centre of mass and rotated onto its principal axes,
/// which is the frame the engine stores bodies in (EDEM does the same).
ClumpTemplate toPrincipalFrame(const ClumpTemplate& t, const MassProperties& mp);

}  // namespace dem
