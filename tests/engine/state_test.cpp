// Determinism, exact checkpoint/restart, failure reporting and VTU output. Beyond verify cases
// determinism and checkpoint: 2 threads from the start, restart on 2 threads, merged contacts.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

using verify::makeBed;
using verify::stateWords;

/// Whether two state vectors (stateWords: position, velocity, spin, orientation) are bit-identical.
bool sameBits(const std::vector<double>& a, const std::vector<double>& b) { return verify::differingWords(a, b) == 0.0; }

std::string tempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "seedlab_engine_tests";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

/// Two free soil spheres (R = 2 mm) with a runaway limit of 50 m/s and time step dt: body 0 at
/// rest at `rest`, body 1 at `x` with velocity `v`.
World runawayPair(double dt, const Vec3& rest, const Vec3& x, const Vec3& v) {
  WorldSettings s;
  s.timeStep = dt;
  s.runawaySpeed = 50.0;
  World w(s);
  const MaterialId id = w.addMaterial(materialE("soil", 6.552e6, 0.2, 1950));
  w.addSphere(rest, 0.002, id);
  w.addSphere(x, 0.002, id, v);
  return w;
}

}  // namespace

TEST_CASE("Two identical runs give identical bits, for 1 and 2 threads alike", "[engine]") {
  std::vector<double> ref;
  for (int threads : {2, 2, 1}) {
    World w = makeBed(threads);
    REQUIRE(w.advance(0.03));
    REQUIRE(w.phaseTimes().rebuilds > 1);  // neighbour rebuilds happened
    REQUIRE(w.activeContactCount() > 100);
    const auto bits = stateWords(w);
    if (ref.empty()) ref = bits;
    INFO("threads = " << threads);
    CHECK(sameBits(bits, ref));
  }
  // Recording contact events does not change the trajectory.
  World w = makeBed(1, true);
  REQUIRE(w.advance(0.03));
  CHECK(sameBits(stateWords(w), ref));
  CHECK(w.contacts().size() == w.activeContactCount());
}

TEST_CASE("steps(n) fuses each second half kick into the next first half to the bits of n calls of step()", "[engine]") {
  for (int variant = 0; variant < 3; ++variant) {
    INFO("variant " << variant << " (0: lone spheres and clumps, 1: the same with frozen bodies, 2: Merge on 2 threads)");
    World a = variant == 2 ? makeBed(2, false, MultiContact::Merge) : makeBed(1);
    World b = variant == 2 ? makeBed(2, false, MultiContact::Merge) : makeBed(1);
    if (variant == 1) {
      // Bodies above 2 cm are frozen: fixed bodies among the moving ones of a chunk.
      REQUIRE(a.freezeOutside(Vec3(-1, -1, -1), Vec3(1, 1, 0.02)) > 10);
      REQUIRE(b.freezeOutside(Vec3(-1, -1, -1), Vec3(1, 1, 0.02)) > 10);
    }
    REQUIRE(a.steps(3000));
    for (int k = 0; k < 3000; ++k) REQUIRE(b.step());
    REQUIRE(a.activeContactCount() > 100);
    CHECK(a.time() == b.time());
    CHECK(sameBits(stateWords(a), stateWords(b)));
  }
}

namespace {

/// 1280 lone spheres (five chunks of the integrator) falling into a 32 mm box and settling: body k
/// is sphere k. `freeze`: some spheres on the floor are frozen; `large`: the large-bed paths
/// (prefetch, streamed records) for this small bed; `skin` 0 = automatic; `side`: spheres per
/// row (8: the 1280 spheres; 16: 5120 in a 64 mm box).
World loneBed(int threads, bool freeze, bool large, double skin = 0.0, int side = 8, std::vector<double> shares = {}, bool lateFloorSphere = false) {
  WorldSettings s;
  s.timeStep = 1e-5;
  s.threads = threads;
  s.threadShares = std::move(shares);
  s.skin = skin;
  if (large) s.prefetchSpheres = 0;
  World w(s);
  const MaterialId id = w.addMaterial(materialE("soil", 6.552e6, 0.2, 1950));
  w.setInteraction(id, id, interaction(0.3, 0.5, 0.03));
  verify::addBoxWalls(w, id, 0.004 * side, false);
  verify::Lcg rnd{11};
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        const Vec3 x(0.002 + 0.004 * i + 0.0003 * rnd(), 0.002 + 0.004 * j + 0.0003 * rnd(), 0.0016 + 0.0034 * k);
        const BodyIndex b = w.addSphere(x, 0.0013 + 0.0003 * rnd(), id, Vec3(0, 0, -0.3 * rnd()));
        if (freeze && k == 0 && (i + 3 * j) % 5 == 0) w.setBodyFixed(b, true);  // on the floor
      }
  // The last sphere, in a gap of the bottom layer: every partner comes before it, in the first
  // pair range, while the cut puts the sphere itself in the last.
  if (lateFloorSphere) w.addSphere(Vec3(0.004, 0.004, 0.0016), 0.0012, id, Vec3::Zero());
  return w;
}

}  // namespace

TEST_CASE("A bed above the threads' size threshold gives the same bits on 2 threads as on 1", "[engine]") {
  // 5120 spheres: above 4096, the zeroing, the wall entries, the sums of the wall forces, the
  // integration and the rebuild test follow the cut of the pair ranges (PairList::sphereCut) on
  // 2 threads, the even splits on 1.
  // The walls' loads too, which the threads sum in turn over their own entries. The third run
  // starts from a cut far off balance (a quarter of the work to thread 0), which the engine
  // corrects from the threads' busy times as it goes: the bits do not depend on the cut.
  std::vector<double> oneThread, oneThreadLoads;
  std::size_t oneThreadContacts = 0;
  for (const int variant : {0, 1, 2}) {
    const int threads = variant == 0 ? 1 : 2;
    INFO(threads << " thread(s), variant " << variant);
    World w = loneBed(threads, false, false, 0.0, 16, variant == 2 ? std::vector<double>{0.25, 0.75} : std::vector<double>{});
    REQUIRE(w.bodyCount() == 5120);
    REQUIRE(w.steps(1500));
    REQUIRE(w.phaseTimes().rebuilds > 2);
    REQUIRE(w.activeContactCount() > 1000);
    std::vector<double> loads;
    for (WallIndex k = 0; k < static_cast<WallIndex>(w.wallCount()); ++k) {
      const WallLoad l = w.wallLoad(k);
      for (int c = 0; c < 3; ++c) loads.insert(loads.end(), {l.force[c], l.torque[c]});
    }
    REQUIRE(w.wallLoad(0).force.norm() > 0.0);  // the floor carries the bed
    if (threads == 1) {
      oneThread = stateWords(w), oneThreadLoads = loads, oneThreadContacts = w.activeContactCount();
    } else {
      CHECK(sameBits(stateWords(w), oneThread));
      CHECK(sameBits(loads, oneThreadLoads));
      CHECK(w.activeContactCount() == oneThreadContacts);
    }
  }
  WorldSettings bad;
  bad.threads = 2;
  bad.threadShares = {1.0};
  CHECK_THROWS_WITH(World(bad), Catch::Contains("threadShares has 1 entries for 2 threads"));
  bad.threadShares = {1.0, 0.0};
  CHECK_THROWS_WITH(World(bad), Catch::Contains("threadShares entry 0 must be > 0"));
}

TEST_CASE("A sphere that one thread's pairs reach and another thread moves gets the bits of one thread", "[engine]") {
  // The late floor sphere's pairs all lie in thread 0's range while the cut gives the sphere to
  // thread 1: thread 0 zeroes and adds to it, thread 1 waits for thread 0 before it moves it.
  std::vector<double> oneThread;
  for (const int threads : {1, 2}) {
    INFO(threads << " thread(s)");
    World w = loneBed(threads, false, false, 0.0, 16, {}, true);
    REQUIRE(w.bodyCount() == 5121);
    REQUIRE(w.steps(1500));
    const BodyIndex late = 5120;
    REQUIRE(w.view().bodies.position[static_cast<std::size_t>(late)].z() < 0.003);  // still on the floor, among the first layer
    const Vec3 x = w.view().bodies.position[static_cast<std::size_t>(late)];
    CHECK((x.head<2>() - Eigen::Vector2d(0.004, 0.004)).norm() > 1e-4);  // pushed about by its partners
    if (threads == 1) {
      CHECK(w.threadShares().empty());
      oneThread = stateWords(w);
    } else {
      CHECK(w.threadShares().size() == 2);
      CHECK(sameBits(stateWords(w), oneThread));
    }
  }
}

TEST_CASE("steps(n) on a bed of lone spheres gives the bits of n calls of step(), on 1 and 2 threads", "[engine]") {
  // 1280 lone spheres (five chunks of the integrator) settling in a box: body k is sphere k, so
  // the force columns are swapped between the spheres and the bodies instead of copied
  // (WorldImpl::swapForces), which makeBed's clumps rule out. One pair range on 1 thread, two on
  // 2; frozen spheres among the moving ones; and the large-bed paths (prefetch, streamed
  // records) switched on for this small bed.
  std::vector<double> oneThread;
  for (int variant = 0; variant < 4; ++variant) {
    const int threads = variant == 0 ? 1 : 2;
    const bool freeze = variant == 2, large = variant == 3;
    INFO("variant " << variant << " (0: 1 thread, 1: 2 threads, 2: with frozen spheres, 3: large-bed paths)");
    World a = loneBed(threads, freeze, large), b = loneBed(threads, freeze, large);
    REQUIRE(a.steps(2000));
    for (int k = 0; k < 2000; ++k) REQUIRE(b.step());
    REQUIRE(a.phaseTimes().rebuilds > 2);
    REQUIRE(a.activeContactCount() > 300);
    CHECK(sameBits(stateWords(a), stateWords(b)));
    // The same bed on 2 threads, with or without the large-bed paths, gives the 1-thread bits.
    if (variant == 0) oneThread = stateWords(a);
    if (!freeze) CHECK(sameBits(stateWords(a), oneThread));
    bool forces = true;
    for (BodyIndex k = 0; k < static_cast<BodyIndex>(a.bodyCount()); ++k)
      forces = forces && a.bodyForce(k) == b.bodyForce(k) && a.bodyTorque(k) == b.bodyTorque(k);
    CHECK(forces);
  }
}

TEST_CASE("sortBodies renumbers a bed along its longest axis and the bed moves as before", "[engine]") {
  // makeBed: spheres and two-sphere clumps falling into a box. The sorted copy holds the same
  // bodies in another order; only the order of the sums may differ, so after the fall the two
  // must agree to within rounding grown by the contacts, far below a sphere's size (measured: to
  // the bit, as a sphere's two or three contact forces add the same in either order).
  World a = makeBed(1), b = makeBed(1);
  const std::vector<BodyIndex> to = b.sortBodies();
  REQUIRE(to.size() == a.bodyCount());
  std::vector<int> seen(to.size(), 0);
  for (const BodyIndex k : to) ++seen.at(static_cast<std::size_t>(k));
  CHECK(std::all_of(seen.begin(), seen.end(), [](int n) { return n == 1; }));  // a permutation
  CHECK_FALSE(std::is_sorted(to.begin(), to.end()));                           // and not the identity
  {
    // The cells along the axis of the largest extent never decrease.
    const WorldView v = b.view();
    Vec3 lo = v.bodies.position[0], hi = lo;
    for (const Vec3& x : v.bodies.position) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const double h = 2.0 * *std::max_element(v.spheres.radius.begin(), v.spheres.radius.end());
    bool ordered = true;
    for (std::size_t k = 1; k < v.bodies.size(); ++k)
      ordered = ordered && std::floor((v.bodies.position[k][axis] - lo[axis]) / h) >= std::floor((v.bodies.position[k - 1][axis] - lo[axis]) / h);
    CHECK(ordered);
    // Every body keeps its spheres: the same sphere centres, body by body.
    const WorldView u = a.view();
    bool same = u.spheres.size() == v.spheres.size();
    for (std::size_t si = 0; si < u.spheres.size() && same; ++si) {
      const auto nb = static_cast<std::size_t>(to[static_cast<std::size_t>(u.spheres.body[si])]);
      const Vec3 off = u.spheres.position[si] - u.bodies.position[static_cast<std::size_t>(u.spheres.body[si])];
      bool found = false;
      for (std::size_t sj = 0; sj < v.spheres.size() && !found; ++sj)
        found = static_cast<std::size_t>(v.spheres.body[sj]) == nb && v.spheres.position[sj] - v.bodies.position[nb] == off;
      same = found;
    }
    CHECK(same);
  }
  REQUIRE(a.advance(0.03));
  REQUIRE(b.advance(0.03));
  REQUIRE(a.activeContactCount() > 100);
  CHECK(a.activeContactCount() == b.activeContactCount());
  double most = 0.0;
  for (std::size_t k = 0; k < to.size(); ++k)
    most = std::max(most, (a.view().bodies.position[k] - b.view().bodies.position[static_cast<std::size_t>(to[k])]).norm());
  INFO("largest difference of a body position: " << most << " m");
  CHECK(most < 1e-9);
  CHECK(b.energy().kinetic() == Approx(a.energy().kinetic()).epsilon(1e-6));
  CHECK_THROWS_AS(b.sortBodies(), std::logic_error);  // after the first step
}

TEST_CASE("A sorted bed gives the same bits on 2 threads as on 1, and its kinematic groups follow", "[engine]") {
  // The 5120-sphere bed in cell order (its tallest axis slowest, then x, then y, where it was
  // added with y slower than x): other pairs, rows and cut than in the order of addition.
  std::vector<double> oneThread;
  for (const int threads : {1, 2}) {
    INFO(threads << " thread(s)");
    World w = loneBed(threads, false, false, 0.0, 16);
    w.sortBodies();
    REQUIRE(w.steps(1500));
    REQUIRE(w.activeContactCount() > 1000);
    if (threads == 1) oneThread = stateWords(w);
    else CHECK(sameBits(stateWords(w), oneThread));
  }
  // A kinematic group registered before the sort moves its own bodies after it.
  World w = loneBed(1, true, false);
  std::vector<BodyIndex> group;
  for (BodyIndex k = 0; k < static_cast<BodyIndex>(w.bodyCount()); ++k)
    if (w.view().bodies.position[static_cast<std::size_t>(k)].z() < 0.002 && group.size() < 12) {
      w.setBodyFixed(k, true);
      group.push_back(k);
    }
  REQUIRE(group.size() == 12);
  const Vec3 u(0.0, 0.0, 0.01);
  w.addKinematicGroup(group, [u](double t) {
    WallState st;
    st.pose = Pose(Eigen::Translation3d(u * t));
    st.velocity = u;
    return st;
  });
  std::vector<Vec3> start;
  for (const BodyIndex k : group) start.push_back(w.view().bodies.position[static_cast<std::size_t>(k)]);
  const std::vector<BodyIndex> to = w.sortBodies();
  REQUIRE(w.steps(10));
  // Each body of the group has risen by u t from where it was (its velocity was set at
  // registration, so the position is the check).
  std::size_t moved = 0;
  for (std::size_t g = 0; g < group.size(); ++g) {
    const Vec3 d = w.view().bodies.position[static_cast<std::size_t>(to[static_cast<std::size_t>(group[g])])] - start[g];
    moved += (d - u * w.time()).norm() < 1e-12 ? 1 : 0;
  }
  CHECK(moved == group.size());
}

TEST_CASE("A bed of lone spheres rebuilds its neighbour list exactly when a sphere has moved half the skin", "[engine]") {
  // The Verlet criterion, computed here from the positions: a rebuild in a step if and only if
  // some sphere ended the step's drift more than skin/2 from where it was at the last rebuild
  // (the walls do not move). A list rebuilt late misses pairs that came within touch; one rebuilt
  // early costs time. Halving the displacement that needsRebuild() compares fails the first check.
  for (const int threads : {1, 2}) {
    INFO(threads << " thread(s)");
    const double skin = 4e-4, half = 0.5 * skin;
    World w = loneBed(threads, false, false, skin);
    auto positions = [&w] {
      const auto p = w.view().spheres.position;
      return std::vector<Vec3>(p.begin(), p.end());
    };
    std::vector<Vec3> atBuild = positions();
    REQUIRE(w.step());
    REQUIRE(w.phaseTimes().rebuilds == 1);  // the first step builds the list before it moves
    std::int64_t rebuilds = 0, late = 0, early = 0;
    for (int k = 0; k < 3000; ++k) {
      const std::int64_t before = w.phaseTimes().rebuilds;
      REQUIRE(w.step());
      const std::vector<Vec3> now = positions();
      double d2 = 0.0;
      for (std::size_t i = 0; i < now.size(); ++i) d2 = std::max(d2, (now[i] - atBuild[i]).squaredNorm());
      const bool rebuilt = w.phaseTimes().rebuilds > before;
      const bool beyond = std::sqrt(d2) > half;
      if (beyond && !rebuilt) ++late;
      if (rebuilt && !beyond) ++early;
      if (rebuilt) atBuild = now, ++rebuilds;
    }
    CHECK(late == 0);
    CHECK(early == 0);
    CHECK(rebuilds > 5);  // the criterion was met many times, not only at the start
  }
}

TEST_CASE("A runaway speed that a fused kick finds stops steps(n) with a dump", "[engine]") {
  // A free sphere falls from 49.9 m/s: gravity takes it past the 50 m/s limit at step
  // ceil(0.1 / (9.81 x 2e-5)) = 510.
  World w = runawayPair(2e-5, Vec3(1, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, -49.9));
  const BodyIndex fast = 1;
  auto r = w.steps(1000);
  REQUIRE_FALSE(r);
  REQUIRE(r.error().particles.size() == 1);
  CHECK(r.error().particles[0].body == fast);
  CHECK(r.error().particles[0].velocity.z() < -50.0);
  // step() by step() stops at the step that crosses the limit; steps() at that one or the next.
  CHECK(w.stepCount() >= 510);
  CHECK(w.stepCount() <= 511);
}

TEST_CASE("A bed of one material gives the same bits through the one-material pair filter as through the general one", "[engine]") {
  // The contact law must not depend on a material that no particle uses: a second, unused
  // material switches the engine from the filter without material lookups to the general one.
  World one = makeBed(1);
  World two = makeBed(1);
  two.addMaterial(verify::seedMaterial());
  REQUIRE(one.advance(0.03));
  REQUIRE(two.advance(0.03));
  REQUIRE(one.activeContactCount() > 100);
  CHECK(sameBits(stateWords(one), stateWords(two)));
}

TEST_CASE("The large-bed paths (pair-loop and wall-entry prefetch, streamed motion records) do not change the bits", "[engine]") {
  // WorldSettings::prefetchSpheres = 0 turns on, for this small bed, what beds of 32768 spheres
  // and more do: the pair loop prefetches, through the one-material filter (None) and the general
  // one (Merge), on 2 threads, so that a pair range ends inside the list; the wall entries
  // prefetch those a few ahead, up to the last entry; the first half of the
  // step writes the lone spheres' motion records with streaming stores. None of them can change a
  // result by itself; what this guards is the code under those switches, which no other test
  // runs (the Prefetch instantiations of the pair loop, the streaming store of the records and
  // its fence).
  WorldSettings always;
  always.prefetchSpheres = 0;
  for (const MultiContact mode : {MultiContact::None, MultiContact::Merge}) {
    World plain = makeBed(2, false, mode);
    World fetched = makeBed(2, false, mode, always);
    REQUIRE(plain.advance(0.03));
    REQUIRE(fetched.advance(0.03));
    REQUIRE(plain.activeContactCount() > 100);
    INFO("mode = " << static_cast<int>(mode));
    CHECK(sameBits(stateWords(plain), stateWords(fetched)));
  }
  WorldSettings bad;
  bad.prefetchSpheres = -1;
  CHECK_THROWS_WITH(World(bad), Catch::Contains("prefetchSpheres -1 must be >= 0"));
}

TEST_CASE("Merged multi-contacts are deterministic across thread counts and restart to the same bits", "[engine]") {
  std::vector<double> ref;
  for (int threads : {2, 1}) {
    World w = makeBed(threads, false, MultiContact::Merge);
    REQUIRE(w.advance(0.03));
    const auto bits = stateWords(w);
    if (ref.empty()) ref = bits;
    INFO("threads = " << threads);
    CHECK(sameBits(bits, ref));
  }
  const std::string path = tempPath("restart_merge.ckpt");
  World a = makeBed(1, false, MultiContact::Merge);
  REQUIRE(a.advance(0.02));
  REQUIRE(a.saveCheckpoint(path));
  REQUIRE(a.advance(0.01));
  World b = makeBed(2, false, MultiContact::Merge);
  REQUIRE(b.loadCheckpoint(path));
  REQUIRE(b.advance(0.01));
  CHECK(sameBits(stateWords(a), stateWords(b)));
}

TEST_CASE("A checkpoint-restart run gives the same bits as an uninterrupted one", "[engine]") {
  const std::string path = tempPath("restart.ckpt");
  World a = makeBed(1);
  REQUIRE(a.advance(0.01));
  REQUIRE(a.saveCheckpoint(path));
  REQUIRE(a.advance(0.01));
  World b = makeBed(2);
  REQUIRE(b.loadCheckpoint(path));
  REQUIRE(b.advance(0.01));
  CHECK(b.stepCount() == a.stepCount());
  CHECK(sameBits(stateWords(a), stateWords(b)));
  // A mismatching world is refused with a message.
  World c;
  auto bad = c.loadCheckpoint(path);
  REQUIRE_FALSE(bad);
  CHECK(bad.error().find("materials") != std::string::npos);
  CHECK_FALSE(c.loadCheckpoint(tempPath("does_not_exist.ckpt")));
  // A checkpoint of another format version is refused with both versions named; a truncated one
  // is refused too.
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  REQUIRE(bytes.size() > 100);
  const std::string older = tempPath("older_format.ckpt"), cut = tempPath("truncated.ckpt");
  std::string oldBytes = bytes;
  oldBytes[7] = '2';
  std::ofstream(older, std::ios::binary) << oldBytes;
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  World d = makeBed(1);
  auto v = d.loadCheckpoint(older);
  REQUIRE_FALSE(v);
  CHECK(v.error().find("format 2") != std::string::npos);
  CHECK(v.error().find("reads format 6") != std::string::npos);
  auto t = d.loadCheckpoint(cut);
  REQUIRE_FALSE(t);
  CHECK(t.error().find("truncated") != std::string::npos);
}

TEST_CASE("NaN and runaway speeds stop the run with a dump of the offending particles", "[engine]") {
  World w = runawayPair(1e-5, Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(60.0, 0, 0));
  const BodyIndex fast = 1;
  auto r = w.step();
  REQUIRE_FALSE(r);
  REQUIRE(r.error().particles.size() == 1);
  CHECK(r.error().particles[0].body == fast);
  CHECK(r.error().message.find("body 1") != std::string::npos);
  w.setBodyVelocity(fast, Vec3(std::nan(""), 0, 0), Vec3::Zero());
  r = w.step();
  REQUIRE_FALSE(r);
  CHECK(r.error().message.find("NaN") != std::string::npos);
}

TEST_CASE("VTU output holds particles with velocity, force and clump id, and the walls", "[engine]") {
  World w = makeBed(1);
  REQUIRE(w.advance(0.001));
  const std::string p = tempPath("particles.vtu"), q = tempPath("walls.vtu");
  REQUIRE(w.writeParticlesVtu(p));
  REQUIRE(w.writeWallsVtu(q));
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  CHECK(text.find("NumberOfPoints=\"" + std::to_string(w.sphereCount()) + "\"") != std::string::npos);
  for (const char* name : {"velocity", "force", "clump_id", "radius"}) CHECK(text.find(std::string("Name=\"") + name + "\"") != std::string::npos);
  std::ifstream g(q);
  std::stringstream sg;
  sg << g.rdbuf();
  CHECK(sg.str().find("NumberOfCells=\"10\"") != std::string::npos);  // 5 planes x 2 triangles
  CHECK_FALSE(w.writeParticlesVtu("/nonexistent_dir/x.vtu"));
}
