#pragma once
/// Velocity Verlet for translation and angular momentum; Richardson quaternion update for
/// clumps (physics.md 5.2 option 1, LAMMPS/LIGGGHTS richardson), gyroscopic term included.
#include "particle_store.hpp"

namespace dem {

/// First half kick + drift: V += dt/2 (F/m + g); X += dt V; L += dt/2 T; q(t+dt); omega(t+dt/2 L);
/// the element spheres of moving bodies follow. Returns false if any moving body's new position
/// is not finite (the step then fails like one that the second half rejects).
/// pendingKick: the previous step's integrateSecondHalf() was not called; its kick (without
/// omega, which this half sets again) and its checks come first, in the same pass, to the same
/// bits: one pass over the bodies instead of two (World::advance).
/// streamRecords: a bed larger than the cache (WorldSettings::prefetchSpheres): the lone spheres'
/// motion records are written with non-temporal stores, which skip reading the old lines (the
/// contact pass reads them back from memory anyway). The same bits either way.
/// bodyCut (threads + 1 entries, or null): thread t takes the chunks of bodies that start in
/// [bodyCut[t], bodyCut[t + 1]), the bodies of the spheres whose forces it adds in the contact
/// pass (PairList::sphereCut); null: the chunks are split evenly. The same bits either way.
bool integrateFirstHalf(BodyStore& b, SphereStore& s, const Vec3& gravity, double dt, int threads, bool pendingKick = false,
                        double maxSpeed = 0.0, bool streamRecords = false, const std::int32_t* bodyCut = nullptr);
/// integrateFirstHalf() for the bodies [k0, k1) on the calling thread (inside a parallel region:
/// the contact pass's threads go on to integrate their own spheres), the lone spheres' forces
/// and torques read from force and torque (indexed by body: the sphere columns when every body
/// is one lone sphere, before they are swapped into the body columns). The same bits.
bool integrateFirstHalfBodies(BodyStore& b, SphereStore& s, const Vec3& gravity, double dt, bool pendingKick, double maxSpeed, bool streamRecords,
                              std::size_t k0, std::size_t k1, const Vec3* force, const Vec3* torque);
/// Second half kick: V += dt/2 (F/m + g); L += dt/2 T; omega from L. Returns false if any
/// moving body has a non-finite velocity or angular momentum or a speed above maxSpeed (m/s).
bool integrateSecondHalf(BodyStore& b, SphereStore& s, const Vec3& gravity, double dt, int threads, double maxSpeed,
                         const std::int32_t* bodyCut = nullptr);
/// The element spheres of body k follow it.
void moveBodySpheres(const BodyStore& b, SphereStore& s, std::size_t k);
/// Element spheres follow their bodies: position, velocity, omega, comOffset.
void updateSpheresFromBodies(const BodyStore& b, SphereStore& s, int threads);
/// omega = R diag(1/I) R^T L.
Vec3 angularVelocityFromMomentum(const Quat& q, const Vec3& inertia, const Vec3& L);
/// Richardson-extrapolated quaternion update over dt at fixed L (physics.md 5.2 step 3).
Quat richardsonUpdate(const Quat& q, const Vec3& inertia, const Vec3& L, double dt);

}  // namespace dem
