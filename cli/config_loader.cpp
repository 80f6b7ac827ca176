#include "cli/config_loader.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

namespace dem::cli {

namespace {

std::expected<nlohmann::json, std::string> nodeToJson(const toml::node& node, const std::string& key) {
  if (auto v = node.as_integer()) return nlohmann::json(v->get());
  if (auto v = node.as_floating_point()) return nlohmann::json(v->get());
  if (auto v = node.as_boolean()) return nlohmann::json(v->get());
  if (auto v = node.as_string()) return nlohmann::json(v->get());
  if (auto arr = node.as_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : *arr) {
      auto j = nodeToJson(e, key);
      if (!j) return j;
      out.push_back(*j);
    }
    return out;
  }
  return std::unexpected(fmt::format("key '{}': unsupported value type (use numbers, booleans, strings or lists)", key));
}

std::expected<void, std::string> flatten(const toml::table& table, const std::string& prefix, nlohmann::json& out) {
  for (const auto& [k, node] : table) {
    std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (auto sub = node.as_table()) {
      if (auto r = flatten(*sub, key, out); !r) return r;
      continue;
    }
    auto j = nodeToJson(node, key);
    if (!j) return std::unexpected(j.error());
    out[key] = *j;
  }
  return {};
}

}  // namespace

std::expected<nlohmann::json, std::string> loadTomlFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return std::unexpected(fmt::format("{}: cannot read the config file (does it exist?)", path.string()));
  std::stringstream buf;
  buf << in.rdbuf();
  // Debian's toml++ is built with exceptions: parse errors arrive as toml::parse_error.
  toml::table parsed;
  try {
    parsed = toml::parse(buf.str(), path.string());
  } catch (const toml::parse_error& err) {
    return std::unexpected(fmt::format("{}:{}:{}: TOML syntax error: {}", path.string(), err.source().begin.line,
                                       err.source().begin.column, err.description()));
  }
  nlohmann::json flat = nlohmann::json::object();
  if (auto r = flatten(parsed, "", flat); !r) return std::unexpected(path.string() + ": " + r.error());
  return flat;
}

namespace {
std::expected<nlohmann::json, std::string> toNested(const toml::node& node, const std::string& key) {
  if (auto t = node.as_table()) {
    nlohmann::json obj = nlohmann::json::object();
    for (const auto& [k, v] : *t) {
      auto j = toNested(v, key.empty() ? std::string(k.str()) : key + "." + std::string(k.str()));
      if (!j) return j;
      obj[std::string(k.str())] = *j;
    }
    return obj;
  }
  if (auto a = node.as_array()) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& e : *a) {
      auto j = toNested(e, key);
      if (!j) return j;
      arr.push_back(*j);
    }
    return arr;
  }
  return nodeToJson(node, key);
}

void flattenInto(const nlohmann::json& j, const std::string& prefix, nlohmann::json& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it.value().is_object())
      flattenInto(it.value(), key, out);
    else
      out[key] = it.value();
  }
}
}  // namespace

std::expected<nlohmann::json, std::string> loadTomlDocument(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return std::unexpected(fmt::format("{}: cannot read the file (does it exist?)", path.string()));
  std::stringstream buf;
  buf << in.rdbuf();
  try {
    toml::table parsed = toml::parse(buf.str(), path.string());
    auto j = toNested(parsed, "");
    if (!j) return std::unexpected(path.string() + ": " + j.error());
    return *j;
  } catch (const toml::parse_error& err) {
    return std::unexpected(fmt::format("{}:{}:{}: TOML syntax error: {}", path.string(), err.source().begin.line,
                                       err.source().begin.column, err.description()));
  }
}

nlohmann::json flattenJson(const nlohmann::json& nested) {
  nlohmann::json out = nlohmann::json::object();
  flattenInto(nested, "", out);
  return out;
}

std::expected<std::pair<std::string, nlohmann::json>, std::string> parseOverride(const std::string& text) {
  auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    return std::unexpected(fmt::format("--set '{}': expected key=value", text));
  std::string key = text.substr(0, eq);
  std::string value = text.substr(eq + 1);
  while (!key.empty() && key.back() == ' ') key.pop_back();
  try {
    toml::table parsed = toml::parse("v = " + value);
    if (auto node = parsed.get("v")) {
      auto j = nodeToJson(*node, key);
      if (j) return std::pair{key, *j};
    }
  } catch (const toml::parse_error&) {
    // not a TOML value: taken as a bare string below
  }
  return std::pair{key, nlohmann::json(value)};
}

std::expected<rigs::ParamSet, std::string> loadConfig(const rigs::ParamSchema& schema,
                                                      const std::filesystem::path& configFile,
                                                      const std::vector<std::string>& overrides,
                                                      const nlohmann::json& shortcutOverrides) {
  nlohmann::json merged = nlohmann::json::object();
  if (!configFile.empty()) {
    auto file = loadTomlFile(configFile);
    if (!file) return std::unexpected(file.error());
    // Check the file on its own first so that its errors name the file.
    if (auto r = rigs::resolveParams(schema, *file, configFile.string()); !r) return std::unexpected(r.error());
    merged.update(*file);
  }
  nlohmann::json sets = nlohmann::json::object();
  for (const auto& o : overrides) {
    auto kv = parseOverride(o);
    if (!kv) return std::unexpected(kv.error());
    sets[kv->first] = kv->second;
  }
  if (auto r = rigs::resolveParams(schema, sets, "--set"); !r) return std::unexpected(r.error());
  merged.update(sets);
  if (auto r = rigs::resolveParams(schema, shortcutOverrides, "command line"); !r) return std::unexpected(r.error());
  merged.update(shortcutOverrides);
  return rigs::resolveParams(schema, merged, configFile.empty() ? "configuration" : configFile.string());
}

namespace {
toml::array toTomlArray(const nlohmann::json& arr);

void insertValue(toml::table& t, const std::string& key, const nlohmann::json& v) {
  if (v.is_boolean()) t.insert_or_assign(key, v.get<bool>());
  else if (v.is_number_integer()) t.insert_or_assign(key, v.get<std::int64_t>());
  else if (v.is_number()) t.insert_or_assign(key, v.get<double>());
  else if (v.is_string()) t.insert_or_assign(key, v.get<std::string>());
  else if (v.is_array()) t.insert_or_assign(key, toTomlArray(v));
}

toml::array toTomlArray(const nlohmann::json& arr) {
  toml::array a;
  for (const auto& e : arr) {
    if (e.is_boolean()) a.push_back(e.get<bool>());
    else if (e.is_number_integer()) a.push_back(e.get<std::int64_t>());
    else if (e.is_number()) a.push_back(e.get<double>());
    else if (e.is_string()) a.push_back(e.get<std::string>());
  }
  return a;
}
}  // namespace

std::string toToml(const rigs::ParamSet& params) {
  toml::table root;
  for (auto it = params.json().begin(); it != params.json().end(); ++it) {
    if (it.value().is_null()) continue;  // unset (nullable) keys: absent in TOML means the same
    toml::table* t = &root;
    std::string key = it.key();
    std::size_t pos;
    while ((pos = key.find('.')) != std::string::npos) {
      std::string head = key.substr(0, pos);
      key = key.substr(pos + 1);
      auto* sub = (*t)[head].as_table();
      if (!sub) {
        t->insert_or_assign(head, toml::table{});
        sub = (*t)[head].as_table();
      }
      t = sub;
    }
    insertValue(*t, key, it.value());
  }
  std::stringstream out;
  out << "# seedlab resolved configuration (every parameter, including defaults)\n" << root << "\n";
  return out.str();
}

}  // namespace dem::cli
