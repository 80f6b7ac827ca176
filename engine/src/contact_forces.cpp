// The per-contact loop. Sphere-sphere geometry (physics.md 0) is computed inline here rather than
// in a separate narrow-phase pass: the pair list already is the narrow-phase candidate list, and
// fusing saves one write and read of every contact's geometry per step. Wall geometry comes from
// walls.cpp (wallFeatures), the law from models/contact_law.hpp (switch over LawId, no virtual
// calls).
#include "contact_forces.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <thread>
#include <unordered_map>

#include "integrate.hpp"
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
  in.omegaI = s.motion[i].omega;
  in.omegaJ = s.motion[j].omega;
  in.vRel = (s.motion[i].velocity + in.omegaI.cross(rci)) - (s.motion[j].velocity + in.omegaJ.cross(rcj));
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
    // A sphere centred on its body's centre of mass (every lone sphere) has the lever a_i.
    in.leverI = s.comOffset[i] == Vec3::Zero() ? ai : (s.comOffset[i] + rci).norm();
    in.leverJ = s.comOffset[j] == Vec3::Zero() ? aj : (s.comOffset[j] + rcj).norm();
    in.omegaMagI = s.motion[i].omegaMag;
    in.omegaMagJ = s.motion[j].omegaMag;
    in.omegaInvI = s.motion[i].omegaInv;
    in.omegaInvJ = s.motion[j].omegaInv;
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
  bool batched = false;            // the contacts went to the WallBatch, which adds them itself
};

/// Sphere-wall contacts of the plain law waiting for the batch kernel (models::evaluateHertzWallBatch),
/// one per lane, with what the flush needs to put the results where the scalar path would.
struct WallBatch {
  models::HertzBatch b;
  int lanes = 0;
  alignas(64) double spring[3 * models::HertzBatch::cLanes];  ///< the slots' springs (HertzBatchData::spring, stride 3)
  std::int32_t entry[models::HertzBatch::cLanes];   ///< wall entry
  std::int32_t wall[models::HertzBatch::cLanes];
  WallSlot* slot[models::HertzBatch::cLanes];
  Vec3 point[models::HertzBatch::cLanes];           ///< contact point xc (unit: m)
};

/// All features of sphere s against wall wi; updates the slots of `hist`. With a batch (not null),
/// the contacts of a batchable law (no JKR, no multi-contact weights, a free sphere) are queued
/// there for entry e instead (r.batched; flush() adds them).
template <class Flush>
inline void sphereWall(const WorldImpl& w, std::size_t si, std::size_t wi, WallHistory& hist, double dt, double invDt, WallResult& r,
                       std::vector<ContactEvent>* events, const double* scale, const double* dampScale, WallBatch* batch,
                       std::size_t e, Flush&& flush) {
  const SphereStore& s = w.spheres;
  const WallData& wall = w.walls[wi];
  const double R = s.radius[si];
  const double mergeCos = w.mergeCos;
  WallFeature f[cMaxWallFeatures];
  const std::size_t q = w.table.index(s.material[si], wall.def.material);
  const models::PairParams& p = w.table.params[q];
  const bool jkr = models::isJkrLaw(p.law);
  r.batched = batch && !scale && w.table.batchable[q] == 1 && s.invMass[si] > 0.0;
  const WallPairList& wp = w.wallPairs;
  const int nf = wallFeatures(wall, s.position[si], R, jkr ? w.reach : 0.0, mergeCos, f, wp.tri.data() + 3 * static_cast<std::size_t>(wp.triStart[e]),
                              wp.triStart[e + 1] - wp.triStart[e]);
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
    if (r.batched) {
      sl.history.active = 1;
      models::HertzBatch& b = batch->b;
      const int l = batch->lanes;
      b.i[l] = static_cast<std::int32_t>(si);
      b.k[l] = l;
      b.p[l] = static_cast<std::int32_t>(q);
      b.nx[l] = in.n.x(), b.ny[l] = in.n.y(), b.nz[l] = in.n.z();
      b.delta[l] = in.delta;
      b.ri[l] = R;
      b.invMassSum[l] = s.invMass[si];
      const Vec3 vw = wallPointVelocity(wall.state, xc);
      b.vwx[l] = vw.x(), b.vwy[l] = vw.y(), b.vwz[l] = vw.z();
      batch->spring[3 * l] = sl.history.xi.x(), batch->spring[3 * l + 1] = sl.history.xi.y(), batch->spring[3 * l + 2] = sl.history.xi.z();
      batch->entry[l] = static_cast<std::int32_t>(e);
      batch->wall[l] = static_cast<std::int32_t>(wi);
      batch->slot[l] = &sl;
      batch->point[l] = xc;
      if (++batch->lanes == models::HertzBatch::cLanes) flush();
      continue;
    }
    in.omegaI = s.motion[si].omega;
    in.omegaMagI = s.motion[si].omegaMag;
    in.omegaInvI = s.motion[si].omegaInv;
    in.omegaJ = wall.state.angularVelocity;
    in.vRel = (s.motion[si].velocity + in.omegaI.cross(rci)) - wallPointVelocity(wall.state, xc);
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

/// Lane l of the batch: spheres i, j, contact k, parameter column q, and the geometry the pair
/// filter computed (x_i - x_j, its squared norm, the radii, 1/m_i + 1/m_j).
[[gnu::always_inline]] inline void writeLane(models::HertzBatch& b, int l, std::size_t i, std::size_t j, std::size_t k, std::size_t q, double dx,
                                             double dy, double dz, double r2, double ri, double rj, double ims) {
  b.i[l] = static_cast<std::int32_t>(i);
  b.j[l] = static_cast<std::int32_t>(j);
  b.k[l] = static_cast<std::int32_t>(k);
  b.p[l] = static_cast<std::int32_t>(q);
  b.dx[l] = dx;
  b.dy[l] = dy;
  b.dz[l] = dz;
  b.r2[l] = r2;
  b.ri[l] = ri;
  b.rj[l] = rj;
  b.invMassSum[l] = ims;
}

/// How many pairs ahead pairRangeT prefetches the kernel's gather and scatter (8 and 16 measured
/// the same at 200k spheres), and the filter's own loads (32: 16 and 48 measured no better).
constexpr std::size_t cPrefetchPairs = 8;
constexpr std::size_t cPrefetchFar = 32;

/// Pairs [k0, k1) of the pair list: calls sink(i, j, force on i, torque on i, torque on j) for
/// every active contact, in pair order, and writes its event into ev[k - k0] (if ev). Touching
/// pairs of a batchable law go through the batch kernel, the others through spherePair(); a
/// pending batch is flushed before a scalar pair so that the order holds. Returns the number of
/// active contacts.
/// OneLaw: a single material whose pairs the batch takes (q = 0 for every pair, no material loads).
/// Prefetch: the partner's data are prefetched cPrefetchPairs ahead (WorldSettings::prefetchSpheres).
template <bool OneLaw, bool Prefetch, class Sink>
std::size_t pairRangeT(WorldImpl& w, const PairRangeSettings& rs, std::size_t k0, std::size_t k1, Sink&& sink, ContactEvent* ev) {
  if (k0 >= k1) return 0;  // no pairs: the columns below may be empty (data() of an empty vector is null)
  const SphereStore& s = w.spheres;
  models::HertzBatch b;
  models::HertzBatchData bd;
  bd.position = s.position.data()->data();
  bd.motion = s.motion.data();
  bd.comOffset = s.comOffset.data()->data();
  bd.radius = s.radius.data();
  bd.invMass = s.invMass.data();
  bd.inertia = s.inertia.data();
  bd.simple = s.simple.data();
  bd.allLone = w.allLone;
  bd.uniform = OneLaw;
  bd.params = &w.table.columns;
  PairHistory& hist = w.history;
  Vec3* xi = hist.xi.data();
  std::uint8_t* state = hist.state.data();
  bd.spring = xi->data();
  bd.springStride = 3;
  const std::uint8_t* batchQ = w.table.batchable.data();  // 1 = a Hertz law, 2 = a JKR law
  const models::PairParams* params = w.table.params.data();
  double* const jkrA = hist.jkrRadius.data();  // held while the table has a JKR law
  const double jkrReach = w.reach;
  bool jkrLanes = false;  // the pending batch has JKR lanes
  const std::size_t nMat = w.table.count;
  const double* X = bd.position;
  const double* R = bd.radius;
  const double* invMass = bd.invMass;
  const MaterialId* mat = s.material.data();
  // Raw pointers: the history's state bytes may alias anything, so members of w would be
  // reloaded after every store.
  const SphereIndex* first = w.pairs.first.data();
  const SphereIndex* second = w.pairs.second.data();
  const Vec3* const F = s.force.data();
  const Vec3* const T = s.torque.data();
  auto flush = [&](int n) __attribute__((noinline)) {
    models::evaluateHertzBatch(b, n, bd, rs.dt);
    {
      // Local copies of the captured pointers: the byte stores may alias anything, and would make
      // the loop reload them through the closure after each.
      double* const XI = xi->data();
      std::uint8_t* const st = state;
      const models::HertzBatch& c = b;
      for (int l = 0; l < n; ++l) {
        const auto k = static_cast<std::size_t>(c.k[l]);
        XI[3 * k] = c.xix[l], XI[3 * k + 1] = c.xiy[l], XI[3 * k + 2] = c.xiz[l];
        st[k] |= 1;  // active
      }
      if (!OneLaw && jkrLanes) {
        // JKR lanes: the contact radius, and touched (the filter found the pair interacting).
        double* const A = jkrA;
        const double* const gamma = bd.params->gamma.data();
        for (int l = 0; l < n; ++l) {
          if (!(gamma[c.p[l]] > 0.0)) continue;
          const auto k = static_cast<std::size_t>(c.k[l]);
          A[k] = c.jkrA[l];
          st[k] |= 2;
        }
      }
      jkrLanes = false;
    }
    // A loop of its own, with a local copy of the sink: the byte stores above, and the vector
    // stores of Eigen, may alias anything, and would make the sink reload its pointers after each.
    auto add = sink;
    const models::HertzBatch& c = b;
    for (int l = 0; l < n; ++l) {
      add(static_cast<std::size_t>(c.i[l]), static_cast<std::size_t>(c.j[l]), Vec3(c.fx[l], c.fy[l], c.fz[l]),
          Vec3(c.tix[l], c.tiy[l], c.tiz[l]), Vec3(c.tjx[l], c.tjy[l], c.tjz[l]));
    }
    if (ev) {
      for (int l = 0; l < n; ++l) {
        const auto i = static_cast<std::size_t>(b.i[l]), j = static_cast<std::size_t>(b.j[l]);
        ContactEvent& e = ev[static_cast<std::size_t>(b.k[l]) - k0];
        const Vec3 nrm(b.nx[l], b.ny[l], b.nz[l]);
        e.sphereA = static_cast<SphereIndex>(i);
        e.sphereB = static_cast<SphereIndex>(j);
        e.bodyA = s.body[i];
        e.bodyB = s.body[j];
        e.point = s.position[i] + (-b.ai[l] * nrm);
        e.normal = nrm;
        e.overlap = b.delta[l];
        e.normalForce = b.fn[l];
        e.tangentialForce = Vec3(b.ftx[l], b.fty[l], b.ftz[l]);
      }
    }
  };
  const bool batching = !rs.weighted, merge = rs.merge;
  int lanes = 0;
  std::size_t active = 0;
  // Row by row (the list is sorted by i): the data of sphere i are loaded once for all its pairs.
  const std::int32_t* rowStart = w.pairs.rowStart.data();
  const auto iEnd = static_cast<std::size_t>(first[k1 - 1]) + 1;
  for (auto i = static_cast<std::size_t>(first[k0]); i < iEnd; ++i) {
    const std::size_t kb = std::max(static_cast<std::size_t>(rowStart[i]), k0);
    const std::size_t ke = std::min(static_cast<std::size_t>(rowStart[i + 1]), k1);
    const double pxi = X[3 * i], pyi = X[3 * i + 1], pzi = X[3 * i + 2], ri = R[i], imi = invMass[i];
    const std::size_t qi = OneLaw ? 0 : static_cast<std::size_t>(mat[i]) * nMat;
    for (std::size_t k = kb; k < ke; ++k) {
      const auto j = static_cast<std::size_t>(second[k]);
      if constexpr (Prefetch) {
        // The data that miss the cache in a large bed: the partner's motion record (the kernel's
        // gather), its force and torque (the scatter) and the spring. The partner of a pair
        // between layers lies a layer of spheres away; the hardware prefetchers apparently do not
        // run far enough ahead on these sparse streams. The filter's own loads of the partner
        // (position, radius, 1/m) are prefetched farther ahead: at the kernel's distance they
        // measured slower (the load follows at once), at 32 pairs 13-17 % faster at 200k.
        if (k + cPrefetchPairs < k1) {
          const auto jp = static_cast<std::size_t>(second[k + cPrefetchPairs]);
          __builtin_prefetch(bd.motion + jp);
          __builtin_prefetch(xi + k + cPrefetchPairs, 1);
          __builtin_prefetch(F + jp, 1);
          __builtin_prefetch(T + jp, 1);
        }
        if (k + cPrefetchFar < k1) {
          const auto jf = static_cast<std::size_t>(second[k + cPrefetchFar]);
          __builtin_prefetch(X + 3 * jf);
          __builtin_prefetch(R + jf);
          __builtin_prefetch(invMass + jf);
        }
      }
      if (!OneLaw && merge && mergesPair(w, i, j)) continue;  // computeMergedContacts
      const std::size_t q = OneLaw ? 0 : qi + static_cast<std::size_t>(mat[j]);
      if (OneLaw || (batching && batchQ[q] == 1)) {
        const double dx = pxi - X[3 * j], dy = pyi - X[3 * j + 1], dz = pzi - X[3 * j + 2];
        const double rj = R[j];
        const double rsum = ri + rj;
        const double r2 = dx * dx + dy * dy + dz * dz;
        const bool touching = r2 < rsum * rsum;
        const double ims = imi + invMass[j];
        // The lane is written whether or not it is kept (no branch on touching).
        writeLane(b, lanes, i, j, k, q, dx, dy, dz, r2, ri, rj, ims);
        const bool lane = touching & (r2 > 0.0) & (ims > 0.0);
        lanes += lane ? 1 : 0;
        // The branches below are rarely taken, so the filter runs without mispredictions.
        if (!touching & (state[k] != 0)) hist.clear(k);  // a contact that just ended
        if (lanes == models::HertzBatch::cLanes) {
          flush(lanes);
          active += static_cast<std::size_t>(lanes);
          lanes = 0;
        }
        if (lane | !touching) continue;
        // Touching but not for the batch (coincident centres, two frozen bodies): scalar path.
      } else if (!OneLaw && batching && batchQ[q] == 2) {
        // A JKR law: interacts from touch, or within reach (models::jkrInteraction), as spherePair()
        // decides; the pairs that interact go to the batch, with the warm start of the radius.
        const double dx = pxi - X[3 * j], dy = pyi - X[3 * j + 1], dz = pzi - X[3 * j + 2];
        const double rj = R[j];
        const double rsum = ri + rj, reach = rsum + jkrReach;
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (!(r2 < reach * reach)) {  // beyond reach (which is >= touch)
          if (state[k] != 0) hist.clear(k);
          continue;
        }
        const double delta = rsum - std::sqrt(r2), rStar = ri * rj / rsum;
        if (!models::jkrActive(params[q], rStar, delta, (state[k] & 2) != 0)) {
          // Not interacting: touched is reset, and a contact that just ended is cleared.
          if (state[k] & 1) hist.clear(k);
          else state[k] = 0;
          continue;
        }
        const double ims = imi + invMass[j];
        if ((r2 > 0.0) & (ims > 0.0)) {
          writeLane(b, lanes, i, j, k, q, dx, dy, dz, r2, ri, rj, ims);
          b.jkrA[lanes] = jkrA[k];
          jkrLanes = true;
          if (++lanes == models::HertzBatch::cLanes) {
            flush(lanes);
            active += static_cast<std::size_t>(lanes);
            lanes = 0;
          }
          continue;
        }
        // Coincident centres, two frozen bodies: the scalar path (the state is untouched so far).
      }
      if (lanes > 0) {
        flush(lanes);
        active += static_cast<std::size_t>(lanes);
        lanes = 0;
      }
      PairResult r;
      const double sc = rs.weighted ? w.pairScale[k] : 1.0, dsc = rs.weighted ? w.pairDampScale[k] : 1.0;
      ContactHistory h = hist.get(k);
      const bool on = spherePair(w, i, j, h, rs.dt, rs.invDt, r, ev ? &ev[k - k0] : nullptr, sc, dsc);
      hist.set(k, h);
      if (!on) continue;
      ++active;
      sink(i, j, r.force, r.torqueI, r.torqueJ);
    }
  }
  if (lanes > 0) {
    flush(lanes);
    active += static_cast<std::size_t>(lanes);
  }
  return active;
}

template <class Sink>
std::size_t pairRange(WorldImpl& w, const PairRangeSettings& rs, std::size_t k0, std::size_t k1, Sink&& sink, ContactEvent* ev) {
  const bool oneLaw = !rs.weighted && !rs.merge && w.table.count == 1 && w.table.batchable[0] == 1;
  // WorldSettings::prefetchSpheres: large beds, whose columns no longer fit the last-level cache.
  // Measured on the settle benchmark (README, Speed): faster at 200k spheres, a little slower at
  // 10k, where the data are in the cache anyway.
  if (w.largeBed())
    return oneLaw ? pairRangeT<true, true>(w, rs, k0, k1, sink, ev) : pairRangeT<false, true>(w, rs, k0, k1, sink, ev);
  return oneLaw ? pairRangeT<true, false>(w, rs, k0, k1, sink, ev) : pairRangeT<false, false>(w, rs, k0, k1, sink, ev);
}

/// The work of a thread's range, in units of one pair that the filter tests, as profiled on the
/// settle bed (10k spheres, one thread): a touching pair costs 1.4 more (the kernel and the
/// scatter), a sphere 2.4 (its integration, zeroing and row), a wall entry 5.7.
constexpr std::uint64_t cCostPair = 10, cCostTouching = 14, cCostSphere = 24, cCostWallEntry = 57;

/// Cuts the list into `ranges` ranges of whole rows, range t with share[t] of the work (the cost
/// constants above; equal shares if share does not have one per range; `active`: the pairs'
/// history states, touching = bit 0; `wallRow`: the wall entries of each sphere, or null), then
/// sets PairList::owner, sphereCut and pairCut.
void updatePairOwners(PairList& pl, std::size_t ns, int ranges, const std::uint8_t* active, const std::int32_t* wallRow,
                      const std::vector<double>& share) {
  if (pl.ownerRanges == ranges && pl.owner.size() == ns && pl.partialSlot.size() == ns) return;
  const auto nr = static_cast<std::size_t>(ranges);
  auto rowCost = [&](std::size_t i) {
    std::uint64_t c = cCostSphere;
    for (auto k = static_cast<std::size_t>(pl.rowStart[i]); k < static_cast<std::size_t>(pl.rowStart[i + 1]); ++k)
      c += cCostPair + ((active[k] & 1) != 0 ? cCostTouching : 0);
    if (wallRow) c += cCostWallEntry * static_cast<std::uint64_t>(wallRow[i + 1] - wallRow[i]);
    return c;
  };
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < ns; ++i) total += rowCost(i);
  pl.sphereCut.assign(nr + 1, static_cast<std::int32_t>(ns));
  pl.sphereCut[0] = 0;
  std::vector<double> start(nr, 0.0);  // the work before range t, as a fraction
  for (std::size_t r = 1; r < nr; ++r) start[r] = start[r - 1] + (share.size() == nr ? share[r - 1] : 1.0 / static_cast<double>(nr));
  std::uint64_t sum = 0;
  std::size_t t = 1;
  for (std::size_t i = 0; i < ns && t < nr; ++i) {
    // Row i starts range t once the rows before it hold its start of the work.
    while (t < nr && static_cast<double>(sum) >= static_cast<double>(total) * start[t]) pl.sphereCut[t++] = static_cast<std::int32_t>(i);
    sum += rowCost(i);
  }
  pl.pairCut.resize(nr + 1);
  for (std::size_t r = 0; r <= nr; ++r) pl.pairCut[r] = pl.rowStart[static_cast<std::size_t>(pl.sphereCut[r])];
  const std::vector<std::int32_t>& bound = pl.pairCut;
  pl.owner.assign(ns, -1);
  std::vector<std::int16_t> firstRange(ns, -1);  // boundary spheres: the range of the first pair
  pl.partialFirstPair.assign(pl.pairCut.begin() + 1, pl.pairCut.end());
  for (std::size_t si = 0; si < ns; ++si) {
    const auto r0 = static_cast<std::size_t>(pl.rowStart[si]), r1 = static_cast<std::size_t>(pl.rowStart[si + 1]);
    const auto c0 = static_cast<std::size_t>(pl.colStart[si]), c1 = static_cast<std::size_t>(pl.colStart[si + 1]);
    if (r0 == r1 && c0 == c1) continue;
    // colPair is ascending and every pair with si as j comes before those with si as i.
    const auto kMin = static_cast<std::int32_t>(c0 < c1 ? static_cast<std::size_t>(pl.colPair[c0]) : r0);
    const auto kMax = static_cast<std::int32_t>(r0 < r1 ? r1 - 1 : static_cast<std::size_t>(pl.colPair[c1 - 1]));
    const auto r = static_cast<std::size_t>(std::upper_bound(bound.begin(), bound.end(), kMin) - bound.begin()) - 1;
    if (kMax < bound[r + 1]) {
      pl.owner[si] = static_cast<std::int16_t>(r);
    } else {
      firstRange[si] = static_cast<std::int16_t>(r);
      pl.partialFirstPair[r] = std::min(pl.partialFirstPair[r], kMin);
    }
  }
  // The boundary spheres' slots, by the range of the first pair, then by the sphere's own range.
  pl.partialSlot.assign(ns, -1);
  pl.partialStart.assign(nr + 1, 0);
  pl.partialSphere.clear();
  for (std::size_t r = 0; r < nr; ++r) {
    for (std::size_t si = 0; si < ns; ++si)
      if (firstRange[si] == static_cast<std::int16_t>(r)) {
        pl.partialSlot[si] = static_cast<std::int32_t>(pl.partialSphere.size());
        pl.partialSphere.push_back(static_cast<std::int32_t>(si));
      }
    pl.partialStart[r + 1] = static_cast<std::int32_t>(pl.partialSphere.size());
  }
  pl.partialApplyStart.assign(nr + 1, 0);
  pl.partialApply.clear();
  for (std::size_t r = 0; r < nr; ++r) {
    for (auto si = static_cast<std::size_t>(pl.sphereCut[r]); si < static_cast<std::size_t>(pl.sphereCut[r + 1]); ++si)
      if (pl.partialSlot[si] >= 0) pl.partialApply.push_back(pl.partialSlot[si]);
    pl.partialApplyStart[r + 1] = static_cast<std::int32_t>(pl.partialApply.size());
  }
  // Spheres owned across the cut, and the ranges that wait for the others before they move.
  pl.lentStart.assign(nr + 1, 0);
  pl.lentSphere.clear();
  std::vector<std::vector<std::int32_t>> kept(nr);
  pl.rangeWaits.assign(nr, 0);
  for (std::size_t r = 0; r < nr; ++r) {
    for (auto si = static_cast<std::size_t>(pl.sphereCut[r]); si < static_cast<std::size_t>(pl.sphereCut[r + 1]); ++si) {
      const int o = pl.owner[si];
      if (o < 0 || static_cast<std::size_t>(o) == r) continue;
      pl.lentSphere.push_back(static_cast<std::int32_t>(si));
      kept[static_cast<std::size_t>(o)].push_back(static_cast<std::int32_t>(si));
    }
    pl.lentStart[r + 1] = static_cast<std::int32_t>(pl.lentSphere.size());
    // Range 0 holds nothing back, and range 1 only for itself: held results of other ranges
    // reach the ranges from 2 on.
    pl.rangeWaits[r] = pl.lentStart[r + 1] > pl.lentStart[r] || pl.partialApplyStart[r + 1] > pl.partialApplyStart[r] || r >= 2;
  }
  pl.keptStart.assign(nr + 1, 0);
  pl.keptSphere.clear();
  for (std::size_t r = 0; r < nr; ++r) {
    pl.keptSphere.insert(pl.keptSphere.end(), kept[r].begin(), kept[r].end());
    pl.keptStart[r + 1] = static_cast<std::int32_t>(pl.keptSphere.size());
  }
  pl.ownerRanges = ranges;
}

/// Waits (spinning, then yielding: more threads than cores) until done() is true.
template <class Done>
void spinUntil(Done&& done) {
  for (int spins = 0; !done(); ++spins) {
    if (spins < 256) {
#if defined(__x86_64__)
      __builtin_ia32_pause();
#endif
    } else {
      std::this_thread::yield();
    }
  }
}

/// Passes between corrections of the shares, and the imbalance below which they stay.
constexpr int cBalancePasses = 64;
constexpr double cBalanceTolerance = 0.02;

/// Every cBalancePasses passes: if the threads' busy times differ by more than the tolerance,
/// each range's share is set to what it would take at its measured rate (time per share), and
/// the list is cut again at the next pass.
void correctShares(WorldImpl& w) {
  WorldImpl::RangeBalance& b = w.balance;
  if (++b.passes < cBalancePasses) return;
  const std::size_t nr = b.busy.size();
  b.passes = 0;
  if (b.share.size() != nr) b.share.assign(nr, 1.0 / static_cast<double>(nr));
  double mean = 0.0, most = 0.0;
  for (const auto& x : b.busy) mean += x.seconds / static_cast<double>(nr), most = std::max(most, x.seconds);
  if (mean > 0.0 && most > (1.0 + cBalanceTolerance) * mean) {
    std::vector<double> speed(nr);  // share per second
    double total = 0.0;
    for (std::size_t r = 0; r < nr; ++r) total += speed[r] = b.share[r] / std::max(b.busy[r].seconds, 1e-3 * mean);
    for (std::size_t r = 0; r < nr; ++r) b.share[r] = speed[r] / total;
    w.pairs.ownerRanges = 0;  // cut again
  }
  for (auto& x : b.busy) x.seconds = 0.0;
}

}  // namespace

double largestMove2(const double* x, const double* x0, std::size_t k0, std::size_t k1) {
  double most = 0.0;
#pragma omp simd reduction(max : most)
  for (std::size_t k = k0; k < k1; ++k) {
    const double dx = x[3 * k] - x0[3 * k], dy = x[3 * k + 1] - x0[3 * k + 1], dz = x[3 * k + 2] - x0[3 * k + 2];
    most = std::max(most, dx * dx + dy * dy + dz * dz);
  }
  return most;
}

void computeContactForces(WorldImpl& w) { computeContactForces(w, nullptr); }

void computeContactForces(WorldImpl& w, FusedDrift* drift) {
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
  // Before the threads: no allocation inside.
  if (w.table.anyTypeC) w.history.reserveRolling();
  if (w.table.anyJkr) w.history.reserveJkr();

  // Sphere-sphere pairs. The pair list is cut into one contiguous range per thread; each range
  // adds its pairs' results in pair order to the spheres it owns (PairList::owner). A boundary
  // sphere's first range sums its results in the sphere's slot (PairList::partialSlot), the
  // later ranges hold theirs back; once every range is done, the thread of the sphere's own
  // range sets the force to the slot's sum and adds the held results range by range. Every
  // sphere thus sums its contacts in pair order, so the bits do not depend on the thread count,
  // and no per-pair result array is kept.
  std::vector<ContactEvent> pairEvents;
  if (record) pairEvents.resize(np);
  updateLiveSets(w);
  const std::size_t nLive = w.liveAll ? ns : w.liveSpheres.size();
  auto liveSphere = [&](std::size_t idx) { return w.liveAll ? idx : static_cast<std::size_t>(w.liveSpheres[idx]); };
  constexpr std::size_t cMinPairsPerRange = 128;  // below this, one range (the tests' small beds still split)
  const int ranges = nt > 1 && np >= cMinPairsPerRange * static_cast<std::size_t>(nt) ? nt : 1;
  if (ranges > 1)
    updatePairOwners(w.pairs, ns, ranges, w.history.state.data(),
                     nwp > 0 && w.wallPairs.rowStart.size() == ns + 1 ? w.wallPairs.rowStart.data() : nullptr, w.balance.share);
  if (w.balance.busy.size() != static_cast<std::size_t>(ranges)) w.balance.busy.assign(static_cast<std::size_t>(ranges), {}), w.balance.passes = 0;
  const std::int16_t* owner = ranges > 1 ? w.pairs.owner.data() : nullptr;
  w.boundary.resize(static_cast<std::size_t>(ranges));
  if (ranges > 1) {
    w.partialForce.resize(w.pairs.partialSphere.size());
    w.partialTorque.resize(w.pairs.partialSphere.size());
  }
  std::vector<std::vector<ContactEvent>> wallEvents;
  if (record) wallEvents.resize(nwp);
  // Contacts of each wall entry, zeroed by the thread that takes the entry (wallEntry): kept
  // between steps, so that its lines stay with the threads that write them.
  w.wallCount.resize(nwp);
  int* const wallCount = w.wallCount.data();
  std::atomic<int> rangesDone{0}, loadsDone{0};
  // Wall contacts, after the pairs (the order of the sums is fixed).
  auto addWallEntries = [&](const std::size_t si) {
    for (auto e = static_cast<std::size_t>(w.wallPairs.rowStart[si]); e < static_cast<std::size_t>(w.wallPairs.rowStart[si + 1]); ++e) {
      if (wallCount[e] == 0) continue;
      s.force[si] += w.wallForces.force[e];
      s.torque[si] += w.wallForces.torque[e];
    }
  };
  // One parallel region: the forces are zeroed, then each thread takes its pair range and goes on
  // to the wall entries without waiting: those of its range's spheres when the list is cut (the
  // cut balances pairs, contacts and entries together), else dealt out in dynamic chunks of 256.
  // Every result goes to a slot of its own (sphere of an owned range, held contribution, wall
  // entry), so the bits do not depend on who computes what.
  const bool parallel = nt > 1 && (ranges > 1 || nLive > 4096 || nwp > 256);
  const bool largeBed = w.largeBed();
  constexpr std::size_t cPrefetchEntries = 4;
  // By range: each thread zeroes, and takes the wall entries of, the spheres of its own pair range
  // (PairList::sphereCut), the ones whose forces it adds and whose bodies it integrates
  // (integrateFirstHalf()'s bodyCut), so that their cache lines stay with one core. Cores on two
  // dies hand a line over in about 350 ns: with the entries dealt out dynamically, an entry's
  // history and sphere went to either thread from step to step, and the two threads' wall passes
  // together cost 2.8 times one thread's (perf, settle bed of 10k spheres).
  const std::int32_t* cut = ranges > 1 ? w.pairs.sphereCut.data() : nullptr;
  const std::int32_t* wallRow = nwp > 0 && w.wallPairs.rowStart.size() == ns + 1 ? w.wallPairs.rowStart.data() : nullptr;
  const bool zeroByRange = cut && w.liveAll, wallsByRange = cut && wallRow;
  // The next step's drift by the same threads (FusedDrift): each range's spheres are its bodies.
  const bool fused = drift && cut && zeroByRange && (wallsByRange || nwp == 0) && !record && !merge && w.swapForces && w.movingAll;
  if (drift) drift->done = fused;
  int notPlaced = 0;
  double maxMoved2 = 0.0;
#pragma omp parallel num_threads(nt) if (parallel) reduction(+ : active) reduction(| : notPlaced) reduction(max : maxMoved2)
  {
    // This thread's busy time: from here to the wall loads, less its waits for the other ranges.
    const double busyFrom = omp_get_wtime();
    double waited = 0.0;
    if (zeroByRange) {
      // Each sphere is zeroed by the thread that adds to it first: its owner, or for a boundary
      // sphere the thread of its cut, which sets it from its slot. Nobody else writes a range's
      // spheres before every range has finished its pairs, so no barrier follows.
      const PairList& pl = w.pairs;
#pragma omp for schedule(static, 1) nowait
      for (int t = 0; t < ranges; ++t) {
        auto zero = [&](std::size_t k0, std::size_t k1) {
          std::fill(s.force.begin() + static_cast<std::ptrdiff_t>(k0), s.force.begin() + static_cast<std::ptrdiff_t>(k1), Vec3::Zero());
          std::fill(s.torque.begin() + static_cast<std::ptrdiff_t>(k0), s.torque.begin() + static_cast<std::ptrdiff_t>(k1), Vec3::Zero());
        };
        auto from = static_cast<std::size_t>(cut[t]);
        for (auto l = static_cast<std::size_t>(pl.lentStart[static_cast<std::size_t>(t)]); l < static_cast<std::size_t>(pl.lentStart[static_cast<std::size_t>(t) + 1]); ++l) {
          const auto lent = static_cast<std::size_t>(pl.lentSphere[l]);
          zero(from, lent);
          from = lent + 1;
        }
        zero(from, static_cast<std::size_t>(cut[t + 1]));
        for (auto l = static_cast<std::size_t>(pl.keptStart[static_cast<std::size_t>(t)]); l < static_cast<std::size_t>(pl.keptStart[static_cast<std::size_t>(t) + 1]); ++l)
          zero(static_cast<std::size_t>(pl.keptSphere[l]), static_cast<std::size_t>(pl.keptSphere[l]) + 1);
      }
    } else {
#pragma omp for schedule(static)
      for (std::int64_t idx = 0; idx < static_cast<std::int64_t>(nLive); ++idx) {
        const std::size_t k = liveSphere(static_cast<std::size_t>(idx));
        s.force[k].setZero();
        s.torque[k].setZero();
      }
    }
#pragma omp for schedule(static, 1) nowait
    for (int t = 0; t < ranges; ++t) {
      const std::size_t r0 = ranges > 1 ? static_cast<std::size_t>(w.pairs.pairCut[static_cast<std::size_t>(t)]) : 0;
      const std::size_t r1 = ranges > 1 ? static_cast<std::size_t>(w.pairs.pairCut[static_cast<std::size_t>(t) + 1]) : np;
      std::vector<Contribution>& held = w.boundary[static_cast<std::size_t>(t)];
      held.clear();
      // This range's slots (none for one range).
      const std::int32_t* const slot = ranges > 1 ? w.pairs.partialSlot.data() : nullptr;
      const std::int32_t q0 = ranges > 1 ? w.pairs.partialStart[static_cast<std::size_t>(t)] : 0;
      const std::int32_t q1 = ranges > 1 ? w.pairs.partialStart[static_cast<std::size_t>(t) + 1] : 0;
      double* const PF = ranges > 1 && q1 > q0 ? w.partialForce.data()->data() : nullptr;
      double* const PT = ranges > 1 && q1 > q0 ? w.partialTorque.data()->data() : nullptr;
      // The slots' lines were last read by the threads that applied them: their ownership comes
      // back while the rows before the slots' first pair run, and the slots are zeroed then.
      const std::size_t rz = PF ? std::clamp<std::size_t>(static_cast<std::size_t>(w.pairs.partialFirstPair[static_cast<std::size_t>(t)]), r0, r1) : r1;
      if (PF)
        for (std::int32_t q = q0; q < q1; q += 2) {
          __builtin_prefetch(PF + 3 * q, 1);
          __builtin_prefetch(PT + 3 * q, 1);
        }
      // The columns as raw doubles, captured by value: Eigen's vector stores may alias anything,
      // so through s the compiler would reload every pointer after each store. (No spheres: no
      // pairs, and data() is null.)
      double* const F = s.force.empty() ? nullptr : s.force.data()->data();
      double* const T = s.torque.empty() ? nullptr : s.torque.data()->data();
      auto add = [F, T, owner, t, &held, slot, q0, q1, PF, PT](std::size_t i, std::size_t j, const Vec3& f, const Vec3& ti,
                                                              const Vec3& tj) __attribute__((always_inline)) {
        if (!owner || owner[i] == t) {
          F[3 * i] += f.x(), F[3 * i + 1] += f.y(), F[3 * i + 2] += f.z();
          T[3 * i] += ti.x(), T[3 * i + 1] += ti.y(), T[3 * i + 2] += ti.z();
        } else if (const std::int32_t q = slot[i]; q >= q0 && q < q1) {
          PF[3 * q] += f.x(), PF[3 * q + 1] += f.y(), PF[3 * q + 2] += f.z();
          PT[3 * q] += ti.x(), PT[3 * q + 1] += ti.y(), PT[3 * q + 2] += ti.z();
        } else {
          held.push_back({static_cast<std::int32_t>(i), f, ti});
        }
        if (!owner || owner[j] == t) {
          F[3 * j] -= f.x(), F[3 * j + 1] -= f.y(), F[3 * j + 2] -= f.z();
          T[3 * j] += tj.x(), T[3 * j + 1] += tj.y(), T[3 * j + 2] += tj.z();
        } else if (const std::int32_t q = slot[j]; q >= q0 && q < q1) {
          PF[3 * q] -= f.x(), PF[3 * q + 1] -= f.y(), PF[3 * q + 2] -= f.z();
          PT[3 * q] += tj.x(), PT[3 * q + 1] += tj.y(), PT[3 * q + 2] += tj.z();
        } else {
          held.push_back({static_cast<std::int32_t>(j), -f, tj});
        }
      };
      active += pairRange(w, rs, r0, rz, add, record ? pairEvents.data() + r0 : nullptr);
      if (PF) {
        std::fill(w.partialForce.begin() + q0, w.partialForce.begin() + q1, Vec3::Zero());
        std::fill(w.partialTorque.begin() + q0, w.partialTorque.begin() + q1, Vec3::Zero());
      }
      active += pairRange(w, rs, rz, r1, add, record ? pairEvents.data() + rz : nullptr);
      rangesDone.fetch_add(1, std::memory_order_release);
    }
    // The boundary spheres of range t, once every range is done (called after the wall entries,
    // which do not touch the sphere columns, so that the other ranges have mostly finished):
    // the first range's sums, then the held results of the ranges up to t in range order (range
    // u holds results for the spheres of ranges u and above only).
    auto addBoundary = [&](int t) {
      const PairList& pl = w.pairs;
      const bool fromOthers = pl.rangeWaits[static_cast<std::size_t>(t)] != 0;  // PairList::rangeWaits
      if (fromOthers) {
        const double waitFrom = omp_get_wtime();
        spinUntil([&] { return rangesDone.load(std::memory_order_acquire) == ranges; });
        waited += omp_get_wtime() - waitFrom;
      }
      const auto a0 = static_cast<std::size_t>(pl.partialApplyStart[static_cast<std::size_t>(t)]);
      const auto a1 = static_cast<std::size_t>(pl.partialApplyStart[static_cast<std::size_t>(t) + 1]);
      for (std::size_t a = a0; a < a1; ++a) {
        const auto q = static_cast<std::size_t>(pl.partialApply[a]);
        const auto si = static_cast<std::size_t>(pl.partialSphere[q]);
        s.force[si] = w.partialForce[q];
        s.torque[si] = w.partialTorque[q];
      }
      const std::int32_t s0 = pl.sphereCut[static_cast<std::size_t>(t)], s1 = pl.sphereCut[static_cast<std::size_t>(t) + 1];
      for (int u = 0; u <= t; ++u)
        for (const Contribution& c : w.boundary[static_cast<std::size_t>(u)]) {
          if (c.sphere < s0 || c.sphere >= s1) continue;
          s.force[static_cast<std::size_t>(c.sphere)] += c.force;
          s.torque[static_cast<std::size_t>(c.sphere)] += c.torque;
        }
    };
    // Sphere-wall entries. Contacts of the plain law wait in this thread's batch for the kernel;
    // the flush adds them to their entries in queue order, which is the scalar path's feature
    // order (every entry belongs to one thread, and a lane's bits do not depend on its batch).
    WallBatch wb;
    models::HertzBatchData wd;
    wd.motion = s.motion.data();
    wd.comOffset = s.comOffset.empty() ? nullptr : s.comOffset.data()->data();
    wd.inertia = s.inertia.data();
    wd.simple = s.simple.data();
    wd.allLone = w.allLone;
    wd.params = &w.table.columns;
    wd.spring = wb.spring;
    wd.springStride = 3;
    auto flushWalls = [&] {
      const int n = wb.lanes;
      if (n == 0) return;
      models::evaluateHertzWallBatch(wb.b, n, wd, dt);
      const models::HertzBatch& b = wb.b;
      // Written out component by component, in Eigen's order: Eigen's sums of small temporaries
      // stored two doubles as scalars and reloaded them as one packet (a store-forwarding stall).
      for (int l = 0; l < n; ++l) {
        const auto e = static_cast<std::size_t>(wb.entry[l]);
        const double fx = b.fx[l], fy = b.fy[l], fz = b.fz[l];
        double* xi = wb.slot[l]->history.xi.data();
        xi[0] = b.xix[l], xi[1] = b.xiy[l], xi[2] = b.xiz[l];
        const Vec3& o = w.walls[static_cast<std::size_t>(wb.wall[l])].state.pose.translation();
        const double ax = wb.point[l].x() - o.x(), ay = wb.point[l].y() - o.y(), az = wb.point[l].z() - o.z();
        double* F = w.wallForces.force[e].data();
        double* T = w.wallForces.torque[e].data();
        double* WT = w.wallForces.wallTorque[e].data();
        F[0] += fx, F[1] += fy, F[2] += fz;
        T[0] += b.tix[l], T[1] += b.tiy[l], T[2] += b.tiz[l];
        WT[0] += ay * -fz - az * -fy, WT[1] += az * -fx - ax * -fz, WT[2] += ax * -fy - ay * -fx;  // (x_c - origin) x (-F)
        ++wallCount[e];
        if (record) {
          ContactEvent ev;
          ev.sphereA = static_cast<SphereIndex>(b.i[l]);
          ev.bodyA = s.body[static_cast<std::size_t>(b.i[l])];
          ev.wall = static_cast<WallIndex>(wb.wall[l]);
          ev.point = wb.point[l];
          ev.normal = Vec3(b.nx[l], b.ny[l], b.nz[l]);
          ev.overlap = b.delta[l];
          ev.normalForce = b.fn[l];
          ev.tangentialForce = Vec3(b.ftx[l], b.fty[l], b.ftz[l]);
          wallEvents[e].push_back(ev);
        }
      }
      wb.lanes = 0;
    };
    auto wallEntry = [&](const std::size_t e) {
      if (largeBed && e + cPrefetchEntries < nwp) {
        // Large beds: the history slots and the sphere of an entry a few ahead (the entries
        // are sparse in the sphere columns, and the slots span several cache lines).
        const char* h = reinterpret_cast<const char*>(&w.wallHistory[e + cPrefetchEntries]);
        for (std::size_t o = 0; o < sizeof(WallHistory); o += 64) __builtin_prefetch(h + o, 1);
        const auto sp = static_cast<std::size_t>(w.wallPairs.sphere[e + cPrefetchEntries]);
        __builtin_prefetch(&s.position[sp]);
        __builtin_prefetch(&s.motion[sp]);
        __builtin_prefetch(&s.radius[sp]);
      }
      WallResult r2;
      // Zeroed first: a flush inside sphereWall may already add this entry's first contacts.
      w.wallForces.force[e] = w.wallForces.torque[e] = w.wallForces.wallTorque[e] = Vec3::Zero();
      wallCount[e] = 0;
      if (merge && mergesWallEntry(w, static_cast<std::size_t>(w.wallPairs.sphere[e]))) return;  // wallCount[e] stays 0
      sphereWall(w, static_cast<std::size_t>(w.wallPairs.sphere[e]), static_cast<std::size_t>(w.wallPairs.wall[e]), w.wallHistory[e], dt,
                 invDt, r2, record ? &wallEvents[e] : nullptr, ws(e), wdp(e), &wb, e, flushWalls);
      if (r2.batched) return;
      w.wallForces.force[e] = r2.force;
      w.wallForces.torque[e] = r2.torque;
      w.wallForces.wallTorque[e] = r2.wallTorque;
      wallCount[e] = r2.contacts;
    };
    // One thread per range (the loops' static schedule): its busy time is its range's.
    auto busyUntilHere = [&] {
      const int me = omp_get_thread_num();
      if (ranges > 1 && omp_get_num_threads() == ranges) w.balance.busy[static_cast<std::size_t>(me)].seconds += omp_get_wtime() - busyFrom - waited;
    };
    // FusedDrift: range t's spheres have their forces once its boundary spheres have theirs and
    // the wall entries are added (in the order of the pass below); the other threads read only
    // boundary spheres (a range waits for every range before it adds to them, addBoundary()), so
    // the interior ones move at once.
    auto driftRange = [&](int t) {
      const auto k0 = static_cast<std::size_t>(cut[t]), k1 = static_cast<std::size_t>(cut[t + 1]);
      if (nwp > 0)
        for (std::size_t si = k0; si < k1; ++si) addWallEntries(si);
      if (!integrateFirstHalfBodies(w.bodies, s, w.settings.gravity, dt, true, drift->maxSpeed, largeBed, k0, k1, s.force.data(), s.torque.data()))
        notPlaced = 1;
      maxMoved2 = std::max(maxMoved2, largestMove2(s.position.data()->data(), w.positionAtBuild.data()->data(), k0, k1));
    };
    if (wallsByRange) {
#pragma omp for schedule(static, 1) nowait
      for (int t = 0; t < ranges; ++t)
        for (auto e = static_cast<std::size_t>(wallRow[cut[t]]); e < static_cast<std::size_t>(wallRow[cut[t + 1]]); ++e) wallEntry(e);
      flushWalls();
      // The wall loads, summed in entry order as the serial loop below does, each thread over
      // its own entries in turn (range t goes on from range t - 1's sums): the entries' forces
      // stay in the cache of the core that wrote them, and only the sums change cores. The same
      // bits as the serial loop. Range 0 sums at once, the others after their own work, when
      // the range before them has mostly long finished.
      auto sumLoads = [&](int t) {
        if (t > 0) {
          const double waitFrom = omp_get_wtime();
          spinUntil([&] { return loadsDone.load(std::memory_order_acquire) == t; });
          waited += omp_get_wtime() - waitFrom;
        }
        if (t == 0)
          for (auto& wall : w.walls) wall.load = WallLoad{};
        for (auto e = static_cast<std::size_t>(wallRow[cut[t]]); e < static_cast<std::size_t>(wallRow[cut[t + 1]]); ++e) {
          WallData& wall = w.walls[static_cast<std::size_t>(w.wallPairs.wall[e])];
          wall.load.force -= w.wallForces.force[e];
          wall.load.torque += w.wallForces.wallTorque[e];
          active += static_cast<std::size_t>(wallCount[e]);
        }
        loadsDone.store(t + 1, std::memory_order_release);
      };
#pragma omp for schedule(static, 1) nowait
      for (int t = 0; t < ranges; ++t) {
        if (t == 0) sumLoads(t);
        if (ranges > 1) addBoundary(t);
        if (fused) driftRange(t);
        if (t > 0) sumLoads(t);
      }
      busyUntilHere();
    } else {
#pragma omp for schedule(dynamic, 256) nowait
      for (std::int64_t ee = 0; ee < static_cast<std::int64_t>(nwp); ++ee) wallEntry(static_cast<std::size_t>(ee));
      flushWalls();
#pragma omp for schedule(static, 1) nowait
      for (int t = 0; t < ranges; ++t) {
        if (ranges > 1) addBoundary(t);
        if (fused) driftRange(t);
      }
      busyUntilHere();
    }
  }
  if (!wallsByRange)
    for (std::size_t e = 0; e < nwp; ++e) active += static_cast<std::size_t>(wallCount[e]);

  if (ranges > 1) correctShares(w);
  if (fused) {
    drift->placed = notPlaced == 0;
    drift->maxMoved2 = maxMoved2;
  } else if (zeroByRange && nLive > 4096) {
#pragma omp parallel for schedule(static, 1) num_threads(nt)
    for (int t = 0; t < ranges; ++t)
      for (auto si = static_cast<std::size_t>(cut[t]); si < static_cast<std::size_t>(cut[t + 1]); ++si) addWallEntries(si);
  } else {
#pragma omp parallel for schedule(static) num_threads(nt) if (nt > 1 && nLive > 4096)
    for (std::int64_t ss = 0; ss < static_cast<std::int64_t>(nLive); ++ss) addWallEntries(liveSphere(static_cast<std::size_t>(ss)));
  }
  if (record) {
    for (std::size_t k = 0; k < np; ++k)
      if (w.history.active(k)) w.events.push_back(pairEvents[k]);
    for (auto& v : wallEvents) w.events.insert(w.events.end(), v.begin(), v.end());
  }
  w.activeContacts = active;

  // Wall loads (serial, entry order), unless the threads summed them by range above.
  if (!wallsByRange) {
    for (auto& wall : w.walls) wall.load = WallLoad{};
    for (std::size_t e = 0; e < nwp; ++e) {
      WallData& wall = w.walls[static_cast<std::size_t>(w.wallPairs.wall[e])];
      wall.load.force -= w.wallForces.force[e];
      wall.load.torque += w.wallForces.wallTorque[e];
    }
  }
  if (merge) w.activeContacts += computeMergedContacts(w);

}

void accumulateBodyForces(WorldImpl& w) {
  SphereStore& s = w.spheres;
  BodyStore& b = w.bodies;
  const int nt = std::max(1, w.settings.threads);
  updateLiveSets(w);
  if (w.swapForces) {
    // The sphere columns are the body columns; the old body columns the spheres get back are
    // scratch (the next contact pass zeroes every live sphere before it adds).
    std::swap(s.force, b.force);
    std::swap(s.torque, b.torque);
    return;
  }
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
  for (std::size_t k = 0; k < w.bonds.size(); ++k) live[static_cast<std::size_t>(w.bonds.i[k])] = live[static_cast<std::size_t>(w.bonds.j[k])] = 1;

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
  w.allLone = std::all_of(s.simple.begin(), s.simple.end(), [](std::uint8_t v) { return v != 0; });
  w.movingAll = w.movingSpheres.size() == ns;
  w.swapForces = w.liveAll && w.allLone && nb == ns;
  for (std::size_t k = 0; k < nb && w.swapForces; ++k) w.swapForces = b.firstSphere[k] == static_cast<std::int32_t>(k);
  // Every index: drop the lists, the passes then run over 0..n-1 directly.
  // (v = std::vector<...>{} frees the storage; v = {} would keep it.)
  if (w.liveAll) w.liveSpheres = std::vector<std::int32_t>{}, w.liveBodies = std::vector<std::int32_t>{};
  if (w.movingAll) w.movingSpheres = std::vector<std::int32_t>{};
}

}  // namespace dem
