#pragma once
// Triangulation of the Bullet shapes walls are made of (private to render/).
#include <vector>

#include "dem/types.hpp"

class btCollisionShape;

namespace dem::render::detail {

/// Appends world-space triangles (3 vertices each) of `shape` at `pose` to `out`.
/// Infinite planes become a square patch of half size `planeHalfSize` (unit: m) centred on the
/// projection of `planeCentre` onto the plane. Returns false for shape types it cannot draw.
bool appendShapeTriangles(const btCollisionShape& shape, const Pose& pose, double planeHalfSize,
                          const Vec3& planeCentre, std::vector<Vec3>& out);

}  // namespace dem::render::detail
