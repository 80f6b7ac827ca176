#pragma once
/// Typed parameter schemas and resolved parameter sets.
///
/// Every rig declares its settings as a ParamSchema: flat dotted keys ("drop.height_m") with a
/// type, an SI default, an allowed range or choice list, a unit and a help line. The CLI's
/// config loader (the only text parser) checks a TOML file and `--set` overrides against the
/// schema; the rig then reads the resolved, validated values from a ParamSet.
#include <expected>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem::rigs {

/// Value type of a parameter.
enum class ParamType { Real, Int, Bool, String, Choice, RealList };

/// One parameter's declaration.
struct ParamSpec {
  std::string key;                 ///< dotted key, units in the name where they apply ("height_m")
  ParamType type = ParamType::Real;
  nlohmann::json defaultValue;     ///< SI default
  double min = -std::numeric_limits<double>::infinity();  ///< inclusive lower bound (Real, Int, RealList)
  double max = std::numeric_limits<double>::infinity();   ///< inclusive upper bound
  bool minExclusive = false;       ///< lower bound excluded (e.g. a time step must be > 0)
  std::vector<std::string> choices;  ///< allowed words for Choice
  std::string unit;                ///< e.g. "m", "s", "1" (dimensionless)
  std::string help;                ///< one line
  bool nullable = false;           ///< null is allowed and means "not set here" (e.g. take it from the data file)

  /// "a number in (0, 0.001]", "one of plane, frozen, live", ... for error messages.
  std::string allowedText() const;
  /// Checks (and converts, e.g. int -> real) a value; the error names key, value and what is allowed.
  std::expected<nlohmann::json, std::string> check(const nlohmann::json& value) const;
};

/// An ordered set of parameter declarations.
class ParamSchema {
 public:
  /// Adds a declaration; a key may be declared once.
  ParamSchema& add(ParamSpec spec);
  ParamSchema& real(std::string key, double def, double lo, double hi, std::string unit, std::string help,
                    bool loExclusive = false);
  ParamSchema& integer(std::string key, long long def, long long lo, long long hi, std::string help);
  ParamSchema& boolean(std::string key, bool def, std::string help);
  ParamSchema& text(std::string key, std::string def, std::string help);
  ParamSchema& choice(std::string key, std::string def, std::vector<std::string> choices, std::string help);
  /// A real that may stay unset (null, the default): e.g. a material value taken from the data file.
  ParamSchema& optionalReal(std::string key, double lo, double hi, std::string unit, std::string help,
                            bool loExclusive = false);
  ParamSchema& realList(std::string key, std::vector<double> def, double lo, double hi, std::string unit,
                        std::string help);
  /// Changes the default of a declared key (a rig's own default for a common setting).
  ParamSchema& setDefault(const std::string& key, nlohmann::json value);
  /// Appends every declaration of another schema.
  ParamSchema& merge(const ParamSchema& other);

  const ParamSpec* find(const std::string& key) const;
  const std::vector<ParamSpec>& specs() const { return mSpecs; }
  /// Closest declared key by edit distance, for "did you mean" hints; empty if none is close.
  std::string closestKey(const std::string& key) const;
  /// Object of key -> default value.
  nlohmann::json defaults() const;

 private:
  std::vector<ParamSpec> mSpecs;
};

/// Resolved, validated values (every declared key present).
class ParamSet {
 public:
  ParamSet() = default;
  explicit ParamSet(nlohmann::json flat) : mValues(std::move(flat)) {}
  double real(const std::string& key) const;
  long long integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  std::string text(const std::string& key) const;
  std::vector<double> realList(const std::string& key) const;
  /// Value of an optionalReal key; nullopt when unset.
  std::optional<double> optionalReal(const std::string& key) const;
  bool has(const std::string& key) const { return mValues.contains(key); }
  /// Sets a value without checking (for programs that build sets in code, e.g. tests).
  void set(const std::string& key, nlohmann::json value) { mValues[key] = std::move(value); }
  const nlohmann::json& json() const { return mValues; }

 private:
  const nlohmann::json& at(const std::string& key) const;
  nlohmann::json mValues = nlohmann::json::object();
};

/// Validates `overrides` (flat key -> value) against `schema` and fills in defaults.
/// `source` names where the values came from (a file path or "--set") for error messages.
std::expected<ParamSet, std::string> resolveParams(const ParamSchema& schema, const nlohmann::json& overrides,
                                                   const std::string& source);

}  // namespace dem::rigs
