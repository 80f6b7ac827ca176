// Lab data sets: loading (JSON, CSV), validation and the paper converter.
//
// Errors are one line naming the file, the observation (index and key, or the CSV line) and the
// field, so that a person fixing a notebook transcription knows where to look. Units are checked
// twice: a unit must measure what its quantity measures (a distance in "deg" is refused), and one
// (rig, quantity) must use one unit throughout a file ("mm" in one row and "m" in another is
// refused rather than silently converted, because such a mix is usually a transcription slip).
#include "gap/lab_data.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace dem::gap {

const std::vector<std::string>& knownRigs() {
  static const std::vector<std::string> rigs = {"drop_tower", "tilting_box", "ramp_45",
                                                "direct_shear", "piling_box", "sphere_drop"};
  return rigs;
}

std::string Quantity::key() const { return rig + "/" + seed + "/" + condition + "/" + name; }

std::vector<Quantity> LabDataSet::quantities() const {
  std::vector<Quantity> out;
  out.reserve(obs.size());
  for (const auto& o : obs) out.push_back(o.q);
  return out;
}

int LabDataSet::find(const Quantity& q) const {
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (obs[i].q.rig == q.rig && obs[i].q.seed == q.seed && obs[i].q.condition == q.condition &&
        obs[i].q.name == q.name)
      return static_cast<int>(i);
  return -1;
}

std::string unitDimension(const std::string& unit) {
  static const std::map<std::string, std::string> table = {
      {"1", "dimensionless"}, {"m", "length"},  {"mm", "length"},   {"cm", "length"}, {"um", "length"},
      {"deg", "angle"},       {"rad", "angle"}, {"Pa", "stress"},   {"kPa", "stress"}, {"MPa", "stress"},
      {"s", "time"},          {"ms", "time"},   {"kg", "mass"},     {"g", "mass"},    {"m/s", "velocity"},
      {"N", "force"},         {"px", "pixel"}};
  auto it = table.find(unit);
  return it == table.end() ? std::string() : it->second;
}

std::string quantityDimension(const std::string& name) {
  static const std::map<std::string, std::string> table = {
      {"restitution", "dimensionless"},       {"static_friction", "dimensionless"},
      {"rolling_friction", "dimensionless"},  {"rebound_height", "length"},
      {"drop_height", "length"},              {"distance", "length"},
      {"tilt_angle", "angle"},                {"angle_of_repose", "angle"},
      {"friction_angle", "angle"},            {"peak_shear_stress", "stress"},
      {"residual_shear_stress", "stress"},    {"cohesion", "stress"},
      {"heap_height", "length"},              {"rest_time", "time"}};
  auto it = table.find(name);
  return it == table.end() ? std::string() : it->second;
}

std::pair<double, double> meanAndSd(const std::vector<double>& values) {
  if (values.empty()) return {0.0, 0.0};
  double m = 0.0;
  for (double v : values) m += v;
  m /= static_cast<double>(values.size());
  if (values.size() < 2) return {m, 0.0};
  double s = 0.0;
  for (double v : values) s += (v - m) * (v - m);
  return {m, std::sqrt(s / static_cast<double>(values.size() - 1))};
}

void completeSummaries(LabDataSet& data) {
  for (auto& o : data.obs) {
    if (!o.values.empty()) {
      auto [m, s] = meanAndSd(o.values);
      o.mean = m;
      o.n = static_cast<int>(o.values.size());
      if (o.values.size() >= 2) {
        o.sd = s;
        o.sdAssumed = false;
      }
    }
    if (o.n < 1) o.n = 1;
    if (o.sd <= 0.0 && (o.values.size() < 2)) {
      o.sd = data.defaultCv * std::abs(o.mean);
      o.sdAssumed = true;
    }
  }
}

namespace {

std::string obsLabel(std::size_t i, const Observation& o) {
  return fmt::format("observation {} ({})", i, o.q.key());
}

bool allFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

std::string rigList() {
  std::string s;
  for (const auto& r : knownRigs()) s += (s.empty() ? "" : ", ") + r;
  return s;
}

}  // namespace

std::expected<void, std::string> validateLabData(const LabDataSet& data, const std::string& origin) {
  if (!(data.defaultCv >= 0.0 && data.defaultCv < 10.0))
    return std::unexpected(fmt::format("{}: field 'default_cv' = {} is outside [0, 10)", origin, data.defaultCv));
  std::map<std::string, std::pair<std::string, std::size_t>> unitOf;  // rig/quantity -> unit, first obs
  for (std::size_t i = 0; i < data.obs.size(); ++i) {
    const auto& o = data.obs[i];
    const std::string where = fmt::format("{}: {}", origin, obsLabel(i, o));
    if (o.q.rig.empty()) return std::unexpected(where + ": missing field 'rig'");
    if (std::find(knownRigs().begin(), knownRigs().end(), o.q.rig) == knownRigs().end())
      return std::unexpected(fmt::format("{}: field 'rig': unknown rig '{}' (known: {})", where, o.q.rig, rigList()));
    if (o.q.seed.empty()) return std::unexpected(where + ": missing field 'seed'");
    if (o.q.name.empty()) return std::unexpected(where + ": missing field 'quantity'");
    if (o.q.unit.empty()) return std::unexpected(where + ": missing field 'unit'");
    const std::string dim = unitDimension(o.q.unit);
    if (dim.empty())
      return std::unexpected(fmt::format("{}: field 'unit': unknown unit '{}' (use 1, m, mm, cm, um, deg, rad, Pa, "
                                         "kPa, MPa, s, ms, kg, g, m/s, N, px)",
                                         where, o.q.unit));
    const std::string want = quantityDimension(o.q.name);
    if (!want.empty() && want != dim)
      return std::unexpected(fmt::format("{}: field 'unit': '{}' measures {}, but quantity '{}' is a {}", where,
                                         o.q.unit, dim, o.q.name, want));
    const std::string uk = o.q.rig + "/" + o.q.name;
    if (auto it = unitOf.find(uk); it == unitOf.end()) {
      unitOf[uk] = {o.q.unit, i};
    } else if (it->second.first != o.q.unit) {
      return std::unexpected(fmt::format("{}: field 'unit': inconsistent units for {}: '{}' here but '{}' in "
                                         "observation {}; use one unit per quantity",
                                         where, uk, o.q.unit, it->second.first, it->second.second));
    }
    if (o.values.empty() && o.n < 1)
      return std::unexpected(where + ": missing field 'values' (replicates) or 'mean' with 'n' >= 1");
    if (!allFinite(o.values) || !std::isfinite(o.mean) || !std::isfinite(o.sd))
      return std::unexpected(where + ": field 'values'/'mean'/'sd': not a finite number");
    if (o.sd < 0.0) return std::unexpected(fmt::format("{}: field 'sd' = {} is negative", where, o.sd));
    for (std::size_t k = 0; k < o.curves.size(); ++k) {
      const auto& c = o.curves[k];
      const std::string cw = fmt::format("{}: curves[{}]", where, k);
      if (c.x.size() != c.y.size() || c.x.size() < 2)
        return std::unexpected(fmt::format("{}: fields 'x' and 'y' must have the same length >= 2 (got {} and {})", cw,
                                           c.x.size(), c.y.size()));
      if (!c.ySd.empty() && c.ySd.size() != c.y.size())
        return std::unexpected(fmt::format("{}: field 'y_sd' has {} values, 'y' has {}", cw, c.ySd.size(), c.y.size()));
      if (!allFinite(c.x) || !allFinite(c.y) || !allFinite(c.ySd))
        return std::unexpected(cw + ": fields 'x'/'y'/'y_sd': not a finite number");
      for (std::size_t m = 1; m < c.x.size(); ++m)
        if (!(c.x[m] > c.x[m - 1])) return std::unexpected(cw + ": field 'x' must increase strictly");
      if (unitDimension(c.xUnit).empty() || unitDimension(c.yUnit).empty())
        return std::unexpected(fmt::format("{}: field 'x_unit'/'y_unit': unknown unit '{}'/'{}'", cw, c.xUnit, c.yUnit));
    }
  }
  return {};
}

namespace {

// Reads a required/optional field with a clear error.
template <class T>
std::expected<T, std::string> field(const nlohmann::json& j, const char* name, const std::string& where,
                                    std::optional<T> fallback = std::nullopt) {
  if (!j.contains(name) || j[name].is_null()) {
    if (fallback) return *fallback;
    return std::unexpected(fmt::format("{}: missing field '{}'", where, name));
  }
  try {
    return j[name].get<T>();
  } catch (const std::exception& e) {
    return std::unexpected(fmt::format("{}: field '{}': {}", where, name, e.what()));
  }
}

/// The error for the first key of `obj` that is not in `allowed`, naming them, or "" if there is
/// none: a misspelt field would otherwise be dropped without a word (a "sd" typed "sdev" read as
/// no SD).
std::string unknownField(const nlohmann::json& obj, const std::vector<std::string>& allowed, const std::string& where) {
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end())
      return fmt::format("{}: unknown field '{}' (allowed: {})", where, it.key(), fmt::join(allowed, ", "));
  return {};
}

std::expected<Curve, std::string> curveFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) return std::unexpected(where + ": must be an object");
  static const std::vector<std::string> cKeys = {"kind", "x_name", "x_unit", "y_name", "y_unit", "x", "y", "y_sd", "segments"};
  if (auto e = unknownField(j, cKeys, where); !e.empty()) return std::unexpected(e);
  Curve c;
  auto kind = field<std::string>(j, "kind", where, std::string());
  auto xn = field<std::string>(j, "x_name", where, std::string("x"));
  auto xu = field<std::string>(j, "x_unit", where);
  auto yn = field<std::string>(j, "y_name", where, std::string("y"));
  auto yu = field<std::string>(j, "y_unit", where);
  auto x = field<std::vector<double>>(j, "x", where);
  auto y = field<std::vector<double>>(j, "y", where);
  auto ysd = field<std::vector<double>>(j, "y_sd", where, std::vector<double>{});
  if (!kind) return std::unexpected(kind.error());
  if (!xn) return std::unexpected(xn.error());
  if (!xu) return std::unexpected(xu.error());
  if (!yn) return std::unexpected(yn.error());
  if (!yu) return std::unexpected(yu.error());
  if (!x) return std::unexpected(x.error());
  if (!y) return std::unexpected(y.error());
  if (!ysd) return std::unexpected(ysd.error());
  c.kind = *kind; c.xName = *xn; c.xUnit = *xu; c.yName = *yn; c.yUnit = *yu;
  c.x = *x; c.y = *y; c.ySd = *ysd;
  if (j.contains("segments")) {
    for (const auto& s : j["segments"]) {
      auto n = field<std::string>(s, "name", where + ": segments");
      auto a = field<double>(s, "x_from", where + ": segments");
      auto b = field<double>(s, "x_to", where + ": segments");
      if (!n) return std::unexpected(n.error());
      if (!a) return std::unexpected(a.error());
      if (!b) return std::unexpected(b.error());
      c.segments.push_back({*n, *a, *b});
    }
  }
  return c;
}

}  // namespace

std::expected<LabDataSet, std::string> labDataFromJson(const nlohmann::json& j, const std::string& origin) {
  if (!j.is_object()) return std::unexpected(origin + ": the top level must be a JSON object");
  LabDataSet d;
  if (j.contains("format") && j["format"] != "seedlab-lab-data/1")
    return std::unexpected(fmt::format("{}: field 'format': '{}' is not 'seedlab-lab-data/1'", origin,
                                       j["format"].dump()));
  d.name = j.value("name", std::string());
  d.source = j.value("source", std::string());
  if (j.contains("default_cv")) {
    if (!j["default_cv"].is_number()) return std::unexpected(origin + ": field 'default_cv' must be a number");
    d.defaultCv = j["default_cv"].get<double>();
  }
  static const std::vector<std::string> cTopKeys = {"format", "name", "source", "default_cv", "observations"};
  static const std::vector<std::string> cObsKeys = {"rig",    "seed", "condition",  "quantity", "unit",       "values", "mean",
                                                    "n",      "sd",   "sd_assumed", "curves",   "photographs", "note"};
  if (auto e = unknownField(j, cTopKeys, origin); !e.empty()) return std::unexpected(e);
  if (!(d.defaultCv >= 0.0) || !std::isfinite(d.defaultCv))
    return std::unexpected(fmt::format("{}: field 'default_cv' = {} must be a finite number >= 0", origin, d.defaultCv));
  if (!j.contains("observations")) return std::unexpected(origin + ": missing field 'observations'");
  if (!j["observations"].is_array()) return std::unexpected(origin + ": field 'observations' must be an array");
  std::size_t i = 0;
  for (const auto& oj : j["observations"]) {
    const std::string where = fmt::format("{}: observation {}", origin, i);
    if (!oj.is_object()) return std::unexpected(where + ": must be an object");
    if (auto e = unknownField(oj, cObsKeys, where); !e.empty()) return std::unexpected(e);
    Observation o;
    auto rig = field<std::string>(oj, "rig", where);
    if (!rig) return std::unexpected(rig.error());
    auto seed = field<std::string>(oj, "seed", where);
    if (!seed) return std::unexpected(seed.error());
    auto cond = field<std::string>(oj, "condition", where, std::string());
    if (!cond) return std::unexpected(cond.error());
    auto qn = field<std::string>(oj, "quantity", where);
    if (!qn) return std::unexpected(qn.error());
    auto unit = field<std::string>(oj, "unit", where);
    if (!unit) return std::unexpected(unit.error());
    o.q = {*rig, *seed, *cond, *qn, *unit};
    const std::string w2 = fmt::format("{}: observation {} ({})", origin, i, o.q.key());
    if (oj.contains("values")) {
      for (const char* k : {"mean", "sd", "n"})
        if (oj.contains(k))
          return std::unexpected(fmt::format("{}: field '{}' is given beside 'values': give the replicates ('values') or "
                                             "their summary ('mean', 'sd', 'n'), not both",
                                             w2, k));
      auto v = field<std::vector<double>>(oj, "values", w2);
      if (!v) return std::unexpected(v.error());
      if (v->empty()) return std::unexpected(w2 + ": field 'values' is empty");
      o.values = *v;
    } else {
      auto m = field<double>(oj, "mean", w2);
      if (!m) return std::unexpected(m.error() + " (give 'values' or 'mean' and 'n')");
      auto n = field<int>(oj, "n", w2);
      if (!n) return std::unexpected(n.error());
      if (*n < 1) return std::unexpected(fmt::format("{}: field 'n' = {} must be >= 1", w2, *n));
      o.mean = *m;
      o.n = *n;
      if (oj.contains("sd") && !oj["sd"].is_null()) {
        auto s = field<double>(oj, "sd", w2);
        if (!s) return std::unexpected(s.error());
        // Checked here: completeSummaries() below replaces an SD <= 0 by default_cv * |mean|.
        if (!(*s >= 0.0) || !std::isfinite(*s))
          return std::unexpected(fmt::format("{}: field 'sd' = {} must be a finite number >= 0 (0 or null: default_cv * |mean|)", w2, *s));
        o.sd = *s;
        o.sdAssumed = oj.value("sd_assumed", false);
      }
    }
    if (oj.contains("curves")) {
      if (!oj["curves"].is_array()) return std::unexpected(w2 + ": field 'curves' must be an array");
      std::size_t k = 0;
      for (const auto& cj : oj["curves"]) {
        auto c = curveFromJson(cj, fmt::format("{}: curves[{}]", w2, k++));
        if (!c) return std::unexpected(c.error());
        o.curves.push_back(std::move(*c));
      }
    }
    if (oj.contains("photographs")) {
      auto p = field<std::vector<std::string>>(oj, "photographs", w2);
      if (!p) return std::unexpected(p.error());
      o.photographs = *p;
    }
    o.note = oj.value("note", std::string());
    d.obs.push_back(std::move(o));
    ++i;
  }
  completeSummaries(d);
  if (auto ok = validateLabData(d, origin); !ok) return std::unexpected(ok.error());
  return d;
}

nlohmann::json labDataToJson(const LabDataSet& d) {
  nlohmann::json j;
  j["format"] = "seedlab-lab-data/1";
  j["name"] = d.name;
  j["source"] = d.source;
  j["default_cv"] = d.defaultCv;
  j["observations"] = nlohmann::json::array();
  for (const auto& o : d.obs) {
    nlohmann::json oj = {{"rig", o.q.rig}, {"seed", o.q.seed}, {"condition", o.q.condition},
                         {"quantity", o.q.name}, {"unit", o.q.unit}};
    if (!o.values.empty()) {
      oj["values"] = o.values;
    } else {
      oj["mean"] = o.mean;
      oj["sd"] = o.sd;
      oj["n"] = o.n;
      oj["sd_assumed"] = o.sdAssumed;
    }
    if (!o.curves.empty()) {
      oj["curves"] = nlohmann::json::array();
      for (const auto& c : o.curves) {
        nlohmann::json cj = {{"kind", c.kind}, {"x_name", c.xName}, {"x_unit", c.xUnit}, {"y_name", c.yName},
                             {"y_unit", c.yUnit}, {"x", c.x}, {"y", c.y}};
        if (!c.ySd.empty()) cj["y_sd"] = c.ySd;
        if (!c.segments.empty()) {
          cj["segments"] = nlohmann::json::array();
          for (const auto& s : c.segments) cj["segments"].push_back({{"name", s.name}, {"x_from", s.xFrom}, {"x_to", s.xTo}});
        }
        oj["curves"].push_back(cj);
      }
    }
    if (!o.photographs.empty()) oj["photographs"] = o.photographs;
    if (!o.note.empty()) oj["note"] = o.note;
    j["observations"].push_back(oj);
  }
  return j;
}

namespace {

std::string trim(const std::string& s) {
  auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::expected<double, std::string> parseNumber(const std::string& s, const std::string& where) {
  try {
    std::size_t pos = 0;
    double v = std::stod(s, &pos);
    if (pos != s.size()) throw std::invalid_argument("trailing text");
    return v;
  } catch (const std::exception&) {
    return std::unexpected(fmt::format("{}: '{}' is not a number", where, s));
  }
}

std::expected<LabDataSet, std::string> loadCsv(const std::filesystem::path& path) {
  const std::string origin = path.string();
  std::ifstream in(path);
  if (!in) return std::unexpected(origin + ": cannot open the file");
  std::string line;
  std::vector<std::string> header;
  int lineNo = 0;
  LabDataSet d;
  d.name = path.filename().string();
  d.source = origin;
  std::map<std::string, std::size_t> index;  // key -> obs index (pooling of replicate rows)
  while (std::getline(in, line)) {
    ++lineNo;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    auto cells = splitCsv(t);
    if (header.empty()) {
      header = cells;
      for (const char* need : {"rig", "seed", "quantity", "unit"})
        if (std::find(header.begin(), header.end(), need) == header.end())
          return std::unexpected(fmt::format("{}: line {}: missing field '{}' in the header", origin, lineNo, need));
      bool hasValue = std::any_of(header.begin(), header.end(), [](const std::string& h) { return h.rfind("value", 0) == 0; });
      bool hasMean = std::find(header.begin(), header.end(), "mean") != header.end();
      if (!hasValue && !hasMean)
        return std::unexpected(fmt::format("{}: line {}: missing field 'value' (or 'mean', 'sd', 'n') in the header",
                                           origin, lineNo));
      continue;
    }
    const std::string where = fmt::format("{}: line {}", origin, lineNo);
    if (cells.size() > header.size())
      return std::unexpected(fmt::format("{}: {} cells but the header has {}", where, cells.size(), header.size()));
    cells.resize(header.size());
    auto col = [&](const std::string& name) -> std::string {
      auto it = std::find(header.begin(), header.end(), name);
      return it == header.end() ? std::string() : cells[static_cast<std::size_t>(it - header.begin())];
    };
    Quantity q{col("rig"), col("seed"), col("condition"), col("quantity"), col("unit")};
    for (const auto& [name, val] : {std::pair<const char*, const std::string*>{"rig", &q.rig}, {"seed", &q.seed},
                                    {"quantity", &q.name}, {"unit", &q.unit}})
      if (val->empty()) return std::unexpected(fmt::format("{}: missing field '{}'", where, name));
    std::vector<double> vals;
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (header[c].rfind("value", 0) != 0 || cells[c].empty()) continue;
      auto v = parseNumber(cells[c], where + ": field '" + header[c] + "'");
      if (!v) return std::unexpected(v.error());
      vals.push_back(*v);
    }
    const std::string key = q.key() + "|" + q.unit;
    if (!vals.empty()) {
      auto it = index.find(key);
      if (it == index.end()) {
        Observation o;
        o.q = q;
        o.values = vals;
        index[key] = d.obs.size();
        d.obs.push_back(o);
      } else {
        auto& v = d.obs[it->second].values;
        v.insert(v.end(), vals.begin(), vals.end());
      }
      continue;
    }
    const std::string ms = col("mean");
    if (ms.empty()) return std::unexpected(where + ": missing field 'value' or 'mean'");
    auto m = parseNumber(ms, where + ": field 'mean'");
    if (!m) return std::unexpected(m.error());
    const std::string ns = col("n");
    if (ns.empty()) return std::unexpected(where + ": missing field 'n'");
    auto n = parseNumber(ns, where + ": field 'n'");
    if (!n) return std::unexpected(n.error());
    if (*n < 1.0 || std::floor(*n) != *n)
      return std::unexpected(fmt::format("{}: field 'n' = {} must be an integer >= 1", where, ns));
    Observation o;
    o.q = q;
    o.mean = *m;
    o.n = static_cast<int>(*n);
    if (const std::string ss = col("sd"); !ss.empty()) {
      auto s = parseNumber(ss, where + ": field 'sd'");
      if (!s) return std::unexpected(s.error());
      o.sd = *s;
    }
    if (index.contains(key)) return std::unexpected(fmt::format("{}: {} is given twice", where, q.key()));
    index[key] = d.obs.size();
    d.obs.push_back(o);
  }
  if (header.empty()) return std::unexpected(origin + ": empty file (no header line)");
  completeSummaries(d);
  if (auto ok = validateLabData(d, origin); !ok) return std::unexpected(ok.error());
  return d;
}

}  // namespace

std::expected<LabDataSet, std::string> loadLabData(const std::filesystem::path& path) {
  const std::string origin = path.string();
  if (!std::filesystem::exists(path)) return std::unexpected(origin + ": no such file");
  auto ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".csv") return loadCsv(path);
  if (ext != ".json") return std::unexpected(origin + ": unknown file type (use .json or .csv)");
  std::ifstream in(path);
  if (!in) return std::unexpected(origin + ": cannot open the file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    return std::unexpected(fmt::format("{}: not valid JSON: {}", origin, e.what()));
  }
  return labDataFromJson(j, origin);
}

std::expected<void, std::string> saveLabData(const LabDataSet& data, const std::filesystem::path& path) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) return std::unexpected(tmp + ": cannot write");
    out << labDataToJson(data).dump(2) << "\n";
    if (!out) return std::unexpected(tmp + ": write failed");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) return std::unexpected(fmt::format("{}: cannot rename into place: {}", path.string(), ec.message()));
  return {};
}

std::expected<LabDataSet, std::string> convertPaperLabData(const std::filesystem::path& file, double defaultCv) {
  const std::string origin = file.string();
  std::ifstream in(file);
  if (!in) return std::unexpected(origin + ": cannot open the file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    return std::unexpected(fmt::format("{}: not valid JSON: {}", origin, e.what()));
  }
  LabDataSet d;
  d.name = "Reference paper lab measurements";
  d.source = origin + " (means only; SD assumed as default_cv x mean)";
  d.defaultCv = defaultCv;
  auto perSeed = [&](const char* rigKey, const char* field, const std::string& rig, const std::string& qname,
                     const std::string& unit) -> std::expected<void, std::string> {
    if (!j.contains(rigKey)) return std::unexpected(fmt::format("{}: missing field '{}'", origin, rigKey));
    const auto& r = j[rigKey];
    if (!r.contains(field)) return std::unexpected(fmt::format("{}: missing field '{}.{}'", origin, rigKey, field));
    if (!r.contains("replicates"))
      return std::unexpected(fmt::format("{}: missing field '{}.replicates'", origin, rigKey));
    const int n = r["replicates"].get<int>();
    for (const auto& [seed, v] : r[field].items()) {
      Observation o;
      o.q = {rig, seed, "", qname, unit};
      o.mean = v.get<double>();
      o.n = n;
      o.note = fmt::format("paper {}.{} (mean of {} replicates; SD not stated)", rigKey, field, n);
      d.obs.push_back(o);
    }
    return {};
  };
  if (auto ok = perSeed("drop_tower", "apparent_restitution", "drop_tower", "restitution", "1"); !ok)
    return std::unexpected(ok.error());
  if (auto ok = perSeed("tilting_soil_box", "apparent_static_friction", "tilting_box", "static_friction", "1"); !ok)
    return std::unexpected(ok.error());
  if (auto ok = perSeed("ramp_45", "horizontal_distance_mm", "ramp_45", "distance", "mm"); !ok)
    return std::unexpected(ok.error());
  if (j.contains("direct_shear") && j["direct_shear"].contains("max_shear_strength_kPa")) {
    Observation o;
    o.q = {"direct_shear", "soil", "", "peak_shear_stress", "kPa"};
    o.mean = j["direct_shear"]["max_shear_strength_kPa"].get<double>();
    o.n = j["direct_shear"].value("replicates", 3);
    o.note = "paper direct_shear.max_shear_strength_kPa (normal load not stated)";
    d.obs.push_back(o);
  }
  completeSummaries(d);
  if (auto ok = validateLabData(d, origin); !ok) return std::unexpected(ok.error());
  return d;
}

std::vector<CurveSegment> defaultSegments(const Curve& c) {
  std::vector<CurveSegment> s;
  if (c.x.size() < 2) return s;
  const double x0 = c.x.front(), x1 = c.x.back();
  if (c.kind == "shear") {
    auto it = std::max_element(c.y.begin(), c.y.end());
    const double xp = c.x[static_cast<std::size_t>(it - c.y.begin())];
    const double w = 0.15 * (x1 - x0);
    s.push_back({"pre-peak", x0, std::max(x0, xp - w)});
    s.push_back({"peak", std::max(x0, xp - w), std::min(x1, xp + w)});
    s.push_back({"residual", std::min(x1, xp + w), x1});
  } else if (c.kind == "bounce") {
    auto it = std::min_element(c.y.begin(), c.y.end());
    const double xi = c.x[static_cast<std::size_t>(it - c.y.begin())];
    const double w = 0.05 * (x1 - x0);
    s.push_back({"fall", x0, std::max(x0, xi - w)});
    s.push_back({"impact", std::max(x0, xi - w), std::min(x1, xi + w)});
    s.push_back({"flight", std::min(x1, xi + w), x1});
  } else if (c.kind == "profile") {
    // The slope part lies between 10 % and 90 % of the heap height; split it into thirds.
    const double ymin = *std::min_element(c.y.begin(), c.y.end());
    const double ymax = *std::max_element(c.y.begin(), c.y.end());
    double xa = x0, xb = x1;
    for (std::size_t i = 0; i < c.x.size(); ++i)
      if (c.y[i] >= ymin + 0.9 * (ymax - ymin)) { xa = c.x[i]; break; }
    for (std::size_t i = c.x.size(); i-- > 0;)
      if (c.y[i] >= ymin + 0.1 * (ymax - ymin)) { xb = c.x[i]; break; }
    if (xb <= xa) { xa = x0; xb = x1; }
    const double d3 = (xb - xa) / 3.0;
    s.push_back({"slope-upper", xa, xa + d3});
    s.push_back({"slope-middle", xa + d3, xa + 2 * d3});
    s.push_back({"slope-lower", xa + 2 * d3, xb});
  }
  return s;
}

}  // namespace dem::gap
