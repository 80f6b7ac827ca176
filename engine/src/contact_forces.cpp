// The per-contact loop. Sphere-sphere geometry (physics.md 0) is computed inline here rather than
// in a separate narrow-phase pass: the pair list already is the narrow-phase candidate list, and
// fusing saves one write and read of every contact's geometry per step. Wall geometry comes from
// walls.cpp (wallFeatures), the law from models/contact_law.hpp (switch over LawId, no virtual
// calls).
#include "contact_forces.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <unordered_map>

#include "merged_contacts.hpp"
#include "models/contact_law.hpp"
#include "models/hertz_batch.hpp"
#include "world_impl.hpp"

namespace dem {
namespace {

using models::ContactHistory;
using models::ContactInput;
using models::ContactOutput;

struct PairResult {
  Vec3 force;    // on i
  Vec3 torqueI;  // about centre of i
  Vec3 torqueJ;  // about centre of j
};

/// Sphere-sphere contact k. Returns false when not touching (history cleared).
[[gnu::always_inline]] inline bool spherePair(const WorldImpl& w, std::size_t i, std::size_t j, ContactHistory& h, double dt, double invDt, PairResult& r,
                       ContactEvent* ev, double forceScale = 1.0, double dampMassScale = 1.0) {
  const SphereStore& s = w.spheres;
  const Vec3 d = s.position[i] - s.position[j];
  const double ri = s.radius[i], rj = s.radius[j];
  const double rsum = ri + rj;
  const double r2 = d.squaredNorm();
  const models::PairParams& p = w.table.at(s.material[i], s.material[j]);
  const bool jkr = models::isJkrLaw(p.law);
  if (r2 >= rsum * rsum) {
    const double reach = rsum + w.reach;
    if (!jkr || r2 >= reach * reach) {
      if (h.active || h.touched) h.clear();
      return false;
    }
  }
  const double dist = std::sqrt(r2);
  ContactInput in;
  in.n = dist > 0.0 ? Vec3(d * (1.0 / dist)) : Vec3(Vec3::UnitZ());
  in.delta = rsum - dist;
  in.rStar = ri * rj / rsum;
  if (jkr && !models::jkrInteraction(p, in.rStar, in.delta, h)) {
    if (h.active) h.clear();
    return false;
  }
  const double ai = ri - 0.5 * in.delta, aj = rj - 0.5 * in.delta;
  const Vec3 rci = -ai * in.n, rcj = aj * in.n;
  in.omegaI = s.omega[i];
  in.omegaJ = s.omega[j];
  in.vRel = (s.velocity[i] + in.omegaI.cross(rci)) - (s.velocity[j] + in.omegaJ.cross(rcj));
  const double invM = s.invMass[i] + s.invMass[j];
  if (!(invM > 0.0)) {  // two frozen bodies
    h.active = 0;
    return false;
  }
  in.mStar = 1.0 / invM;
  in.dt = dt;
  in.invDt = invDt;
  in.forceScale = forceScale;
  in.dampMassScale = dampMassScale;
  if (p.law == models::LawId::HertzCdt || p.law == models::LawId::HertzJkrCdt) {
    in.leverI = s.simple[i] ? ai : (s.comOffset[i] + rci).norm();
    in.leverJ = s.simple[j] ? aj : (s.comOffset[j] + rcj).norm();
    in.omegaMagI = s.omegaMag[i];
    in.omegaMagJ = s.omegaMag[j];
    in.omegaInvI = s.omegaInv[i];
    in.omegaInvJ = s.omegaInv[j];
    in.inertiaI = s.inertia[i];
    in.inertiaJ = s.inertia[j];
  } else if (p.law == models::LawId::HertzEpsd || p.law == models::LawId::HertzJkrEpsd) {
    const double li2 = (s.comOffset[i] + rci).squaredNorm(), lj2 = (s.comOffset[j] + rcj).squaredNorm();
    const double invA = s.invMass[i] > 0.0 ? 1.0 / (s.inertia[i] + li2 / s.invMass[i]) : 0.0;
    const double invB = s.invMass[j] > 0.0 ? 1.0 / (s.inertia[j] + lj2 / s.invMass[j]) : 0.0;
    in.rollInertia = 1.0 / (invA + invB);
  }
  ContactOutput out;
  models::evaluateContact(p, in, h, out);
  h.active = 1;
  r.force = out.fn * in.n + out.ft;
  r.torqueI = rci.cross(r.force) + out.torqueI;
  r.torqueJ = rcj.cross(-r.force) + out.torqueJ;
  if (ev) {
    ev->sphereA = static_cast<SphereIndex>(i);
    ev->sphereB = static_cast<SphereIndex>(j);
    ev->bodyA = s.body[i];
    ev->bodyB = s.body[j];
    ev->point = s.position[i] + rci;
    ev->normal = in.n;
    ev->overlap = in.delta;
    ev->normalForce = out.fn;
    ev->tangentialForce = out.ft;
  }
  return true;
}

struct WallResult {
  Vec3 force = Vec3::Zero();       // on the sphere
  Vec3 torque = Vec3::Zero();      // about the sphere centre
  Vec3 wallTorque = Vec3::Zero();  // on the wall about its origin
  int contacts = 0;
};

/// All features of sphere s against wall wi; updates the slots of `hist`.
inline void sphereWall(const WorldImpl& w, std::size_t si, std::size_t wi, WallHistory& hist, double dt, double invDt, WallResult& r,
                       std::vector<ContactEvent>* events, const double* scale = nullptr, const double* dampScale = nullptr) {
  const SphereStore& s = w.spheres;
  const WallData& wall = w.walls[wi];
  const double R = s.radius[si];
  const double mergeCos = w.mergeCos;
  WallFeature f[cMaxWallFeatures];
  const models::PairParams& p = w.table.at(s.material[si], wall.def.material);
  const bool jkr = models::isJkrLaw(p.law);
  const int nf = wallFeatures(wall, s.position[si], R, jkr ? w.reach : 0.0, mergeCos, f);
  bool used[cMaxWallFeatures] = {false, false, false};
  for (int k = 0; k < nf; ++k) {
    if (!jkr && f[k].distance >= R) continue;
    // Match the feature to a history slot: same face id, or (mesh) the closest previous normal.
    int slot = -1;
    double bestDot = std::cos(30.0 * M_PI / 180.0);
    for (int m = 0; m < cMaxWallFeatures; ++m) {
      if (used[m] || hist.slot[m].feature != f[k].feature) continue;
      if (f[k].feature >= 0) { slot = m; break; }
      const double dd = hist.slot[m].normal.dot(f[k].normal);
      if (dd > bestDot) { bestDot = dd; slot = m; }
    }
    if (slot < 0) {
      for (int m = 0; m < cMaxWallFeatures; ++m) {
        if (!used[m] && hist.slot[m].feature == -1) { slot = m; break; }
      }
    }
    if (slot < 0) {
      for (int m = 0; m < cMaxWallFeatures; ++m) if (!used[m]) { slot = m; break; }
      hist.slot[slot] = WallSlot{};
    }
    WallSlot& sl = hist.slot[slot];
    if (jkr && !models::jkrInteraction(p, R, R - f[k].distance, sl.history)) continue;  // slot is cleared below
    used[slot] = true;
    sl.feature = f[k].feature;
    sl.normal = f[k].normal;
    ContactInput in;
    in.n = f[k].normal;
    in.delta = R - f[k].distance;
    const double ai = R - 0.5 * in.delta;
    const Vec3 rci = -ai * in.n;
    const Vec3 xc = s.position[si] + rci;
    in.omegaI = s.omega[si];
    in.omegaMagI = s.omegaMag[si];
    in.omegaInvI = s.omegaInv[si];
    in.omegaJ = wall.state.angularVelocity;
    in.vRel = (s.velocity[si] + in.omegaI.cross(rci)) - wallPointVelocity(wall.state, xc);
    in.rStar = R;
    in.mStar = 1.0 / s.invMass[si];
    in.dt = dt;
    in.invDt = invDt;
    const double lever2 = (s.comOffset[si] + rci).squaredNorm();
    in.leverI = std::sqrt(lever2);
    in.leverJ = 0.0;
    in.inertiaI = s.inertia[si];
    in.rollInertia = s.inertia[si] + lever2 * in.mStar;
    if (scale) {
      in.forceScale = scale[k];
      in.dampMassScale = dampScale[k];
    }
    ContactOutput out;
    models::evaluateContact(p, in, sl.history, out);
    sl.history.active = 1;
    const Vec3 F = out.fn * in.n + out.ft;
    r.force += F;
    r.torque += rci.cross(F) + out.torqueI;
    r.wallTorque += (xc - wall.state.pose.translation()).cross(-F) + out.torqueJ;
    ++r.contacts;
    if (events) {
      ContactEvent ev;
      ev.sphereA = static_cast<SphereIndex>(si);
      ev.bodyA = s.body[si];
      ev.wall = static_cast<WallIndex>(wi);
      ev.point = xc;
      ev.normal = in.n;
      ev.overlap = in.delta;
      ev.normalForce = out.fn;
      ev.tangentialForce = out.ft;
      events->push_back(ev);
    }
  }
  for (int m = 0; m < cMaxWallFeatures; ++m) {
    if (!used[m] && hist.slot[m].feature != -1) hist.slot[m] = WallSlot{};
  }
}

/// Multiple-contact-point correction (physics.md 4): counts the active element contacts N_IJ of
/// every body pair (and body-wall pair) before the force pass and sets each sub-contact's weight:
/// Average w = 1/N, OverlapWeighted w = delta_k / sum delta, DampingMass: m*/N in the damping.
/// Pairs of two lone spheres always have N = 1 and are skipped. Serial, in list order.
void computeMultiContactWeights(WorldImpl& w) {
  const SphereStore& s = w.spheres;
  const MultiContact mode = w.settings.multiContact;
  struct Agg { int n = 0; double sumDelta = 0.0; };
  const std::size_t np = w.pairs.size(), nwp = w.wallPairs.size();
  w.pairScale.assign(np, 1.0);
  w.pairDampScale.assign(np, 1.0);
  w.wallScale.assign(nwp * cMaxWallFeatures, 1.0);
  w.wallDampScale.assign(nwp * cMaxWallFeatures, 1.0);
  std::unordered_map<std::uint64_t, Agg> agg;
  auto key = [](std::uint64_t a, std::uint64_t b) { return (a << 32) | b; };
  std::vector<double> delta(np, 0.0);
  for (std::size_t k = 0; k < np; ++k) {
    const auto i = static_cast<std::size_t>(w.pairs.first[k]), j = static_cast<std::size_t>(w.pairs.second[k]);
    if (s.simple[i] && s.simple[j]) continue;
    const double d = s.radius[i] + s.radius[j] - (s.position[i] - s.position[j]).norm();
    if (d <= 0.0) continue;
    delta[k] = d;
    auto bi = static_cast<std::uint64_t>(s.body[i]), bj = static_cast<std::uint64_t>(s.body[j]);
    if (bi > bj) std::swap(bi, bj);
    Agg& a = agg[key(bi, bj)];
    ++a.n;
    a.sumDelta += d;
  }
  auto assign = [&](double d, const Agg& a, double& scale, double& damp) {
    switch (mode) {
      case MultiContact::Average: scale = 1.0 / a.n; break;
      case MultiContact::OverlapWeighted: scale = d / a.sumDelta; break;
      case MultiContact::DampingMass: damp = 1.0 / a.n; break;
      default: break;
    }
  };
  for (std::size_t k = 0; k < np; ++k) {
    if (delta[k] <= 0.0) continue;
    auto bi = static_cast<std::uint64_t>(s.body[static_cast<std::size_t>(w.pairs.first[k])]);
    auto bj = static_cast<std::uint64_t>(s.body[static_cast<std::size_t>(w.pairs.second[k])]);
    if (bi > bj) std::swap(bi, bj);
    assign(delta[k], agg[key(bi, bj)], w.pairScale[k], w.pairDampScale[k]);
  }
  // Body-wall pairs: the wall is "body J".
  agg.clear();
  std::vector<double> wd(nwp * cMaxWallFeatures, 0.0);
  for (std::size_t e = 0; e < nwp; ++e) {
    const auto si = static_cast<std::size_t>(w.wallPairs.sphere[e]);
    if (s.simple[si]) continue;
    const auto wi = static_cast<std::size_t>(w.wallPairs.wall[e]);
    WallFeature f[cMaxWallFeatures];
    const int nf = wallFeatures(w.walls[wi], s.position[si], s.radius[si], 0.0, w.mergeCos, f);
    for (int m = 0; m < nf; ++m) {
      const double d = s.radius[si] - f[m].distance;
      if (d <= 0.0) continue;
      wd[e * cMaxWallFeatures + static_cast<std::size_t>(m)] = d;
      Agg& a = agg[key(static_cast<std::uint64_t>(s.body[si]), wi)];
      ++a.n;
      a.sumDelta += d;
    }
  }
  for (std::size_t e = 0; e < nwp; ++e) {
    const auto si = static_cast<std::size_t>(w.wallPairs.sphere[e]);
    for (std::size_t m = 0; m < static_cast<std::size_t>(cMaxWallFeatures); ++m) {
      const double d = wd[e * cMaxWallFeatures + m];
      if (d <= 0.0) continue;
      assign(d, agg[key(static_cast<std::uint64_t>(s.body[si]), static_cast<std::uint64_t>(w.wallPairs.wall[e]))],
             w.wallScale[e * cMaxWallFeatures + m], w.wallDampScale[e * cMaxWallFeatures + m]);
    }
  }
}

/// What pairRange() needs besides the world.
struct PairRangeSettings {
  double dt = 0.0, invDt = 0.0;
  bool weighted = false;  ///< multi-contact weights (computeMultiContactWeights) apply
  bool merge = false;     ///< MultiContact::Merge: merged body pairs are computed elsewhere
};

/// Pairs [k0, k1) of the pair list: force on i and the torques of pair k into f/ti/tj[k - k0],
/// act[k - k0] = 1 if it is an active contact, its event into ev[k - k0] (if ev). Touching pairs of
/// a batchable law go through the batch kernel, the others through spherePair(). Returns the
/// number of active contacts.
std::size_t pairRange(WorldImpl& w, const PairRangeSettings& rs, std::size_t k0, std::size_t k1, Vec3* f, Vec3* ti,
                      Vec3* tj, std::uint8_t* act, ContactEvent* ev) {
  const SphereStore& s = w.spheres;
  models::HertzBatch b;
  models::HertzBatchData bd;
  bd.position = s.position.data()->data();
  bd.velocity = s.velocity.data()->data();
  bd.omega = s.omega.data()->data();
  bd.comOffset = s.comOffset.data()->data();
  bd.radius = s.radius.data();
  bd.omegaMag = s.omegaMag.data();
  bd.omegaInv = s.omegaInv.data();
  bd.invMass = s.invMass.data();
  bd.inertia = s.inertia.data();
  bd.params = &w.table.columns;
  static_assert(sizeof(ContactHistory) % sizeof(double) == 0 && offsetof(ContactHistory, xi) == 0);
  bd.spring = w.history.data()->xi.data();
  bd.springStride = static_cast<int>(sizeof(ContactHistory) / sizeof(double));
  int lanes = 0;
  std::size_t active = 0;
  auto flush = [&] {
    models::evaluateHertzBatch(b, lanes, bd, rs.dt);
    for (int l = 0; l < lanes; ++l) {
      ContactHistory& h = w.history[static_cast<std::size_t>(b.k[l])];
      h.xi = Vec3(b.xix[l], b.xiy[l], b.xiz[l]);
      h.active = 1;
      const auto o = static_cast<std::size_t>(b.o[l]);
      f[o] = Vec3(b.fx[l], b.fy[l], b.fz[l]);
      ti[o] = Vec3(b.tix[l], b.tiy[l], b.tiz[l]);
      tj[o] = Vec3(b.tjx[l], b.tjy[l], b.tjz[l]);
    }
    if (ev) {
      for (int l = 0; l < lanes; ++l) {
        const auto i = static_cast<std::size_t>(b.i[l]), j = static_cast<std::size_t>(b.j[l]);
        ContactEvent& e = ev[b.o[l]];
        const Vec3 n(b.nx[l], b.ny[l], b.nz[l]);
        e.sphereA = static_cast<SphereIndex>(i);
        e.sphereB = static_cast<SphereIndex>(j);
        e.bodyA = s.body[i];
        e.bodyB = s.body[j];
        e.point = s.position[i] + (-b.ai[l] * n);
        e.normal = n;
        e.overlap = b.delta[l];
        e.normalForce = b.fn[l];
        e.tangentialForce = Vec3(b.ftx[l], b.fty[l], b.ftz[l]);
      }
    }
    active += static_cast<std::size_t>(lanes);
    lanes = 0;
  };
  for (std::size_t k = k0; k < k1; ++k) {
    const std::size_t o = k - k0;
    act[o] = 0;
    const auto i = static_cast<std::size_t>(w.pairs.first[k]), j = static_cast<std::size_t>(w.pairs.second[k]);
    if (rs.merge && mergesPair(w, i, j)) continue;  // computeMergedContacts
    const models::PairParams& p = w.table.at(s.material[i], s.material[j]);
    if (!rs.weighted && models::batchable(p)) {
      const Vec3 d = s.position[i] - s.position[j];
      const double rsum = s.radius[i] + s.radius[j];
      const double r2 = d.squaredNorm();
      ContactHistory& h = w.history[k];
      if (r2 >= rsum * rsum) {
        if (h.active || h.touched) h.clear();
        continue;
      }
      if (r2 > 0.0 && s.invMass[i] + s.invMass[j] > 0.0) {
        act[o] = 1;
        b.i[lanes] = static_cast<std::int32_t>(i);
        b.j[lanes] = static_cast<std::int32_t>(j);
        b.k[lanes] = static_cast<std::int32_t>(k);
        b.o[lanes] = static_cast<std::int32_t>(o);
        b.p[lanes] = static_cast<std::int32_t>(static_cast<std::size_t>(s.material[i]) * w.table.count +
                                              static_cast<std::size_t>(s.material[j]));
        if (++lanes == models::HertzBatch::cLanes) flush();
        continue;
      }
    }
    PairResult r;
    const double sc = rs.weighted ? w.pairScale[k] : 1.0, dsc = rs.weighted ? w.pairDampScale[k] : 1.0;
    if (!spherePair(w, i, j, w.history[k], rs.dt, rs.invDt, r, ev ? &ev[o] : nullptr, sc, dsc)) continue;
    act[o] = 1;
    ++active;
    f[o] = r.force;
    ti[o] = r.torqueI;
    tj[o] = r.torqueJ;
  }
  if (lanes > 0) flush();
  return active;
}

}  // namespace

void computeContactForces(WorldImpl& w) {
  SphereStore& s = w.spheres;
  const std::size_t ns = s.size();
  const std::size_t np = w.pairs.size();
  const std::size_t nwp = w.wallPairs.size();
  const double dt = w.settings.timeStep;
  const double invDt = 1.0 / dt;
  const int nt = std::max(1, w.settings.threads);
  const bool record = w.settings.recordContacts;
  if (record) w.events.clear();
  std::size_t active = 0;
  const bool merge = w.settings.multiContact == MultiContact::Merge;
  const bool weighted = w.settings.multiContact != MultiContact::None && !merge;
  if (weighted) computeMultiContactWeights(w);
  auto ws = [&](std::size_t e) { return weighted ? &w.wallScale[e * cMaxWallFeatures] : nullptr; };
  auto wdp = [&](std::size_t e) { return weighted ? &w.wallDampScale[e * cMaxWallFeatures] : nullptr; };
  const PairRangeSettings rs{dt, invDt, weighted, merge};

  // Sphere-sphere pairs. One thread: windows of pairs scattered onto the spheres in pair order.
  // Several: every pair's result stored, then gathered per sphere in the same order, so the sums
  // (and the bits) do not depend on the thread count.
  std::vector<ContactEvent> pairEvents;
  if (record) pairEvents.resize(np);
  PairForces& pf = w.pairForces;
  updateLiveSets(w);
  const std::size_t nLive = w.liveAll ? ns : w.liveSpheres.size();
  auto liveSphere = [&](std::size_t idx) { return w.liveAll ? idx : static_cast<std::size_t>(w.liveSpheres[idx]); };
  if (nt == 1) {
    for (std::size_t idx = 0; idx < nLive; ++idx) {
      const std::size_t k = liveSphere(idx);
      s.force[k].setZero();
      s.torque[k].setZero();
    }
    constexpr std::size_t cWindow = 256;
    Vec3 f[cWindow], ti[cWindow], tj[cWindow];
    std::uint8_t act[cWindow];
    for (std::size_t k0 = 0; k0 < np; k0 += cWindow) {
      const std::size_t k1 = std::min(np, k0 + cWindow);
      active += pairRange(w, rs, k0, k1, f, ti, tj, act, record ? &pairEvents[k0] : nullptr);
      for (std::size_t k = k0; k < k1; ++k) {
        if (!act[k - k0]) continue;
        const auto i = static_cast<std::size_t>(w.pairs.first[k]), j = static_cast<std::size_t>(w.pairs.second[k]);
        s.force[i] += f[k - k0];
        s.torque[i] += ti[k - k0];
        s.force[j] -= f[k - k0];
        s.torque[j] += tj[k - k0];
      }
    }
  } else {
    pf.force.resize(np);
    pf.torqueI.resize(np);
    pf.torqueJ.resize(np);
    pf.active.resize(np);
    constexpr std::size_t cChunk = 1024;
    const auto chunks = static_cast<std::int64_t>((np + cChunk - 1) / cChunk);
#pragma omp parallel for schedule(static) num_threads(nt) reduction(+ : active)
    for (std::int64_t c = 0; c < chunks; ++c) {
      const std::size_t k0 = static_cast<std::size_t>(c) * cChunk, k1 = std::min(np, k0 + cChunk);
      active += pairRange(w, rs, k0, k1, &pf.force[k0], &pf.torqueI[k0], &pf.torqueJ[k0], &pf.active[k0],
                          record ? &pairEvents[k0] : nullptr);
    }
  }

  // Sphere-wall entries.
  std::vector<std::vector<ContactEvent>> wallEvents;
  if (record) wallEvents.resize(nwp);
  std::vector<int> wallCount(nwp, 0);
#pragma omp parallel for schedule(static) num_threads(nt) if (nt > 1 && nwp > 256)
  for (std::int64_t ee = 0; ee < static_cast<std::int64_t>(nwp); ++ee) {
    const auto e = static_cast<std::size_t>(ee);
    WallResult r2;
    if (merge && mergesWallEntry(w, static_cast<std::size_t>(w.wallPairs.sphere[e]))) {
      w.wallForces.force[e] = w.wallForces.torque[e] = w.wallForces.wallTorque[e] = Vec3::Zero();
      continue;  // wallCount[e] stays 0
    }
    sphereWall(w, static_cast<std::size_t>(w.wallPairs.sphere[e]), static_cast<std::size_t>(w.wallPairs.wall[e]),
               w.wallHistory[e], dt, invDt, r2, record ? &wallEvents[e] : nullptr, ws(e), wdp(e));
    w.wallForces.force[e] = r2.force;
    w.wallForces.torque[e] = r2.torque;
    w.wallForces.wallTorque[e] = r2.wallTorque;
    wallCount[e] = r2.contacts;
  }
  for (std::size_t e = 0; e < nwp; ++e) active += static_cast<std::size_t>(wallCount[e]);

  const PairList& pl = w.pairs;
  const bool gather = nt > 1;
#pragma omp parallel for schedule(static) num_threads(nt) if (gather)
  for (std::int64_t ss = 0; ss < static_cast<std::int64_t>(nLive); ++ss) {
    const auto si = liveSphere(static_cast<std::size_t>(ss));
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    if (gather) {
      // Same order as the serial scatter: pairs with si as j come from earlier rows.
      for (auto c = pl.colStart[si]; c < pl.colStart[si + 1]; ++c) {
        const auto k = static_cast<std::size_t>(pl.colPair[static_cast<std::size_t>(c)]);
        if (!pf.active[k]) continue;
        f -= pf.force[k];
        t += pf.torqueJ[k];
      }
      for (auto k = static_cast<std::size_t>(pl.rowStart[si]); k < static_cast<std::size_t>(pl.rowStart[si + 1]); ++k) {
        if (!pf.active[k]) continue;
        f += pf.force[k];
        t += pf.torqueI[k];
      }
    } else {
      f = s.force[si];
      t = s.torque[si];
    }
    for (auto e = static_cast<std::size_t>(w.wallPairs.rowStart[si]); e < static_cast<std::size_t>(w.wallPairs.rowStart[si + 1]); ++e) {
      if (wallCount[e] == 0) continue;
      f += w.wallForces.force[e];
      t += w.wallForces.torque[e];
    }
    s.force[si] = f;
    s.torque[si] = t;
  }
  if (record) {
    for (std::size_t k = 0; k < np; ++k)
      if (w.history[k].active) w.events.push_back(pairEvents[k]);
    for (auto& v : wallEvents) w.events.insert(w.events.end(), v.begin(), v.end());
  }
  w.activeContacts = active;

  // Wall loads (serial, entry order).
  for (auto& wall : w.walls) wall.load = WallLoad{};
  for (std::size_t e = 0; e < nwp; ++e) {
    WallData& wall = w.walls[static_cast<std::size_t>(w.wallPairs.wall[e])];
    wall.load.force -= w.wallForces.force[e];
    wall.load.torque += w.wallForces.wallTorque[e];
  }
  if (merge) w.activeContacts += computeMergedContacts(w);

}

void accumulateBodyForces(WorldImpl& w) {
  SphereStore& s = w.spheres;
  BodyStore& b = w.bodies;
  const int nt = std::max(1, w.settings.threads);
  updateLiveSets(w);
  const std::size_t nb = w.liveAll ? b.size() : w.liveBodies.size();
#pragma omp parallel for schedule(static) num_threads(nt) if (nb > 4096)
  for (std::int64_t bb = 0; bb < static_cast<std::int64_t>(nb); ++bb) {
    const auto bi = w.liveAll ? static_cast<std::size_t>(bb) : static_cast<std::size_t>(w.liveBodies[static_cast<std::size_t>(bb)]);
    const auto first = static_cast<std::size_t>(b.firstSphere[bi]);
    if (b.simple[bi]) {
      b.force[bi] = s.force[first];
      b.torque[bi] = s.torque[first];
      continue;
    }
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (std::size_t k = first; k < first + static_cast<std::size_t>(b.sphereCount[bi]); ++k) {
      f += s.force[k];
      t += s.comOffset[k].cross(s.force[k]) + s.torque[k];
    }
    b.force[bi] = f;
    b.torque[bi] = t;
  }
}

void updateLiveSets(WorldImpl& w) {
  if (w.liveValid) return;
  w.liveValid = true;
  SphereStore& s = w.spheres;
  BodyStore& b = w.bodies;
  const std::size_t ns = s.size(), nb = b.size();
  std::vector<std::uint8_t> live(ns, 0), moving(ns, 0);
  for (std::size_t k = 0; k < ns; ++k)
    if (!b.fixed[static_cast<std::size_t>(s.body[k])]) live[k] = moving[k] = 1;
  for (const auto& g : w.kinematic)
    for (BodyIndex bi : g.bodies) {
      const auto first = static_cast<std::size_t>(b.firstSphere[static_cast<std::size_t>(bi)]);
      for (std::size_t k = first; k < first + static_cast<std::size_t>(b.sphereCount[static_cast<std::size_t>(bi)]); ++k) moving[k] = 1;
    }
  for (std::size_t k = 0; k < w.pairs.size(); ++k)
    live[static_cast<std::size_t>(w.pairs.first[k])] = live[static_cast<std::size_t>(w.pairs.second[k])] = 1;
  for (SphereIndex k : w.wallPairs.sphere) live[static_cast<std::size_t>(k)] = 1;
  for (const Bond& bd : w.bonds) live[static_cast<std::size_t>(bd.i)] = live[static_cast<std::size_t>(bd.j)] = 1;

  w.liveSpheres.clear();
  w.movingSpheres.clear();
  std::vector<std::uint8_t> liveBody(nb, 0);
  for (std::size_t k = 0; k < ns; ++k) {
    if (moving[k]) w.movingSpheres.push_back(static_cast<std::int32_t>(k));
    if (live[k]) {
      w.liveSpheres.push_back(static_cast<std::int32_t>(k));
      liveBody[static_cast<std::size_t>(s.body[k])] = 1;
    } else {
      s.force[k].setZero();
      s.torque[k].setZero();
    }
  }
  w.liveBodies.clear();
  for (std::size_t k = 0; k < nb; ++k) {
    if (liveBody[k]) {
      w.liveBodies.push_back(static_cast<std::int32_t>(k));
    } else {
      b.force[k].setZero();
      b.torque[k].setZero();
    }
  }
  w.liveAll = w.liveSpheres.size() == ns;
  w.movingAll = w.movingSpheres.size() == ns;
  // Every index: drop the lists, the passes then run over 0..n-1 directly.
  if (w.liveAll) w.liveSpheres = {}, w.liveBodies = {};
  if (w.movingAll) w.movingSpheres = {};
}

}  // namespace dem
