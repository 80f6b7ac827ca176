// The effect catalogue: parsing, validation and configuration composition.
//
// An effect never carries code: it names the options of the engine, the particle models or the
// instrument that it switches on, and its parameters are substituted into those options. A value
// "$key" in configKeys is replaced by the parameter `key`; any other JSON value is set as is.
#include "gap/effects.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include <fmt/format.h>

#include "gap/lab_data.hpp"

namespace dem::gap {

double EffectParam::fromUnit(double u) const {
  if (scale == ParamScale::Log) return std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo)));
  return lo + u * (hi - lo);
}

double EffectParam::toUnit(double v) const {
  if (scale == ParamScale::Log) return (std::log(v) - std::log(lo)) / (std::log(hi) - std::log(lo));
  return (v - lo) / (hi - lo);
}

bool EffectSpec::touches(const std::string& rig) const {
  return std::find(rigs.begin(), rigs.end(), rig) != rigs.end();
}

const EffectSpec* EffectCatalogue::find(const std::string& name) const {
  for (const auto& e : effects)
    if (e.name == name) return &e;
  return nullptr;
}

std::string Model::label() const {
  if (effects.empty()) return "baseline";
  std::string s;
  for (const auto& [n, v] : effects) s += (s.empty() ? "" : "+") + n;
  return s;
}

namespace {

// Settings of the model: the engine, the particles (seed.*, material.*, interaction.*), the
// instruments (camera.*, tilt.* ...) and the rig set-up. Never a rig's output. "RIG:key" scopes a
// key to one rig.
bool allowedKey(std::string k) {
  if (auto colon = k.find(':'); colon != std::string::npos) {
    const std::string rig = k.substr(0, colon);
    if (std::find(knownRigs().begin(), knownRigs().end(), rig) == knownRigs().end()) return false;
    k = k.substr(colon + 1);
  }
  for (const char* p : {"engine.", "particles.", "instrument.", "rig.", "run.", "seed.", "material.", "interaction.",
                        "camera.", "drop.", "tilt.", "ramp.", "piling.", "shear.", "fit."})
    if (k.rfind(p, 0) == 0 && k.size() > std::string(p).size()) return true;
  return false;
}

}  // namespace

std::expected<EffectCatalogue, std::string> effectCatalogueFromJson(const nlohmann::json& j, const std::string& origin) {
  if (!j.is_object() || !j.contains("effects") || !j["effects"].is_array())
    return std::unexpected(origin + ": missing field 'effects' (an array)");
  EffectCatalogue cat;
  std::set<std::string> names;
  std::size_t i = 0;
  for (const auto& ej : j["effects"]) {
    const std::string where = fmt::format("{}: effects[{}]", origin, i++);
    EffectSpec e;
    try {
      if (!ej.contains("name")) return std::unexpected(where + ": missing field 'name'");
      e.name = ej["name"].get<std::string>();
      e.description = ej.value("description", std::string());
      if (!ej.contains("rigs")) return std::unexpected(where + " (" + e.name + "): missing field 'rigs'");
      e.rigs = ej["rigs"].get<std::vector<std::string>>();
      if (!ej.contains("config")) return std::unexpected(where + " (" + e.name + "): missing field 'config'");
      e.configKeys = ej["config"];
      if (!ej.contains("params")) return std::unexpected(where + " (" + e.name + "): missing field 'params'");
      for (const auto& pj : ej["params"]) {
        EffectParam p;
        if (!pj.contains("key") || !pj.contains("lo") || !pj.contains("hi"))
          return std::unexpected(where + " (" + e.name + "): a parameter misses field 'key', 'lo' or 'hi'");
        p.key = pj["key"].get<std::string>();
        p.lo = pj["lo"].get<double>();
        p.hi = pj["hi"].get<double>();
        p.unit = pj.value("unit", std::string("1"));
        p.description = pj.value("description", std::string());
        const std::string sc = pj.value("scale", std::string("linear"));
        if (sc == "linear") p.scale = ParamScale::Linear;
        else if (sc == "log") p.scale = ParamScale::Log;
        else return std::unexpected(fmt::format("{} ({}): param '{}': field 'scale' = '{}' (use linear or log)", where, e.name, p.key, sc));
        e.params.push_back(p);
      }
    } catch (const std::exception& ex) {
      return std::unexpected(fmt::format("{}: {}", where, ex.what()));
    }
    const std::string w = where + " (" + e.name + ")";
    if (e.name.empty()) return std::unexpected(where + ": field 'name' is empty");
    if (!names.insert(e.name).second) return std::unexpected(w + ": field 'name': duplicate effect");
    if (e.rigs.empty()) return std::unexpected(w + ": field 'rigs' is empty");
    for (const auto& r : e.rigs)
      if (std::find(knownRigs().begin(), knownRigs().end(), r) == knownRigs().end())
        return std::unexpected(fmt::format("{}: field 'rigs': unknown rig '{}'", w, r));
    std::set<std::string> keys, used;
    for (const auto& p : e.params) {
      if (!keys.insert(p.key).second) return std::unexpected(fmt::format("{}: param '{}' declared twice", w, p.key));
      if (!(p.lo < p.hi) || !std::isfinite(p.lo) || !std::isfinite(p.hi))
        return std::unexpected(fmt::format("{}: param '{}': need lo < hi (got {} and {})", w, p.key, p.lo, p.hi));
      if (p.scale == ParamScale::Log && p.lo <= 0.0)
        return std::unexpected(fmt::format("{}: param '{}': a log-scale prior needs lo > 0 (got {})", w, p.key, p.lo));
    }
    if (!e.configKeys.is_object() || e.configKeys.empty())
      return std::unexpected(w + ": field 'config' must be a non-empty object of configuration keys");
    for (const auto& [k, v] : e.configKeys.items()) {
      if (!allowedKey(k))
        return std::unexpected(fmt::format("{}: config key '{}' must start with engine., particles., instrument., rig., run., "
                                           "seed., material., interaction., camera., drop., tilt., ramp., piling., shear. "
                                           "or fit. (a model setting, optionally RIG:key), never a rig's output", w, k));
      if (v.is_string()) {
        const auto s = v.get<std::string>();
        if (!s.empty() && s[0] == '$') {
          if (!keys.contains(s.substr(1)))
            return std::unexpected(fmt::format("{}: config key '{}' uses '{}', which is not a declared parameter", w, k, s));
          used.insert(s.substr(1));
        }
      }
    }
    for (const auto& p : e.params)
      if (!used.contains(p.key))
        return std::unexpected(fmt::format("{}: param '{}' is not used by any config key", w, p.key));
    cat.effects.push_back(std::move(e));
  }
  if (cat.effects.empty()) return std::unexpected(origin + ": field 'effects' is empty");
  return cat;
}

std::expected<EffectCatalogue, std::string> loadEffectCatalogue(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return std::unexpected(path.string() + ": cannot open the file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    return std::unexpected(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
  }
  return effectCatalogueFromJson(j, path.string());
}

std::filesystem::path defaultEffectCataloguePath(const std::filesystem::path& sourceDir) {
  return sourceDir / "gap" / "effects.json";
}

std::expected<nlohmann::json, std::string> composeConfig(const Model& model, const EffectCatalogue& catalogue,
                                                         const std::string& rig) {
  nlohmann::json cfg = model.baseParams.is_object() ? model.baseParams : nlohmann::json::object();
  std::map<std::string, std::string> setBy;
  for (const auto& [name, values] : model.effects) {
    const EffectSpec* e = catalogue.find(name);
    if (!e) return std::unexpected(fmt::format("model: unknown effect '{}'", name));
    if (values.size() != e->params.size())
      return std::unexpected(fmt::format("model: effect '{}' has {} parameters, got {} values", name, e->params.size(), values.size()));
    for (std::size_t i = 0; i < values.size(); ++i) {
      const auto& p = e->params[i];
      const double tol = 1e-9 * (p.hi - p.lo);
      if (!(values[i] >= p.lo - tol && values[i] <= p.hi + tol))
        return std::unexpected(fmt::format("model: effect '{}' param '{}' = {} is outside its prior [{}, {}] {}", name,
                                           p.key, values[i], p.lo, p.hi, p.unit));
    }
    if (!rig.empty() && !e->touches(rig)) continue;
    for (const auto& [k, v] : e->configKeys.items()) {
      nlohmann::json val = v;
      if (v.is_string() && !v.get<std::string>().empty() && v.get<std::string>()[0] == '$') {
        const auto key = v.get<std::string>().substr(1);
        for (std::size_t i = 0; i < e->params.size(); ++i)
          if (e->params[i].key == key) val = values[i];
      }
      if (cfg.contains(k) && setBy.contains(k) && cfg[k] != val)
        return std::unexpected(fmt::format("model: effects '{}' and '{}' both set '{}' differently", setBy[k], name, k));
      cfg[k] = val;
      setBy[k] = name;
    }
  }
  return cfg;
}

}  // namespace dem::gap
