#pragma once
/// Contact forces: the contact law over every neighbour pair and wall candidate, then the
/// deterministic accumulation onto spheres and bodies.
#include <cstddef>

namespace dem {

struct WorldImpl;

/// Evaluates all contacts at the current positions/velocities and fills sphere and body forces,
/// wall loads and (optionally) the contact event list. Bit-identical for any thread count: with
/// one thread forces are scattered in pair order; with more, each range adds to the spheres it
/// owns, and the boundary spheres' results (slots, then held results) are added in the same order.
void computeContactForces(WorldImpl& w);

/// The next step's first half (the pending kick, then kick and drift), run by the contact pass's
/// threads on their own spheres as soon as each sphere's forces are complete, instead of in a
/// pass of its own after the step (World::steps()). Only for a bed of lone spheres whose pair
/// list is cut into one range per thread, without bonds, drag, kinematic bodies, merged
/// contacts or recorded events (World::stepOnce() and computeContactForces() check); done says
/// whether the pass did it.
struct FusedDrift {
  double maxSpeed = 0.0;  ///< (unit: m/s) integrateFirstHalf()'s check
  bool done = false;      ///< out: the spheres were moved
  bool placed = true;     ///< out: integrateFirstHalf()'s result
  double maxMoved2 = 0.0; ///< out: the largest squared displacement since the last rebuild (unit: m^2)
};
/// computeContactForces(), then the drift if drift is not null and the pass can do it.
void computeContactForces(WorldImpl& w, FusedDrift* drift);
/// The largest squared distance between x and x0 over the spheres [k0, k1) (3 doubles each): the
/// rebuild test's displacement since the last build, as one vector loop.
double largestMove2(const double* x, const double* x0, std::size_t k0, std::size_t k1);
/// Body force/torque from the sphere sums: F = sum F_s, T = sum (x_s - X) x F_s + T_s.
void accumulateBodyForces(WorldImpl& w);
/// Recomputes the live and moving sets (WorldImpl::liveSpheres) if they are stale, and zeroes the
/// forces of the spheres and bodies that drop out. Live: spheres of moving bodies and every
/// sphere of a pair, wall entry or bond; moving: spheres of non-fixed and kinematic bodies.
void updateLiveSets(WorldImpl& w);

}  // namespace dem
