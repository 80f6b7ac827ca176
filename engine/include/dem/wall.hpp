#pragma once
/// Walls: Bullet collision shapes as apparatus geometry, with prescribed or servo kinematics.
#include <expected>
#include <functional>
#include <memory>
#include <array>
#include <string>
#include <vector>

#include "dem/types.hpp"

class btCollisionShape;
class btTriangleMesh;

namespace dem {

/// How a wall moves.
enum class WallMotionKind {
  Fixed,       ///< stays at its pose
  Prescribed,  ///< pose and velocities from a function of time
  Servo        ///< moves along an axis to hold a force (ServoSettings)
};

/// Kinematic state of a wall at one time.
struct WallState {
  Pose pose = Pose::Identity();           ///< shape frame -> world frame
  Vec3 velocity = Vec3::Zero();           ///< velocity of pose.translation() (unit: m/s)
  Vec3 angularVelocity = Vec3::Zero();    ///< about pose.translation(), world frame (unit: rad/s)
};

/// How a servo wall answers the particle force (ServoSettings::mode).
enum class ServoMode {
  /// Displacement servo: wall speed along axis = clamp(gain * (F.axis - targetForce), +-maxSpeed).
  Velocity,
  /// Dead weight: the wall is a free rigid body of `mass` moving along `axis` only, loaded by the
  /// constant force -targetForce * axis (a lever and weights, as in the ZJ direct shear box)
  /// and by the particle force: mass * x'' = F.axis - targetForce (symplectic Euler each step,
  /// from the load of the previous force pass). targetForce is the whole dead load (the wall's
  /// own weight included: gravity is not applied to the wall separately); gain and maxSpeed are
  /// not used. The velocity the wall has when the mode is set (e.g. from a Velocity servo) is kept.
  DeadWeight
};

/// Servo control: the wall moves along `axis` so that (force of the particles on the wall) . axis
/// approaches targetForce, by the law of `mode`.
struct ServoSettings {
  ServoMode mode = ServoMode::Velocity;
  Vec3 axis = Vec3::UnitZ();   ///< unit direction of motion (normalised by the engine)
  double targetForce = 0.0;    ///< (unit: N)
  double gain = 1e-3;          ///< Velocity only (unit: m/(N s)), > 0
  double maxSpeed = 0.1;       ///< Velocity only (unit: m/s), > 0
  double mass = 0.0;           ///< DeadWeight only: the wall's inertia along axis (unit: kg), > 0
};

/// Definition of one wall.
struct WallDef {
  /// btStaticPlaneShape, btBoxShape, btCylinderShapeZ or btBvhTriangleMeshShape (see loadStlMesh).
  std::shared_ptr<btCollisionShape> shape;
  Pose pose = Pose::Identity();              ///< initial pose, shape frame -> world frame
  MaterialId material = 0;
  std::string name;                          ///< e.g. "floor"
  bool visible = true;                       ///< rigs may hide walls from the renderer
  bool inside = false;                       ///< box/cylinder only: particles are confined INSIDE the solid (a container)
  std::function<WallState(double t)> motion; ///< empty = fixed at pose; t in s
};

/// Force and torque that the particles exert on a wall (its load cell).
struct WallLoad {
  Vec3 force = Vec3::Zero();   ///< (unit: N)
  Vec3 torque = Vec3::Zero();  ///< about the wall's current pose origin (unit: N m)
};

/// A triangle mesh loaded from an STL file (ASCII or binary), ready to be a wall shape.
struct StlMesh {
  std::shared_ptr<btTriangleMesh> triangles;  ///< keeps the vertex data alive
  std::shared_ptr<btCollisionShape> shape;    ///< btBvhTriangleMeshShape over `triangles`
  std::size_t triangleCount = 0;
};

/// Loads an STL file; `scale` converts file units to m (e.g. 1e-3 for mm). Errors name the file.
std::expected<StlMesh, std::string> loadStlMesh(const std::string& path, double scale = 1.0);

/// Builds a BVH triangle-mesh shape from vertices (unit: m) and index triples.
StlMesh makeTriangleMesh(const std::vector<Vec3>& vertices, const std::vector<std::array<int, 3>>& triangles);

/// An open tube of `segments` flat faces about the z axis, z in [z0, z1], inscribed radius r
/// (unit: m): the direct shear box's rings.
StlMesh makeTubeMesh(double r, double z0, double z1, int segments);

}  // namespace dem
