#pragma once
/// Read-only snapshot of the engine state for observers (renderer, instruments, output).
/// The engine fills it; observers never include engine/src headers and never mutate the world.
/// Spans stay valid until the next World::step() or any call that adds/removes particles.
#include <span>
#include <string_view>

#include "dem/types.hpp"

class btCollisionShape;

namespace dem {

/// Element spheres in struct-of-arrays form. Every array has `count` entries.
struct SphereView {
  std::span<const Vec3> position;      ///< world position of the sphere centre (unit: m)
  std::span<const double> radius;      ///< (unit: m)
  std::span<const BodyIndex> body;     ///< rigid body the sphere belongs to
  std::span<const MaterialId> material;
  std::size_t size() const { return radius.size(); }
};

/// Rigid bodies (a lone sphere is a body with one element). Every array has `count` entries.
struct BodyView {
  std::span<const Vec3> position;         ///< centre of mass (unit: m)
  std::span<const Quat> orientation;      ///< body frame -> world frame
  std::span<const Vec3> velocity;         ///< (unit: m/s)
  std::span<const Vec3> angularVelocity;  ///< world frame (unit: rad/s)
  std::span<const double> mass;           ///< (unit: kg)
  std::span<const std::uint8_t> fixed;    ///< 1 = frozen (does not move)
  std::size_t size() const { return mass.size(); }
};

/// One wall: the same Bullet shape the engine collides against, at its current pose.
struct WallView {
  const btCollisionShape* shape = nullptr;  ///< box, cylinder, static plane or triangle mesh
  Pose pose = Pose::Identity();             ///< shape frame -> world frame, now
  MaterialId material = 0;
  std::string_view name;                    ///< e.g. "floor", "upper_ring"
  bool visible = true;                      ///< rigs may hide walls (e.g. an enclosing lid)
};

struct WorldView {
  double time = 0.0;                        ///< simulated time (unit: s)
  SphereView spheres;
  BodyView bodies;
  std::span<const WallView> walls;
};

}  // namespace dem
