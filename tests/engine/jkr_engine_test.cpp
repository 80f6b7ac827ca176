// JKR cohesion in the engine (physics.md 2): the force-overlap curve's key points (V1 and V2),
// the pull-off force bracketed at +-1 %, and V2's touch hysteresis.
#include <catch2/catch.hpp>

#include <filesystem>

#include "models/cohesion_jkr.hpp"
#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;
using verify::jkrWorld;

namespace {

const Material cSoft = verify::jkrMaterial();
constexpr double cGamma = verify::cJkrGamma, cR = verify::cJkrR;

models::JkrParams jkrParams() { return models::JkrParams{cGamma, eStarOf(cSoft, cSoft), cR}; }

/// Force on the sphere (along +z) right at the start (e = 0.3).
double forceAt(double delta, JkrVersion v = JkrVersion::V1) {
  World w = jkrWorld(delta, Vec3::Zero(), 0.3, v);
  REQUIRE(w.step());
  return -w.wallLoad(0).force.z();
}

/// Overlap on the stable branch where F_JKR = f (bisection on a over u^3 > 9/4).
double stableOverlapForForce(double f) {
  const auto p = jkrParams();
  double lo = models::jkrMaxAttractionRadius(p), hi = 100.0 * lo;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (models::jkrForceFromRadius(mid, p) < f ? lo : hi) = mid;
  }
  return models::jkrOverlapFromRadius(0.5 * (lo + hi), p);
}

}  // namespace

TEST_CASE("JKR in the engine follows the key points of the F(delta) curve", "[engine]") {
  const auto p = jkrParams();
  const double piGR = M_PI * cGamma * cR;
  CHECK(forceAt(0.0) == Approx(-8.0 / 3.0 * piGR).epsilon(1e-3));
  CHECK(forceAt(models::jkrMaxAttractionOverlap(p)) == Approx(-3.0 * piGR).epsilon(1e-3));
  // V1 attracts on approach inside delta_c and not beyond it.
  CHECK(forceAt(0.98 * models::jkrBreakOverlap(p)) < -1.5 * piGR);
  CHECK(forceAt(1.02 * models::jkrBreakOverlap(p)) == 0.0);
  // V2: nothing before touch.
  CHECK(forceAt(0.5 * models::jkrBreakOverlap(p), JkrVersion::V2) == 0.0);
}

// A JKR sphere resting on a plane under gravity sits at the analytic overlap: covered by verify case jkr_resting.

TEST_CASE("The pull-off force of a sphere pulled from a plane is the curve minimum 3 pi gamma R*", "[engine]") {
  const double m = sphereMass(cSoft.density, cR);
  const double fMax = 3.0 * M_PI * cGamma * cR;  // physics.md 2.3: deepest attraction of EDEM's curve
  auto detaches = [&](double pull) {
    // Start at rest at the equilibrium for the pull (or at the max-attraction point if none).
    const double delta = pull < fMax ? stableOverlapForForce(-pull) : models::jkrMaxAttractionOverlap(jkrParams());
    World w = jkrWorld(delta, Vec3(0, 0, pull / m));
    REQUIRE(w.advance(0.1));
    return w.view().bodies.position[0].z() > cR + 1e-4;
  };
  CHECK_FALSE(detaches(0.99 * fMax));
  CHECK(detaches(1.01 * fMax));
}

TEST_CASE("JKR V2 attaches only at touch and detaches below delta_c", "[engine]") {
  const auto p = jkrParams();
  // Approach slowly from outside delta_c: no force until delta = 0.
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = 2e-6;
  s.jkrVersion = JkrVersion::V2;
  s.recordContacts = true;
  World w(s);
  const MaterialId id = w.addMaterial(cSoft);
  InteractionParams ip;
  ip.restitution = 0.3;
  ip.surfaceEnergy = cGamma;
  w.setInteraction(id, id, ip);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id));
  const double start = 2.0 * models::jkrBreakOverlap(p);  // negative: a gap
  w.addSphere(Vec3(0, 0, cR - start), cR, id, Vec3(0, 0, -0.001));
  bool forceBeforeTouch = false, touched = false;
  for (int k = 0; k < 200000 && !touched; ++k) {
    REQUIRE(w.step());
    const double delta = cR - w.view().bodies.position[0].z();
    if (delta < 0.0 && !w.contacts().empty()) forceBeforeTouch = true;
    if (delta >= 0.0) touched = true;
  }
  CHECK(touched);
  CHECK_FALSE(forceBeforeTouch);
  REQUIRE(w.step());
  CHECK(w.contacts().size() == 1);  // attached now
}

namespace {

/// 192 soil spheres with Table 6's JKR surface energy (soil-soil and soil-wall) falling into a box.
World cohesiveBed(int threads, MultiContact mode = MultiContact::None, JkrVersion version = JkrVersion::V1) {
  WorldSettings s;
  s.timeStep = 5e-6;
  s.threads = threads;
  s.multiContact = mode;
  s.jkrVersion = version;
  World w(s);
  const MaterialId id = w.addMaterial(verify::materialE("soil", 6.552e6, 0.2, 1950));
  InteractionParams ip = interaction(0.3, 0.5, 0.03);
  ip.surfaceEnergy = 4.436;
  w.setInteraction(id, id, ip);
  verify::addBoxWalls(w, id, 0.012, false);
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i)
        w.addSphere(Vec3(0.0015 + 0.003 * i + 0.0002 * (k % 3), 0.0015 + 0.003 * j + 0.0001 * (k % 2), 0.0013 + 0.0026 * k), 0.0012, id);
  return w;
}

}  // namespace

TEST_CASE("JKR sphere pairs through the batch kernel follow the scalar contact path to the bit", "[engine]") {
  // With multi-contact weights on, every pair takes the scalar path (spherePair, evaluateContact);
  // between lone spheres the weight is 1, so the physics is the same and the bits must be too.
  // The walls are JKR as well (the scalar path in both runs). The bed touches down, compacts and
  // its cohesive contacts reach beyond touch: V1, and V2 with its touch hysteresis.
  for (const JkrVersion version : {JkrVersion::V1, JkrVersion::V2}) {
    INFO("JKR version " << (version == JkrVersion::V1 ? 1 : 2));
    World batched = cohesiveBed(1, MultiContact::None, version);
    World scalar = cohesiveBed(1, MultiContact::Average, version);
    REQUIRE(batched.steps(24000));
    REQUIRE(scalar.steps(24000));
    CHECK(batched.activeContactCount() > 150);
    CHECK(verify::differingWords(verify::stateWords(batched), verify::stateWords(scalar)) == 0.0);
  }
}

TEST_CASE("A cohesive bed restarts from a checkpoint to the same bits as an uninterrupted run", "[engine]") {
  // Every JKR contact starts its contact-radius solve from the last step's radius (the history
  // column that the checkpoint must carry: without it the restart would cold-start and differ in
  // the last bits).
  const std::string path = (std::filesystem::temp_directory_path() / "seedlab_jkr_bed.ckpt").string();
  World a = cohesiveBed(1);
  REQUIRE(a.steps(20000));               // 0.1 s: the bed has touched down
  REQUIRE(a.activeContactCount() > 150);
  REQUIRE(a.saveCheckpoint(path));
  REQUIRE(a.steps(3000));
  for (const int threads : {1, 2}) {
    INFO(threads << " thread(s) after the restart");
    World b = cohesiveBed(threads);
    REQUIRE(b.loadCheckpoint(path));
    REQUIRE(b.steps(3000));
    CHECK(verify::differingWords(verify::stateWords(b), verify::stateWords(a)) == 0.0);
  }
  std::filesystem::remove(path);
}
