#pragma once
/// Arrays and records the engine produces after a step (read after the step, not callbacks).
#include <string>
#include <vector>

#include "dem/types.hpp"

namespace dem {

/// One active contact of the last step (World::contacts(), when WorldSettings::recordContacts).
struct ContactEvent {
  BodyIndex bodyA = -1;           ///< first body (always a particle body)
  BodyIndex bodyB = -1;           ///< second body, or -1 for a wall contact
  WallIndex wall = -1;            ///< wall of a particle-wall contact, else -1
  SphereIndex sphereA = -1;       ///< element sphere of bodyA
  SphereIndex sphereB = -1;       ///< element sphere of bodyB (-1 for walls)
  Vec3 point = Vec3::Zero();      ///< contact point x_c (unit: m)
  Vec3 normal = Vec3::Zero();     ///< unit normal, from B (or the wall) towards A
  double overlap = 0.0;           ///< delta (unit: m)
  double normalForce = 0.0;       ///< F_n on A along `normal`, > 0 repulsive (unit: N)
  Vec3 tangentialForce = Vec3::Zero();  ///< F_t on A (unit: N)
  Vec3 force() const { return normalForce * normal + tangentialForce; }  ///< total force on A (unit: N)
};

/// Energy bookkeeping (unit: J).
struct Energy {
  double translational = 0.0;     ///< sum 1/2 m V^2
  double rotational = 0.0;        ///< sum 1/2 omega . L
  double gravitational = 0.0;     ///< -sum m g . X (zero at the origin)
  double elastic = 0.0;           ///< stored in contact springs (normal Hertz, tangential, rolling)
  double dissipated = 0.0;        ///< cumulative work of contact forces not stored elastically
  double wallWork = 0.0;          ///< cumulative work done by moving walls on the particles
  double kinetic() const { return translational + rotational; }
  double total() const { return kinetic() + gravitational + elastic; }  ///< mechanical energy
};

/// One particle named in a StepError dump.
struct ParticleDump {
  BodyIndex body = -1;
  Vec3 position = Vec3::Zero();         ///< (unit: m)
  Vec3 velocity = Vec3::Zero();         ///< (unit: m/s)
  Vec3 angularVelocity = Vec3::Zero();  ///< (unit: rad/s)
  Vec3 force = Vec3::Zero();            ///< (unit: N)
};

/// Why a step failed (NaN, runaway speed, bad state). The world is left as it was at the failure.
struct StepError {
  std::string message;                  ///< human-readable, names the step, time and particles
  std::vector<ParticleDump> particles;  ///< the offending particles (at most 20)
};

}  // namespace dem
