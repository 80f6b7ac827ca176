#pragma once
/// Wall store: Bullet shapes as geometry, their kinematics and load cells.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dem/wall.hpp"
#include "dem/world_view.hpp"

class btBvhTriangleMeshShape;

namespace dem {

enum class WallKind { Plane, Box, Cylinder, Mesh };

/// One wall with its shape parameters extracted from Bullet once.
struct WallData {
  WallDef def;
  WallKind kind = WallKind::Plane;
  WallState state;                 ///< now
  Pose poseInverse = Pose::Identity();  ///< state.pose.inverse(), refreshed with the state
  void refresh() { poseInverse = state.pose.inverse(); }
  Pose poseAtBuild = Pose::Identity();  ///< pose at the last neighbour rebuild
  std::optional<ServoSettings> servo;
  WallLoad load;                   ///< particles on the wall, last step
  // Shape parameters in the shape frame.
  Vec3 planeNormal = Vec3::UnitZ();
  double planeConstant = 0.0;
  Vec3 halfExtents = Vec3::Zero();  ///< box half extents; cylinder (r, r, half height)
  const btBvhTriangleMeshShape* mesh = nullptr;
};

/// One contact feature of a sphere against a wall.
struct WallFeature {
  Vec3 normal;            ///< unit, from the wall towards the sphere centre (world)
  double distance = 0.0;  ///< centre-to-surface distance along normal (unit: m); overlap = R - distance
  std::int32_t feature = 0;  ///< face id; -2 = mesh patch (matched by normal)
};

/// Extracts the shape kind and parameters; throws std::invalid_argument for unsupported shapes.
WallData makeWallData(WallDef def);

/// Signed gap estimate (distance from the sphere centre to the nearest wall surface minus the
/// radius) used by the broad phase; for meshes: -1 if any triangle's AABB is within reach.
double wallGap(const WallData& w, const Vec3& centre, double radius, double reach);

/// Contact features of a sphere (centre, radius) with the wall at its current pose: all features
/// with distance < radius + reach, at most cMaxWallFeatures, closest first. Mesh triangles whose
/// normals lie within mergeCos of a closer contact's normal are merged into it (one contact per
/// flat patch, edges and vertices included). Returns the number written.
/// triangles, count >= 0: for a mesh wall, `count` candidate triangles (three shape-frame vertices
/// each) that hold every triangle within radius + reach of the centre (meshTriangles()); the BVH
/// is not walked then. count < 0: the BVH finds them.
int wallFeatures(const WallData& w, const Vec3& centre, double radius, double reach, double mergeCos,
                 WallFeature* out, const Vec3* triangles = nullptr, int count = -1);

/// The triangles of mesh wall w (at pose `pose`) within `limit` of the point x (world), appended
/// to `out` as three shape-frame vertices each, in the BVH's order; returns how many. A sphere
/// within `limit - radius - reach` of x finds all its contact triangles among them.
int meshTriangles(const WallData& w, const Pose& pose, const Vec3& x, double limit, std::vector<Vec3>& out);

/// Velocity of the wall material point at x (world) (unit: m/s).
/// v + omega x (x - origin), written out in Eigen's order (the same bits): GCC built the cross
/// product from scalar stores and reloaded it as a two-row packet, a store-forwarding stall on
/// every sphere-wall contact.
inline Vec3 wallPointVelocity(const WallState& s, const Vec3& x) {
  const Vec3& w = s.angularVelocity;
  const Vec3& o = s.pose.translation();
  const double rx = x.x() - o.x(), ry = x.y() - o.y(), rz = x.z() - o.z();
  return {s.velocity.x() + (w.y() * rz - w.z() * ry), s.velocity.y() + (w.z() * rx - w.x() * rz), s.velocity.z() + (w.x() * ry - w.y() * rx)};
}

/// Empty if the servo settings are usable, else what is wrong with them (names the field).
std::string servoSettingsError(const ServoSettings& s);

/// Moves a servo wall over one step dt by its ServoSettings::mode, from w.load (the particle
/// force of the last force pass); sets w.state.velocity and the pose translation.
void advanceServo(WallData& w, double dt);

/// Triangulates a wall for output (planes as a square of side `planeSize` around the pose origin).
void triangulateWall(const WallData& w, double planeSize, std::vector<Vec3>& vertices,
                     std::vector<std::array<int, 3>>& triangles);

}  // namespace dem
