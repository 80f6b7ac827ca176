#pragma once
/// Contact forces: the contact law over every neighbour pair and wall candidate, then the
/// deterministic accumulation onto spheres and bodies.
namespace dem {

struct WorldImpl;

/// Evaluates all contacts at the current positions/velocities and fills sphere and body forces,
/// wall loads and (optionally) the contact event list. Bit-identical for any thread count: with
/// one thread forces are scattered in pair order; with more, per-pair results are gathered per
/// sphere in the same order.
void computeContactForces(WorldImpl& w);
/// Body force/torque from the sphere sums: F = sum F_s, T = sum (x_s - X) x F_s + T_s.
void accumulateBodyForces(WorldImpl& w);
/// Recomputes the live and moving sets (WorldImpl::liveSpheres) if they are stale, and zeroes the
/// forces of the spheres and bodies that drop out. Live: spheres of moving bodies and every
/// sphere of a pair, wall entry or bond; moving: spheres of non-fixed and kinematic bodies.
void updateLiveSets(WorldImpl& w);

}  // namespace dem
