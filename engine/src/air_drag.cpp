// Quadratic air drag on rigid bodies. The velocity is the one at force evaluation (the half-step
// velocity of velocity Verlet, as for the contact damping), so the drag is first order in dt like
// every other velocity-dependent force of the step.
#include "air_drag.hpp"

#include <cmath>
#include <numbers>

namespace dem {

void applyAirDrag(WorldImpl& w) {
  const WorldSettings& st = w.settings;
  if (!st.airDrag || !(st.airDragCd > 0.0) || !(st.airDensity > 0.0)) return;
  BodyStore& b = w.bodies;
  const double half = 0.5 * st.airDensity * st.airDragCd;
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (b.fixed[k]) continue;
    const Vec3& v = b.velocity[k];
    const double speed = v.norm();
    if (speed == 0.0) continue;
    const auto first = static_cast<std::size_t>(b.firstSphere[k]);
    const double density = w.materials[static_cast<std::size_t>(w.spheres.material[first])].density;
    const double volume = b.mass[k] / density;
    const double rEq = std::cbrt(3.0 * volume / (4.0 * std::numbers::pi));
    const double area = std::numbers::pi * rEq * rEq;
    b.force[k] -= half * area * speed * v;
  }
}

}  // namespace dem
