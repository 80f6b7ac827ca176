#pragma once
// A synthetic, analytic stand-in for the rigs, used only by the gap tests. It reads the model
// the way a real rig run would: through composeConfig(), i.e. the configuration keys that the
// effects of gap/effects.json set. Each effect changes only the rigs it declares, with a
// signature (seed, drop height) that is physically motivated but simple:
//   drop:   e = e0 (1 - 0.25 c (1 - blend)) / sqrt(k2/k1) (H/200)^(-0.1 (k2/k1 - 1))
//               (1 - a Cd sqrt(H/200)) (1 - 0.8 g L / sqrt(H/200))      (+ frame-rate apex loss)
//   tilt:   mu = mu0 - 0.06 c s + 0.04 r / w + 0.4 g L + 0.03 d w
//   ramp:   S = 3 mm f (1/mur - 1) (1 + 0.3 c blend)(1 + 0.25 c s)(1 + 0.08 v spread) (k2/k1)^(-1/4)
//               / (1 + 0.12 r / w) / (1 + 1.5 g L) (1 + 0.25 kr (1.3 - c))
//   piling: theta = atan(0.6 mu0 + 1.5 mur + 0.05 c) - 3 c blend - 2.5 c s + 1.5 spread v
//               + 3 kr (1 + eta)(1.3 - c) - 0.8 d        (deg)
// with per-seed constants c (non-sphericity), w (size), L (lightness), a (drag), f (ramp
// shape), v (Table 1 size spread). Replicates scatter with a rig-specific CV from a seeded generator (common random
// numbers: the same seed gives the same scatter).
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <stdexcept>
#include <string>

#include "gap/effects.hpp"
#include "gap/simulator.hpp"

namespace dem::gap::test {

struct SeedTraits {
  double c;  // non-sphericity
  double w;  // size factor
  double l;  // lightness (inverse mass)
  double a;  // drag sensitivity
  double f;  // ramp distance factor
  double v;  // Table 1 size spread relative to the mean seed's
};

inline SeedTraits seedTraits(const std::string& seed) {
  if (seed == "soybean") return {0.3, 1.0, 1.0, 0.08, 1.0, 0.6};
  if (seed == "red_bean") return {0.6, 0.8, 1.4, 0.12, 1.0, 1.0};
  if (seed == "kidney_bean") return {1.0, 1.3, 0.6, 0.06, 0.5, 1.6};
  return {0.0, 1.0, 1.0, 0.05, 1.0, 0.5};
}

inline double cfgNum(const nlohmann::json& cfg, const std::string& key, double fallback) {
  return cfg.contains(key) && cfg[key].is_number() ? cfg[key].get<double>() : fallback;
}

inline double dropHeightMm(const std::string& condition) {
  // condition "drop_height=400mm"; default 200 mm.
  auto pos = condition.find("drop_height=");
  if (pos == std::string::npos) return 200.0;
  return std::stod(condition.substr(pos + 12));
}

/// The analytic mean of one quantity under a composed configuration.
inline double syntheticMean(const nlohmann::json& cfg, const Quantity& q) {
  const SeedTraits t = seedTraits(q.seed);
  const double e0 = cfgNum(cfg, "materials.seed_soil.restitution", 0.25);
  const double mu0 = cfgNum(cfg, "materials.seed_soil.static_friction", 0.45);
  const double mur = cfgNum(cfg, "materials.seed_soil.rolling_friction", 0.10);
  const double blend = cfg.value("engine.multi_contact_correction", false) ? cfgNum(cfg, "engine.multi_contact_blend", 1.0) : 0.0;
  const double s = cfg.contains("particles.fill_tolerance_mm")
                       ? std::log(0.8 / cfgNum(cfg, "particles.fill_tolerance_mm", 0.8)) / std::log(16.0) : 0.0;
  const double spread = cfg.value("particles.size_spread", false) ? cfgNum(cfg, "particles.size_spread_scale", 1.0) : 0.0;
  const double k = cfg.value("engine.seed_soil_normal_model", std::string("linear")) == "hysteretic"
                       ? cfgNum(cfg, "engine.seed_soil_unloading_ratio", 1.0) : 1.0;
  const double r = cfg.value("run.bed", std::string("plane")) == "frozen" ? cfgNum(cfg, "rig.bed_particle_radius_mm", 1.0) : 0.0;
  const bool epsd = cfg.value("engine.rolling_model", std::string("cdt")) == "epsd";
  const double kr = epsd ? cfgNum(cfg, "engine.rolling_stiffness_factor", 0.5) : 0.0;
  const double eta = epsd ? cfgNum(cfg, "engine.rolling_damping_ratio", 0.3) : 0.0;
  const double g = cfg.value("engine.seed_soil_cohesion_model", std::string("none")) == "jkr"
                       ? cfgNum(cfg, "engine.seed_soil_surface_energy_J_m2", 0.0) : 0.0;
  const double cd = cfg.value("engine.air_drag", false) ? cfgNum(cfg, "engine.air_drag_cd", 0.0) : 0.0;
  const double thr = cfgNum(cfg, "instrument.slip_threshold_mm", 0.0);
  const double fps = cfgNum(cfg, "instrument.camera_fps", 0.0);
  if (q.rig == "drop_tower" || q.rig == "sphere_drop") {
    const double h = dropHeightMm(q.condition) / 200.0;
    double e = e0 * (1.0 - 0.25 * t.c * (1.0 - blend));
    e *= std::pow(h, -0.1 * (k - 1.0)) / std::sqrt(k);
    e *= 1.0 - t.a * cd * std::sqrt(h);
    e *= 1.0 - 0.8 * g * t.l / std::sqrt(h);
    if (fps > 0.0) {
      // Apex missed between frames: mean loss g dt^2 / 24 of the rebound height H2 = e^2 H.
      const double h2 = e * e * dropHeightMm(q.condition) * 1e-3;
      const double loss = 9.81 / (24.0 * fps * fps);
      e = std::sqrt(std::max(0.0, h2 - loss) / (dropHeightMm(q.condition) * 1e-3));
    }
    return e;
  }
  if (q.rig == "tilting_box") return mu0 - 0.06 * t.c * s + 0.04 * r / t.w + 0.4 * g * t.l + 0.03 * thr * t.w;
  if (q.rig == "ramp_45") {
    double v = 3.0 * t.f * (1.0 / mur - 1.0);
    v *= (1.0 + 0.3 * t.c * blend) * (1.0 + 0.25 * t.c * s) * (1.0 + 0.08 * t.v * spread) * std::pow(k, -0.25);
    v /= (1.0 + 0.12 * r / t.w) * (1.0 + 1.5 * g * t.l);
    v *= 1.0 + 0.25 * kr * (1.3 - t.c);
    return v;
  }
  if (q.rig == "piling_box") {
    const double base = std::atan(0.6 * mu0 + 1.5 * mur + 0.05 * t.c) * 180.0 / M_PI;
    return base - 3.0 * t.c * blend - 2.5 * t.c * s + 1.5 * spread * t.v + 3.0 * kr * (1.0 + eta) * (1.3 - t.c) - 0.8 * thr;
  }
  if (q.rig == "direct_shear") return cfgNum(cfg, "materials.soil.shear_strength_kPa", 42.6);
  throw std::runtime_error("synthetic simulator: no model of rig '" + q.rig + "'");
}

inline double rigCv(const std::string& rig) {
  static const std::map<std::string, double> cv = {{"drop_tower", 0.06}, {"sphere_drop", 0.02}, {"tilting_box", 0.05},
                                                   {"ramp_45", 0.08},    {"piling_box", 0.03},  {"direct_shear", 0.04}};
  auto it = cv.find(rig);
  return it == cv.end() ? 0.05 : it->second;
}

/// A simulator over `catalogue`; `calls` (if given) counts its calls.
inline Simulator makeSyntheticSimulator(const EffectCatalogue& catalogue, int* calls = nullptr) {
  return [&catalogue, calls](const Model& m, const std::vector<Quantity>& qs, std::uint64_t seed) {
    if (calls) ++*calls;
    auto cfg = composeConfig(m, catalogue);
    if (!cfg) throw std::runtime_error(cfg.error());
    const int reps = static_cast<int>(cfgNum(*cfg, "run.reps", 5));
    std::vector<SimResult> out;
    for (const auto& q : qs) {
      SimResult r;
      const double mean = syntheticMean(*cfg, q);
      std::uint64_t h = seed * 0x9e3779b97f4a7c15ULL;
      for (char ch : q.key()) h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ULL;
      std::mt19937_64 rng(h);
      std::normal_distribution<double> z(0.0, 1.0);
      for (int i = 0; i < reps; ++i) r.values.push_back(mean * (1.0 + rigCv(q.rig) * z(rng)));
      r.summarise();
      out.push_back(r);
    }
    return out;
  };
}

/// The three calibration parameters of the baseline and their calibration ranges.
inline std::vector<EffectParam> syntheticBaselineSpace() {
  return {{"materials.seed_soil.restitution", 0.10, 0.40, "1", ParamScale::Linear, "seed-soil restitution"},
          {"materials.seed_soil.static_friction", 0.30, 0.70, "1", ParamScale::Linear, "seed-soil static friction"},
          {"materials.seed_soil.rolling_friction", 0.05, 0.20, "1", ParamScale::Linear, "seed-soil rolling friction"}};
}

inline Model syntheticBaseline() {
  Model m;
  m.baseParams = {{"materials.seed_soil.restitution", 0.25},
                  {"materials.seed_soil.static_friction", 0.45},
                  {"materials.seed_soil.rolling_friction", 0.10}};
  return m;
}

/// What the synthetic lab measures: two drop heights, tilt, ramp and piling for three seeds.
inline std::vector<Quantity> syntheticQuantities() {
  std::vector<Quantity> qs;
  for (const char* s : {"soybean", "red_bean", "kidney_bean"}) {
    qs.push_back({"drop_tower", s, "", "restitution", "1"});
    qs.push_back({"drop_tower", s, "drop_height=400mm", "restitution", "1"});
    qs.push_back({"tilting_box", s, "", "static_friction", "1"});
    qs.push_back({"ramp_45", s, "", "distance", "mm"});
    qs.push_back({"piling_box", s, "", "angle_of_repose", "deg"});
  }
  return qs;
}

/// The catalogue the stand-in reads: tests/gap/synthetic_effects.json, the design-stage keys of
/// gap.md (the shipped gap/effects.json names the real rig settings and runs on the real rigs,
/// tests/gap/rig_effects_test.cpp).
inline EffectCatalogue syntheticCatalogue() {
  auto c = loadEffectCatalogue(std::filesystem::path(SEEDLAB_SOURCE_DIR) / "tests" / "gap" / "synthetic_effects.json");
  if (!c) throw std::runtime_error(c.error());
  return *c;
}

}  // namespace dem::gap::test
