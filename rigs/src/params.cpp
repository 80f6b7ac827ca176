#include "rigs/params.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace dem::rigs {

namespace {

std::string numberText(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:g}", v);
}

std::string rangeText(const ParamSpec& s) {
  bool hasLo = std::isfinite(s.min), hasHi = std::isfinite(s.max);
  if (!hasLo && !hasHi) return "any number";
  if (hasLo && !hasHi) return fmt::format("a number {} {}", s.minExclusive ? ">" : ">=", numberText(s.min));
  if (!hasLo) return fmt::format("a number <= {}", numberText(s.max));
  return fmt::format("a number in {}{}, {}]", s.minExclusive ? "(" : "[", numberText(s.min), numberText(s.max));
}

bool inRange(const ParamSpec& s, double v) {
  if (!std::isfinite(v)) return false;
  if (s.minExclusive ? !(v > s.min) : !(v >= s.min)) return false;
  return v <= s.max;
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

std::string ParamSpec::allowedText() const {
  switch (type) {
    case ParamType::Real: return rangeText(*this);
    case ParamType::Int: return "an integer" + rangeText(*this).substr(std::string("a number").size());
    case ParamType::Bool: return "true or false";
    case ParamType::String: return "a string";
    case ParamType::Choice: return fmt::format("one of {}", fmt::join(choices, ", "));
    case ParamType::RealList: return "a list of numbers, each " + rangeText(*this).substr(2);
  }
  return "?";
}

std::expected<nlohmann::json, std::string> ParamSpec::check(const nlohmann::json& v) const {
  if (nullable && v.is_null()) return v;
  auto fail = [&] {
    return std::unexpected(fmt::format("key '{}': value {} is not allowed; expected {}{}", key, v.dump(),
                                       allowedText(), unit.empty() || unit == "1" ? "" : " (unit: " + unit + ")"));
  };
  switch (type) {
    case ParamType::Real:
      if (!v.is_number() || !inRange(*this, v.get<double>())) return fail();
      return nlohmann::json(v.get<double>());
    case ParamType::Int: {
      if (!v.is_number_integer()) {
        if (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()) {
          auto iv = static_cast<long long>(v.get<double>());
          if (inRange(*this, static_cast<double>(iv))) return nlohmann::json(iv);
        }
        return fail();
      }
      auto iv = v.get<long long>();
      if (!inRange(*this, static_cast<double>(iv))) return fail();
      return nlohmann::json(iv);
    }
    case ParamType::Bool:
      if (!v.is_boolean()) return fail();
      return v;
    case ParamType::String:
      if (!v.is_string()) return fail();
      return v;
    case ParamType::Choice:
      if (!v.is_string() || std::find(choices.begin(), choices.end(), v.get<std::string>()) == choices.end())
        return fail();
      return v;
    case ParamType::RealList: {
      nlohmann::json out = nlohmann::json::array();
      if (v.is_number()) {
        if (!inRange(*this, v.get<double>())) return fail();
        out.push_back(v.get<double>());
        return out;
      }
      if (!v.is_array() || v.empty()) return fail();
      for (const auto& e : v) {
        if (!e.is_number() || !inRange(*this, e.get<double>())) return fail();
        out.push_back(e.get<double>());
      }
      return out;
    }
  }
  return fail();
}

ParamSchema& ParamSchema::add(ParamSpec spec) {
  if (find(spec.key)) throw std::logic_error("parameter declared twice: " + spec.key);
  if (!spec.check(spec.defaultValue)) throw std::logic_error("default outside allowed range: " + spec.key);
  spec.defaultValue = *spec.check(spec.defaultValue);
  mSpecs.push_back(std::move(spec));
  return *this;
}

ParamSchema& ParamSchema::real(std::string key, double def, double lo, double hi, std::string unit,
                               std::string help, bool loExclusive) {
  return add({.key = std::move(key), .type = ParamType::Real, .defaultValue = def, .min = lo, .max = hi,
              .minExclusive = loExclusive, .choices = {}, .unit = std::move(unit), .help = std::move(help)});
}
ParamSchema& ParamSchema::integer(std::string key, long long def, long long lo, long long hi, std::string help) {
  return add({.key = std::move(key), .type = ParamType::Int, .defaultValue = def, .min = static_cast<double>(lo),
              .max = static_cast<double>(hi), .minExclusive = false, .choices = {}, .unit = "1",
              .help = std::move(help)});
}
ParamSchema& ParamSchema::boolean(std::string key, bool def, std::string help) {
  return add({.key = std::move(key), .type = ParamType::Bool, .defaultValue = def, .min = 0, .max = 1,
              .minExclusive = false, .choices = {}, .unit = "", .help = std::move(help)});
}
ParamSchema& ParamSchema::text(std::string key, std::string def, std::string help) {
  return add({.key = std::move(key), .type = ParamType::String, .defaultValue = def, .min = 0, .max = 0,
              .minExclusive = false, .choices = {}, .unit = "", .help = std::move(help)});
}
ParamSchema& ParamSchema::choice(std::string key, std::string def, std::vector<std::string> choices,
                                 std::string help) {
  return add({.key = std::move(key), .type = ParamType::Choice, .defaultValue = def, .min = 0, .max = 0,
              .minExclusive = false, .choices = std::move(choices), .unit = "", .help = std::move(help)});
}
ParamSchema& ParamSchema::optionalReal(std::string key, double lo, double hi, std::string unit, std::string help,
                                       bool loExclusive) {
  return add({.key = std::move(key), .type = ParamType::Real, .defaultValue = nullptr, .min = lo, .max = hi,
              .minExclusive = loExclusive, .choices = {}, .unit = std::move(unit), .help = std::move(help),
              .nullable = true});
}

ParamSchema& ParamSchema::realList(std::string key, std::vector<double> def, double lo, double hi,
                                   std::string unit, std::string help) {
  return add({.key = std::move(key), .type = ParamType::RealList, .defaultValue = def, .min = lo, .max = hi,
              .minExclusive = false, .choices = {}, .unit = std::move(unit), .help = std::move(help)});
}

ParamSchema& ParamSchema::setDefault(const std::string& key, nlohmann::json value) {
  for (auto& s : mSpecs) {
    if (s.key != key) continue;
    auto checked = s.check(value);
    if (!checked) throw std::logic_error("bad default: " + checked.error());
    s.defaultValue = *checked;
    return *this;
  }
  throw std::logic_error("setDefault of an undeclared key: " + key);
}

ParamSchema& ParamSchema::merge(const ParamSchema& other) {
  for (const auto& s : other.mSpecs) add(s);
  return *this;
}

const ParamSpec* ParamSchema::find(const std::string& key) const {
  for (const auto& s : mSpecs)
    if (s.key == key) return &s;
  return nullptr;
}

std::string ParamSchema::closestKey(const std::string& key) const {
  std::string best;
  std::size_t bestD = std::max<std::size_t>(3, key.size() / 4) + 1;
  for (const auto& s : mSpecs) {
    auto d = editDistance(key, s.key);
    if (d < bestD) {
      bestD = d;
      best = s.key;
    }
  }
  return best;
}

nlohmann::json ParamSchema::defaults() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& s : mSpecs) j[s.key] = s.defaultValue;
  return j;
}

const nlohmann::json& ParamSet::at(const std::string& key) const {
  auto it = mValues.find(key);
  if (it == mValues.end()) throw std::out_of_range("parameter not in the resolved set: " + key);
  return *it;
}
double ParamSet::real(const std::string& key) const { return at(key).get<double>(); }
long long ParamSet::integer(const std::string& key) const { return at(key).get<long long>(); }
bool ParamSet::boolean(const std::string& key) const { return at(key).get<bool>(); }
std::string ParamSet::text(const std::string& key) const { return at(key).get<std::string>(); }
std::vector<double> ParamSet::realList(const std::string& key) const { return at(key).get<std::vector<double>>(); }
std::optional<double> ParamSet::optionalReal(const std::string& key) const {
  const auto& v = at(key);
  if (v.is_null()) return std::nullopt;
  return v.get<double>();
}

std::expected<ParamSet, std::string> resolveParams(const ParamSchema& schema, const nlohmann::json& overrides,
                                                   const std::string& source) {
  nlohmann::json values = schema.defaults();
  for (auto it = overrides.begin(); it != overrides.end(); ++it) {
    const auto* spec = schema.find(it.key());
    if (!spec) {
      auto hint = schema.closestKey(it.key());
      return std::unexpected(fmt::format("{}: unknown key '{}'{}", source, it.key(),
                                         hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
    }
    auto checked = spec->check(it.value());
    if (!checked) return std::unexpected(fmt::format("{}: {}", source, checked.error()));
    values[it.key()] = *checked;
  }
  return ParamSet(std::move(values));
}

}  // namespace dem::rigs
