#pragma once
/// Settle-and-freeze with the engine: put insertion placements or a saved bed into a
/// dem::World, let them fall and come to rest under gravity, capture the rested state as a Bed,
/// and add a Bed back as fixed (frozen) or live bodies. The caller builds the World (settings,
/// materials, interactions, container walls); these functions only add bodies and step.
/// World exceptions (std::invalid_argument for bad ids) are caught and returned as errors.
#include <cstdint>
#include <expected>
#include <span>
#include <string>
#include <vector>

#include "dem/world.hpp"
#include "particles/bed.hpp"
#include "particles/packing.hpp"

namespace dem::particles {

/// When a settling run stops (SI units).
struct SettleOptions {
  double maxTime = 2.0;           ///< simulated time limit (unit: s)
  double checkInterval = 0.005;   ///< simulated time between rest checks (unit: s)
  /// At rest when the kinetic energy of the settling bodies per unit mass stays below this
  /// (unit: J/kg; 1e-6 J/kg ~ an rms speed of 1.4 mm/s).
  double kineticEnergyPerMass = 1e-6;
  int quietChecks = 3;            ///< consecutive checks below the threshold needed
  bool freeze = true;             ///< fix the bodies (World::setBodyFixed) once at rest or at maxTime
};

/// Outcome of settle().
struct SettleResult {
  bool atRest = false;               ///< the rest criterion was met before maxTime
  double simulatedTime = 0.0;        ///< time advanced (unit: s)
  double kineticEnergyPerMass = 0.0; ///< at the end (unit: J/kg)
  std::int64_t steps = 0;            ///< time steps taken
};

/// Adds placements as clumps (single-sphere templates as spheres) of material m. The
/// templates' mass properties are used as given (scaled by placement.scale), so their density
/// must be the material's. Returns the body indices in placement order.
std::expected<std::vector<BodyIndex>, std::string> addPlacements(World& world,
                                                                 std::span<const InsertionTemplate> templates,
                                                                 std::span<const Placement> placements, MaterialId m,
                                                                 bool fixed = false);

/// Advances the world until `bodies` are at rest (SettleOptions) or maxTime, then optionally
/// freezes them. A step error (NaN, runaway) is returned as the error message.
std::expected<SettleResult, std::string> settle(World& world, std::span<const BodyIndex> bodies,
                                                const SettleOptions& options = {});

/// The current state of `bodies` as a Bed. bodyTemplate / bodyScale are taken from
/// `placements` (same order as bodies) when given, else -1 / 1.
Bed captureBed(const World& world, std::span<const BodyIndex> bodies, const std::string& material,
               std::uint64_t seed, std::span<const Placement> placements = {});

/// How a saved bed enters a world.
enum class BedMode {
  FrozenSpheres,  ///< every element sphere as a fixed lone sphere (cheapest, a rough rigid surface)
  Clumps          ///< every body as a clump from its template (needs bodyTemplate, templates)
};

/// Adds a bed to a world; `fixed` applies to Clumps mode (FrozenSpheres are always fixed).
/// Returns the new body indices.
std::expected<std::vector<BodyIndex>, std::string> addBedToWorld(World& world, const Bed& bed, MaterialId m,
                                                                 BedMode mode = BedMode::FrozenSpheres,
                                                                 std::span<const InsertionTemplate> templates = {},
                                                                 bool fixed = true);

}  // namespace dem::particles
