// Walls from Bullet shapes: meshes give one contact per flat patch, containers, moving walls.
#include <catch2/catch.hpp>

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

}  // namespace

TEST_CASE("A sphere sliding across a fine flat mesh feels one contact with the weight", "[engine]") {
  WorldSettings s;
  s.timeStep = 2e-6;
  s.recordContacts = true;
  World w(s);
  const Material m = materialE("seed", 1e8, 0.3, 1100);
  const MaterialId id = w.addMaterial(m);
  InteractionParams ip;
  ip.restitution = 0.2;
  ip.staticFriction = 0.0;
  ip.rollingFriction = 0.0;
  w.setInteraction(id, id, ip);
  StlMesh mesh = flatMesh(40, 0.1);  // 2.5 mm cells, 3200 triangles, sphere of 5 mm radius covers many
  WallDef d;
  d.shape = mesh.shape;
  d.material = id;
  d.name = "mesh";
  w.addWall(d);
  const double R = 0.005;
  const double mg = sphereMass(m.density, R) * 9.81;
  const double eStar = 1.0 / (2.0 * (1.0 - m.poisson * m.poisson) / m.youngsModulus());
  const double delta = std::pow(3.0 * mg / (4.0 * eStar * std::sqrt(R)), 2.0 / 3.0);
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
  const Material m = materialE("seed", 1e8, 0.3, 1100);
  const MaterialId id = w.addMaterial(m);
  WallDef d;
  d.shape = std::make_shared<btBoxShape>(btVector3(0.05, 0.05, 0.05));
  d.inside = true;
  d.material = id;
  d.name = "box";
  w.addWall(d);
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
  InteractionParams ip;
  ip.restitution = 0.6;
  ip.staticFriction = 0.0;
  ip.rollingFriction = 0.0;
  w.setInteraction(id, rigid, ip);
  WallDef d;
  d.shape = std::make_shared<btCylinderShapeZ>(btVector3(0.02, 0.02, 0.05));
  d.inside = true;
  d.material = rigid;
  d.name = "drum";
  w.addWall(d);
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
  const Material m = materialE("seed", 1e8, 0.3, 1100);
  const MaterialId id = w.addMaterial(m);
  const MaterialId rigid = w.addMaterial(rigidMaterial());
  WallDef d;
  d.shape = std::make_shared<btBoxShape>(btVector3(0.02, 0.02, 0.01));
  d.pose = Pose(Eigen::Translation3d(0.0, 0.0, -0.01));
  d.material = rigid;
  d.name = "block";
  w.addWall(d);
  const double R = 0.005;
  const BodyIndex b = w.addSphere(Vec3(0.003, 0.0, R), R, id);
  REQUIRE(w.advance(0.05));
  const double mg = sphereMass(m.density, R) * 9.81;
  const double eStar = m.youngsModulus() / (1.0 - m.poisson * m.poisson);
  const double delta = std::pow(3.0 * mg / (4.0 * eStar * std::sqrt(R)), 2.0 / 3.0);
  CHECK(R - w.view().bodies.position[static_cast<std::size_t>(b)].z() == Approx(delta).epsilon(0.01));
  CHECK(w.wallLoad(0).force.z() == Approx(-mg).epsilon(1e-3));
}

TEST_CASE("A moving floor carries a resting sphere at its speed", "[engine]") {
  WorldSettings s;
  s.timeStep = 2e-6;
  World w(s);
  const Material m = materialE("seed", 1e8, 0.3, 1100);
  const MaterialId id = w.addMaterial(m);
  InteractionParams ip;
  ip.staticFriction = 0.5;
  ip.rollingFriction = 0.05;
  w.setInteraction(id, id, ip);
  WallDef d = planeWall(Vec3::UnitZ(), Vec3::Zero(), id, "belt");
  const double vb = 0.05;
  d.motion = [vb](double t) {
    WallState st;
    st.pose = Pose(Eigen::Translation3d(vb * t, 0.0, 0.0));
    st.velocity = Vec3(vb, 0.0, 0.0);
    return st;
  };
  w.addWall(d);
  const double R = 0.004;
  const BodyIndex b = w.addSphere(Vec3(0, 0, R), R, id);
  REQUIRE(w.advance(0.2));
  // A rolling sphere on a belt accelerating from rest ends up moving with the belt.
  CHECK(w.view().bodies.velocity[static_cast<std::size_t>(b)].x() == Approx(vb).epsilon(0.01));
}
