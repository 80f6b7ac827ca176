// Writing LIGGGHTS 3.8 case pieces. The mapping of each of our models is in liggghts/README.md;
// the formulas we rely on are those of physics.md section 1, which LIGGGHTS's hertz/history/cdt
// models share (normal_model_hertz.h: same S_n, S_t, beta and damping constants).
#include "liggghts/case.hpp"

#include <cmath>
#include <fstream>
#include <numbers>

#include <fmt/format.h>

#include "dem/world.hpp"

namespace dem::liggghts {

std::string num(double v) { return fmt::format("{}", v); }

std::string meshSurfaces(const std::vector<MeshWall>& meshes) {
  std::string in;
  for (const auto& m : meshes) in += fmt::format("fix {} all mesh/surface file {}.stl type {}\n", m.name, m.name, m.type);
  return in;
}

std::string meshWallFix(const std::string& id, const std::string& group, const std::vector<MeshWall>& meshes,
                        const ModelMapping& mapping) {
  std::string names;
  for (const auto& m : meshes) names += " " + m.name;
  return fmt::format("fix {} {} wall/gran {} mesh n_meshes {} meshes{}\n", id, group, mapping.wallModel, meshes.size(), names);
}

std::uint64_t primeAbove(std::uint64_t from) {
  for (std::uint64_t n = from | 1u;; n += 2) {
    bool prime = n > 2;
    for (std::uint64_t d = 3; d * d <= n && prime; d += 2) prime = n % d != 0;
    if (prime) return n;
  }
}

std::string oneClumpInsertion(std::size_t k, const MultisphereTemplate& t, const Vec3& c, double h) {
  std::string in = multisphereTemplateFix(fmt::format("tpl{}", k), 1, t, primeAbove(15485863 + 1000 * k),
                                          static_cast<int>(k) + 1);
  in += fmt::format("fix dist{} all particledistribution/discrete {} 1 tpl{} 1.0\n", k, primeAbove(32452843 + 1000 * k), k);
  in += fmt::format("region reg{} block {} {} {} {} {} {} units box volume_limit 1e-30\n", k, num(c.x() - h), num(c.x() + h),
                    num(c.y() - h), num(c.y() + h), num(c.z() - h), num(c.z() + h));
  in += fmt::format("fix ins{} all insert/pack seed {} distributiontemplate dist{} insert_every once overlapcheck no "
                    "orientation template particles_in_region 1 region reg{} ntry_mc 10000\n",
                    k, primeAbove(49979687 + 1000 * k), k, k);
  return in;
}

nlohmann::json launchJson(const LaunchOptions& o, const ModelMapping& mapping) {
  return {{"np", o.np},
          {"mpi_args", o.mpiArgs},
          {"hostfile", o.hostfile},
          {"allow_approx", o.allowApprox},
          {"approximate", mapping.approximate},
          {"model", mapping.toJson()}};
}

std::vector<Triangle> quad(const Vec3& c, const Vec3& u, const Vec3& v, double hu, double hv) {
  const Vec3 p00 = c - hu * u - hv * v, p10 = c + hu * u - hv * v, p11 = c + hu * u + hv * v, p01 = c - hu * u + hv * v;
  return {{p00, p10, p11}, {p00, p11, p01}};
}

std::vector<Triangle> box(const Vec3& c, const Vec3& h, const Mat3& r) {
  std::vector<Triangle> out;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2) {
      const Vec3 n = side * r.col(axis);
      const Vec3 u = r.col((axis + 1) % 3), v = r.col((axis + 2) % 3);
      const double hu = h[(axis + 1) % 3], hv = h[(axis + 2) % 3];
      // u x v = +n for side +1; swap for side -1 so that every face points outward.
      auto f = side > 0 ? quad(c + h[axis] * n, u, v, hu, hv) : quad(c + h[axis] * n, v, u, hv, hu);
      out.insert(out.end(), f.begin(), f.end());
    }
  return out;
}

std::expected<void, std::string> writeStl(const std::filesystem::path& path, const std::string& solidName,
                                          const std::vector<Triangle>& triangles) {
  std::ofstream f(path);
  if (!f) return std::unexpected(fmt::format("cannot write STL file '{}'", path.string()));
  f << "solid " << solidName << "\n";
  for (const auto& t : triangles) {
    Vec3 n = (t.b - t.a).cross(t.c - t.a);
    if (n.norm() > 0) n.normalize();
    f << fmt::format("facet normal {} {} {}\n outer loop\n", num(n.x()), num(n.y()), num(n.z()));
    for (const Vec3* p : {&t.a, &t.b, &t.c}) f << fmt::format("  vertex {} {} {}\n", num(p->x()), num(p->y()), num(p->z()));
    f << " endloop\nendfacet\n";
  }
  f << "endsolid " << solidName << "\n";
  if (!f) return std::unexpected(fmt::format("cannot write STL file '{}'", path.string()));
  return {};
}

std::expected<void, std::string> writeScript(const std::filesystem::path& caseDir, const std::string& text) {
  const auto path = caseDir / cScriptName;
  std::ofstream f(path);
  f << text;
  if (!f) return std::unexpected(fmt::format("cannot write '{}'", path.string()));
  return {};
}

nlohmann::json ModelMapping::toJson() const {
  return {{"pair_style", "gran " + pairStyle}, {"wall_model", wallModel}, {"approximate", approximate}, {"notes", notes}};
}

namespace {

double effectiveModulus(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson * a.poisson) / a.youngsModulus() + (1.0 - b.poisson * b.poisson) / b.youngsModulus());
}

}  // namespace

std::expected<ModelMapping, std::string> mapContactModel(const rigs::ParamSet& p, const std::vector<AtomType>& types,
                                                         const std::vector<TypePair>& pairs, bool allowApprox,
                                                         double characteristicRadius) {
  ModelMapping m;
  const auto name = [&](const TypePair& tp) {
    return types[static_cast<std::size_t>(tp.a - 1)].name + "-" + types[static_cast<std::size_t>(tp.b - 1)].name;
  };
  if (p.has("engine.multi_contact") && p.text("engine.multi_contact") != "none")
    return std::unexpected(fmt::format(
        "engine.multi_contact = {}: LIGGGHTS has no multi-sphere contact correction (physics.md 4); run with "
        "engine.multi_contact = none on --engine liggghts",
        p.text("engine.multi_contact")));
  if (p.has("engine.tensile_clipping") && p.boolean("engine.tensile_clipping"))
    return std::unexpected(std::string(
        "engine.tensile_clipping = true is not mapped onto LIGGGHTS (its hertz model keeps the tensile damping force, "
        "as ours does with clipping off); run with engine.tensile_clipping = false on --engine liggghts"));
  if (p.has("engine.air_drag_cd") && p.real("engine.air_drag_cd") > 0.0)
    return std::unexpected(std::string(
        "engine.air_drag_cd > 0: LIGGGHTS has no quadratic air drag (fix viscous is linear); set engine.air_drag_cd = 0 "
        "on --engine liggghts"));
  std::optional<RollingModel> rolling;
  const std::size_t n = types.size();
  m.cohesionEnergyDensity.assign(n * n, 0.0);
  bool cohesion = false;
  for (const auto& tp : pairs) {
    if (!tp.inContact) continue;
    if (tp.params.bond)
      return std::unexpected(fmt::format(
          "interaction.{}.bond.*: LIGGGHTS 3.8 (Debian) has no bonded-particle model (no bond/gran atom style); "
          "bonds cannot run on --engine liggghts",
          name(tp)));
    const RollingModel rm = tp.params.rollingFriction > 0.0 ? tp.params.rolling : RollingModel::None;
    if (tp.params.rollingFriction > 0.0) {
      if (rolling && *rolling != rm)
        return std::unexpected(std::string("LIGGGHTS applies one rolling model to every pair; the pairs in contact "
                                           "mix constant_torque and epsd (engine.rolling_model)"));
      rolling = rm;
    }
    if (tp.params.surfaceEnergy > 0.0) {
      if (!allowApprox)
        return std::unexpected(fmt::format(
            "interaction.{}.jkr_surface_energy_J_m2 = {} J/m^2: LIGGGHTS has no full JKR model ('model jkr' is invalid "
            "in 3.8); set it to 0, or pass --allow-approx to map it onto the simplified JKR (sjkr) with the stated "
            "equivalence (the result is then marked approximate)",
            name(tp), tp.params.surfaceEnergy));
      // sjkr: F = k A (A = contact area of the overlap). Equivalence (ours): equal cohesive force at
      // EDEM's JKR break-point contact radius a_c, where F_JKR = -1.5 pi gamma R* (physics.md 2.3).
      const Material& ma = types[static_cast<std::size_t>(tp.a - 1)].material;
      const Material& mb = types[static_cast<std::size_t>(tp.b - 1)].material;
      const double es = effectiveModulus(ma, mb), g = tp.params.surfaceEnergy, r = characteristicRadius;
      const double ac = std::cbrt(9.0 * std::numbers::pi * g * r * r / (2.0 * es) * (0.75 - 1.0 / std::sqrt(2.0)));
      const double k = 1.5 * g * r / (ac * ac);
      m.cohesionEnergyDensity[static_cast<std::size_t>((tp.a - 1) * static_cast<int>(n) + (tp.b - 1))] = k;
      m.cohesionEnergyDensity[static_cast<std::size_t>((tp.b - 1) * static_cast<int>(n) + (tp.a - 1))] = k;
      m.notes.push_back(fmt::format(
          "APPROXIMATE: JKR gamma = {} J/m^2 of {} -> sjkr cohesionEnergyDensity k = {:.4g} J/m^3 (equal force "
          "1.5 pi gamma R* at the JKR break-point contact radius a_c = {:.4g} m for R* = {:.4g} m; sjkr has no "
          "attraction at negative overlap and a force linear in contact area, so pull-off and hysteresis differ)",
          g, name(tp), k, ac, r));
      cohesion = true;
      m.approximate = true;
    }
  }
  std::string model = "model hertz tangential history";
  if (rolling == RollingModel::ConstantTorque) {
    model += " rolling_friction cdt";
    m.notes.push_back(
        "rolling: constant_torque (EDEM type A: absolute omega of each body, lever arm R_i) -> cdt (relative omega, "
        "lever arm R*, torsional part dropped); identical for a particle on a fixed wall, not for particle pairs");
  } else if (rolling == RollingModel::Epsd) {
    model += " rolling_friction epsd";
    m.notes.push_back("rolling: epsd (Ai et al. 2011 type C) -> epsd, eta_r = coefficientRollingViscousDamping");
  }
  if (cohesion) model += " cohesion sjkr";
  m.pairStyle = model;
  m.wallModel = model;
  const std::string cv = p.has("engine.coulomb") ? p.text("engine.coulomb") : "elastic_only";
  m.notes.push_back(fmt::format(
      "Coulomb limit: LIGGGHTS's tangential history caps |F_t| at mu |F_n| with the damping part of F_n "
      "(physics.md 1.3 variant B = engine.coulomb total_normal); this run has engine.coulomb = {}{}",
      cv, cv == "total_normal" ? " (same)" : " (differs while a contact slides)"));
  m.notes.push_back("normal: Hertz + EDEM damping (c_n = -2 sqrt(5/6) beta sqrt(S_n m*)), tensile damping force kept; "
                    "tangential: S_t = 8 G* sqrt(R* delta), history projected (not rescaled) onto the tangent plane");
  return m;
}

std::string materialBlock(const std::vector<AtomType>& types, const std::vector<TypePair>& pairs,
                          const ModelMapping& mapping) {
  const std::size_t n = types.size();
  std::string s = "# materials (types:";
  for (std::size_t i = 0; i < n; ++i) s += fmt::format(" {} = {}", i + 1, types[i].name);
  s += ")\n";
  auto perType = [&](const char* prop, auto get) {
    std::string line = fmt::format("fix m_{} all property/global {} peratomtype", prop, prop);
    for (const auto& t : types) line += " " + num(get(t.material));
    return line + "\n";
  };
  s += perType("youngsModulus", [](const Material& m) { return m.youngsModulus(); });
  s += perType("poissonsRatio", [](const Material& m) { return m.poisson; });
  auto matrix = [&](const char* prop, auto get) {
    std::vector<double> v(n * n, 0.5);
    for (const auto& tp : pairs) {
      const double x = get(tp.params);
      v[static_cast<std::size_t>(tp.a - 1) * n + static_cast<std::size_t>(tp.b - 1)] = x;
      v[static_cast<std::size_t>(tp.b - 1) * n + static_cast<std::size_t>(tp.a - 1)] = x;
    }
    std::string line = fmt::format("fix m_{} all property/global {} peratomtypepair {}", prop, prop, n);
    for (double x : v) line += " " + num(x);
    return line + "\n";
  };
  s += matrix("coefficientRestitution", [](const InteractionParams& p) { return p.restitution; });
  s += matrix("coefficientFriction", [](const InteractionParams& p) { return p.staticFriction; });
  s += matrix("coefficientRollingFriction", [](const InteractionParams& p) { return p.rollingFriction; });
  if (mapping.pairStyle.find("epsd") != std::string::npos)
    s += matrix("coefficientRollingViscousDamping", [](const InteractionParams& p) { return p.rollingDamping; });
  if (mapping.pairStyle.find("sjkr") != std::string::npos) {
    std::string line = fmt::format("fix m_cohesion all property/global cohesionEnergyDensity peratomtypepair {}", n);
    for (double x : mapping.cohesionEnergyDensity) line += " " + num(x);
    s += line + "\n";
  }
  s += "pair_style gran " + mapping.pairStyle + "\npair_coeff * *\n";
  return s;
}

std::string multisphereTemplateFix(const std::string& id, int atomType, const MultisphereTemplate& t, std::uint64_t seed,
                                   int bodyType) {
  std::string s = fmt::format("fix {} all particletemplate/multisphere {} atom_type {} density constant {} nspheres {} "
                              "ntry 1000000 spheres",
                              id, seed, atomType, num(t.density), t.radii.size());
  for (std::size_t i = 0; i < t.radii.size(); ++i)
    s += fmt::format(" {} {} {} {}", num(t.centres[i].x()), num(t.centres[i].y()), num(t.centres[i].z()), num(t.radii[i]));
  const Mat3& I = t.inertia;
  s += fmt::format(" type {} mass {} inertia_tensor {} {} {} {} {} {} use_density\n", bodyType, num(t.mass), num(I(0, 0)),
                   num(I(0, 1)),
                   num(I(0, 2)), num(I(1, 1)), num(I(1, 2)), num(I(2, 2)));
  return s;
}

std::expected<OneSeedCase, std::string> prepareOneSeedCase(const rigs::ParamSet& p, const std::filesystem::path& dataDir,
                                                           const std::string& rigName, bool allowApprox) {
  if (const std::string bed = p.text("run.bed"); bed != "plane")
    return std::unexpected(fmt::format("{} --engine liggghts: run.bed = {} is not supported yet; use run.bed = "
                                       "plane (a frozen bed needs fixed-atom masses mapped as our engine's fixed "
                                       "bodies; see liggghts/README.md)",
                                       rigName, bed));
  auto seed = rigs::seedModel(p, dataDir);
  if (!seed) return std::unexpected(seed.error());
  auto db = rigs::loadMaterials(p, {seed->material, "soil"}, {});
  if (!db) return std::unexpected(db.error());
  OneSeedCase c;
  c.seed = std::move(*seed);
  c.seedMaterial = *db->material(c.seed.material);
  c.soilMaterial = *db->material("soil");
  c.types = {{c.seed.material, c.seedMaterial}, {"soil", c.soilMaterial}};
  c.pairs = {{1, 2, *db->interaction(c.seed.material, "soil"), true},
             {1, 1, *db->interaction(c.seed.material, c.seed.material), false},
             {2, 2, *db->interaction("soil", "soil"), false}};
  auto mapping = mapContactModel(p, c.types, c.pairs, allowApprox, c.seed.minRadius);
  if (!mapping) return std::unexpected(rigName + " --engine liggghts: " + mapping.error());
  c.mapping = std::move(*mapping);
  auto dt = rigs::chooseTimeStep(p, {c.seedMaterial, c.soilMaterial}, c.seed.minRadius, 0.4);
  if (!dt) return std::unexpected(dt.error());
  c.dt = *dt;
  return c;
}

std::string scriptPreamble() {
  return "atom_style granular\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\nunits si\n";
}

std::string gravityFix() {
  const Vec3 g = WorldSettings{}.gravity;
  return fmt::format("fix gravity all gravity {} vector {} {} {}\n", num(g.norm()), num(g.x() / g.norm()),
                     num(g.y() / g.norm()), num(g.z() / g.norm()));
}

std::string oneSeedBlock(bool single, const Vec3& com, const MultisphereTemplate& t, const Vec3& regionHalf,
                         std::int64_t& insertStep) {
  std::string in;
  if (single) {
    in += fmt::format("create_atoms 1 single {} {} {} units box\n", num(com.x()), num(com.y()), num(com.z()));
    in += fmt::format("set atom 1 diameter {} density {}\n", num(2.0 * t.radii[0]), num(t.density));
    in += "fix integrate all nve/sphere\n";
    insertStep = 0;
    return in;
  }
  in += multisphereTemplateFix("seedtpl", 1, t, 15485863);
  in += "fix seeddist all particledistribution/discrete 32452843 1 seedtpl 1.0\n";
  const Vec3& h = regionHalf;
  const bool tiny = 8.0 * h.x() * h.y() * h.z() < 1e-10;
  in += fmt::format("region seedregion block {} {} {} {} {} {} units box{}\n", num(com.x() - h.x()), num(com.x() + h.x()),
                    num(com.y() - h.y()), num(com.y() + h.y()), num(com.z() - h.z()), num(com.z() + h.z()),
                    tiny ? " volume_limit 1e-30" : "");
  in += "fix insert all insert/pack seed 49979687 distributiontemplate seeddist insert_every once overlapcheck no "
        "orientation template particles_in_region 1 region seedregion ntry_mc 10000\n";
  in += "fix ms all multisphere\n";
  insertStep = 1;
  return in;
}

}  // namespace dem::liggghts
