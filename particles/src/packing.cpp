// Random sequential insertion (see packing.hpp). The overlap test uses a dense cell grid over
// the region's bounding box with head/next linked lists (no per-cell allocation), so a test
// costs 27 cell visits; 1e5 spheres need ~1 MB of grid.
#include "particles/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "particles/random.hpp"
#include "particles/scaling.hpp"

namespace dem::particles {
namespace {

struct Aabb {
  Vec3 lo, hi;
};

Aabb regionBounds(const Region& r) {
  if (const auto* b = std::get_if<BoxRegion>(&r)) return {b->lo, b->hi};
  if (const auto* c = std::get_if<CylinderRegion>(&r))
    return {c->baseCentre - Vec3(c->radius, c->radius, 0.0), c->baseCentre + Vec3(c->radius, c->radius, c->height)};
  const auto& o = std::get<OrientedBoxRegion>(r);
  Aabb a{Vec3::Constant(1e300), Vec3::Constant(-1e300)};
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner((k & 1) ? o.halfExtents.x() : -o.halfExtents.x(), (k & 2) ? o.halfExtents.y() : -o.halfExtents.y(),
                      (k & 4) ? o.halfExtents.z() : -o.halfExtents.z());
    const Vec3 w = o.pose * corner;
    a.lo = a.lo.cwiseMin(w);
    a.hi = a.hi.cwiseMax(w);
  }
  return a;
}

std::string checkRegion(const Region& r) {
  if (const auto* b = std::get_if<BoxRegion>(&r)) {
    if (!((b->hi - b->lo).minCoeff() > 0.0)) return "box region: need hi > lo in x, y and z";
  } else if (const auto* c = std::get_if<CylinderRegion>(&r)) {
    if (!(c->radius > 0.0) || !(c->height > 0.0)) return "cylinder region: radius and height must be > 0 (m)";
  } else {
    const auto& o = std::get<OrientedBoxRegion>(r);
    if (!(o.halfExtents.minCoeff() > 0.0)) return "oriented box region: halfExtents must be > 0 (m)";
  }
  return {};
}

/// A uniform trial point in the region shrunk by `shrink` (m); false if nothing is left.
bool trialPoint(const Region& r, double shrink, Rng& rng, Vec3& out) {
  if (const auto* b = std::get_if<BoxRegion>(&r)) {
    const Vec3 lo = b->lo + Vec3::Constant(shrink), hi = b->hi - Vec3::Constant(shrink);
    if ((hi - lo).minCoeff() < 0.0) return false;
    for (int k = 0; k < 3; ++k) out[k] = uniformIn(rng, lo[k], hi[k]);
    return true;
  }
  if (const auto* c = std::get_if<CylinderRegion>(&r)) {
    const double rad = c->radius - shrink, z0 = shrink, z1 = c->height - shrink;
    if (rad < 0.0 || z1 < z0) return false;
    const double rr = rad * std::sqrt(uniformIn(rng, 0.0, 1.0));
    const double th = uniformIn(rng, 0.0, 2.0 * std::numbers::pi);
    out = c->baseCentre + Vec3(rr * std::cos(th), rr * std::sin(th), uniformIn(rng, z0, z1));
    return true;
  }
  const auto& o = std::get<OrientedBoxRegion>(r);
  const Vec3 h = o.halfExtents - Vec3::Constant(shrink);
  if (h.minCoeff() < 0.0) return false;
  Vec3 local;
  for (int k = 0; k < 3; ++k) local[k] = uniformIn(rng, -h[k], h[k]);
  out = o.pose * local;
  return true;
}

/// Dense cell grid of sphere indices.
class CellGrid {
 public:
  CellGrid(const Aabb& box, double cell) : mLo(box.lo) {
    const Vec3 ext = box.hi - box.lo;
    double c = cell;
    for (;;) {
      for (int k = 0; k < 3; ++k) mN[k] = std::max(1, static_cast<int>(std::ceil(ext[k] / c)));
      if (static_cast<double>(mN[0]) * mN[1] * mN[2] <= 4.0e6) break;  // <= 16 MB of cell heads
      c *= 1.25;
    }
    mCell = c;
    mHead.assign(static_cast<std::size_t>(mN[0]) * mN[1] * mN[2], -1);
  }
  void insert(int id, const Vec3& p) {
    const std::size_t k = index(cellOf(p));
    if (static_cast<std::size_t>(id) >= mNext.size()) mNext.resize(static_cast<std::size_t>(id) + 1, -1);
    mNext[static_cast<std::size_t>(id)] = mHead[k];
    mHead[k] = id;
  }
  template <class F>
  bool anyNear(const Vec3& p, F&& hit) const {
    const Eigen::Vector3i c = cellOf(p);
    for (int i = std::max(0, c[0] - 1); i <= std::min(mN[0] - 1, c[0] + 1); ++i)
      for (int j = std::max(0, c[1] - 1); j <= std::min(mN[1] - 1, c[1] + 1); ++j)
        for (int k = std::max(0, c[2] - 1); k <= std::min(mN[2] - 1, c[2] + 1); ++k)
          for (int s = mHead[index({i, j, k})]; s >= 0; s = mNext[static_cast<std::size_t>(s)])
            if (hit(s)) return true;
    return false;
  }

 private:
  Eigen::Vector3i cellOf(const Vec3& p) const {
    Eigen::Vector3i c;
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(static_cast<int>(std::floor((p[k] - mLo[k]) / mCell)), 0, mN[k] - 1);
    return c;
  }
  std::size_t index(const Eigen::Vector3i& c) const {
    return (static_cast<std::size_t>(c[0]) * static_cast<std::size_t>(mN[1]) + static_cast<std::size_t>(c[1])) *
               static_cast<std::size_t>(mN[2]) + static_cast<std::size_t>(c[2]);
  }
  Vec3 mLo;
  double mCell = 1.0;
  int mN[3] = {1, 1, 1};
  std::vector<int> mHead, mNext;
};

}  // namespace

double regionVolume(const Region& r) {
  if (const auto* b = std::get_if<BoxRegion>(&r)) return (b->hi - b->lo).prod();
  if (const auto* c = std::get_if<CylinderRegion>(&r)) return std::numbers::pi * c->radius * c->radius * c->height;
  return 8.0 * std::get<OrientedBoxRegion>(r).halfExtents.prod();
}

bool sphereInside(const Region& r, const Vec3& p, double radius, double gap) {
  const double m = radius + gap;
  if (const auto* b = std::get_if<BoxRegion>(&r))
    return ((p - b->lo).array() >= m).all() && ((b->hi - p).array() >= m).all();
  if (const auto* c = std::get_if<CylinderRegion>(&r)) {
    const Vec3 d = p - c->baseCentre;
    return std::hypot(d.x(), d.y()) <= c->radius - m && d.z() >= m && d.z() <= c->height - m;
  }
  const auto& o = std::get<OrientedBoxRegion>(r);
  const Vec3 local = o.pose.inverse(Eigen::Isometry) * p;
  return (local.cwiseAbs().array() <= (o.halfExtents.array() - m)).all();
}

InsertionTemplate makeInsertionTemplate(const ClumpTemplate& t, double density, double weight, int material) {
  InsertionTemplate it;
  const MassProperties mp = computeMassProperties(t, density);
  it.clump = toPrincipalFrame(t, mp);
  it.mass = mp;
  it.mass.centreOfMass = Vec3::Zero();
  it.mass.inertia = mp.principalMoments.asDiagonal();
  it.mass.principalAxes = Mat3::Identity();
  it.weight = weight;
  it.material = material;
  return it;
}

void placementSpheres(const InsertionTemplate& t, const Placement& p, std::vector<Vec3>& centres,
                      std::vector<double>& radii) {
  for (std::size_t i = 0; i < t.clump.size(); ++i) {
    centres.push_back(p.pose * (p.scale * t.clump.centres[i]));
    radii.push_back(p.scale * t.clump.radii[i]);
  }
}

std::expected<InsertionResult, std::string> insertParticles(std::span<const InsertionTemplate> templates,
                                                            const Region& region, const InsertionTarget& target,
                                                            const InsertionOptions& o,
                                                            std::span<const ObstacleSphere> obstacles) {
  if (templates.empty()) return std::unexpected("insertParticles: no templates");
  double weightSum = 0.0;
  for (std::size_t k = 0; k < templates.size(); ++k) {
    const auto& t = templates[k];
    if (t.clump.size() == 0 || t.clump.centres.size() != t.clump.radii.size())
      return std::unexpected(fmt::format("insertParticles: template {} ('{}') has no spheres or mismatched arrays", k,
                                         t.clump.name));
    if (!(t.weight >= 0.0)) return std::unexpected(fmt::format("insertParticles: template {} weight must be >= 0", k));
    if (!(t.mass.mass > 0.0))
      return std::unexpected(fmt::format("insertParticles: template {} ('{}') needs mass properties with mass > 0", k,
                                         t.clump.name));
    weightSum += t.weight;
  }
  if (!(weightSum > 0.0)) return std::unexpected("insertParticles: all template weights are 0");
  if (auto e = checkRegion(region); !e.empty()) return std::unexpected("insertParticles: " + e);
  if (!(target.value >= 0.0) || !std::isfinite(target.value))
    return std::unexpected(fmt::format("insertParticles: target value {} must be finite and >= 0", target.value));
  if (o.maxAttemptsPerParticle < 1) return std::unexpected("insertParticles: maxAttemptsPerParticle must be >= 1");
  if (!(o.wallGap >= 0.0) || !(o.minGap >= 0.0)) return std::unexpected("insertParticles: wallGap and minGap must be >= 0 (m)");
  double maxScale = 1.0;
  if (o.volumeScale) {
    if (auto ok = o.volumeScale->validate(); !ok) return std::unexpected("insertParticles: volumeScale: " + ok.error());
    if (!(o.volumeScale->lo > 0.0) && o.volumeScale->sd > 0.0)
      return std::unexpected("insertParticles: volumeScale.lo must be > 0 (a volume ratio)");
    maxScale = std::cbrt(o.volumeScale->sd > 0.0 ? o.volumeScale->hi : o.volumeScale->mean);
    if (!(maxScale > 0.0)) return std::unexpected("insertParticles: volumeScale mean must be > 0");
  }

  const double targetMass = target.kind == InsertionTarget::Kind::Mass ? target.value
                            : target.kind == InsertionTarget::Kind::BulkDensity ? target.value * regionVolume(region)
                                                                                 : 0.0;
  const std::size_t targetCount = target.kind == InsertionTarget::Kind::Count
                                      ? static_cast<std::size_t>(std::llround(target.value))
                                      : o.maxParticles;

  double rMaxParticle = 0.0, rMaxObstacle = 0.0;
  for (const auto& t : templates)
    for (double r : t.clump.radii) rMaxParticle = std::max(rMaxParticle, r * maxScale);
  for (const auto& ob : obstacles) rMaxObstacle = std::max(rMaxObstacle, ob.radius);
  const double cell = std::max(2.0 * rMaxParticle, rMaxParticle + rMaxObstacle) + o.minGap;
  const Aabb box = regionBounds(region);
  CellGrid grid(box, cell);

  std::vector<Vec3> centres;
  std::vector<double> radii;
  const Vec3 lo = box.lo - Vec3::Constant(cell), hi = box.hi + Vec3::Constant(cell);
  for (const auto& ob : obstacles) {
    if (((ob.centre - lo).array() < 0.0).any() || ((hi - ob.centre).array() < 0.0).any()) continue;
    grid.insert(static_cast<int>(centres.size()), ob.centre);
    centres.push_back(ob.centre);
    radii.push_back(ob.radius);
  }
  const std::size_t nObstacles = centres.size();

  InsertionResult res;
  Rng rng(o.seed);
  std::vector<Vec3> trial;
  std::vector<double> trialR;
  const bool byMass = target.kind != InsertionTarget::Kind::Count;
  if (byMass && targetMass <= 0.0) {
    res.reached = true;
    return res;
  }
  bool lastOne = false;
  while (res.placements.size() < targetCount) {
    // Draw the particle: template, scale, orientation.
    const double u = uniform01(rng) * weightSum;
    std::size_t ti = templates.size() - 1;
    double acc = 0.0;
    for (std::size_t k = 0; k < templates.size(); ++k) {
      acc += templates[k].weight;
      if (u < acc && templates[k].weight > 0.0) {
        ti = k;
        break;
      }
    }
    while (templates[ti].weight <= 0.0 && ti > 0) --ti;  // round-off at the top end
    const InsertionTemplate& t = templates[ti];
    const double scale = o.volumeScale ? std::cbrt(o.volumeScale->sample(rng)) : 1.0;
    const Quat q = o.randomOrientation ? uniformRotation(rng) : Quat::Identity();
    const double m = t.mass.mass * scale * scale * scale;

    if (byMass && res.mass + m > targetMass) {
      // Stop at the count whose total is closest to the target.
      if (res.mass + m - targetMass >= targetMass - res.mass) {
        res.reached = true;
        break;
      }
      lastOne = true;
    }

    double minR = 1e300;
    for (double r : t.clump.radii) minR = std::min(minR, r * scale);
    const Mat3 rot = q.toRotationMatrix();
    bool placed = false;
    for (int a = 0; a < o.maxAttemptsPerParticle && !placed; ++a) {
      Vec3 p;
      ++res.attempts;
      if (!trialPoint(region, minR + o.wallGap, rng, p)) break;
      trial.clear();
      trialR.clear();
      bool ok = true;
      for (std::size_t i = 0; i < t.clump.size() && ok; ++i) {
        const Vec3 c = p + rot * (scale * t.clump.centres[i]);
        const double r = scale * t.clump.radii[i];
        ok = sphereInside(region, c, r, o.wallGap);
        trial.push_back(c);
        trialR.push_back(r);
      }
      for (std::size_t i = 0; i < trial.size() && ok; ++i)
        ok = !grid.anyNear(trial[i], [&](int s) {
          const double d = trialR[i] + radii[static_cast<std::size_t>(s)] + o.minGap;
          return (trial[i] - centres[static_cast<std::size_t>(s)]).squaredNorm() < d * d;
        });
      if (!ok) continue;
      placed = true;
      Placement pl;
      pl.templateIndex = static_cast<int>(ti);
      pl.scale = scale;
      pl.pose = Pose::Identity();
      pl.pose.linear() = rot;
      pl.pose.translation() = p;
      pl.mass = m;
      pl.material = t.material;
      const int body = static_cast<int>(res.placements.size());
      for (std::size_t i = 0; i < trial.size(); ++i) {
        grid.insert(static_cast<int>(centres.size()), trial[i]);
        centres.push_back(trial[i]);
        radii.push_back(trialR[i]);
        res.sphereBody.push_back(body);
      }
      res.placements.push_back(pl);
      res.mass += m;
      res.solidVolume += t.mass.volume * scale * scale * scale;
    }
    if (!placed) {
      res.reached = false;
      res.message = fmt::format(
          "region full: particle {} found no free place in {} trials (placed {} particles, {:.6g} kg{}); "
          "use a larger region, a smaller target or insert in layers and settle",
          res.placements.size() + 1, o.maxAttemptsPerParticle, res.placements.size(), res.mass,
          target.kind == InsertionTarget::Kind::Count ? std::string()
                                                      : fmt::format(" of the target {:.6g} kg", targetMass));
      res.sphereCentres.assign(centres.begin() + static_cast<std::ptrdiff_t>(nObstacles), centres.end());
      res.sphereRadii.assign(radii.begin() + static_cast<std::ptrdiff_t>(nObstacles), radii.end());
      return res;
    }
    if (lastOne) {
      res.reached = true;
      break;
    }
  }
  if (!byMass) {
    res.reached = res.placements.size() == targetCount;
  } else if (!res.reached) {
    res.message = fmt::format("stopped at maxParticles = {} before the target mass {:.6g} kg", o.maxParticles,
                              targetMass);
  }
  res.sphereCentres.assign(centres.begin() + static_cast<std::ptrdiff_t>(nObstacles), centres.end());
  res.sphereRadii.assign(radii.begin() + static_cast<std::ptrdiff_t>(nObstacles), radii.end());
  return res;
}

}  // namespace dem::particles
