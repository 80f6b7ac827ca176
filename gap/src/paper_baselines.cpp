// Naive and paper-calibrated baselines for the paper's data (see the header for the formulas).
#include "gap/paper_baselines.hpp"

#include <cmath>
#include <fstream>

#include <fmt/format.h>

namespace dem::gap {

Model naiveBaseline(const LabDataSet& lab, double inclineLengthMm) {
  Model m;
  m.baseParams["per_seed"] = nlohmann::json::object();
  auto& ps = m.baseParams["per_seed"];
  const double a = M_PI / 4.0;
  for (const auto& o : lab.obs) {
    if (!o.q.condition.empty()) continue;
    if (o.q.rig == "drop_tower" && o.q.name == "restitution")
      ps[o.q.seed]["materials.seed_soil.restitution"] = o.mean;
    else if (o.q.rig == "tilting_box" && o.q.name == "static_friction")
      ps[o.q.seed]["materials.seed_soil.static_friction"] = o.mean;
    else if (o.q.rig == "tilting_box" && o.q.name == "tilt_angle")
      ps[o.q.seed]["materials.seed_soil.static_friction"] = std::tan(o.mean * (o.q.unit == "rad" ? 1.0 : M_PI / 180.0));
    else if (o.q.rig == "ramp_45" && o.q.name == "distance") {
      const double s = o.q.unit == "m" ? o.mean * 1e3 : o.q.unit == "cm" ? o.mean * 10.0 : o.mean;
      ps[o.q.seed]["materials.seed_soil.rolling_friction"] = inclineLengthMm * std::sin(a) / (inclineLengthMm * std::cos(a) + s);
    }
  }
  return m;
}

std::expected<Model, std::string> paperCalibratedBaseline(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return std::unexpected(file.string() + ": cannot open the file");
  nlohmann::json j;
  try {
    in >> j;
    Model m;
    auto& ps = m.baseParams["per_seed"];
    ps = nlohmann::json::object();
    const double e = j.at("drop_tower").at("paper_calibrated_seed_soil_restitution").get<double>();
    for (const auto& [seed, mu] : j.at("tilting_soil_box").at("paper_calibrated_seed_soil_static_friction").items()) {
      ps[seed]["materials.seed_soil.restitution"] = e;
      ps[seed]["materials.seed_soil.static_friction"] = mu.get<double>();
    }
    for (const auto& [seed, mur] : j.at("ramp_45").at("paper_calibrated_seed_soil_rolling_friction").items())
      ps[seed]["materials.seed_soil.rolling_friction"] = mur.get<double>();
    return m;
  } catch (const std::exception& ex) {
    return std::unexpected(fmt::format("{}: {}", file.string(), ex.what()));
  }
}

}  // namespace dem::gap
