// The batched parallel-bond update (models::updateBondBatch) against the scalar model it
// specialises (models::updateBond, which the verification suite checks against closed forms),
// with the inputs built as the engine built them for the scalar model: the same state, loads,
// torques and failures, to the bit, in both frame modes, for intact, failing and broken bonds and
// for coincident centres.
#include <catch2/catch.hpp>

#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "models/bond_batch.hpp"
#include "models/bond_parallel.hpp"

namespace {

using dem::BondParams;
using dem::Vec3;
using namespace dem::models;

bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool sameBits(const Vec3& a, const Vec3& b) { return sameBits(a.x(), b.x()) && sameBits(a.y(), b.y()) && sameBits(a.z(), b.z()); }

/// One bond's inputs.
struct Case {
  Vec3 xi, xj, vi, vj, wi, wj;
  double ri = 0.0, rj = 0.0;
  BondGeometry g{};
  int params = 0;
  BondState state;
};

/// The scalar model's result for one bond, with the contact geometry the engine built for it.
struct Reference {
  BondState state;
  Vec3 force, torqueI, torqueJ;
  double status = 0.0;  // as BondBatch::status
};

Reference reference(const Case& c, const BondParams& p, double dt, BondFrameMode mode) {
  Reference r;
  r.state = c.state;
  if (c.state.broken) {
    r.status = 2.0;
    return r;
  }
  const Vec3 d = c.xi - c.xj;
  const double dist = d.norm();
  const Vec3 n = dist > 0.0 ? Vec3(d / dist) : Vec3(Vec3::UnitZ());
  const double delta = c.ri + c.rj - dist;
  const Vec3 rcj = (c.rj - 0.5 * delta) * n;
  const Vec3 rci = rcj + c.xj - c.xi;
  const Vec3 vRel = (c.vi + c.wi.cross(rci)) - (c.vj + c.wj.cross(rcj));
  const Vec3 wRel = c.wi - c.wj;
  const BondLoad load = updateBond(r.state, p, c.g, n, vRel, wRel, dt, mode);
  if (load.brokeNow) {
    r.status = 1.0;
    return r;
  }
  r.force = load.force;
  r.torqueI = rci.cross(load.force) + load.moment;
  r.torqueJ = rcj.cross(-load.force) - load.moment;
  return r;
}

/// Random bonds near their strength: about half of them fail, some were broken before, one
/// lane in eight has coincident centres.
std::vector<Case> randomCases(int count, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), r(1.0e-3, 1.6e-3), gap(0.95, 1.05);
  auto vec = [&](double scale) -> Vec3 { return Vec3(u(rng), u(rng), u(rng)) * scale; };
  std::vector<Case> cases(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    Case& c = cases[static_cast<std::size_t>(k)];
    c.ri = r(rng), c.rj = r(rng);
    c.xi = vec(0.02);
    c.xj = k % 8 == 3 ? c.xi : Vec3(c.xi - (c.ri + c.rj) * gap(rng) * vec(1.0).normalized());
    c.vi = vec(0.1), c.vj = vec(0.1), c.wi = vec(20.0), c.wj = vec(20.0);
    c.g = *makeBondGeometry(0.5 * std::min(c.ri, c.rj));
    c.params = k % 3 == 0 ? 1 : 0;
    // Loads from well below to above what the strength allows (sigma_c = tau_c = 5e4 Pa).
    const double level = 0.15 + 0.5 * (u(rng) + 1.0);
    const double f = level * 5e4 * c.g.area, m = level * 5e4 * c.g.inertia / c.g.radius;
    c.state.normalForce = vec(f), c.state.shearForce = vec(f), c.state.twistMoment = vec(m), c.state.bendMoment = vec(m);
    if (k % 11 == 5) c.state = BondState{.broken = true};
  }
  return cases;
}

}  // namespace

TEST_CASE("bond batch: every lane matches the scalar parallel-bond model to the bit", "[kernel][batch]") {
  BondParams p0, p1;
  p0.normalStiffnessPerArea = 2e9, p0.shearStiffnessPerArea = 1e9, p0.criticalNormalStress = 5e4, p0.criticalShearStress = 5e4;
  p1.normalStiffnessPerArea = 8e9, p1.shearStiffnessPerArea = 3e9, p1.criticalNormalStress = 7e4, p1.criticalShearStress = 4e4;
  const BondParams* table[2] = {&p0, &p1};
  const double sn[2] = {p0.normalStiffnessPerArea, p1.normalStiffnessPerArea}, st[2] = {p0.shearStiffnessPerArea, p1.shearStiffnessPerArea};
  const double sc[2] = {p0.criticalNormalStress, p1.criticalNormalStress}, tc[2] = {p0.criticalShearStress, p1.criticalShearStress};
  const double dt = 1e-5;
  std::mt19937_64 rng(20261224);
  constexpr int cBonds = 101;  // three whole batches and a part one, from k0 = 0
  const std::vector<Case> cases = randomCases(cBonds, rng);

  for (const bool reproject : {true, false}) {
    INFO("frame mode: " << (reproject ? "Reproject" : "EdemRawVectors"));
    const BondFrameMode mode = reproject ? BondFrameMode::Reproject : BondFrameMode::EdemRawVectors;
    // The engine's layout: one sphere per bond end (sphere 2k is i, 2k + 1 is j).
    std::vector<Vec3> x;
    std::vector<double> radius;
    std::vector<SphereMotion> motion;
    std::vector<std::int32_t> bi, bj, bp;
    std::vector<double> alive, geometry[cBondGeometryFields], state[cBondStateFields];
    for (int k = 0; k < cBonds; ++k) {
      const Case& c = cases[static_cast<std::size_t>(k)];
      x.push_back(c.xi), x.push_back(c.xj);
      radius.push_back(c.ri), radius.push_back(c.rj);
      SphereMotion mi, mj;
      mi.velocity = c.vi, mi.omega = c.wi, mj.velocity = c.vj, mj.omega = c.wj;
      motion.push_back(mi), motion.push_back(mj);
      bi.push_back(2 * k), bj.push_back(2 * k + 1), bp.push_back(c.params);
      alive.push_back(c.state.broken ? 0.0 : 1.0);
      const double g[cBondGeometryFields] = {c.g.radius, c.g.area, c.g.polarInertia, c.g.inertia};
      for (int f = 0; f < cBondGeometryFields; ++f) geometry[f].push_back(g[f]);
      const Vec3* v[4] = {&c.state.normalForce, &c.state.shearForce, &c.state.twistMoment, &c.state.bendMoment};
      for (int f = 0; f < cBondStateFields; ++f) state[f].push_back((*v[f / 3])[f % 3]);
    }
    BondColumns cols;
    cols.i = bi.data(), cols.j = bj.data(), cols.params = bp.data(), cols.alive = alive.data();
    for (int f = 0; f < cBondGeometryFields; ++f) cols.geometry[f] = geometry[f].data();
    for (int f = 0; f < cBondStateFields; ++f) cols.state[f] = state[f].data();
    BondBatchData d;
    d.position = x.data()->data(), d.radius = radius.data(), d.motion = motion.data();
    d.sn = sn, d.st = st, d.sigmaC = sc, d.tauC = tc, d.reproject = reproject;

    int statusCount[3] = {0, 0, 0};
    for (int k0 = 0; k0 < cBonds; k0 += BondBatch::cLanes) {
      const int n = std::min(BondBatch::cLanes, cBonds - k0);
      BondBatch out;
      updateBondBatch(cols, static_cast<std::size_t>(k0), n, d, dt, out);
      for (int l = 0; l < n; ++l) {
        const std::size_t k = static_cast<std::size_t>(k0 + l);
        const Case& c = cases[k];
        const Reference ref = reference(c, *table[c.params], dt, mode);
        INFO("bond " << k << (c.xi == c.xj ? " (coincident centres)" : ""));
        REQUIRE(out.status[l] == ref.status);
        ++statusCount[static_cast<int>(ref.status)];
        CHECK(alive[k] == (ref.state.broken ? 0.0 : 1.0));
        CHECK(sameBits(Vec3(state[0][k], state[1][k], state[2][k]), ref.state.normalForce));
        CHECK(sameBits(Vec3(state[3][k], state[4][k], state[5][k]), ref.state.shearForce));
        CHECK(sameBits(Vec3(state[6][k], state[7][k], state[8][k]), ref.state.twistMoment));
        CHECK(sameBits(Vec3(state[9][k], state[10][k], state[11][k]), ref.state.bendMoment));
        if (ref.status != 0.0) continue;
        CHECK(sameBits(Vec3(out.fx[l], out.fy[l], out.fz[l]), ref.force));
        CHECK(sameBits(Vec3(out.tix[l], out.tiy[l], out.tiz[l]), ref.torqueI));
        CHECK(sameBits(Vec3(out.tjx[l], out.tjy[l], out.tjz[l]), ref.torqueJ));
      }
    }
    // Every kind of lane was there: intact, failing now, broken before.
    CHECK(statusCount[0] > 10);
    CHECK(statusCount[1] > 10);
    CHECK(statusCount[2] > 5);
  }
}
