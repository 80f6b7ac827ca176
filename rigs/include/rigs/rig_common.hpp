#pragma once
/// What every rig shares: the settings of materials, seeds, engine and bed; loading the
/// materials database with the run's overrides; the particle to drop/lay/roll; the soil bed.
#include <expected>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/clump_template.hpp"
#include "dem/material.hpp"
#include "dem/settings.hpp"
#include "particles/material_db.hpp"
#include "rigs/params.hpp"
#include "rigs/rig.hpp"

namespace dem {
class World;
}

namespace dem::rigs {

/// Seed kinds of the paper plus the check sphere.
inline const std::vector<std::string> cSeedKinds = {"soybean", "red_bean", "kidney_bean", "sphere"};

/// material.<name>.{density_kg_m3, shear_modulus_Pa, poisson} and
/// interaction.<a>-<b>.{restitution, static_friction, rolling_friction, jkr_surface_energy_J_m2}
/// for every pair the rigs can make (seed-soil, seed-seed, seed-steel, seed-acrylic, soil-soil,
/// soil-steel, soil-acrylic, and the same for the check sphere), plus the soil-soil bond keys
/// interaction.soil-soil.bond.*; all unset (null) by default = the value of data.materials.
/// The check sphere: material.sphere.* defaults to soybean's Table 6 values.
ParamSchema materialSchema();
/// seed.spheres (0 = the paper's 9/9/17), seed.aspect_spread, seed.diameter_m (check sphere),
/// seed.orientation (random | fixed).
ParamSchema seedSchema();
/// engine.multi_contact, engine.coulomb, engine.rolling_model, engine.tensile_clipping.
ParamSchema engineSchema();
/// commonSchema + materialSchema + seedSchema + engineSchema: the start of every rig's schema.
ParamSchema rigBaseSchema();

/// Loads data.materials (already resolved to an existing path), adds the check-sphere
/// material and the wall defaults, applies every material.* / interaction.* override of the
/// run, and validates that every pair among `particleMaterials` and with `wallMaterials` exists.
std::expected<particles::MaterialDb, std::string> loadMaterials(const ParamSet& params,
                                                                const std::vector<std::string>& particleMaterials,
                                                                const std::vector<std::string>& wallMaterials);

/// A material and an interaction as result.json records them (SI units in the key names).
nlohmann::json materialJson(const Material& m);
nlohmann::json interactionJson(const InteractionParams& p);

/// Adds the named materials to the world with every interaction between them (with the
/// run's engine.rolling_model); returns name -> id.
std::map<std::string, MaterialId> registerMaterials(World& world, const particles::MaterialDb& db,
                                                    const std::vector<std::string>& names);

/// Engine settings of the run (threads, multi-contact, Coulomb variant, clipping); the time
/// step is chosen by chooseTimeStep.
WorldSettings worldSettings(const ParamSet& params);

/// engine.time_step_s if set, else engine.time_step_fraction x the Rayleigh step of the
/// smallest sphere (of the given materials). An explicit step above the stable fraction is an
/// error that states the stable value.
std::expected<double, std::string> chooseTimeStep(const ParamSet& params, const std::vector<Material>& materials,
                                                  double minRadius, double maxStableFraction);

/// The particle a rig drops, lays or rolls.
struct SeedModel {
  std::string kind;                        ///< soybean, red_bean, kidney_bean or sphere
  std::string material;                    ///< material name (= kind)
  std::vector<ClumpTemplate> variants;     ///< principal-frame templates (one without aspect spread)
  double minRadius = 0.0;                  ///< smallest element radius (unit: m)
  double length = 0.0;                     ///< nominal L (unit: m), the diameter for a sphere
};

/// Builds the seed model of run.seed_kind from data/paper/seeds.csv (fillEllipsoid with
/// seed.spheres spheres; Table 1's spread of L/W when seed.aspect_spread).
std::expected<SeedModel, std::string> seedModel(const ParamSet& params, const std::filesystem::path& dataDir);

/// The shared part of Rig::check() for the rigs that put seeds of one kind on the soil: refuses
/// run.bed = live with `liveRefusal` (the rig's own reason), builds the seed model and loads the
/// materials of the seed and the soil.
std::expected<void, std::string> checkSeedOnSoil(const ParamSet& params, const std::filesystem::path& dataDir,
                                                 const std::string& liveRefusal);

}  // namespace dem::rigs

namespace dem::rigs {

/// A settled soil bed kept as fixed spheres, to be reused by every replicate of a run
/// (settling once instead of once per replicate).
struct SoilBed {
  double surfaceZ = 0.0;           ///< mean height of the bed's top surface (unit: m)
  std::vector<Vec3> centres;       ///< element spheres (unit: m)
  std::vector<double> radii;       ///< (unit: m)
  std::size_t bodies = 0;          ///< soil particles (clumps) the spheres came from
  double settleTime = 0.0;         ///< simulated settling time (unit: s)
  int tiles = 1;                   ///< copies of one settled tile that cover the footprint
};

/// Longest side of a bed settled in one piece (unit: m); larger footprints are tiled.
inline constexpr double cBedTileMax = 0.3;

/// Settles `layers` layers of soil particles (six shapes, 2.4-3.0 mm, normal distribution of
/// volume) on a plane over the footprint in a world of its own and returns their final spheres.
/// Footprints longer than cBedTileMax on a side are covered by copies of one settled tile.
std::expected<SoilBed, std::string> prepareFrozenBed(const Vec3& lo, const Vec3& hi, const Material& soil,
                                                     const InteractionParams& soilSoil, int layers, std::uint64_t seed,
                                                     int threads);
/// Adds a prepared bed to a world as fixed spheres of the given material.
void addFrozenBed(World& world, const SoilBed& bed, MaterialId soil);
/// Adds the rigid plane z = 0 of the given material; returns its wall index.
int addBedPlane(World& world, MaterialId soil, const std::string& name = "bed");

}  // namespace dem::rigs
