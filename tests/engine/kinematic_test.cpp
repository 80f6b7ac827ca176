// Kinematic groups (World::addKinematicGroup): fixed bodies that follow a prescribed rigid motion,
// as a frozen soil bed carried by the tilting box.
#include <catch2/catch.hpp>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

TEST_CASE("A kinematic group follows its rigid motion exactly and carries its velocity", "[engine]") {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = 1e-5;
  World w(s);
  const MaterialId id = w.addMaterial(materialE("soil", 1e7, 0.3, 1500));
  const Vec3 pivot(0.01, 0, 0);
  std::vector<BodyIndex> bed;
  for (int i = 0; i < 5; ++i) bed.push_back(w.addSphere(Vec3(0.002 * i, 0.001, 0), 0.001, id, Vec3::Zero(), true));
  const double rate = 0.7;  // rad/s about -y through the pivot
  auto motion = [pivot, rate](double t) {
    WallState st;
    st.pose = Pose::Identity();
    st.pose.linear() = Eigen::AngleAxisd(-rate * t, Vec3::UnitY()).toRotationMatrix();
    st.pose.translation() = pivot;
    st.angularVelocity = -rate * Vec3::UnitY();
    return st;
  };
  w.addKinematicGroup(bed, motion);
  REQUIRE(w.advance(0.5));
  const auto v = w.view();
  const Mat3 R = Eigen::AngleAxisd(-rate * w.time(), Vec3::UnitY()).toRotationMatrix();
  for (int i = 0; i < 5; ++i) {
    const auto k = static_cast<std::size_t>(bed[static_cast<std::size_t>(i)]);
    const Vec3 expected = pivot + R * (Vec3(0.002 * i, 0.001, 0) - pivot);
    CHECK((v.bodies.position[k] - expected).norm() < 1e-12);
    const Vec3 vel = (-rate * Vec3::UnitY()).cross(expected - pivot);
    CHECK((v.bodies.velocity[k] - vel).norm() < 1e-12);
  }
  // Only fixed bodies can be kinematic.
  const BodyIndex loose = w.addSphere(Vec3(0, 0, 0.01), 0.001, id);
  CHECK_THROWS_AS(w.addKinematicGroup({loose}, motion), std::invalid_argument);
}

TEST_CASE("A particle on a moving kinematic bed is carried at the bed's speed by friction", "[engine]") {
  WorldSettings s;
  s.timeStep = 2e-6;
  World w(s);
  const MaterialId id = w.addMaterial(materialE("soil", 1e7, 0.3, 1500));
  InteractionParams ip;
  ip.restitution = 0.3;
  ip.staticFriction = 0.8;
  w.setInteraction(id, id, ip);
  std::vector<BodyIndex> bed;
  const double r = 0.001;
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j) bed.push_back(w.addSphere(Vec3(2 * r * i, 2 * r * j, 0), r, id, Vec3::Zero(), true));
  const BodyIndex top = w.addSphere(Vec3(r, r, std::sqrt(2.0) * 2 * r * 0.999), r, id);
  const double u = 0.01;
  w.addKinematicGroup(bed, [u](double t) {
    WallState st;
    st.pose = Pose::Identity();
    st.pose.translation() = Vec3(u * t, 0, 0);
    st.velocity = Vec3(u, 0, 0);
    return st;
  });
  REQUIRE(w.advance(0.2));
  const auto v = w.view();
  const Vec3 vt = v.bodies.velocity[static_cast<std::size_t>(top)];
  CHECK(vt.x() == Approx(u).epsilon(0.01));
  CHECK(std::abs(vt.y()) < 1e-4 * u * 100);
  CHECK(std::abs(vt.z()) < 1e-3);
  // Energy bookkeeping includes the bed's work: nothing is created.
  CHECK(w.energy().dissipated > -1e-9);
}

namespace {

/// A fixed sphere (the paddle) driven at u along x by a kinematic group, and a free sphere of the
/// same size 0.1 mm ahead of it; no gravity, e = 0.5, no friction.
struct PaddleScene {
  World w;
  BodyIndex paddle = -1, ball = -1;
  static constexpr double r = 0.001, u = 0.1;
  PaddleScene() : w(settings()) {
    const MaterialId id = w.addMaterial(materialE("soil", 1e7, 0.3, 1500));
    InteractionParams ip;
    ip.restitution = 0.5;
    ip.staticFriction = 0.0;
    w.setInteraction(id, id, ip);
    paddle = w.addSphere(Vec3(0, 0, 0), r, id, Vec3::Zero(), true);
    ball = w.addSphere(Vec3(2 * r + 1e-4, 0, 0), r, id);
    w.addKinematicGroup({paddle}, [](double t) {
      WallState st;
      st.pose = Pose::Identity();
      st.pose.translation() = Vec3(u * t, 0, 0);
      st.velocity = Vec3(u, 0, 0);
      return st;
    });
  }
  static WorldSettings settings() {
    WorldSettings s;
    s.timeStep = 2e-6;
    s.gravity = Vec3::Zero();
    return s;
  }
  double ballVx() const { return w.view().bodies.velocity[static_cast<std::size_t>(ball)].x(); }
};

}  // namespace

TEST_CASE("A kinematic paddle knocks a free sphere off at (1 + e) u and stops working once it has left", "[engine]") {
  // Collision with a body of infinite mass moving at u: the free sphere leaves at (1 + e) u, and
  // the contact dissipates 1/2 m u^2 (1 - e^2) (in the paddle's frame it arrives at u and leaves
  // at e u). After the pair has dropped out of the neighbour list the paddle exerts no force, so
  // its booked work (and with it the dissipation) must stay put while it keeps moving.
  PaddleScene sc;
  const double u = PaddleScene::u;
  REQUIRE(sc.w.advance(0.01));
  const double m = sc.w.view().bodies.mass[static_cast<std::size_t>(sc.ball)];
  const double vOut = sc.ballVx();
  CHECK(vOut == Approx(1.5 * u).epsilon(0.01));
  const double lost = 0.5 * m * u * u * (1.0 - 0.25);
  const double d1 = sc.w.energy().dissipated;
  CHECK(d1 == Approx(lost).epsilon(0.01));
  // The gap is now e u t = 0.5 mm, well beyond the skin: keep moving, nothing more is booked.
  REQUIRE(sc.w.advance(0.04));
  CHECK(sc.w.energy().dissipated == Approx(d1).epsilon(1e-9));
  CHECK(sc.ballVx() == Approx(vOut).epsilon(1e-12));
}

TEST_CASE("A kinematic paddle whose ball is taken away mid-contact does no more work", "[engine]") {
  // The pair vanishes with the ball (moved away by setBodyPose while pressed): the paddle, now in
  // no pair, must carry zero force, so the work booked for it stops growing.
  PaddleScene sc;
  const double u = PaddleScene::u;
  // Mid-contact: the ball is being pushed (0 < v < (1 + e) u) and the paddle has done work.
  REQUIRE(sc.w.advance(0.00105));
  REQUIRE(sc.ballVx() > 0.05 * u);
  REQUIRE(sc.ballVx() < 1.45 * u);
  REQUIRE(sc.w.energy().wallWork > 0.0);
  sc.w.setBodyPose(sc.ball, Vec3(1.0, 0, 0), Quat::Identity());
  const double w0 = sc.w.energy().wallWork;
  REQUIRE(sc.w.advance(0.005));
  CHECK(sc.w.energy().wallWork == Approx(w0).epsilon(1e-12));
}
