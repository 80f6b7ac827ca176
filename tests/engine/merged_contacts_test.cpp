// MultiContact::Merge (physics.md 4, option 3): element contacts of one body pair whose normals
// lie within theta_merge become one contact; separate patches stay separate.
#include <catch2/catch.hpp>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

World makeWorld(MultiContact mode) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = 2e-7;
  s.multiContact = mode;
  return World(s);
}

MaterialId seedMaterial(World& w, double e) {
  const MaterialId id = w.addMaterial(materialE("seed", 1e8, 0.3, 1100));
  InteractionParams ip;
  ip.restitution = e;
  ip.staticFriction = 0.3;
  w.setInteraction(id, id, ip);
  return id;
}

ClumpTemplate dumbbell() {
  ClumpTemplate t;
  t.name = "dumbbell";
  t.centres = {Vec3(-0.0015, 0, 0), Vec3(0.0015, 0, 0)};
  t.radii = {0.002, 0.002};
  return t;
}

/// Two dumbbells approach each other along z: stacked flat (two parallel element contacts) or
/// end to end (one). Returns the normal restitution (relative velocity out / in).
double pairRestitution(MultiContact mode, bool flat, double e) {
  World w = makeWorld(mode);
  const MaterialId id = seedMaterial(w, e);
  Pose lower = Pose::Identity(), upper = Pose::Identity();
  if (!flat) {
    lower.linear() = upper.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
    upper.translation() = Vec3(0, 0, 0.007 + 1e-5);
  } else {
    upper.translation() = Vec3(0, 0, 0.004 + 1e-5);
  }
  const double v = 0.5;
  const BodyIndex a = w.addClump(dumbbell(), id, lower, Vec3(0, 0, 0.5 * v));
  const BodyIndex b = w.addClump(dumbbell(), id, upper, Vec3(0, 0, -0.5 * v));
  REQUIRE(w.advance(2e-3));
  const auto view = w.view();
  const double rel = view.bodies.velocity[static_cast<std::size_t>(b)].z() - view.bodies.velocity[static_cast<std::size_t>(a)].z();
  REQUIRE(rel > 0.0);
  return rel / v;
}

}  // namespace

TEST_CASE("Merged contacts make a clump pair's restitution independent of how many elements touch", "[engine]") {
  const double e = 0.5;
  // Without correction two parallel element contacts double the stiffness and damping.
  CHECK(pairRestitution(MultiContact::None, true, e) < 0.95 * pairRestitution(MultiContact::None, false, e));
  const double single = pairRestitution(MultiContact::Merge, false, e), flat = pairRestitution(MultiContact::Merge, true, e);
  CHECK(single == Approx(e).epsilon(0.02));
  CHECK(flat == Approx(single).epsilon(0.02));
}

TEST_CASE("Merge clusters element contacts by normal: parallel ones merge, separate patches stay separate", "[engine]") {
  for (bool apart : {false, true}) {
    World w = makeWorld(MultiContact::Merge);
    const MaterialId id = seedMaterial(w, 0.5);
    w.addClump(dumbbell(), id, Pose::Identity());
    if (apart) {
      // A sphere resting in the dumbbell's waist touches both elements; normals 2 atan(1.5/h)
      // apart, far more than theta_merge = 20 degrees: two contacts.
      const double h = std::sqrt(0.004 * 0.004 - 0.0015 * 0.0015) - 1e-5;
      w.addSphere(Vec3(0, 0, h), 0.002, id);
    } else {
      // A second dumbbell stacked flat: two element contacts with the same normal: one contact.
      w.addClump(dumbbell(), id, Pose(Eigen::Translation3d(0, 0, 0.004 - 1e-5)));
    }
    REQUIRE(w.step());
    INFO("apart = " << apart);
    CHECK(w.activeContactCount() == (apart ? 2u : 1u));
  }
}

TEST_CASE("A merged contact conserves energy with e = 1 and no friction", "[engine]") {
  World w = makeWorld(MultiContact::Merge);
  const MaterialId id = w.addMaterial(materialE("seed", 1e8, 0.3, 1100));
  InteractionParams ip;
  ip.restitution = 1.0;
  ip.staticFriction = 0.0;
  w.setInteraction(id, id, ip);
  w.addClump(dumbbell(), id, Pose::Identity(), Vec3(0, 0, 0.25));
  w.addClump(dumbbell(), id, Pose(Eigen::Translation3d(0.0005, 0, 0.004 + 1e-5)), Vec3(0, 0, -0.25));
  REQUIRE(w.step());
  const double e0 = w.energy().total();
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) {
    REQUIRE(w.step());
    worst = std::max(worst, std::abs(w.energy().total() / e0 - 1.0));
  }
  CHECK(worst < 1e-3);
}
