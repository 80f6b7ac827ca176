#pragma once
/// Bonded-particle phase (EDEM bonding, Potyondy & Cundall 2004 parallel bond; physics.md 3):
/// persistent sphere-sphere edges formed once at the formation time, updated incrementally each
/// step, broken permanently by the stress criterion. Kernels in models/bond_parallel.hpp.
#include <cstdint>
#include <vector>

#include "dem/types.hpp"
#include "models/bond_parallel.hpp"

namespace dem {

struct WorldImpl;

/// One bond between spheres i < j.
struct Bond {
  SphereIndex i = 0;
  SphereIndex j = 0;
  models::BondState state;
  models::BondGeometry geometry{};
  std::int32_t params = 0;  ///< index into the material-pair bond table
};

/// Forms the bonds of every material pair whose formation time has come (once per pair).
void formBonds(WorldImpl& w);
/// Updates all unbroken bonds and adds their forces/torques to the spheres (serial, bond order).
void computeBondForces(WorldImpl& w);

}  // namespace dem
