// Multiple-contact-point problem of multi-sphere bodies (physics.md 4): a dumbbell clump dropped
// flat (two element contacts) and upright (one) on a wall. Without correction (EDEM) the flat
// drop is stiffer and more damped, so e depends on orientation; options 1, 2 and 3 restore it.
#include <catch2/catch.hpp>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

double clumpRestitution(MultiContact mode, bool flat, double e) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = 2e-7;
  s.multiContact = mode;
  World w(s);
  const MaterialId id = w.addMaterial(materialE("seed", 1e8, 0.3, 1100));
  InteractionParams ip;
  ip.restitution = e;
  ip.staticFriction = 0.3;
  ip.rollingFriction = 0.0;
  w.setInteraction(id, id, ip);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id));
  ClumpTemplate t;
  t.name = "dumbbell";
  t.centres = {Vec3(-0.0015, 0, 0), Vec3(0.0015, 0, 0)};
  t.radii = {0.002, 0.002};
  const double v = 0.5;
  Pose pose = Pose::Identity();
  if (!flat) pose.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  pose.translation() = Vec3(0, 0, (flat ? 0.002 : 0.0035) + 1e-5);
  const BodyIndex b = w.addClump(t, id, pose, Vec3(0, 0, -v));
  REQUIRE(w.advance(2e-3));
  const auto view = w.view();
  REQUIRE(view.bodies.velocity[static_cast<std::size_t>(b)].z() > 0.0);
  return view.bodies.velocity[static_cast<std::size_t>(b)].z() / v;
}

}  // namespace

TEST_CASE("Without correction a clump's restitution depends on its orientation (EDEM-like)", "[engine]") {
  const double e = 0.5;
  const double upright = clumpRestitution(MultiContact::None, false, e), flat = clumpRestitution(MultiContact::None, true, e);
  CHECK(upright == Approx(e).epsilon(0.02));
  CHECK(flat < 0.95 * upright);  // two sub-contacts: sqrt(2) x the damping ratio
}

TEST_CASE("Multi-contact corrections make the clump's restitution orientation-independent", "[engine]") {
  const double e = 0.5;
  for (MultiContact mode : {MultiContact::Average, MultiContact::OverlapWeighted, MultiContact::DampingMass, MultiContact::Merge}) {
    INFO("mode " << static_cast<int>(mode));
    const double upright = clumpRestitution(mode, false, e), flat = clumpRestitution(mode, true, e);
    CHECK(flat == Approx(upright).epsilon(0.02));
    CHECK(upright == Approx(e).epsilon(0.02));
  }
}
