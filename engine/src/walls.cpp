// Wall geometry. Bullet provides the shapes and, for triangle meshes, the BVH that finds the
// candidate triangles near a sphere; the distances themselves are our own closed forms (Ericson,
// "Real-Time Collision Detection" 5.1.5 for the closest point on a triangle), which is much faster
// than btCollisionWorld::contactPairTest in the hot loop (toolchain.md "Bullet contact queries").
// Mesh contacts are merged by normal: a sphere on a flat mesh of many triangles sees one contact
// per patch (the closest triangle's), whether it touches faces, shared edges or vertices.
#include "walls.hpp"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletCollision/CollisionShapes/btTriangleCallback.h>
#include <BulletCollision/CollisionShapes/btTriangleMesh.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>

#include "contact_cache.hpp"

namespace dem {
namespace {

Vec3 toVec(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
btVector3 toBt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }

/// Closest point on triangle abc to p (Ericson 5.1.5).
Vec3 closestPointTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

struct TriangleCollector : public btTriangleCallback {
  Vec3 centre;        // shape frame
  double reachR = 0;  // radius + reach
  struct Hit { double dist; Vec3 normal; };
  Hit hits[16];
  int count = 0;
  void processTriangle(btVector3* tri, int, int) override { add(toVec(tri[0]), toVec(tri[1]), toVec(tri[2])); }
  void add(const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 q = closestPointTriangle(centre, a, b, c);
    const Vec3 d = centre - q;
    const double dist = d.norm();
    if (dist >= reachR) return;
    Vec3 n;
    if (dist > 1e-14) {
      n = d / dist;
    } else {
      n = (b - a).cross(c - a).normalized();
    }
    // One-sided faces are not assumed: a sphere is pushed away from whichever side it is on.
    if (count < 16) {
      hits[count++] = Hit{dist, n};
    } else {
      int worst = 0;
      for (int k = 1; k < 16; ++k) if (hits[k].dist > hits[worst].dist) worst = k;
      if (dist < hits[worst].dist) hits[worst] = Hit{dist, n};
    }
  }
};

/// Insertion sort by (distance, feature): tiny fixed arrays (std::sort trips -Warray-bounds here).
void sortFeatures(WallFeature* f, int n) {
  for (int a = 1; a < n; ++a) {
    const WallFeature x = f[a];
    int b = a - 1;
    while (b >= 0 && (f[b].distance > x.distance || (f[b].distance == x.distance && f[b].feature > x.feature))) {
      f[b + 1] = f[b];
      --b;
    }
    f[b + 1] = x;
  }
}

/// T * c written out: the sums of Eigen's product in the same order, without the two-row packet
/// that GCC assembles from two scalar stores and reloads at once (a store-forwarding stall on
/// every sphere-wall entry).
inline Vec3 transformPoint(const Pose& T, const Vec3& c) {
  const auto& m = T.matrix();
  return {((m(0, 0) * c.x() + m(0, 1) * c.y()) + m(0, 2) * c.z()) + m(0, 3), ((m(1, 0) * c.x() + m(1, 1) * c.y()) + m(1, 2) * c.z()) + m(1, 3),
          ((m(2, 0) * c.x() + m(2, 1) * c.y()) + m(2, 2) * c.z()) + m(2, 3)};
}

}  // namespace

WallData makeWallData(WallDef def) {
  if (!def.shape) throw std::invalid_argument("addWall: WallDef.shape is null (wall '" + def.name + "')");
  WallData w;
  const int type = def.shape->getShapeType();
  if (type == STATIC_PLANE_PROXYTYPE) {
    const auto* s = static_cast<const btStaticPlaneShape*>(def.shape.get());
    w.kind = WallKind::Plane;
    w.planeNormal = toVec(s->getPlaneNormal()).normalized();
    w.planeConstant = s->getPlaneConstant();
  } else if (type == BOX_SHAPE_PROXYTYPE) {
    const auto* s = static_cast<const btBoxShape*>(def.shape.get());
    w.kind = WallKind::Box;
    w.halfExtents = toVec(s->getHalfExtentsWithMargin());
  } else if (type == CYLINDER_SHAPE_PROXYTYPE) {
    const auto* s = static_cast<const btCylinderShape*>(def.shape.get());
    if (s->getUpAxis() != 2) throw std::invalid_argument("addWall: cylinder walls must be btCylinderShapeZ (wall '" + def.name + "')");
    w.kind = WallKind::Cylinder;
    w.halfExtents = toVec(s->getHalfExtentsWithMargin());
  } else if (type == TRIANGLE_MESH_SHAPE_PROXYTYPE) {
    w.kind = WallKind::Mesh;
    w.mesh = static_cast<const btBvhTriangleMeshShape*>(def.shape.get());
  } else {
    throw std::invalid_argument("addWall: unsupported Bullet shape type " + std::to_string(type) + " (wall '" + def.name +
                                "'); use btStaticPlaneShape, btBoxShape, btCylinderShapeZ or btBvhTriangleMeshShape");
  }
  if (def.inside && w.kind != WallKind::Box && w.kind != WallKind::Cylinder)
    throw std::invalid_argument("addWall: inside = true needs a box or cylinder shape (wall '" + def.name + "')");
  w.state.pose = def.pose;
  w.refresh();
  w.poseAtBuild = def.pose;
  w.def = std::move(def);
  return w;
}

int wallFeatures(const WallData& w, const Vec3& centre, double radius, double reach, double mergeCos, WallFeature* out,
                 const Vec3* triangles, int count) {
  const Pose& pose = w.state.pose;
  const Mat3 rot = pose.linear();
  const Vec3 p = transformPoint(w.poseInverse, centre);  // shape frame
  const double lim = radius + reach;
  int n = 0;
  auto emit = [&](const Vec3& localNormal, double dist, int feature) {
    if (dist >= lim || n >= cMaxWallFeatures) return;
    out[n++] = WallFeature{rot * localNormal, dist, feature};
  };
  switch (w.kind) {
    case WallKind::Plane: {
      emit(w.planeNormal, w.planeNormal.dot(p) - w.planeConstant, 0);
      break;
    }
    case WallKind::Box: {
      const Vec3& h = w.halfExtents;
      if (w.def.inside) {
        WallFeature tmp[6];
        int m = 0;
        for (int k = 0; k < 3; ++k) {
          const double up = h[k] - p[k], dn = h[k] + p[k];
          Vec3 e = Vec3::Zero();
          if (up < lim) { e[k] = -1.0; tmp[m++] = WallFeature{e, up, 2 * k}; }
          if (dn < lim) { e.setZero(); e[k] = 1.0; tmp[m++] = WallFeature{e, dn, 2 * k + 1}; }
        }
        sortFeatures(tmp, m);
        for (int k = 0; k < m; ++k) emit(tmp[k].normal, tmp[k].distance, tmp[k].feature);
      } else {
        const Vec3 q = p.cwiseMax(-h).cwiseMin(h);
        const Vec3 d = p - q;
        const double dist = d.norm();
        if (dist > 0.0) {
          emit(d / dist, dist, 0);
        } else {
          int best = 0;
          double bestGap = h[0] - std::abs(p[0]);
          for (int k = 1; k < 3; ++k) {
            const double g = h[k] - std::abs(p[k]);
            if (g < bestGap) { bestGap = g; best = k; }
          }
          Vec3 e = Vec3::Zero();
          e[best] = p[best] >= 0.0 ? 1.0 : -1.0;
          emit(e, -bestGap, 0);
        }
      }
      break;
    }
    case WallKind::Cylinder: {
      const double r = w.halfExtents.x(), hh = w.halfExtents.z();
      const double rho = std::hypot(p.x(), p.y());
      const Vec3 radial = rho > 0.0 ? Vec3(p.x() / rho, p.y() / rho, 0.0) : Vec3(Vec3::UnitX());
      if (w.def.inside) {
        WallFeature tmp[3] = {{-radial, r - rho, 0}, {-Vec3::UnitZ(), hh - p.z(), 1}, {Vec3::UnitZ(), hh + p.z(), 2}};
        sortFeatures(tmp, 3);
        for (auto& f : tmp) emit(f.normal, f.distance, f.feature);
      } else {
        const double qr = std::min(rho, r);
        const double qz = std::clamp(p.z(), -hh, hh);
        const Vec3 q(radial.x() * qr, radial.y() * qr, qz);
        const Vec3 d = p - q;
        const double dist = d.norm();
        if (dist > 0.0) {
          emit(d / dist, dist, 0);
        } else {
          const double gr = r - rho, gz = hh - std::abs(p.z());
          if (gr < gz) emit(radial, -gr, 0);
          else emit(Vec3(0, 0, p.z() >= 0 ? 1.0 : -1.0), -gz, 0);
        }
      }
      break;
    }
    case WallKind::Mesh: {
      TriangleCollector cb;
      cb.centre = p;
      cb.reachR = lim;
      if (count >= 0) {
        for (int t = 0; t < count; ++t) cb.add(triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]);
      } else {
        const btVector3 lo = toBt(p - Vec3::Constant(lim)), hi = toBt(p + Vec3::Constant(lim));
        w.mesh->processAllTriangles(&cb, lo, hi);
      }
      // Sorted, so the features do not depend on the order in which the triangles came.
      std::sort(cb.hits, cb.hits + cb.count, [](const auto& a, const auto& b) {
        if (a.dist != b.dist) return a.dist < b.dist;
        if (a.normal.x() != b.normal.x()) return a.normal.x() < b.normal.x();
        if (a.normal.y() != b.normal.y()) return a.normal.y() < b.normal.y();
        return a.normal.z() < b.normal.z();
      });
      Vec3 kept[cMaxWallFeatures];
      int nk = 0;
      for (int k = 0; k < cb.count && nk < cMaxWallFeatures; ++k) {
        bool merged = false;
        for (int m = 0; m < nk; ++m) if (kept[m].dot(cb.hits[k].normal) >= mergeCos) { merged = true; break; }
        if (merged) continue;
        kept[nk++] = cb.hits[k].normal;
        emit(cb.hits[k].normal, cb.hits[k].dist, -2);
      }
      break;
    }
  }
  return n;
}

int meshTriangles(const WallData& w, const Pose& pose, const Vec3& x, double limit, std::vector<Vec3>& out) {
  struct Near : public btTriangleCallback {
    Vec3 p;
    double limit = 0.0;
    std::vector<Vec3>* out = nullptr;
    int count = 0;
    void processTriangle(btVector3* tri, int, int) override {
      const Vec3 a = toVec(tri[0]), b = toVec(tri[1]), c = toVec(tri[2]);
      if (!((p - closestPointTriangle(p, a, b, c)).norm() < limit)) return;
      out->push_back(a), out->push_back(b), out->push_back(c);
      ++count;
    }
  } cb;
  cb.p = transformPoint(pose.inverse(), x);
  cb.limit = limit;
  cb.out = &out;
  w.mesh->processAllTriangles(&cb, toBt(cb.p - Vec3::Constant(limit)), toBt(cb.p + Vec3::Constant(limit)));
  return cb.count;
}

double wallGap(const WallData& w, const Vec3& centre, double radius, double reach) {
  if (w.kind == WallKind::Mesh) {
    TriangleCollector cb;
    const Vec3 p = transformPoint(w.poseInverse, centre);
    cb.centre = p;
    cb.reachR = radius + reach;
    const double lim = radius + reach;
    w.mesh->processAllTriangles(&cb, toBt(p - Vec3::Constant(lim)), toBt(p + Vec3::Constant(lim)));
    return cb.count > 0 ? -1.0 : 1e300;
  }
  WallFeature f[cMaxWallFeatures];
  const int n = wallFeatures(w, centre, radius, reach, 1.0, f);
  double best = 1e300;
  for (int k = 0; k < n; ++k) best = std::min(best, f[k].distance - radius);
  return best;
}

std::string servoSettingsError(const ServoSettings& s) {
  if (!(s.axis.norm() > 0.0)) return "axis must be non-zero";
  if (!std::isfinite(s.targetForce)) return "targetForce must be finite";
  switch (s.mode) {
    case ServoMode::Velocity:
      if (!(s.gain > 0.0) || !(s.maxSpeed > 0.0)) return "gain and maxSpeed must be > 0 (mode Velocity)";
      break;
    case ServoMode::DeadWeight:
      if (!(s.mass > 0.0) || !std::isfinite(s.mass)) return "mass must be > 0 (mode DeadWeight)";
      break;
  }
  return {};
}

void advanceServo(WallData& w, double dt) {
  if (!w.servo) return;
  const ServoSettings& s = *w.servo;
  const double err = w.load.force.dot(s.axis) - s.targetForce;
  double v = 0.0;
  switch (s.mode) {
    case ServoMode::Velocity:
      v = std::clamp(s.gain * err, -s.maxSpeed, s.maxSpeed);
      break;
    case ServoMode::DeadWeight:
      // Free along the axis: m v' = F.axis - W; the pose follows with the new velocity
      // (symplectic Euler, the leapfrog of the particles' half steps).
      v = w.state.velocity.dot(s.axis) + dt * err / s.mass;
      break;
  }
  w.state.velocity = v * s.axis;
  w.state.pose.translation() += w.state.velocity * dt;
}

StlMesh makeTriangleMesh(const std::vector<Vec3>& vertices, const std::vector<std::array<int, 3>>& triangles) {
  StlMesh m;
  m.triangles = std::make_shared<btTriangleMesh>(true, false);
  for (const auto& t : triangles) {
    m.triangles->addTriangle(toBt(vertices.at(static_cast<std::size_t>(t[0]))), toBt(vertices.at(static_cast<std::size_t>(t[1]))),
                             toBt(vertices.at(static_cast<std::size_t>(t[2]))), false);
  }
  m.triangleCount = triangles.size();
  auto tri = m.triangles;
  // The shape holds a raw pointer to the mesh; the deleter keeps the mesh alive with the shape.
  m.shape = std::shared_ptr<btCollisionShape>(new btBvhTriangleMeshShape(tri.get(), true, true),
                                              [tri](btCollisionShape* s) { delete s; });
  return m;
}

StlMesh makeTubeMesh(double r, double z0, double z1, int segments) {
  if (segments < 3) throw std::invalid_argument("makeTubeMesh: segments " + std::to_string(segments) + " must be >= 3");
  if (!(r > 0.0)) throw std::invalid_argument("makeTubeMesh: radius " + std::to_string(r) + " m must be > 0");
  if (!(z1 > z0)) throw std::invalid_argument("makeTubeMesh: z1 " + std::to_string(z1) + " m must be > z0 " + std::to_string(z0) + " m");
  const double rv = r / std::cos(std::numbers::pi / segments);
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  for (int k = 0; k < segments; ++k) {
    const double a = 2 * std::numbers::pi * (k + 0.5) / segments;
    v.emplace_back(rv * std::cos(a), rv * std::sin(a), z0);
    v.emplace_back(rv * std::cos(a), rv * std::sin(a), z1);
  }
  for (int k = 0; k < segments; ++k) {
    const int a = 2 * k, b = 2 * ((k + 1) % segments);
    t.push_back({a, b, a + 1});
    t.push_back({b, b + 1, a + 1});
  }
  return makeTriangleMesh(v, t);
}

std::expected<StlMesh, std::string> loadStlMesh(const std::string& path, double scale) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return std::unexpected("loadStlMesh: cannot open '" + path + "'");
  std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::vector<Vec3> verts;
  std::vector<std::array<int, 3>> tris;
  auto addTri = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const int base = static_cast<int>(verts.size());
    verts.push_back(a * scale);
    verts.push_back(b * scale);
    verts.push_back(c * scale);
    tris.push_back({base, base + 1, base + 2});
  };
  bool binary = false;
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    if (84 + static_cast<std::size_t>(n) * 50 == data.size()) binary = true;
  }
  if (binary) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    for (std::uint32_t t = 0; t < n; ++t) {
      const char* rec = data.data() + 84 + static_cast<std::size_t>(t) * 50;
      float v[12];
      std::memcpy(v, rec, sizeof v);
      addTri(Vec3(v[3], v[4], v[5]), Vec3(v[6], v[7], v[8]), Vec3(v[9], v[10], v[11]));
    }
  } else {
    std::istringstream in(data);
    std::string tok;
    std::vector<Vec3> pending;
    while (in >> tok) {
      if (tok == "vertex") {
        double x, y, z;
        if (!(in >> x >> y >> z)) return std::unexpected("loadStlMesh: bad vertex line in '" + path + "'");
        pending.emplace_back(x, y, z);
        if (pending.size() == 3) { addTri(pending[0], pending[1], pending[2]); pending.clear(); }
      }
    }
  }
  if (tris.empty()) return std::unexpected("loadStlMesh: no triangles in '" + path + "'");
  return makeTriangleMesh(verts, tris);
}

void triangulateWall(const WallData& w, double planeSize, std::vector<Vec3>& vertices, std::vector<std::array<int, 3>>& triangles) {
  const Pose& pose = w.state.pose;
  const int base = static_cast<int>(vertices.size());
  auto quad = [&](const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const int o = static_cast<int>(vertices.size());
    for (const Vec3* v : {&a, &b, &c, &d}) vertices.push_back(pose * *v);
    triangles.push_back({o, o + 1, o + 2});
    triangles.push_back({o, o + 2, o + 3});
  };
  switch (w.kind) {
    case WallKind::Plane: {
      const Vec3 n = w.planeNormal;
      const Vec3 c = n * w.planeConstant;
      const Vec3 t1 = n.unitOrthogonal() * (0.5 * planeSize), t2 = n.cross(t1);
      quad(c - t1 - t2, c + t1 - t2, c + t1 + t2, c - t1 + t2);
      break;
    }
    case WallKind::Box: {
      const Vec3 h = w.halfExtents;
      for (int k = 0; k < 3; ++k) {
        for (double s : {-1.0, 1.0}) {
          Vec3 e = Vec3::Zero(), u = Vec3::Zero(), v = Vec3::Zero();
          e[k] = s * h[k];
          u[(k + 1) % 3] = h[(k + 1) % 3];
          v[(k + 2) % 3] = h[(k + 2) % 3];
          quad(e - u - v, e + u - v, e + u + v, e - u + v);
        }
      }
      break;
    }
    case WallKind::Cylinder: {
      const double r = w.halfExtents.x(), hh = w.halfExtents.z();
      const int seg = 48;
      for (int k = 0; k < seg; ++k) {
        const double a0 = 2 * M_PI * k / seg, a1 = 2 * M_PI * (k + 1) / seg;
        const Vec3 p0(r * std::cos(a0), r * std::sin(a0), 0), p1(r * std::cos(a1), r * std::sin(a1), 0);
        const Vec3 dz(0, 0, hh);
        quad(p0 - dz, p1 - dz, p1 + dz, p0 + dz);
      }
      break;
    }
    case WallKind::Mesh: {
      struct Collect : public btTriangleCallback {
        std::vector<Vec3>* v; std::vector<std::array<int, 3>>* t; const Pose* pose;
        void processTriangle(btVector3* tri, int, int) override {
          const int o = static_cast<int>(v->size());
          for (int k = 0; k < 3; ++k) v->push_back(*pose * toVec(tri[k]));
          t->push_back({o, o + 1, o + 2});
        }
      } cb;
      cb.v = &vertices; cb.t = &triangles; cb.pose = &pose;
      w.mesh->processAllTriangles(&cb, btVector3(-1e30, -1e30, -1e30), btVector3(1e30, 1e30, 1e30));
      break;
    }
  }
  (void)base;
}

}  // namespace dem
