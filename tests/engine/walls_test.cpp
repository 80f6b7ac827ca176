// Walls from Bullet shapes: meshes give one contact per flat patch, containers, moving walls.
#include <btBulletCollisionCommon.h>

#include <catch2/catch.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>

#include "src/contact_cache.hpp"
#include "src/walls.hpp"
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

TEST_CASE("makeTubeMesh refuses a tube it cannot build, naming the argument", "[engine]") {
  CHECK_THROWS_WITH(makeTubeMesh(0.01, 0.0, 0.01, 2), Catch::Contains("segments 2 must be >= 3"));
  CHECK_THROWS_WITH(makeTubeMesh(0.0, 0.0, 0.01, 24), Catch::Contains("radius") && Catch::Contains("must be > 0"));
  CHECK_THROWS_WITH(makeTubeMesh(0.01, 0.01, 0.01, 24), Catch::Contains("z1") && Catch::Contains("must be > z0"));
  CHECK_NOTHROW(makeTubeMesh(0.01, 0.0, 0.01, 3));
}

TEST_CASE("a mesh entry's cached triangles give the same contact features as the BVH query while the sphere moves within the skin",
          "[engine][walls]") {
  // An open 48-gon tube (the shear box's ring) and a flat mesh, both turned and shifted; spheres
  // near their surfaces. The cache is taken at x0 (the rebuild), the features at x1 with
  // |x1 - x0| < skin: they must equal the BVH's to the bit. A stale cache (moved 4 skins) must not.
  const double R = 0.015;
  const StlMesh tube = makeTubeMesh(R, 0.0, 0.006, 48), flat = flatMesh(12, 0.03);
  const double radius = 1.2e-3, reach = 1e-4, skin = 5e-4, mergeCos = std::cos(10.0 * M_PI / 180.0);
  verify::Lcg u{42};
  auto dir = [&] { return Vec3(2 * u() - 1, 2 * u() - 1, 2 * u() - 1).normalized(); };
  int withFeatures = 0, mismatched = 0, staleMismatched = 0, trials = 0;
  for (const StlMesh* mesh : {&tube, &flat}) {
    WallDef def = shapeWall(mesh->shape, 0, "mesh");
    def.pose = Pose(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
    def.pose.translation() = Vec3(0.01, -0.02, 0.005);
    WallData wd = makeWallData(def);
    for (int k = 0; k < 3000; ++k, ++trials) {
      // A point near the surface in the shape frame: on the tube's wall or the flat's plane.
      const double a = 2 * M_PI * u(), z = 0.006 * u();
      const Vec3 onSurface = mesh == &tube ? Vec3(R * std::cos(a), R * std::sin(a), z) : Vec3(0.028 * (u() - 0.5), 0.028 * (u() - 0.5), 0.0);
      const Vec3 x0 = def.pose * (onSurface + (2.0 * u() - 0.5) * radius * dir());
      std::vector<Vec3> cache, stale;
      const int n = meshTriangles(wd, def.pose, x0, (radius + reach + skin) * (1.0 + 1e-9), cache);
      const Vec3 x1 = x0 + 0.999 * skin * u() * dir();
      meshTriangles(wd, def.pose, x1 + 4.0 * skin * dir(), (radius + reach + skin) * (1.0 + 1e-9), stale);
      WallFeature fb[cMaxWallFeatures], fc[cMaxWallFeatures], fs[cMaxWallFeatures];
      const int nb = wallFeatures(wd, x1, radius, reach, mergeCos, fb);
      const int nc = wallFeatures(wd, x1, radius, reach, mergeCos, fc, cache.data(), n);
      const int ns = wallFeatures(wd, x1, radius, reach, mergeCos, fs, stale.data(), static_cast<int>(stale.size() / 3));
      auto same = [](const WallFeature* p, int np, const WallFeature* q, int nq) {
        if (np != nq) return false;
        for (int m = 0; m < np; ++m)
          if (p[m].distance != q[m].distance || p[m].normal != q[m].normal || p[m].feature != q[m].feature) return false;
        return true;
      };
      withFeatures += nb > 0 ? 1 : 0;
      mismatched += same(fb, nb, fc, nc) ? 0 : 1;
      staleMismatched += same(fb, nb, fs, ns) ? 0 : 1;
    }
  }
  INFO(trials << " trials, " << withFeatures << " with contact features");
  CHECK(withFeatures > 2000);
  CHECK(mismatched == 0);
  CHECK(staleMismatched > 100);
}

TEST_CASE("spheres in a moving mesh tube restart from a checkpoint to the same bits", "[engine][walls]") {
  // The mesh entries' candidate triangles are not in the checkpoint: they are derived again from
  // the state at the last rebuild. A restart must give the bits of the uninterrupted run (with
  // the spheres leaning on the tube at the checkpoint; a restart without the triangles fails).
  const double rc = 0.01 * std::cos(M_PI / 24);  // vertices at 10 mm
  const StlMesh tube = makeTubeMesh(rc, 0.0, 0.03, 24);
  auto world = [&] {
    WorldSettings s;
    s.timeStep = 2e-6;
    s.gravity = Vec3(6.0, 0.0, -9.81);  // tilted: the spheres lean on the tube
    World w(s);
    const MaterialId m = w.addMaterial(verify::materialE("glass", 5e7, 0.25, 2500));
    w.setInteraction(m, m, verify::interaction(0.5, 0.4, 0.02));
    w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), m));
    WallDef d = shapeWall(tube.shape, m, "tube");
    d.motion = [](double time) {  // sways along x
      WallState st;
      st.pose.translation() = Vec3(1e-3 * std::sin(40.0 * time), 0.0, 0.0);
      st.velocity = Vec3(40e-3 * std::cos(40.0 * time), 0.0, 0.0);
      return st;
    };
    w.addWall(d);
    for (int k = 0; k < 60; ++k) {  // thrown outwards at the tube
      const Vec3 radial(std::cos(0.7 * k), std::sin(0.7 * k), 0.0);
      w.addSphere(0.007 * radial + Vec3(0.0, 0.0, 0.0015 + 0.0011 * k), 1e-3, m, 0.3 * radial);
    }
    return w;
  };
  const std::string path = (std::filesystem::temp_directory_path() / "seedlab_mesh_tube.ckpt").string();
  World a = world();
  for (int k = 0; k < 50000; ++k) {
    REQUIRE(a.step());
    if (k == 39999) REQUIRE(a.saveCheckpoint(path));
    if (k == 40000) REQUIRE(a.wallLoad(1).force.norm() > 0.0);  // leaning on the tube right after it
  }
  World b = world();
  REQUIRE(b.loadCheckpoint(path));
  REQUIRE(b.steps(10000));
  CHECK(verify::differingWords(verify::stateWords(b), verify::stateWords(a)) == 0.0);
  std::filesystem::remove(path);
}
