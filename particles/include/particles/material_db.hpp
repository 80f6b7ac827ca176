#pragma once
/// Materials database: the paper's Table 6 (shared/data/paper/materials.json) or a user file in
/// the same schema, resolved into dem::Material and dem::InteractionParams, with validation.
///
/// Schema (SI units; keys starting with '_' are comments and ignored anywhere):
/// {
///   "materials":    { "<name>": {"density": kg/m^3, "shear_modulus": Pa, "poisson": -} },
///   "interactions": { "<a>-<b>": {"restitution": -, "static_friction": -, "rolling_friction": -,
///                                 "jkr_surface_energy": J/m^2 (optional, 0),
///                                 "rolling_model": "none" | "constant_torque" | "epsd" (optional),
///                                 "rolling_damping": - (optional, 0.3),
///                                 "bond": {"normal_stiffness_per_area": N/m^3,
///                                          "shear_stiffness_per_area": N/m^3,
///                                          "critical_normal_stress": Pa, "critical_shear_stress": Pa,
///                                          "radius_scale": - (optional), "contact_radius_scale": - (optional),
///                                          "formation_time": s (optional)} (optional)} },
///   "soil_particles": {...}, "time_step_s": s     (informational, accepted and not interpreted here)
/// }
/// Material names may not contain '-' (it separates the pair). A pair is unordered.
///
/// Wall materials (settings, see WallDefaults): the apparatus walls are steel or acrylic; the
/// paper gives no wall properties, so their defaults are documented assumptions.
#include <expected>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "dem/material.hpp"

namespace dem::particles {

/// Interaction with the given restitution, static and rolling friction and otherwise the
/// InteractionParams defaults (constant-torque rolling, no JKR, no bond).
inline InteractionParams frictionPair(double restitution, double staticFriction, double rollingFriction) {
  InteractionParams p;
  p.restitution = restitution;
  p.staticFriction = staticFriction;
  p.rollingFriction = rollingFriction;
  return p;
}

/// Default wall materials and particle-wall interactions (all assumptions, not from the paper).
struct WallDefaults {
  /// Structural steel, EN 1993-1-1 values: E = 210 GPa, nu = 0.3 -> G = E / (2 (1 + nu)) = 80.8 GPa;
  /// density 7850 kg/m^3.
  Material steel{"steel", 7850.0, 2.1e11 / 2.6, 0.3};
  /// Cast acrylic (PMMA) datasheet values (e.g. PLEXIGLAS GS): E = 3.3 GPa, nu = 0.35 ->
  /// G = 1.22 GPa; density 1190 kg/m^3.
  Material acrylic{"acrylic", 1190.0, 3.3e9 / 2.7, 0.35};
  /// Seed on steel: restitution 0.6, static friction 0.4, rolling friction 0.02: typical values of
  /// DEM calibrations of soybean-type seeds on steel (assumption).
  InteractionParams seedSteel = frictionPair(0.6, 0.4, 0.02);
  /// Seed on acrylic: restitution 0.6, static friction 0.4, rolling friction 0.02 (assumption).
  InteractionParams seedAcrylic = frictionPair(0.6, 0.4, 0.02);
  /// Soil on steel: restitution 0.3 (as soil-soil, Table 6), static friction 0.5, rolling
  /// friction 0.05, no JKR and no bonds (assumption).
  InteractionParams soilSteel = frictionPair(0.3, 0.5, 0.05);
  /// Soil on acrylic: restitution 0.3, static friction 0.45, rolling friction 0.05 (assumption).
  InteractionParams soilAcrylic = frictionPair(0.3, 0.45, 0.05);
  /// Particle materials that take the soil-wall defaults; every other particle material
  /// takes the seed-wall defaults.
  std::vector<std::string> soilMaterials{"soil"};
};

/// Materials and pair interactions by name.
class MaterialDb {
 public:
  /// Reads and checks a materials file (schema above). The first problem found is returned as
  /// one message naming the file, the material or pair, and the key.
  static std::expected<MaterialDb, std::string> load(const std::string& path);
  /// As load, from parsed JSON; `source` names it in messages.
  static std::expected<MaterialDb, std::string> fromJson(const nlohmann::json& j, const std::string& source);
  /// The paper's Table 6: `sharedDir`/data/paper/materials.json.
  static std::expected<MaterialDb, std::string> loadDefault(const std::string& sharedDir);

  /// Adds the wall materials (steel, acrylic) and, for every particle material, its steel and
  /// acrylic interactions, except those already present (a file's own values win).
  void addWallDefaults(const WallDefaults& defaults = {});

  /// Checks that every pair that can meet has an interaction: all pairs (including self pairs)
  /// of `particleMaterials`, and each particle material with each of `wallMaterials` (walls do
  /// not meet walls). Also that every name is known. The message names the pair and the key.
  std::expected<void, std::string> validatePairs(std::span<const std::string> particleMaterials,
                                                 std::span<const std::string> wallMaterials = {}) const;

  /// The material of that name, or an error listing the known names.
  std::expected<Material, std::string> material(const std::string& name) const;
  /// The interaction of the unordered pair (a, b), or an error naming the missing pair.
  std::expected<InteractionParams, std::string> interaction(const std::string& a, const std::string& b) const;
  /// Adds or replaces a material (checked as a file's; the error names the material and key).
  std::expected<void, std::string> setMaterial(const Material& m);
  /// Adds or replaces the interaction of (a, b); both must be known materials.
  std::expected<void, std::string> setInteraction(const std::string& a, const std::string& b,
                                                  const InteractionParams& p);

  /// All materials by name.
  const std::map<std::string, Material>& materials() const { return mMaterials; }
  /// All interactions keyed by the pair, names in lexicographic order.
  const std::map<std::pair<std::string, std::string>, InteractionParams>& interactions() const {
    return mInteractions;
  }
  /// Where the data came from (file path or "defaults").
  const std::string& source() const { return mSource; }

  /// The resolved tables (materials with E = 2G(1+nu); interactions with JKR and bond values)
  /// as fixed-width text, for `seedlab materials`.
  std::string formatTable() const;

  /// The canonical key "a-b" of a pair (names sorted).
  static std::string pairKey(const std::string& a, const std::string& b);

 private:
  std::string mSource = "defaults";
  std::map<std::string, Material> mMaterials;
  std::map<std::pair<std::string, std::string>, InteractionParams> mInteractions;
};

/// Range checks of one material; the message names the material and the key ("" if fine).
std::string checkMaterial(const Material& m);
/// Range checks of one interaction; the message names the key ("" if fine).
std::string checkInteraction(const InteractionParams& p);

}  // namespace dem::particles
