// Materials file reader. Every check returns the first problem as one message of the form
// "<file>: <what> '<name>': key '<key>' = <value> <rule>", so a bad file is fixed in one look.
// nlohmann::json is used in its non-throwing modes (parse with allow_exceptions = false, type
// checked before every get) so no exception leaves the library.
#include "particles/material_db.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace dem::particles {
namespace {

using nlohmann::json;

bool isComment(const std::string& key) { return !key.empty() && key.front() == '_'; }

std::string rollingName(RollingModel m) {
  switch (m) {
    case RollingModel::None: return "none";
    case RollingModel::ConstantTorque: return "constant_torque";
    case RollingModel::Epsd: return "epsd";
  }
  return "?";
}

/// Reads a required or optional number; returns an error text (empty = fine).
std::string readNumber(const json& obj, const char* key, double& out, bool required) {
  const auto it = obj.find(key);
  if (it == obj.end()) return required ? fmt::format("key '{}' is missing", key) : std::string();
  if (!it->is_number()) return fmt::format("key '{}' = {} must be a number", key, it->dump());
  out = it->get<double>();
  if (!std::isfinite(out)) return fmt::format("key '{}' must be finite", key);
  return {};
}

std::string unknownKey(const json& obj, std::initializer_list<const char*> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (isComment(it.key())) continue;
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return it.key() == a; }))
      return fmt::format("unknown key '{}' (allowed: {})", it.key(), fmt::join(allowed, ", "));
  }
  return {};
}

}  // namespace

std::string checkMaterial(const Material& m) {
  if (!(m.density > 0.0)) return fmt::format("key 'density' = {} must be > 0 (kg/m^3)", m.density);
  if (!(m.shearModulus > 0.0)) return fmt::format("key 'shear_modulus' = {} must be > 0 (Pa)", m.shearModulus);
  if (!(m.poisson >= 0.0 && m.poisson < 0.5)) return fmt::format("key 'poisson' = {} must be in [0, 0.5)", m.poisson);
  return {};
}

std::string checkInteraction(const InteractionParams& p) {
  if (!(p.restitution > 0.0 && p.restitution <= 1.0))
    return fmt::format("key 'restitution' = {} must be in (0, 1]", p.restitution);
  if (!(p.staticFriction >= 0.0)) return fmt::format("key 'static_friction' = {} must be >= 0", p.staticFriction);
  if (!(p.rollingFriction >= 0.0)) return fmt::format("key 'rolling_friction' = {} must be >= 0", p.rollingFriction);
  if (!(p.rollingDamping >= 0.0)) return fmt::format("key 'rolling_damping' = {} must be >= 0", p.rollingDamping);
  if (!(p.surfaceEnergy >= 0.0))
    return fmt::format("key 'jkr_surface_energy' = {} must be >= 0 (J/m^2)", p.surfaceEnergy);
  if (p.bond) {
    const BondParams& b = *p.bond;
    if (!(b.normalStiffnessPerArea > 0.0))
      return fmt::format("key 'bond.normal_stiffness_per_area' = {} must be > 0 (N/m^3)", b.normalStiffnessPerArea);
    if (!(b.shearStiffnessPerArea > 0.0))
      return fmt::format("key 'bond.shear_stiffness_per_area' = {} must be > 0 (N/m^3)", b.shearStiffnessPerArea);
    if (!(b.criticalNormalStress > 0.0))
      return fmt::format("key 'bond.critical_normal_stress' = {} must be > 0 (Pa)", b.criticalNormalStress);
    if (!(b.criticalShearStress > 0.0))
      return fmt::format("key 'bond.critical_shear_stress' = {} must be > 0 (Pa)", b.criticalShearStress);
    if (!(b.radiusScale > 0.0)) return fmt::format("key 'bond.radius_scale' = {} must be > 0", b.radiusScale);
    if (!(b.contactRadiusScale >= 1.0))
      return fmt::format("key 'bond.contact_radius_scale' = {} must be >= 1", b.contactRadiusScale);
    if (!(b.formationTime >= 0.0)) return fmt::format("key 'bond.formation_time' = {} must be >= 0 (s)", b.formationTime);
  }
  return {};
}

std::string MaterialDb::pairKey(const std::string& a, const std::string& b) {
  return a <= b ? a + "-" + b : b + "-" + a;
}

std::expected<MaterialDb, std::string> MaterialDb::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::unexpected(fmt::format("{}: cannot open the materials file", path));
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/false);
  if (j.is_discarded()) return std::unexpected(fmt::format("{}: not valid JSON", path));
  return fromJson(j, path);
}

std::expected<MaterialDb, std::string> MaterialDb::loadDefault(const std::string& sharedDir) {
  return load(sharedDir + "/data/paper/materials.json");
}

std::expected<MaterialDb, std::string> MaterialDb::fromJson(const json& j, const std::string& src) {
  auto fail = [&](const std::string& what) { return std::unexpected(fmt::format("{}: {}", src, what)); };
  if (!j.is_object()) return fail("the top level must be a JSON object");
  if (auto u = unknownKey(j, {"materials", "interactions", "soil_particles", "time_step_s"}); !u.empty())
    return fail(u);
  MaterialDb db;
  db.mSource = src;

  const auto mats = j.find("materials");
  if (mats == j.end() || !mats->is_object()) return fail("key 'materials' (an object of materials) is missing");
  for (auto it = mats->begin(); it != mats->end(); ++it) {
    const std::string& name = it.key();
    if (isComment(name)) continue;
    auto bad = [&](const std::string& what) { return fail(fmt::format("material '{}': {}", name, what)); };
    if (name.empty() || name.find('-') != std::string::npos)
      return bad("names must be non-empty and may not contain '-' (it separates interaction pairs)");
    if (!it->is_object()) return bad("must be an object");
    if (auto u = unknownKey(*it, {"density", "shear_modulus", "poisson"}); !u.empty()) return bad(u);
    Material m;
    m.name = name;
    for (auto [key, field] : {std::pair{"density", &m.density}, std::pair{"shear_modulus", &m.shearModulus},
                              std::pair{"poisson", &m.poisson}})
      if (auto e = readNumber(*it, key, *field, true); !e.empty()) return bad(e);
    if (auto e = checkMaterial(m); !e.empty()) return bad(e);
    db.mMaterials[name] = m;
  }

  const auto inter = j.find("interactions");
  if (inter == j.end() || !inter->is_object()) return fail("key 'interactions' (an object of pairs) is missing");
  for (auto it = inter->begin(); it != inter->end(); ++it) {
    const std::string& key = it.key();
    if (isComment(key)) continue;
    auto bad = [&](const std::string& what) { return fail(fmt::format("interaction '{}': {}", key, what)); };
    const auto dash = key.find('-');
    if (dash == std::string::npos || key.find('-', dash + 1) != std::string::npos)
      return bad("the key must be '<material>-<material>'");
    const std::string a = key.substr(0, dash), b = key.substr(dash + 1);
    for (const std::string& n : {a, b})
      if (!db.mMaterials.contains(n)) {
        std::vector<std::string> known;
        for (const auto& [k, v] : db.mMaterials) known.push_back(k);
        return bad(fmt::format("unknown material '{}' (known: {})", n, fmt::join(known, ", ")));
      }
    if (db.mInteractions.contains(std::minmax(a, b)))
      return bad(fmt::format("the pair is given twice (also as '{}')", pairKey(a, b)));
    if (!it->is_object()) return bad("must be an object");
    if (auto u = unknownKey(*it, {"restitution", "static_friction", "rolling_friction", "jkr_surface_energy",
                                  "rolling_model", "rolling_damping", "bond"});
        !u.empty())
      return bad(u);
    InteractionParams p;
    for (auto [k, field, req] : {std::tuple{"restitution", &p.restitution, true},
                                 std::tuple{"static_friction", &p.staticFriction, true},
                                 std::tuple{"rolling_friction", &p.rollingFriction, true},
                                 std::tuple{"jkr_surface_energy", &p.surfaceEnergy, false},
                                 std::tuple{"rolling_damping", &p.rollingDamping, false}})
      if (auto e = readNumber(*it, k, *field, req); !e.empty()) return bad(e);
    if (const auto rm = it->find("rolling_model"); rm != it->end()) {
      const std::string v = rm->is_string() ? rm->get<std::string>() : rm->dump();
      if (v == "none") p.rolling = RollingModel::None;
      else if (v == "constant_torque") p.rolling = RollingModel::ConstantTorque;
      else if (v == "epsd") p.rolling = RollingModel::Epsd;
      else return bad(fmt::format("key 'rolling_model' = {} must be \"none\", \"constant_torque\" or \"epsd\"", v));
    }
    if (const auto bj = it->find("bond"); bj != it->end()) {
      if (!bj->is_object()) return bad("key 'bond' must be an object");
      if (auto u = unknownKey(*bj, {"normal_stiffness_per_area", "shear_stiffness_per_area", "critical_normal_stress",
                                    "critical_shear_stress", "radius_scale", "contact_radius_scale",
                                    "formation_time"});
          !u.empty())
        return bad("bond: " + u);
      BondParams bp;
      for (auto [k, field, req] : {std::tuple{"normal_stiffness_per_area", &bp.normalStiffnessPerArea, true},
                                   std::tuple{"shear_stiffness_per_area", &bp.shearStiffnessPerArea, true},
                                   std::tuple{"critical_normal_stress", &bp.criticalNormalStress, true},
                                   std::tuple{"critical_shear_stress", &bp.criticalShearStress, true},
                                   std::tuple{"radius_scale", &bp.radiusScale, false},
                                   std::tuple{"contact_radius_scale", &bp.contactRadiusScale, false},
                                   std::tuple{"formation_time", &bp.formationTime, false}})
        if (auto e = readNumber(*bj, k, *field, req); !e.empty()) return bad("bond." + e);
      p.bond = bp;
    }
    if (auto e = checkInteraction(p); !e.empty()) return bad(e);
    db.mInteractions[std::minmax(a, b)] = p;
  }
  return db;
}

void MaterialDb::addWallDefaults(const WallDefaults& d) {
  std::vector<std::string> particles;
  for (const auto& [name, m] : mMaterials)
    if (name != d.steel.name && name != d.acrylic.name) particles.push_back(name);
  mMaterials.try_emplace(d.steel.name, d.steel);
  mMaterials.try_emplace(d.acrylic.name, d.acrylic);
  for (const std::string& p : particles) {
    const bool soil = std::find(d.soilMaterials.begin(), d.soilMaterials.end(), p) != d.soilMaterials.end();
    mInteractions.try_emplace(std::minmax(p, d.steel.name), soil ? d.soilSteel : d.seedSteel);
    mInteractions.try_emplace(std::minmax(p, d.acrylic.name), soil ? d.soilAcrylic : d.seedAcrylic);
  }
}

std::expected<void, std::string> MaterialDb::validatePairs(std::span<const std::string> particleMaterials,
                                                           std::span<const std::string> wallMaterials) const {
  auto fail = [&](const std::string& what) { return std::unexpected(fmt::format("{}: {}", mSource, what)); };
  for (const auto* list : {&particleMaterials, &wallMaterials})
    for (const std::string& n : *list)
      if (!mMaterials.contains(n)) return fail(fmt::format("material '{}' is used but not defined (key 'materials.{}')", n, n));
  auto need = [&](const std::string& a, const std::string& b) -> std::string {
    if (mInteractions.contains(std::minmax(a, b))) return {};
    return fmt::format("no interaction for the pair '{}-{}' (key 'interactions.{}-{}' or 'interactions.{}-{}'), "
                       "but these materials can meet",
                       a, b, a, b, b, a);
  };
  for (std::size_t i = 0; i < particleMaterials.size(); ++i) {
    for (std::size_t k = i; k < particleMaterials.size(); ++k)
      if (auto e = need(particleMaterials[i], particleMaterials[k]); !e.empty()) return fail(e);
    for (const std::string& w : wallMaterials)
      if (auto e = need(particleMaterials[i], w); !e.empty()) return fail(e);
  }
  return {};
}

std::expected<Material, std::string> MaterialDb::material(const std::string& name) const {
  const auto it = mMaterials.find(name);
  if (it != mMaterials.end()) return it->second;
  std::vector<std::string> known;
  for (const auto& [k, v] : mMaterials) known.push_back(k);
  return std::unexpected(fmt::format("{}: unknown material '{}' (known: {})", mSource, name, fmt::join(known, ", ")));
}

std::expected<InteractionParams, std::string> MaterialDb::interaction(const std::string& a, const std::string& b) const {
  const auto it = mInteractions.find(std::minmax(a, b));
  if (it != mInteractions.end()) return it->second;
  return std::unexpected(fmt::format("{}: no interaction for the pair '{}-{}' (key 'interactions.{}-{}')", mSource, a,
                                     b, a, b));
}

std::expected<void, std::string> MaterialDb::setMaterial(const Material& m) {
  if (m.name.empty() || m.name.find('-') != std::string::npos)
    return std::unexpected(fmt::format("material '{}': names must be non-empty and may not contain '-'", m.name));
  if (auto e = checkMaterial(m); !e.empty()) return std::unexpected(fmt::format("material '{}': {}", m.name, e));
  mMaterials[m.name] = m;
  return {};
}

std::expected<void, std::string> MaterialDb::setInteraction(const std::string& a, const std::string& b,
                                                            const InteractionParams& p) {
  for (const std::string& n : {a, b})
    if (!mMaterials.contains(n))
      return std::unexpected(fmt::format("interaction '{}': unknown material '{}'", pairKey(a, b), n));
  if (auto e = checkInteraction(p); !e.empty())
    return std::unexpected(fmt::format("interaction '{}': {}", pairKey(a, b), e));
  mInteractions[std::minmax(a, b)] = p;
  return {};
}

std::string MaterialDb::formatTable() const {
  std::string out = fmt::format("Materials ({})\n", mSource);
  out += fmt::format("  {:<14} {:>12} {:>12} {:>8} {:>12}\n", "name", "density", "G [Pa]", "nu", "E [Pa]");
  out += fmt::format("  {:<14} {:>12} {:>12} {:>8} {:>12}\n", "", "[kg/m^3]", "", "", "= 2G(1+nu)");
  for (const auto& [name, m] : mMaterials)
    out += fmt::format("  {:<14} {:>12.6g} {:>12.4g} {:>8.3g} {:>12.4g}\n", name, m.density, m.shearModulus,
                       m.poisson, m.youngsModulus());
  out += "\nInteractions\n";
  out += fmt::format("  {:<26} {:>6} {:>6} {:>6} {:<16} {:>9}  {}\n", "pair", "e", "mu_s", "mu_r", "rolling",
                     "JKR gamma", "bond (S_n N/m^3, S_t N/m^3, sigma_c Pa, tau_c Pa)");
  for (const auto& [key, p] : mInteractions) {
    std::string bond = "-";
    if (p.bond)
      bond = fmt::format("{:.4g}, {:.4g}, {:.4g}, {:.4g}", p.bond->normalStiffnessPerArea,
                         p.bond->shearStiffnessPerArea, p.bond->criticalNormalStress, p.bond->criticalShearStress);
    out += fmt::format("  {:<26} {:>6.3g} {:>6.3g} {:>6.3g} {:<16} {:>9.4g}  {}\n", key.first + "-" + key.second,
                       p.restitution, p.staticFriction, p.rollingFriction, rollingName(p.rolling), p.surfaceEnergy,
                       bond);
  }
  return out;
}

}  // namespace dem::particles
