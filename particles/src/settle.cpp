// Settle-and-freeze on top of dem::World's public API only (world.hpp / world_view.hpp).
#include "particles/settle.hpp"

#include <algorithm>
#include <exception>
#include <unordered_map>

#include <fmt/format.h>

#include "particles/scaling.hpp"

namespace dem::particles {

std::expected<std::vector<BodyIndex>, std::string> addPlacements(World& world,
                                                                 std::span<const InsertionTemplate> templates,
                                                                 std::span<const Placement> placements, MaterialId m,
                                                                 bool fixed) {
  std::vector<BodyIndex> out;
  out.reserve(placements.size());
  try {
    for (std::size_t i = 0; i < placements.size(); ++i) {
      const Placement& p = placements[i];
      if (p.templateIndex < 0 || static_cast<std::size_t>(p.templateIndex) >= templates.size())
        return std::unexpected(fmt::format("addPlacements: placement {} has template index {} (have {})", i,
                                           p.templateIndex, templates.size()));
      const InsertionTemplate& t = templates[static_cast<std::size_t>(p.templateIndex)];
      if (t.clump.size() == 1) {
        out.push_back(world.addSphere(p.pose * (p.scale * t.clump.centres[0]), p.scale * t.clump.radii[0], m,
                                      Vec3::Zero(), fixed));
      } else {
        out.push_back(world.addClump(scaleTemplate(t.clump, p.scale), scaleMassProperties(t.mass, p.scale), m, p.pose,
                                     Vec3::Zero(), Vec3::Zero(), fixed));
      }
    }
  } catch (const std::exception& e) {
    return std::unexpected(fmt::format("addPlacements: {}", e.what()));
  }
  return out;
}

std::expected<SettleResult, std::string> settle(World& world, std::span<const BodyIndex> bodies,
                                                const SettleOptions& o) {
  if (!(o.maxTime > 0.0) || !(o.checkInterval > 0.0) || !(o.kineticEnergyPerMass > 0.0) || o.quietChecks < 1)
    return std::unexpected("settle: maxTime, checkInterval and kineticEnergyPerMass must be > 0 and quietChecks >= 1");
  SettleResult res;
  const double t0 = world.time();
  const std::int64_t s0 = world.stepCount();
  auto kineticPerMass = [&]() {
    const WorldView v = world.view();
    double ke = 0.0, mass = 0.0;
    for (BodyIndex b : bodies) {
      const auto i = static_cast<std::size_t>(b);
      const double m = v.bodies.mass[i];
      ke += 0.5 * m * v.bodies.velocity[i].squaredNorm() +
            0.5 * v.bodies.angularVelocity[i].dot(world.bodyAngularMomentum(b));
      mass += m;
    }
    return mass > 0.0 ? ke / mass : 0.0;
  };
  try {
    int quiet = 0;
    while (world.time() - t0 < o.maxTime) {
      const double dt = std::min(o.checkInterval, o.maxTime - (world.time() - t0));
      if (auto ok = world.advance(dt); !ok) return std::unexpected("settle: " + ok.error().message);
      res.kineticEnergyPerMass = kineticPerMass();
      quiet = res.kineticEnergyPerMass < o.kineticEnergyPerMass ? quiet + 1 : 0;
      if (quiet >= o.quietChecks) {
        res.atRest = true;
        break;
      }
      if (dt < o.checkInterval) break;
    }
    if (o.freeze)
      for (BodyIndex b : bodies) world.setBodyFixed(b, true);
  } catch (const std::exception& e) {
    return std::unexpected(fmt::format("settle: {}", e.what()));
  }
  res.simulatedTime = world.time() - t0;
  res.steps = world.stepCount() - s0;
  return res;
}

Bed captureBed(const World& world, std::span<const BodyIndex> bodies, const std::string& material,
               std::uint64_t seed, std::span<const Placement> placements) {
  Bed bed;
  bed.material = material;
  bed.seed = seed;
  const WorldView v = world.view();
  std::unordered_map<BodyIndex, int> index;
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const auto b = static_cast<std::size_t>(bodies[k]);
    index[bodies[k]] = static_cast<int>(k);
    bed.bodyPosition.push_back(v.bodies.position[b]);
    bed.bodyOrientation.push_back(v.bodies.orientation[b]);
    bed.bodyTemplate.push_back(k < placements.size() ? placements[k].templateIndex : -1);
    bed.bodyScale.push_back(k < placements.size() ? placements[k].scale : 1.0);
  }
  for (std::size_t s = 0; s < v.spheres.size(); ++s) {
    const auto it = index.find(v.spheres.body[s]);
    if (it == index.end()) continue;
    bed.centres.push_back(v.spheres.position[s]);
    bed.radii.push_back(v.spheres.radius[s]);
    bed.bodyOf.push_back(it->second);
  }
  bed.updateBounds();
  return bed;
}

std::expected<std::vector<BodyIndex>, std::string> addBedToWorld(World& world, const Bed& bed, MaterialId m,
                                                                 BedMode mode,
                                                                 std::span<const InsertionTemplate> templates,
                                                                 bool fixed) {
  if (auto ok = bed.validate(); !ok) return std::unexpected("addBedToWorld: " + ok.error());
  std::vector<BodyIndex> out;
  try {
    if (mode == BedMode::FrozenSpheres) {
      for (std::size_t s = 0; s < bed.sphereCount(); ++s)
        out.push_back(world.addSphere(bed.centres[s], bed.radii[s], m, Vec3::Zero(), true));
      return out;
    }
    for (std::size_t b = 0; b < bed.bodyCount(); ++b) {
      const int ti = bed.bodyTemplate[b];
      if (ti < 0 || static_cast<std::size_t>(ti) >= templates.size())
        return std::unexpected(fmt::format("addBedToWorld: body {} has template index {} but {} templates were given",
                                           b, ti, templates.size()));
      const InsertionTemplate& t = templates[static_cast<std::size_t>(ti)];
      Pose pose = Pose::Identity();
      pose.linear() = bed.bodyOrientation[b].normalized().toRotationMatrix();
      pose.translation() = bed.bodyPosition[b];
      const double s = bed.bodyScale[b];
      if (t.clump.size() == 1)
        out.push_back(world.addSphere(pose * (s * t.clump.centres[0]), s * t.clump.radii[0], m, Vec3::Zero(), fixed));
      else
        out.push_back(world.addClump(scaleTemplate(t.clump, s), scaleMassProperties(t.mass, s), m, pose, Vec3::Zero(),
                                     Vec3::Zero(), fixed));
    }
  } catch (const std::exception& e) {
    return std::unexpected(fmt::format("addBedToWorld: {}", e.what()));
  }
  return out;
}

}  // namespace dem::particles
