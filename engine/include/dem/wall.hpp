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

/// Servo control: the wall moves along `axis` so that (force of the particles on the wall) . axis
/// approaches targetForce. Wall speed along axis = clamp(gain * (F.axis - targetForce), +-maxSpeed).
struct ServoSettings {
  Vec3 axis = Vec3::UnitZ();   ///< unit direction of motion (normalised by the engine)
  double targetForce = 0.0;    ///< (unit: N)
  double gain = 1e-3;          ///< (unit: m/(N s))
  double maxSpeed = 0.1;       ///< (unit: m/s)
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

}  // namespace dem
