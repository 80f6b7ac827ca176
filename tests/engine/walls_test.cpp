// Walls from Bullet shapes: meshes give one contact per flat patch, containers, moving walls.
#include <btBulletCollisionCommon.h>

#include <catch2/catch.hpp>

#include <memory>
#include <string>
#include <utility>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

/// Flat square mesh in z = 0 of n x n cells (2 n^2 triangles), side L.
StlMesh flatMesh(int n, double L) {
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.emplace_back(-0.5 * L + L * i / n, -0.5 * L + L * j / n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      t.push_back({a, b, d});
      t.push_back({a, d, c});
    }
  return makeTriangleMesh(v, t);
}

/// A wall of `shape` (material m); `inside` confines the particles inside a box or cylinder.
WallDef shapeWall(std::shared_ptr<btCollisionShape> shape, MaterialId m, const std::string& name, bool inside = false) {
  WallDef d;
  d.shape = std::move(shape);
  d.inside = inside;
  d.material = m;
  d.name = name;
  return d;
}

}  // namespace

TEST_CASE("A sphere sliding across a fine flat mesh feels one contact with the weight", "[engine]") {
  WorldSettings s;
  s.timeStep = 2e-6;
  s.recordContacts = true;
  World w(s);
  const Material m = seedMaterial();
  const MaterialId id = w.addMaterial(m);
  w.setInteraction(id, id, interaction(0.2, 0.0));
  StlMesh mesh = flatMesh(40, 0.1);  // 2.5 mm cells, 3200 triangles, sphere of 5 mm radius covers many
  w.addWall(shapeWall(mesh.shape, id, "mesh"));
  const double R = 0.005;
  const double mg = sphereMass(m.density, R) * 9.81;
  const double delta = hertzOverlap(mg, eStarOf(m, m), R);
  // Start on a vertex of the mesh, sliding diagonally over faces, edges and vertices.
  w.addSphere(Vec3(0.0, 0.0, R - delta), R, id, Vec3(0.3, 0.17, 0.0));
  REQUIRE(w.advance(0.01));  // let the small initial bounce decay
  double fMin = 1e300, fMax = 0.0;
  for (int k = 0; k < 20000; ++k) {
    REQUIRE(w.step());
    REQUIRE(w.contacts().size() == 1);
    const double f = -w.wallLoad(0).force.z();  // the sphere pushes the wall down
    fMin = std::min(fMin, f);
    fMax = std::max(fMax, f);
  }
  CHECK(fMin == Approx(mg).epsilon(0.02));
  CHECK(fMax == Approx(mg).epsilon(0.02));
}

TEST_CASE("A sphere in the corner of an inside box touches three faces, and the load is its weight", "[engine]") {
  WorldSettings s;
  s.timeStep = 2e-6;
  s.recordContacts = true;
  s.gravity = Vec3(-3.0, -3.0, -9.0);
  World w(s);
  const Material m = seedMaterial();
  const MaterialId id = w.addMaterial(m);
  w.addWall(shapeWall(std::make_shared<btBoxShape>(btVector3(0.05, 0.05, 0.05)), id, "box", true));
  const double R = 0.004;
  const double mass = sphereMass(m.density, R);
  w.addSphere(Vec3(-0.05 + R, -0.05 + R, -0.05 + R), R, id);
  REQUIRE(w.advance(0.05));
  CHECK(w.contacts().size() == 3);
  const Vec3 load = w.wallLoad(0).force;
  CHECK((load - mass * s.gravity).norm() < 1e-3 * mass * s.gravity.norm());
}

TEST_CASE("A sphere bounces off the inside of a cylinder with the set restitution", "[engine]") {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = 1e-7;
  World w(s);
  const Material m = materialE("Al oxide", 3.8e11, 0.23, 4000);
  const MaterialId id = w.addMaterial(m);
  const MaterialId rigid = w.addMaterial(rigidMaterial());
  w.setInteraction(id, rigid, interaction(0.6, 0.0));
  w.addWall(shapeWall(std::make_shared<btCylinderShapeZ>(btVector3(0.02, 0.02, 0.05)), rigid, "drum", true));
  const Vec3 dir = Vec3(1.0, 1.0, 0.0).normalized();
  const BodyIndex b = w.addSphere(dir * 0.0175, 2.5e-3, id, 3.9 * dir);
  REQUIRE(w.advance(2e-4));
  const Vec3 v = w.view().bodies.velocity[static_cast<std::size_t>(b)];
  CHECK(v.dot(dir) == Approx(-0.6 * 3.9).epsilon(0.01));
  CHECK((v - v.dot(dir) * dir).norm() < 1e-6);
}

TEST_CASE("A sphere rests on top of a solid box at the Hertz overlap", "[engine]") {
  WorldSettings s;
  s.timeStep = 2e-6;
  World w(s);
  const Material m = seedMaterial();
  const MaterialId id = w.addMaterial(m);
  const MaterialId rigid = w.addMaterial(rigidMaterial());
  WallDef d = shapeWall(std::make_shared<btBoxShape>(btVector3(0.02, 0.02, 0.01)), rigid, "block");
  d.pose = Pose(Eigen::Translation3d(0.0, 0.0, -0.01));
  w.addWall(d);
  const double R = 0.005;
  const BodyIndex b = w.addSphere(Vec3(0.003, 0.0, R), R, id);
  REQUIRE(w.advance(0.05));
  const double mg = sphereMass(m.density, R) * 9.81;
  const double delta = hertzOverlap(mg, eStarOf(m, rigidMaterial()), R);
  CHECK(R - w.view().bodies.position[static_cast<std::size_t>(b)].z() == Approx(delta).epsilon(0.01));
  CHECK(w.wallLoad(0).force.z() == Approx(-mg).epsilon(1e-3));
}

// A moving floor carries a resting sphere at its speed: covered by verify case wall_moving.
