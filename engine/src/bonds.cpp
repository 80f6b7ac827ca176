// Bonds are updated in vectorised batches over the threads (models/bond_batch.hpp), after the
// contact gather; every sphere adds its bonds' loads in bond order, so the sums stay identical
// for any thread count. Formation
// uses a one-off neighbour search with the enlarged bonding radius (contactRadiusScale).
#include "bonds.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "broad_phase.hpp"
#include "world_impl.hpp"

namespace dem {

void formBonds(WorldImpl& w) {
  const std::size_t nm = w.materials.size();
  bool due = false;
  double scaleMax = 1.0;
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = a; b < nm; ++b) {
      const std::size_t k = a * nm + b;
      if (!w.bondTable[k] || w.bondFormed[k] || w.time < w.bondTable[k]->formationTime) continue;
      due = true;
      scaleMax = std::max(scaleMax, w.bondTable[k]->contactRadiusScale);
    }
  if (!due) return;
  const SphereStore& s = w.spheres;
  double rMax = 0.0;
  for (double r : s.radius) rMax = std::max(rMax, r);
  PairList candidates;
  updateBroadPhase(s, w.bodies, 2.0 * (scaleMax - 1.0) * rMax + 1e-12, 0.0, w.settings.threads, candidates);
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const auto i = static_cast<std::size_t>(candidates.first[k]), j = static_cast<std::size_t>(candidates.second[k]);
    auto a = static_cast<std::size_t>(s.material[i]), b = static_cast<std::size_t>(s.material[j]);
    if (a > b) std::swap(a, b);
    const std::size_t pk = a * nm + b;
    const auto& bp = w.bondTable[pk];
    if (!bp || w.bondFormed[pk] || w.time < bp->formationTime) continue;
    const double reach = bp->contactRadiusScale * (s.radius[i] + s.radius[j]);
    if ((s.position[i] - s.position[j]).squaredNorm() >= reach * reach) continue;
    w.bonds.add(static_cast<SphereIndex>(i), static_cast<SphereIndex>(j), *models::makeBondGeometry(*bp, s.radius[i], s.radius[j]),
                static_cast<std::int32_t>(pk));
  }
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = a; b < nm; ++b) {
      const std::size_t k = a * nm + b;
      if (w.bondTable[k] && w.time >= w.bondTable[k]->formationTime) w.bondFormed[k] = 1;
    }
}

void BondStore::add(SphereIndex si, SphereIndex sj, const models::BondGeometry& g, std::int32_t paramIndex) {
  i.push_back(static_cast<std::int32_t>(si));
  j.push_back(static_cast<std::int32_t>(sj));
  params.push_back(paramIndex);
  alive.push_back(1.0);
  geometry[models::cBondRadius].push_back(g.radius);
  geometry[models::cBondArea].push_back(g.area);
  geometry[models::cBondPolarInertia].push_back(g.polarInertia);
  geometry[models::cBondInertia].push_back(g.inertia);
  for (auto& c : state) c.push_back(0.0);
}

models::BondColumns BondStore::columns() {
  models::BondColumns c;
  c.i = i.data(), c.j = j.data(), c.params = params.data(), c.alive = alive.data();
  for (int f = 0; f < models::cBondGeometryFields; ++f) c.geometry[f] = geometry[f].data();
  for (int f = 0; f < models::cBondStateFields; ++f) c.state[f] = state[f].data();
  return c;
}

namespace {

/// WorldImpl::bondOwner for `ranges` contiguous ranges of bond batches (as computeBondForces cuts
/// them): the range that holds every bond of a sphere, -1 for a boundary sphere (bonds in two
/// ranges), -2 for a sphere without bonds. Kept until the bonds or the ranges change.
void updateBondOwners(WorldImpl& w, int ranges, std::int64_t batches) {
  const std::size_t nb = w.bonds.size(), ns = w.spheres.size();
  if (w.bondOwnerRanges == ranges && w.bondOwnerBonds == nb && w.bondOwner.size() == ns) return;
  w.bondOwner.assign(ns, -2);
  constexpr std::size_t cLanes = models::BondBatch::cLanes;
  for (int t = 0; t < ranges; ++t) {
    const std::size_t k0 = static_cast<std::size_t>(batches * t / ranges) * cLanes;
    const std::size_t k1 = std::min(nb, static_cast<std::size_t>(batches * (t + 1) / ranges) * cLanes);
    for (std::size_t k = k0; k < k1; ++k)
      for (const std::int32_t si : {w.bonds.i[k], w.bonds.j[k]}) {
        std::int16_t& o = w.bondOwner[static_cast<std::size_t>(si)];
        o = o == -2 ? static_cast<std::int16_t>(t) : (o == t ? o : std::int16_t{-1});
      }
  }
  w.bondOwnerRanges = ranges;
  w.bondOwnerBonds = nb;
}

}  // namespace

void computeBondForces(WorldImpl& w) {
  // Each bond's update depends only on its own state, so the bonds are updated in batches of
  // BondBatch::cLanes, the batches cut into one contiguous range per thread. As in the contact
  // pass, a range adds its loads in bond order straight onto the spheres all of whose bonds it
  // holds (WorldImpl::bondOwner) and holds back those for boundary spheres, which are added after,
  // range by range. Every sphere thus sums its bonds in bond order, for any thread count.
  constexpr int cLanes = models::BondBatch::cLanes;
  const std::size_t nb = w.bonds.size();
  if (nb == 0) return;  // (and the columns below may be empty: data() of an empty vector is null)
  SphereStore& s = w.spheres;
  const std::size_t nq = w.bondTable.size();
  models::BondBatchData d;
  d.position = s.position.data()->data();
  d.radius = s.radius.data();
  d.motion = s.motion.data();
  d.sn = w.bondParams.data(), d.st = d.sn + nq, d.sigmaC = d.sn + 2 * nq, d.tauC = d.sn + 3 * nq;
  d.reproject = !w.settings.bondRawVectors;
  const models::BondColumns c = w.bonds.columns();
  const double dt = w.settings.timeStep;
  const auto batches = static_cast<std::int64_t>((nb + cLanes - 1) / cLanes);
  constexpr std::size_t cMinThreadedBonds = 2048;  // below this, one range (no fork)
  const int nt = std::max(1, w.settings.threads);
  const int ranges = nt > 1 && nb > cMinThreadedBonds ? nt : 1;
  if (ranges > 1) updateBondOwners(w, ranges, batches);
  const std::int16_t* owner = ranges > 1 ? w.bondOwner.data() : nullptr;
  w.bondHeld.resize(static_cast<std::size_t>(ranges));
  double* const F = s.force.data()->data();
  double* const T = s.torque.data()->data();
  const std::int32_t *BI = w.bonds.i.data(), *BJ = w.bonds.j.data();
  // Range t of the batches; returns how many bonds failed in it. Split: several ranges (owner set).
  auto range = [&, F, T, BI, BJ, owner](int t, auto split) {
    std::vector<Contribution>& held = w.bondHeld[static_cast<std::size_t>(t)];
    held.clear();
    auto add = [&](std::size_t si, double fx, double fy, double fz, double tx, double ty, double tz) {
      if (!decltype(split)::value || owner[si] == t) {
        F[3 * si] += fx, F[3 * si + 1] += fy, F[3 * si + 2] += fz;
        T[3 * si] += tx, T[3 * si + 1] += ty, T[3 * si + 2] += tz;
      } else {
        held.push_back({static_cast<std::int32_t>(si), Vec3(fx, fy, fz), Vec3(tx, ty, tz)});
      }
    };
    std::size_t failed = 0;
    models::BondBatch o;
    for (std::int64_t b = batches * t / ranges; b < batches * (t + 1) / ranges; ++b) {
      const auto k0 = static_cast<std::size_t>(b) * cLanes;
      const int n = static_cast<int>(std::min<std::size_t>(cLanes, nb - k0));
      models::updateBondBatch(c, k0, n, d, dt, o);
      for (int l = 0; l < n; ++l) {
        if (o.status[l] != 0.0) {
          failed += o.status[l] == 1.0 ? 1 : 0;
          continue;
        }
        const std::size_t k = k0 + static_cast<std::size_t>(l);
        // F_j -= f is F_j + (-f): the same bits.
        add(static_cast<std::size_t>(BI[k]), o.fx[l], o.fy[l], o.fz[l], o.tix[l], o.tiy[l], o.tiz[l]);
        add(static_cast<std::size_t>(BJ[k]), -o.fx[l], -o.fy[l], -o.fz[l], o.tjx[l], o.tjy[l], o.tjz[l]);
      }
    }
    return failed;
  };
  std::size_t broken = 0;
  if (ranges == 1) {
    broken = range(0, std::false_type{});
  } else {
#pragma omp parallel for schedule(static, 1) num_threads(ranges) reduction(+ : broken)
    for (int t = 0; t < ranges; ++t) broken += range(t, std::true_type{});
  }
  addHeld(s, w.bondHeld);
  w.brokenBonds += broken;
}

}  // namespace dem
