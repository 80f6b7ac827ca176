// Bonds are updated in vectorised batches over the threads (models/bond_batch.hpp), and their
// loads added to the spheres serially in bond order after the contact gather: the sums stay
// identical for any thread count. Formation
// uses a one-off neighbour search with the enlarged bonding radius (contactRadiusScale).
#include "bonds.hpp"

#include <algorithm>
#include <cmath>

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

/// Adds the loads of bonds [k0, k0 + n) (their batch's results o) to their spheres, in bond order;
/// counts the bonds that failed.
void addLoads(WorldImpl& w, std::size_t k0, int n, const models::BondBatch& o) {
  SphereStore& s = w.spheres;
  for (int l = 0; l < n; ++l) {
    if (o.status[l] != 0.0) {
      if (o.status[l] == 1.0) ++w.brokenBonds;
      continue;
    }
    const auto i = static_cast<std::size_t>(w.bonds.i[k0 + static_cast<std::size_t>(l)]);
    const auto j = static_cast<std::size_t>(w.bonds.j[k0 + static_cast<std::size_t>(l)]);
    const Vec3 f(o.fx[l], o.fy[l], o.fz[l]);
    s.force[i] += f;
    s.torque[i] += Vec3(o.tix[l], o.tiy[l], o.tiz[l]);
    s.force[j] -= f;
    s.torque[j] += Vec3(o.tjx[l], o.tjy[l], o.tjz[l]);
  }
}

}  // namespace

void computeBondForces(WorldImpl& w) {
  // Each bond's update depends only on its own state, so the bonds are updated in batches of
  // BondBatch::cLanes, spread over the threads. Their loads are added to the spheres in bond order
  // (serially), so the sums are the same for any thread count; one thread adds each batch's loads
  // at once, several keep every batch's (WorldImpl::bondLoads) until all are done.
  constexpr int cLanes = models::BondBatch::cLanes;
  const std::size_t nb = w.bonds.size();
  if (nb == 0) return;  // (and the columns below may be empty: data() of an empty vector is null)
  const SphereStore& s = w.spheres;
  const std::size_t nq = w.bondTable.size();
  w.bondParams.assign(4 * nq, 0.0);
  for (std::size_t q = 0; q < nq; ++q)
    if (const auto& p = w.bondTable[q]) {
      w.bondParams[q] = p->normalStiffnessPerArea, w.bondParams[nq + q] = p->shearStiffnessPerArea;
      w.bondParams[2 * nq + q] = p->criticalNormalStress, w.bondParams[3 * nq + q] = p->criticalShearStress;
    }
  models::BondBatchData d;
  d.position = s.position.data()->data();
  d.radius = s.radius.data();
  d.motion = s.motion.data();
  d.sn = w.bondParams.data(), d.st = d.sn + nq, d.sigmaC = d.sn + 2 * nq, d.tauC = d.sn + 3 * nq;
  d.reproject = !w.settings.bondRawVectors;
  const models::BondColumns c = w.bonds.columns();
  const double dt = w.settings.timeStep;
  const auto batches = static_cast<std::int64_t>((nb + cLanes - 1) / cLanes);
  auto count = [&](std::int64_t b) { return static_cast<int>(std::min<std::size_t>(cLanes, nb - static_cast<std::size_t>(b) * cLanes)); };
  const int nt = std::max(1, w.settings.threads);
  constexpr std::size_t cMinThreadedBonds = 2048;  // below this, one thread (no scratch, no fork)
  if (nt == 1 || nb <= cMinThreadedBonds) {
    models::BondBatch out;
    for (std::int64_t b = 0; b < batches; ++b) {
      const auto k0 = static_cast<std::size_t>(b) * cLanes;
      models::updateBondBatch(c, k0, count(b), d, dt, out);
      addLoads(w, k0, count(b), out);
    }
    return;
  }
  w.bondLoads.resize(static_cast<std::size_t>(batches));
#pragma omp parallel for schedule(static) num_threads(nt)
  for (std::int64_t b = 0; b < batches; ++b)
    models::updateBondBatch(c, static_cast<std::size_t>(b) * cLanes, count(b), d, dt, w.bondLoads[static_cast<std::size_t>(b)]);
  for (std::int64_t b = 0; b < batches; ++b) addLoads(w, static_cast<std::size_t>(b) * cLanes, count(b), w.bondLoads[static_cast<std::size_t>(b)]);
}

}  // namespace dem
