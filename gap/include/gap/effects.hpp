#pragma once
/// Effects as data (docs/gap.md, "A design that keeps effects honest"): an effect is a name,
/// the configuration keys it switches or sets on the engine, the particle models or the
/// instrument, the prior range of each of its parameters, and the rigs it can touch. The
/// physics lives where it acts; gap/ only composes configurations from this catalogue.
#include <expected>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem::gap {

/// How a parameter is sampled and fitted inside its prior.
enum class ParamScale {
  Linear,  ///< uniform prior on [lo, hi]
  Log      ///< log-uniform prior on [lo, hi] (lo > 0)
};

/// One parameter of an effect (or of the baseline parameter space).
struct EffectParam {
  std::string key;          ///< name used as "$key" in configKeys, e.g. "cd"
  double lo = 0.0;          ///< prior lower bound (unit: unit)
  double hi = 1.0;          ///< prior upper bound (unit: unit)
  std::string unit = "1";   ///< unit of the parameter
  ParamScale scale = ParamScale::Linear;  ///< prior shape
  std::string description;  ///< one line
  /// Maps u in [0, 1] to the prior range (log-uniform for Log).
  double fromUnit(double u) const;
  /// Maps a value to [0, 1] (inverse of fromUnit).
  double toUnit(double v) const;
};

/// One candidate effect.
struct EffectSpec {
  std::string name;         ///< e.g. "air_drag"
  std::string description;  ///< what it adds physically
  std::vector<EffectParam> params;  ///< its parameters; params[0] is its "strength"
  std::vector<std::string> rigs;    ///< rigs it can touch (knownRigs() names)
  /// Configuration keys it sets, as data: {"engine.air_drag": true, "engine.air_drag_cd": "$cd"}.
  /// A string value "$key" is replaced by the parameter's value when composed.
  nlohmann::json configKeys = nlohmann::json::object();
  /// Whether the effect can touch a rig.
  bool touches(const std::string& rig) const;
};

/// The catalogue of effects.
struct EffectCatalogue {
  std::vector<EffectSpec> effects;  ///< in catalogue order
  /// The effect of a name, or null.
  const EffectSpec* find(const std::string& name) const;
};

/// Parses and validates a catalogue: names unique and non-empty, lo < hi, lo > 0 for Log,
/// rigs known, every "$key" in configKeys a declared parameter, every parameter used, config
/// keys prefixed engine./particles./instrument./rig./run. . Errors name `origin` and the field.
std::expected<EffectCatalogue, std::string> effectCatalogueFromJson(const nlohmann::json& j,
                                                                    const std::string& origin = "effects");
/// Loads a catalogue file (gap/effects.json).
std::expected<EffectCatalogue, std::string> loadEffectCatalogue(const std::filesystem::path& path);
/// The path of the catalogue shipped with the sources (gap/effects.json under the source dir).
std::filesystem::path defaultEffectCataloguePath(const std::filesystem::path& sourceDir);

/// A model: baseline parameters plus the switched-on effects with their parameter values.
struct Model {
  /// Baseline parameters as flat dotted keys, e.g. {"materials.seed_soil.restitution": 0.25}.
  nlohmann::json baseParams = nlohmann::json::object();
  /// Switched-on effects: (effect name, its parameter values in EffectSpec::params order).
  std::vector<std::pair<std::string, std::vector<double>>> effects;
  /// Names of the switched-on effects, joined with '+' ("baseline" when none).
  std::string label() const;
};

/// The configuration a model asks of the rigs: baseParams, then each effect's configKeys with
/// "$key" replaced by its value. Errors on an unknown effect, a wrong number
/// of values, a value outside the prior, or two effects setting one key differently. With `rig`
/// given, only the effects whose catalogue entry declares that rig contribute: an effect acts on
/// the rigs it can touch (docs/gap.md) and on no other.
std::expected<nlohmann::json, std::string> composeConfig(const Model& model, const EffectCatalogue& catalogue,
                                                         const std::string& rig = "");

}  // namespace dem::gap
