// Walls are drawn from the very shapes the engine collides against, so what is seen is what
// is simulated. Box extents and cylinder radii include Bullet's collision margin
// (getHalfExtentsWithMargin), as the collision surface does.
#include "wall_mesh.hpp"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletCollision/CollisionShapes/btStridingMeshInterface.h>
#include <BulletCollision/CollisionShapes/btTriangleCallback.h>
#include <BulletCollision/CollisionShapes/btTriangleMeshShape.h>

#include <cmath>
#include <numbers>

namespace dem::render::detail {

namespace {

Vec3 toVec(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

Pose toPose(const btTransform& t) {
  Pose p = Pose::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p.linear()(i, j) = b[i][j];
  p.translation() = toVec(t.getOrigin());
  return p;
}

void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, std::vector<Vec3>& out) {
  out.insert(out.end(), {a, b, c, a, c, d});
}

void appendBox(const Vec3& h, const Pose& pose, std::vector<Vec3>& out) {
  auto v = [&](double sx, double sy, double sz) {
    return Vec3(pose * Vec3(sx * h.x(), sy * h.y(), sz * h.z()));
  };
  quad(v(-1, -1, -1), v(1, -1, -1), v(1, 1, -1), v(-1, 1, -1), out);
  quad(v(-1, -1, 1), v(1, -1, 1), v(1, 1, 1), v(-1, 1, 1), out);
  quad(v(-1, -1, -1), v(1, -1, -1), v(1, -1, 1), v(-1, -1, 1), out);
  quad(v(-1, 1, -1), v(1, 1, -1), v(1, 1, 1), v(-1, 1, 1), out);
  quad(v(-1, -1, -1), v(-1, 1, -1), v(-1, 1, 1), v(-1, -1, 1), out);
  quad(v(1, -1, -1), v(1, 1, -1), v(1, 1, 1), v(1, -1, 1), out);
}

void appendCylinder(const btCylinderShape& cyl, const Pose& pose, std::vector<Vec3>& out) {
  const int axis = cyl.getUpAxis();
  const Vec3 h = toVec(cyl.getHalfExtentsWithMargin());
  const double halfLen = h[axis];
  const double radius = cyl.getRadius();
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  constexpr int cSegments = 64;
  auto point = [&](double ang, double s) {
    Vec3 p = Vec3::Zero();
    p[a1] = radius * std::cos(ang);
    p[a2] = radius * std::sin(ang);
    p[axis] = s * halfLen;
    return Vec3(pose * p);
  };
  Vec3 top = Vec3::Zero(), bottom = Vec3::Zero();
  top[axis] = halfLen;
  bottom[axis] = -halfLen;
  top = pose * top;
  bottom = pose * bottom;
  for (int i = 0; i < cSegments; ++i) {
    const double t0 = 2.0 * std::numbers::pi * i / cSegments;
    const double t1 = 2.0 * std::numbers::pi * (i + 1) / cSegments;
    quad(point(t0, -1), point(t1, -1), point(t1, 1), point(t0, 1), out);
    out.insert(out.end(), {top, point(t0, 1), point(t1, 1)});
    out.insert(out.end(), {bottom, point(t1, -1), point(t0, -1)});
  }
}

void appendSphereShape(double radius, const Pose& pose, std::vector<Vec3>& out) {
  constexpr int cRings = 16, cSegments = 32;
  auto point = [&](int i, int j) {
    const double th = std::numbers::pi * i / cRings, ph = 2.0 * std::numbers::pi * j / cSegments;
    return Vec3(pose * Vec3(radius * std::sin(th) * std::cos(ph),
                            radius * std::sin(th) * std::sin(ph), radius * std::cos(th)));
  };
  for (int i = 0; i < cRings; ++i)
    for (int j = 0; j < cSegments; ++j)
      quad(point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1), out);
}

struct Collector : btInternalTriangleIndexCallback {
  const Pose* pose = nullptr;
  std::vector<Vec3>* out = nullptr;
  void internalProcessTriangleIndex(btVector3* tri, int, int) override {
    for (int k = 0; k < 3; ++k) out->push_back(*pose * toVec(tri[k]));
  }
};

}  // namespace

bool appendShapeTriangles(const btCollisionShape& shape, const Pose& pose, double planeHalfSize,
                          const Vec3& planeCentre, std::vector<Vec3>& out) {
  switch (shape.getShapeType()) {
    case BOX_SHAPE_PROXYTYPE: {
      const auto& box = static_cast<const btBoxShape&>(shape);
      appendBox(toVec(box.getHalfExtentsWithMargin()), pose, out);
      return true;
    }
    case CYLINDER_SHAPE_PROXYTYPE:
      appendCylinder(static_cast<const btCylinderShape&>(shape), pose, out);
      return true;
    case SPHERE_SHAPE_PROXYTYPE:
      appendSphereShape(static_cast<const btSphereShape&>(shape).getRadius(), pose, out);
      return true;
    case STATIC_PLANE_PROXYTYPE: {
      const auto& plane = static_cast<const btStaticPlaneShape&>(shape);
      const Vec3 nLocal = toVec(plane.getPlaneNormal()).normalized();
      const Vec3 n = pose.linear() * nLocal;
      const Vec3 onPlane = pose * (nLocal * plane.getPlaneConstant());
      const Vec3 c = planeCentre - n * n.dot(planeCentre - onPlane);
      const Vec3 helper = std::abs(n.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
      const Vec3 u = n.cross(helper).normalized() * planeHalfSize;
      const Vec3 v = n.cross(u).normalized() * planeHalfSize;
      quad(c - u - v, c + u - v, c + u + v, c - u + v, out);
      return true;
    }
    case TRIANGLE_MESH_SHAPE_PROXYTYPE: {
      const auto& mesh = static_cast<const btTriangleMeshShape&>(shape);
      Collector cb;
      cb.pose = &pose;
      cb.out = &out;
      const btScalar big = BT_LARGE_FLOAT;
      mesh.getMeshInterface()->InternalProcessAllTriangles(&cb, btVector3(-big, -big, -big),
                                                           btVector3(big, big, big));
      return true;
    }
    case COMPOUND_SHAPE_PROXYTYPE: {
      const auto& comp = static_cast<const btCompoundShape&>(shape);
      bool ok = true;
      for (int i = 0; i < comp.getNumChildShapes(); ++i) {
        const Pose child = pose * toPose(comp.getChildTransform(i));
        ok = appendShapeTriangles(*comp.getChildShape(i), child, planeHalfSize, planeCentre, out) && ok;
      }
      return ok;
    }
    default:
      return false;
  }
}

}  // namespace dem::render::detail
