// Bonds are few compared with contacts and their update is cheap, so the phase runs serially in
// bond order after the contact gather: the sums stay identical for any thread count. Formation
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
    Bond bond;
    bond.i = static_cast<SphereIndex>(i);
    bond.j = static_cast<SphereIndex>(j);
    bond.geometry = *models::makeBondGeometry(*bp, s.radius[i], s.radius[j]);
    bond.params = static_cast<std::int32_t>(pk);
    w.bonds.push_back(bond);
  }
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = a; b < nm; ++b) {
      const std::size_t k = a * nm + b;
      if (w.bondTable[k] && w.time >= w.bondTable[k]->formationTime) w.bondFormed[k] = 1;
    }
}

void computeBondForces(WorldImpl& w) {
  SphereStore& s = w.spheres;
  const double dt = w.settings.timeStep;
  for (Bond& b : w.bonds) {
    if (b.state.broken) continue;
    const auto i = static_cast<std::size_t>(b.i), j = static_cast<std::size_t>(b.j);
    const Vec3 d = s.position[i] - s.position[j];
    const double dist = d.norm();
    const Vec3 n = dist > 0.0 ? Vec3(d / dist) : Vec3(Vec3::UnitZ());
    const double delta = s.radius[i] + s.radius[j] - dist;
    // Contact point x_c = x_j + (R_j - delta/2) n (physics.md 0), also for a gap (delta < 0).
    const Vec3 rcj = (s.radius[j] - 0.5 * delta) * n;
    const Vec3 rci = rcj + s.position[j] - s.position[i];
    const Vec3 vRel = (s.motion[i].velocity + s.motion[i].omega.cross(rci)) - (s.motion[j].velocity + s.motion[j].omega.cross(rcj));
    const Vec3 wRel = s.motion[i].omega - s.motion[j].omega;
    const models::BondLoad load = models::updateBond(b.state, *w.bondTable[static_cast<std::size_t>(b.params)], b.geometry, n, vRel, wRel, dt,
                                                     w.settings.bondRawVectors ? models::BondFrameMode::EdemRawVectors : models::BondFrameMode::Reproject);
    if (load.brokeNow) {
      ++w.brokenBonds;
      continue;
    }
    s.force[i] += load.force;
    s.torque[i] += rci.cross(load.force) + load.moment;
    s.force[j] -= load.force;
    s.torque[j] += rcj.cross(-load.force) - load.moment;
  }
}

}  // namespace dem
