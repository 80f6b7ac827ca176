// `seedlab bench settle`: reproduces ../shared/bench/peers (see README.md there). Phase A settles
// the lattice (timed here as the "flowing" figure, with neighbour rebuilds); phase B runs 200
// warm-up steps and then 3 timed blocks on the settled bed, exactly like the peer decks, and
// reports the median block in particle-steps per second. The peer (LIGGGHTS) is run in the same
// invocation on the same lattice when it is installed.
#include "bench/settle_bench.hpp"

#include <btBulletCollisionCommon.h>
#include <sched.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "dem/world.hpp"
#include "median.hpp"
#include "settle_world.hpp"

namespace dem::bench {
namespace {

using Clock = std::chrono::steady_clock;

double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

WallDef plane(const Vec3& n, double c, MaterialId m, const char* name) {
  WallDef d;
  d.shape = std::make_shared<btStaticPlaneShape>(btVector3(n.x(), n.y(), n.z()), c);
  d.material = m;
  d.name = name;
  return d;
}

/// A 9-sphere clump that fits the bench sphere (radius R): a centre sphere and 8 at the cube corners.
ClumpTemplate clump9(double R) {
  ClumpTemplate t;
  t.name = "clump9";
  const double r = 0.45 * R, a = (R - r) / std::sqrt(3.0);
  t.centres.push_back(Vec3::Zero());
  t.radii.push_back(0.6 * R);
  for (int c = 0; c < 8; ++c) {
    t.centres.emplace_back((c & 1) ? a : -a, (c & 2) ? a : -a, (c & 4) ? a : -a);
    t.radii.push_back(r);
  }
  return t;
}

std::string findPeerDir(const SettleBenchOptions& o) {
  if (!o.peerDir.empty()) return o.peerDir;
  if (const char* s = std::getenv("SEEDLAB_SHARED_DIR")) return std::string(s) + "/bench/peers";
  for (const char* c : {"../shared/bench/peers", "../../shared/bench/peers", "/work/shared/bench/peers"})
    if (std::filesystem::exists(std::string(c) + "/ligg_model.in")) return c;
  return "../shared/bench/peers";
}

int defaultSteps(std::size_t n) { return n <= 20000 ? 2000 : (n <= 100000 ? 1000 : 500); }

int runCommand(const std::string& cmd, std::string& output) {
  output.clear();
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), static_cast<int>(buf.size()), p)) output += buf.data();
  return pclose(p);
}

}  // namespace

Lattice readLattice(const std::string& path, const std::string& command) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(fmt::format("{}: cannot open lattice '{}' (generate it with gen_lattice.py N)", command, path));
  Lattice l;
  std::size_t n = 0;
  if (!(f >> n >> l.box.x() >> l.box.y() >> l.box.z()))
    throw std::runtime_error(fmt::format("{}: bad header in '{}' (want 'N Lx Ly Lz')", command, path));
  l.points.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 p;
    if (!(f >> p.x() >> p.y() >> p.z())) throw std::runtime_error(fmt::format("{}: '{}' ends after {} of {} points", command, path, k, n));
    l.points.push_back(p);
  }
  return l;
}

World buildSettleWorld(const Lattice& lat, const std::string& particle, int threads, bool sortCells) {
  const double R = 1.35e-3;
  WorldSettings s;
  s.timeStep = 1e-5;
  s.skin = 0.5e-3;
  s.threads = threads;
  World w(s);
  Material m;
  m.name = "bench";
  m.density = 1950.0;
  m.shearModulus = 2.73e6;
  m.poisson = 0.2;
  const MaterialId id = w.addMaterial(m);
  InteractionParams ip;
  ip.restitution = 0.3;
  ip.staticFriction = 0.5;
  ip.rollingFriction = 0.03;
  ip.rolling = RollingModel::ConstantTorque;
  if (particle == "bonded") {
    // A bonded soil sample: lattice neighbours closer than 1.1 (R_i + R_j) bond at t = 0.
    BondParams bp;
    bp.normalStiffnessPerArea = 2e9;
    bp.shearStiffnessPerArea = 1e9;
    bp.criticalNormalStress = 5e4;
    bp.criticalShearStress = 5e4;
    bp.radiusScale = 0.5;
    bp.contactRadiusScale = 1.1;
    ip.bond = bp;
  }
  w.setInteraction(id, id, ip);
  const Vec3 L = lat.box;
  w.addWall(plane(Vec3::UnitZ(), 0.0, id, "floor"));
  w.addWall(plane(-Vec3::UnitZ(), -L.z(), id, "lid"));
  w.addWall(plane(Vec3::UnitX(), 0.0, id, "x0"));
  w.addWall(plane(-Vec3::UnitX(), -L.x(), id, "x1"));
  w.addWall(plane(Vec3::UnitY(), 0.0, id, "y0"));
  w.addWall(plane(-Vec3::UnitY(), -L.y(), id, "y1"));
  if (particle == "clump9") {
    const ClumpTemplate t = clump9(R);
    const MassProperties mp = computeMassProperties(t, m.density);
    for (const auto& p : lat.points) w.addClump(t, mp, id, Pose(Eigen::Translation3d(p)));
  } else if (particle == "sphere" || particle == "bonded") {
    for (const auto& p : lat.points) w.addSphere(p, R, id);
  } else {
    throw std::runtime_error("bench: --particle '" + particle + "' unknown (allowed: sphere, clump9, bonded)");
  }
  if (sortCells) w.sortBodies();
  return w;
}

void stepOrThrow(World& w, int steps, const char* command) {
  if (auto e = w.steps(steps); !e) throw std::runtime_error(std::string(command) + ": " + e.error().message);
}

std::string phaseSplit(const PhaseTimes& before, const PhaseTimes& after, double particleSteps) {
  const double per = 1e9 / particleSteps;  // s -> ns per particle-step
  return fmt::format("contact forces {:.1f}, integration {:.1f}, wall geometry {:.1f}, rebuilds {:.1f}", per * (after.contactForces - before.contactForces),
                     per * (after.integrate - before.integrate), per * (after.narrowPhase - before.narrowPhase),
                     per * (after.broadPhase - before.broadPhase));
}

SettleBenchResult measureSettle(const SettleBenchOptions& o, std::ostream& log) {
  World w = buildSettleWorld(readLattice(o.lattice, "bench settle"), o.particle, o.threads, sortsCells(o.order));
  SettleBenchResult r;
  r.particles = w.bodyCount();
  r.spheres = w.sphereCount();
  const double n = static_cast<double>(r.particles);
  auto run = [&](int steps) { stepOrThrow(w, steps, "bench settle"); };
  auto t0 = Clock::now();
  run(o.settleSteps);
  const double settleSec = std::chrono::duration<double>(Clock::now() - t0).count();
  r.settleRate = n * o.settleSteps / settleSec;
  log << fmt::format("  ours settle: {} steps in {:.2f} s -> {:.3e} particle-steps/s ({} rebuilds)\n", o.settleSteps, settleSec, r.settleRate,
                     w.phaseTimes().rebuilds);
  run(o.warmupSteps);
  const int steps = o.steps > 0 ? o.steps : defaultSteps(r.particles);
  const int blocks = std::clamp(o.blocks, 1, 8);
  std::vector<double> perStep;
  const PhaseTimes ph0 = w.phaseTimes();
  for (int b = 0; b < blocks; ++b) {
    t0 = Clock::now();
    const double c0 = cpuSeconds();
    run(steps);
    const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu = cpuSeconds() - c0;
    r.blockSecondsPerStep[b] = sec / steps;
    perStep.push_back(sec / steps);
    log << fmt::format("  ours block {}: {} steps, {:.4e} s/step (CPU {:.4e} s/step, {:.1f} ns CPU/particle-step)\n", b + 1, steps, sec / steps,
                       cpu / steps, 1e9 * cpu / steps / static_cast<double>(w.bodyCount()));
  }
  r.rebuildsSettled = static_cast<long>(w.phaseTimes().rebuilds - ph0.rebuilds);
  log << "  ours phases (wall clock, ns/particle-step over the blocks): " << phaseSplit(ph0, w.phaseTimes(), static_cast<double>(blocks) * steps * n)
      << "\n";
  std::sort(perStep.begin(), perStep.end());
  r.settledRate = n / perStep[perStep.size() / 2];
  r.contacts = w.activeContactCount();
  r.memoryPerParticle = static_cast<double>(w.memoryBytes()) / n;
  r.kineticEnergy = w.energy().kinetic();
  r.bonds = w.bondCount();
  r.brokenBonds = w.brokenBondCount();
  return r;
}

double measurePeerSettle(const SettleBenchOptions& o, std::ostream& log, bool reuseSettled) {
  std::string out;
  if (runCommand("command -v liggghts", out) != 0) {
    log << "  peer: liggghts not installed (apt-get install liggghts openmpi-bin); skipped\n";
    return -1.0;
  }
  const Lattice lat = readLattice(o.lattice, "bench settle");
  const std::string peer = std::filesystem::absolute(findPeerDir(o)).string();
  if (!std::filesystem::exists(peer + "/ligg_model.in")) {
    log << "  peer: no ligg_model.in in '" << peer << "'; skipped\n";
    return -1.0;
  }
  const std::string work = o.workDir + "/peer";
  std::filesystem::create_directories(work);
  for (const char* f : {"ligg_model.in", "ligg_settle.in", "ligg_time.in", "gen_lattice.py"})
    std::filesystem::copy_file(peer + "/" + f, work + "/" + f, std::filesystem::copy_options::overwrite_existing);
  const std::size_t n = lat.points.size();
  // The peer reads the .data twin of the lattice; gen_lattice.py writes both for a requested N.
  const std::regex re("lattice_N([0-9]+)\\.xyz");
  std::smatch mt;
  const std::string base = std::filesystem::path(o.lattice).filename().string();
  if (!std::regex_search(base, mt, re)) {
    log << "  peer: lattice file name must be lattice_N<N>.xyz to regenerate the peer's .data; skipped\n";
    return -1.0;
  }
  const std::string nReq = mt[1];
  const std::string cd = "cd '" + work + "' && ";
  if (runCommand(cd + "python3 gen_lattice.py " + nReq, out) != 0) {
    log << "  peer: gen_lattice.py failed: " << out << "\n";
    return -1.0;
  }
  const std::string rst = work + "/ligg_N" + nReq + ".restart";
  const std::string mpi = o.peerRanks > 1 ? fmt::format("mpirun --allow-run-as-root --oversubscribe -np {} ", o.peerRanks) : "";
  if (reuseSettled && std::filesystem::exists(rst)) {
    log << "  peer: LIGGGHTS settled restart of the last round reused\n";
  } else {
    log << "  peer: LIGGGHTS settle (phase A, " << o.settleSteps << " steps) ...\n";
    if (runCommand(cd + mpi + fmt::format("liggghts -in ligg_settle.in -var N {} -var NSETTLE {} -var RST {} -log none", nReq, o.settleSteps, rst), out) != 0) {
      log << "  peer: settle failed:\n" << out << "\n";
      return -1.0;
    }
  }
  const int steps = o.steps > 0 ? o.steps : defaultSteps(n);
  if (runCommand(cd + mpi + fmt::format("liggghts -in ligg_time.in -var RST {} -var NRUN {} -var NREP {} -log none", rst, steps, o.blocks), out) != 0) {
    log << "  peer: timing failed:\n" << out << "\n";
    return -1.0;
  }
  // "Loop time of 4.08 on 1 procs for 2000 steps with 9976 atoms"
  const std::regex loop("Loop time of ([0-9.eE+-]+) on [0-9]+ procs for ([0-9]+) steps with ([0-9]+) atoms");
  std::vector<double> perStep;
  std::size_t atoms = n;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), loop); it != std::sregex_iterator(); ++it) {
    const double sec = std::stod((*it)[1]);
    const int st = std::stoi((*it)[2]);
    atoms = std::stoul((*it)[3]);
    if (st == steps) perStep.push_back(sec / st);
  }
  if (perStep.empty()) {
    log << "  peer: no timed blocks found in the LIGGGHTS output\n";
    return -1.0;
  }
  for (std::size_t k = 0; k < perStep.size(); ++k) log << fmt::format("  peer block {}: {:.4e} s/step\n", k + 1, perStep[k]);
  std::sort(perStep.begin(), perStep.end());
  return static_cast<double>(atoms) / perStep[perStep.size() / 2];
}

/// Round trip of one cache line between two threads (ns, median of 5 runs of 20 000 bounces).
/// The two cores of a VM may share a last-level cache (about 90 ns here) or sit on different dies
/// (about 350 ns); the second makes every line that the two threads share cost several times
/// more, so the two-thread scaling depends on where the host put the cores.
double coreRoundTripNs() {
  // A thread bound to one core (OMP_PROC_BIND binds the initial thread too) would start the other
  // thread on the same core, where each bounce waits for a time slice.
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (sched_getaffinity(0, sizeof mask, &mask) != 0 || CPU_COUNT(&mask) < 2) return std::nan("");
  constexpr long cBounces = 20000;
  std::vector<double> runs;
  for (int run = 0; run < 5; ++run) {
    alignas(64) std::atomic<long> flag{0};
    std::thread other([&flag] {
      for (long i = 0; i < cBounces; ++i) {
        while (flag.load(std::memory_order_acquire) != 2 * i + 1) {
        }
        flag.store(2 * i + 2, std::memory_order_release);
      }
    });
    const auto t0 = Clock::now();
    for (long i = 0; i < cBounces; ++i) {
      flag.store(2 * i + 1, std::memory_order_release);
      while (flag.load(std::memory_order_acquire) != 2 * i + 2) {
      }
    }
    runs.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / cBounces);
    other.join();
  }
  return median(runs);
}

std::string coreProbeReport(double before, double after, const char* span) {
  if (std::isnan(before) || std::isnan(after)) return "cores: not probed (this thread is bound to one core)\n";
  return fmt::format("cores: one cache line bounced between two threads takes {:.0f} ns per round trip before {}, {:.0f} ns after "
                     "(about 90 ns within one last-level cache, 350 ns across dies)\n",
                     before, span, after);
}

int runSettleBench(const SettleBenchOptions& o) {
  try {
    if (o.repeats < 1 || o.repeats > 20) throw std::runtime_error(fmt::format("bench settle: --repeat {} must be in 1-20", o.repeats));
    std::cout << fmt::format("settle benchmark: lattice {}, {} thread(s), particle '{}', bodies in {} order\n", o.lattice, o.threads, o.particle,
                             orderName(o.order));
    std::vector<double> oursNs, peerNs, ratios;
    for (int round = 0; round < o.repeats; ++round) {
      if (o.repeats > 1) std::cout << fmt::format("round {} of {}\n", round + 1, o.repeats);
      // The host may move the cores during the run: the probe runs before and after.
      const bool probe = o.threads > 1 && std::thread::hardware_concurrency() > 1;
      const double tripBefore = probe ? coreRoundTripNs() : 0.0;
      const SettleBenchResult r = measureSettle(o, std::cout);
      if (probe) std::cout << coreProbeReport(tripBefore, coreRoundTripNs(), "the run");
      std::cout << fmt::format("ours:  N = {} bodies ({} spheres), settled bed {:.3e} particle-steps/s ({:.1f} ns/particle-step), "
                               "flowing (settling) {:.3e} particle-steps/s, {} contacts, {} bonds ({} broken), {:.0f} B/particle, {} rebuilds in timed blocks\n",
                               r.particles, r.spheres, r.settledRate, 1e9 / r.settledRate, r.settleRate, r.contacts, r.bonds, r.brokenBonds,
                               r.memoryPerParticle, r.rebuildsSettled);
      std::cout.flush();
      oursNs.push_back(1e9 / r.settledRate);
      if (!o.runPeer) continue;
      const double peer = measurePeerSettle(o, std::cout, round > 0);
      if (peer <= 0.0) continue;
      std::cout << fmt::format("peer:  LIGGGHTS {} rank(s) {:.3e} particle-steps/s ({:.1f} ns/particle-step)\n", o.peerRanks, peer, 1e9 / peer);
      std::cout << fmt::format("ratio: ours / LIGGGHTS = {:.2f}\n", r.settledRate / peer);
      std::cout.flush();
      peerNs.push_back(1e9 / peer);
      ratios.push_back(r.settledRate / peer);
    }
    if (o.repeats > 1) {
      std::cout << fmt::format("summary of {} rounds: ours {} ns/particle-step\n", o.repeats, spread(oursNs));
      if (!ratios.empty()) {
        std::cout << fmt::format("summary: LIGGGHTS {} ns/particle-step\n", spread(peerNs));
        std::cout << fmt::format("summary: ratio ours / LIGGGHTS of each round {}; ratio of the medians {:.2f}\n", spread(ratios),
                                 median(peerNs) / median(oursNs));
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}

}  // namespace dem::bench
