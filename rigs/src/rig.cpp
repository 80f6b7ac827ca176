#include "rigs/rig.hpp"

#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "particles/material_db.hpp"

namespace dem::rigs {

double Series::mean() const {
  if (values.empty()) return std::nan("");
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double Series::sd() const {
  if (values.size() < 2) return 0.0;
  double m = mean(), s = 0.0;
  for (double v : values) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(values.size() - 1));
}

namespace {
nlohmann::json seriesJson(const Series& s) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json vals = nlohmann::json::array();
  for (double v : s.values) vals.push_back(num(v));
  return {{"values", vals}, {"mean", num(s.mean())}, {"sd", num(s.sd())}, {"n", s.values.size()}};
}
}  // namespace

nlohmann::json RigResult::toJson(const ParamSet& params) const {
  nlohmann::json j;
  j["rig"] = rig;
  j["quantity"] = quantity;
  j["unit"] = unit;
  j["instrument"] = seriesJson(instrument);
  j["truth"] = seriesJson(truth);
  j["preset"] = preset;
  j["engine"] = engine;
  j["params"] = params.json();
  j["extra"] = extra;
  j["files"] = files;
  return j;
}

std::expected<RigResult, std::string> RigResult::fromJson(const nlohmann::json& j) {
  if (!j.is_object()) return std::unexpected("result: not a JSON object");
  for (const char* k : {"rig", "quantity", "unit"})
    if (!j.contains(k) || !j[k].is_string()) return std::unexpected(fmt::format("result: key '{}' (a string) is missing", k));
  RigResult r;
  r.rig = j["rig"].get<std::string>();
  r.quantity = j["quantity"].get<std::string>();
  r.unit = j["unit"].get<std::string>();
  auto series = [&](const char* k, Series& out) -> std::expected<void, std::string> {
    if (!j.contains(k) || !j[k].is_object() || !j[k].contains("values") || !j[k]["values"].is_array())
      return std::unexpected(fmt::format("result: key '{}.values' (a list) is missing", k));
    for (const auto& v : j[k]["values"]) {
      if (!v.is_null() && !v.is_number()) return std::unexpected(fmt::format("result: '{}.values' holds {}, not a number", k, v.dump()));
      out.values.push_back(v.is_null() ? std::nan("") : v.get<double>());
    }
    return {};
  };
  if (auto ok = series("instrument", r.instrument); !ok) return std::unexpected(ok.error());
  if (auto ok = series("truth", r.truth); !ok) return std::unexpected(ok.error());
  r.preset = j.value("preset", std::string());
  r.engine = j.value("engine", std::string("seedlab"));
  if (j.contains("extra")) r.extra = j["extra"];
  if (j.contains("files") && j["files"].is_array())
    for (const auto& f : j["files"])
      if (f.is_string()) r.files.push_back(f.get<std::string>());
  return r;
}

std::expected<void, std::string> Rig::check(const ParamSet& params, const std::filesystem::path&) const {
  if (!params.has("data.materials") || params.text("data.materials").empty()) return {};
  auto db = particles::MaterialDb::load(params.text("data.materials"));
  if (!db) return std::unexpected(db.error());
  return {};
}

ParamSchema commonSchema() {
  ParamSchema s;
  s.integer("run.random_seed", 1, 0, 9007199254740991LL, "random seed of the run (replicate r uses seed + r)");
  s.integer("run.reps", 1, 1, 1000, "number of replicates");
  s.choice("run.preset", "quick", {"quick", "paper"}, "fidelity preset: quick (tests, demos, calibration) or paper");
  s.choice("run.bed", "plane", {"plane", "frozen", "live"}, "soil bed: rigid plane, frozen particles, or live soil");
  s.choice("run.seed_kind", "sphere", {"soybean", "red_bean", "kidney_bean", "sphere"},
           "particle dropped/laid/rolled: a seed clump or a single sphere");
  s.integer("run.threads", 1, 0, 256, "OpenMP threads (0 = all cores); one rig run of a few seeds is fastest on 1");
  s.real("engine.time_step_s", 0.0, 0.0, 1e-3, "s", "time step; 0 = automatic from the Rayleigh step");
  s.real("engine.time_step_fraction", 0.2, 0.0, 1.0, "1", "automatic time step as a fraction of the Rayleigh step", true);
  s.boolean("video.enabled", true, "write an MP4 of the run");
  s.real("video.fps", 30.0, 1.0, 240.0, "1/s", "frame rate of the video");
  s.integer("video.width", 1280, 16, 7680, "video width in pixels");
  s.integer("video.height", 720, 16, 4320, "video height in pixels");
  s.real("video.slowmo", 1.0, 0.001, 1e6, "1", "slow-motion factor: simulated time runs this many times slower in the video", true);
  s.text("data.materials", "", "materials/interactions JSON file (empty = data/paper/materials.json)");
  return s;
}

}  // namespace dem::rigs
