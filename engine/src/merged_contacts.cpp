// MultiContact::Merge (physics.md 4, option 3). The standard pass leaves out every element pair
// that involves a multi-sphere body; this pass collects those element contacts, groups them per
// body pair (and body-wall pair), clusters each group by normal and evaluates one contact per
// cluster:
//   delta = max_k delta_k,  n = normalize(sum delta_k n_k),  x_c = sum delta_k x_k / sum delta_k,
//   R* of the deepest element pair,
// so that one physical contact patch of a seed is one Hertz-Mindlin contact whatever the number of
// element spheres that touch. Separate patches (normals more than theta_merge apart, e.g. a seed
// resting on two points) stay separate contacts. History is keyed by (body pair, cluster) and
// matched by normal between steps, so it survives neighbour rebuilds and element hand-overs.
#include "merged_contacts.hpp"

#include <algorithm>
#include <cmath>

#include "models/contact_law.hpp"
#include "walls.hpp"
#include "world_impl.hpp"

namespace dem {
namespace {

/// One touching (or, for JKR, attached-range) element contact, oriented from body B to body A.
struct Element {
  std::uint64_t key = 0;
  std::size_t a = 0;      ///< sphere on body A
  std::size_t b = 0;      ///< sphere on body B, or the wall index
  bool wall = false;
  Vec3 n;                 ///< unit normal, from B towards A
  double delta = 0.0;     ///< overlap (unit: m)
  Vec3 point;             ///< contact point (unit: m)
  double rStar = 0.0;     ///< effective radius (unit: m)
  std::size_t order = 0;  ///< discovery order (tie-break of the sort)
};

struct Cluster {
  Vec3 sumN = Vec3::Zero();   ///< sum of delta-weighted normals
  Vec3 sumX = Vec3::Zero();   ///< sum of delta-weighted points
  double sumD = 0.0;
  std::size_t deepest = 0;    ///< element index
  double maxD = -1e300;
};

/// Weight of an element in the cluster averages: its overlap, floored so that JKR elements in
/// the attached range beyond touch (delta < 0) still count a little.
double weight(double delta, double reach) { return std::max(delta, 0.0) + 1e-3 * std::max(reach, 1e-12); }

}  // namespace

bool mergesPair(const WorldImpl& w, std::size_t i, std::size_t j) {
  return w.settings.multiContact == MultiContact::Merge && !(w.spheres.simple[i] && w.spheres.simple[j]);
}
bool mergesWallEntry(const WorldImpl& w, std::size_t sphere) {
  return w.settings.multiContact == MultiContact::Merge && !w.spheres.simple[sphere];
}

std::size_t computeMergedContacts(WorldImpl& w) {
  SphereStore& s = w.spheres;
  const double dt = w.settings.timeStep;
  std::vector<Element> el;
  // 1. Element contacts of merged sphere pairs and wall entries.
  for (std::size_t k = 0; k < w.pairs.size(); ++k) {
    auto i = static_cast<std::size_t>(w.pairs.first[k]), j = static_cast<std::size_t>(w.pairs.second[k]);
    if (!mergesPair(w, i, j)) continue;
    if (s.invMass[i] + s.invMass[j] <= 0.0) continue;
    if (s.body[i] > s.body[j]) std::swap(i, j);
    const Vec3 d = s.position[i] - s.position[j];
    const double rsum = s.radius[i] + s.radius[j];
    const bool jkr = models::isJkrLaw(w.table.at(s.material[i], s.material[j]).law);
    const double reach = rsum + (jkr ? w.reach : 0.0);
    const double r2 = d.squaredNorm();
    if (r2 >= reach * reach || r2 == 0.0) continue;
    const double dist = std::sqrt(r2);
    Element e;
    e.key = (static_cast<std::uint64_t>(s.body[i]) << 32) | static_cast<std::uint64_t>(s.body[j]);
    e.a = i;
    e.b = j;
    e.n = d / dist;
    e.delta = rsum - dist;
    e.point = s.position[i] - (s.radius[i] - 0.5 * e.delta) * e.n;
    e.rStar = s.radius[i] * s.radius[j] / rsum;
    e.order = el.size();
    el.push_back(e);
  }
  for (std::size_t q = 0; q < w.wallPairs.size(); ++q) {
    const auto si = static_cast<std::size_t>(w.wallPairs.sphere[q]);
    if (!mergesWallEntry(w, si) || s.invMass[si] <= 0.0) continue;
    const auto wi = static_cast<std::size_t>(w.wallPairs.wall[q]);
    const WallData& wall = w.walls[wi];
    const bool jkr = models::isJkrLaw(w.table.at(s.material[si], wall.def.material).law);
    WallFeature f[cMaxWallFeatures];
    const double R = s.radius[si];
    const int nf = wallFeatures(wall, s.position[si], R, jkr ? w.reach : 0.0, w.mergeCos, f);
    for (int m = 0; m < nf; ++m) {
      if (!jkr && f[m].distance >= R) continue;
      Element e;
      e.key = (static_cast<std::uint64_t>(s.body[si]) << 32) | cMergedWallBit | static_cast<std::uint64_t>(wi);
      e.a = si;
      e.b = wi;
      e.wall = true;
      e.n = f[m].normal;
      e.delta = R - f[m].distance;
      e.point = s.position[si] - (R - 0.5 * e.delta) * e.n;
      e.rStar = R;
      e.order = el.size();
      el.push_back(e);
    }
  }
  std::sort(el.begin(), el.end(), [](const Element& x, const Element& y) { return x.key != y.key ? x.key < y.key : x.order < y.order; });

  // 2. Per key: cluster by normal, evaluate, apply.
  std::vector<MergedContact> next;
  next.reserve(w.merged.size() + 8);
  std::vector<std::uint8_t> oldUsed(w.merged.size(), 0);
  const double matchCos = std::cos(30.0 * M_PI / 180.0);
  std::size_t count = 0;
  std::vector<Cluster> clusters;
  for (std::size_t g = 0; g < el.size();) {
    std::size_t end = g;
    while (end < el.size() && el[end].key == el[g].key) ++end;
    clusters.clear();
    for (std::size_t k = g; k < end; ++k) {
      const Element& e = el[k];
      int best = -1;
      double bestDot = w.mergeCos;
      for (std::size_t c = 0; c < clusters.size(); ++c) {
        const double dd = clusters[c].sumN.normalized().dot(e.n);
        if (dd >= bestDot) { bestDot = dd; best = static_cast<int>(c); }
      }
      if (best < 0) { clusters.emplace_back(); best = static_cast<int>(clusters.size()) - 1; }
      Cluster& c = clusters[static_cast<std::size_t>(best)];
      const double wt = weight(e.delta, w.reach);
      c.sumN += wt * e.n;
      c.sumX += wt * e.point;
      c.sumD += wt;
      if (e.delta > c.maxD) { c.maxD = e.delta; c.deepest = k; }
    }
    // Old histories of this key.
    const auto lo = std::lower_bound(w.merged.begin(), w.merged.end(), el[g].key, [](const MergedContact& m, std::uint64_t key) { return m.key < key; });
    for (const Cluster& c : clusters) {
      const Element& d = el[c.deepest];
      MergedContact mc;
      mc.key = d.key;
      mc.normal = c.sumN.normalized();
      std::size_t bestOld = w.merged.size();
      double bestDot = matchCos;
      for (auto it = lo; it != w.merged.end() && it->key == d.key; ++it) {
        const auto o = static_cast<std::size_t>(it - w.merged.begin());
        const double dd = it->normal.dot(mc.normal);
        if (!oldUsed[o] && dd > bestDot) { bestDot = dd; bestOld = o; }
      }
      if (bestOld < w.merged.size()) {
        oldUsed[bestOld] = 1;
        mc.history = w.merged[bestOld].history;
      }
      const models::PairParams& p = d.wall ? w.table.at(s.material[d.a], w.walls[d.b].def.material) : w.table.at(s.material[d.a], s.material[d.b]);
      models::ContactInput in;
      in.n = mc.normal;
      in.delta = c.maxD;
      in.rStar = d.rStar;
      if (models::isJkrLaw(p.law) && !models::jkrInteraction(p, in.rStar, in.delta, mc.history)) continue;  // detached: history dropped
      if (!models::isJkrLaw(p.law) && in.delta <= 0.0) continue;
      const Vec3 xc = c.sumX / c.sumD;
      const Vec3 ra = xc - s.position[d.a];
      in.omegaI = s.motion[d.a].omega;
      in.omegaMagI = s.motion[d.a].omegaMag;
      in.omegaInvI = s.motion[d.a].omegaInv;
      in.inertiaI = s.inertia[d.a];
      const Vec3 va = s.motion[d.a].velocity + in.omegaI.cross(ra);
      const double leverA2 = (s.comOffset[d.a] + ra).squaredNorm();
      in.leverI = std::sqrt(leverA2);
      in.dt = dt;
      Vec3 rb = Vec3::Zero();
      if (d.wall) {
        const WallData& wall = w.walls[d.b];
        in.omegaJ = wall.state.angularVelocity;
        in.vRel = va - wallPointVelocity(wall.state, xc);
        in.mStar = 1.0 / s.invMass[d.a];
        in.leverJ = 0.0;
        in.rollInertia = s.inertia[d.a] + leverA2 * in.mStar;
      } else {
        rb = xc - s.position[d.b];
        in.omegaJ = s.motion[d.b].omega;
        in.omegaMagJ = s.motion[d.b].omegaMag;
        in.omegaInvJ = s.motion[d.b].omegaInv;
        in.inertiaJ = s.inertia[d.b];
        in.vRel = va - (s.motion[d.b].velocity + in.omegaJ.cross(rb));
        in.mStar = 1.0 / (s.invMass[d.a] + s.invMass[d.b]);
        const double leverB2 = (s.comOffset[d.b] + rb).squaredNorm();
        in.leverJ = std::sqrt(leverB2);
        const double invA = s.invMass[d.a] > 0.0 ? 1.0 / (s.inertia[d.a] + leverA2 / s.invMass[d.a]) : 0.0;
        const double invB = s.invMass[d.b] > 0.0 ? 1.0 / (s.inertia[d.b] + leverB2 / s.invMass[d.b]) : 0.0;
        in.rollInertia = 1.0 / (invA + invB);
      }
      models::ContactOutput out;
      models::evaluateContact(p, in, mc.history, out);
      mc.history.active = 1;
      mc.elasticEnergy = out.elasticEnergy;
      const Vec3 F = out.fn * in.n + out.ft;  // on A
      s.force[d.a] += F;
      s.torque[d.a] += ra.cross(F) + out.torqueI;
      if (d.wall) {
        WallData& wall = w.walls[d.b];
        wall.load.force -= F;
        wall.load.torque += (xc - wall.state.pose.translation()).cross(-F) + out.torqueJ;
      } else {
        s.force[d.b] -= F;
        s.torque[d.b] += rb.cross(-F) + out.torqueJ;
      }
      if (w.settings.recordContacts) {
        ContactEvent ev;
        ev.sphereA = static_cast<SphereIndex>(d.a);
        ev.bodyA = s.body[d.a];
        if (d.wall) {
          ev.wall = static_cast<WallIndex>(d.b);
        } else {
          ev.sphereB = static_cast<SphereIndex>(d.b);
          ev.bodyB = s.body[d.b];
        }
        ev.point = xc;
        ev.normal = in.n;
        ev.overlap = in.delta;
        ev.normalForce = out.fn;
        ev.tangentialForce = out.ft;
        w.events.push_back(ev);
      }
      next.push_back(mc);
      ++count;
    }
    g = end;
  }
  w.merged = std::move(next);
  return count;
}

}  // namespace dem
