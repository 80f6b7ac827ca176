#pragma once
/// Aerodynamic drag on the moving bodies (the gap diagnosis' "air drag" effect, docs/gap.md).
#include "world_impl.hpp"

namespace dem {

/// Adds F = -1/2 rho_air Cd A |v| v to the force of every non-fixed body (air at rest), with
/// rho_air = settings.airDensity and Cd = settings.airDragCd; nothing when settings.airDrag is
/// off or Cd is 0. A is the projected area of the sphere of the body's volume (mass / density
/// of its first element's material): pi r_eq^2, r_eq = (3 V / 4 pi)^(1/3), exact for a sphere and
/// an equal-volume estimate for a clump (orientation is ignored). World::energy() books the work of
/// the drag as dissipation (it is the residual of the energy balance).
void applyAirDrag(WorldImpl& w);

}  // namespace dem
