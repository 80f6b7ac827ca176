#pragma once
/// The only text parser of seedlab: TOML config files and `--set key=value` overrides, turned
/// into flat dotted-key JSON objects that rigs::resolveParams checks against a rig's schema.
#include <expected>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rigs/params.hpp"

namespace dem::cli {

/// Reads a TOML file into a flat object {"table.key": value}. Errors name the file (and the
/// line and column of a syntax error).
std::expected<nlohmann::json, std::string> loadTomlFile(const std::filesystem::path& path);

/// Reads a TOML file into nested JSON (tables -> objects, arrays of tables -> arrays).
std::expected<nlohmann::json, std::string> loadTomlDocument(const std::filesystem::path& path);

/// Flattens nested JSON objects into dotted keys ({"a": {"b": 1}} -> {"a.b": 1}).
nlohmann::json flattenJson(const nlohmann::json& nested);

/// Parses one override "key=value"; the value is read as a TOML value (numbers, true/false,
/// [lists], "strings"); a bare word that is not valid TOML is taken as a string.
std::expected<std::pair<std::string, nlohmann::json>, std::string> parseOverride(const std::string& text);

/// Config file + overrides -> validated parameters. Later sources win. Each error is one line
/// naming the source (file or --set), the key, the value and what is allowed.
std::expected<rigs::ParamSet, std::string> loadConfig(const rigs::ParamSchema& schema,
                                                      const std::filesystem::path& configFile,
                                                      const std::vector<std::string>& overrides,
                                                      const nlohmann::json& shortcutOverrides);

/// The resolved configuration as TOML (nested tables), loadable again with --config.
std::string toToml(const rigs::ParamSet& params);

}  // namespace dem::cli
