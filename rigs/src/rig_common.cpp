// Shared rig plumbing. Material values live in data.materials (Table 6 by default); a run's
// material.* / interaction.* settings override single values, and every value that was used
// goes into the result, so a run is reproducible from its output folder alone.
#include "rigs/rig_common.hpp"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <map>

#include <fmt/format.h>

#include "dem/timestep.hpp"
#include "dem/world.hpp"
#include "particles/distributions.hpp"
#include "particles/packing.hpp"
#include "particles/random.hpp"
#include "particles/seed_catalogue.hpp"
#include "particles/soil_shapes.hpp"

namespace dem::rigs {

nlohmann::json materialJson(const Material& m) {
  return {{"density_kg_m3", m.density}, {"shear_modulus_Pa", m.shearModulus}, {"poisson", m.poisson}};
}
nlohmann::json interactionJson(const InteractionParams& p) {
  return {{"restitution", p.restitution}, {"static_friction", p.staticFriction},
          {"rolling_friction", p.rollingFriction}, {"jkr_surface_energy_J_m2", p.surfaceEnergy}};
}

namespace {

const std::vector<std::string> cWallMaterials = {"steel", "acrylic"};

/// Pairs the rigs can make, in the paper's naming ("soybean-soil").
std::vector<std::pair<std::string, std::string>> knownPairs() {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const auto& s : cSeedKinds) {
    pairs.emplace_back(s, "soil");
    pairs.emplace_back(s, s);
    for (const auto& w : cWallMaterials) pairs.emplace_back(s, w);
  }
  pairs.emplace_back("soil", "soil");
  for (const auto& w : cWallMaterials) pairs.emplace_back("soil", w);
  return pairs;
}

struct InteractionKey {
  const char* key;
  double lo, hi;
  bool loExclusive;
  const char* unit;
  double InteractionParams::*field;
};

const InteractionKey cInteractionKeys[] = {
    {"restitution", 0.0, 1.0, true, "1", &InteractionParams::restitution},
    {"static_friction", 0.0, 100.0, false, "1", &InteractionParams::staticFriction},
    {"rolling_friction", 0.0, 100.0, false, "1", &InteractionParams::rollingFriction},
    {"jkr_surface_energy_J_m2", 0.0, 1e4, false, "J/m^2", &InteractionParams::surfaceEnergy},
    {"rolling_damping", 0.0, 100.0, false, "1", &InteractionParams::rollingDamping},
};

struct BondKey {
  const char* key;
  double lo, hi;
  const char* unit;
  double BondParams::*field;
};

const BondKey cBondKeys[] = {
    {"normal_stiffness_per_area_N_m3", 0.0, 1e15, "N/m^3", &BondParams::normalStiffnessPerArea},
    {"shear_stiffness_per_area_N_m3", 0.0, 1e15, "N/m^3", &BondParams::shearStiffnessPerArea},
    {"critical_normal_stress_Pa", 0.0, 1e12, "Pa", &BondParams::criticalNormalStress},
    {"critical_shear_stress_Pa", 0.0, 1e12, "Pa", &BondParams::criticalShearStress},
    {"radius_scale", 0.0, 10.0, "1", &BondParams::radiusScale},
    {"formation_time_s", 0.0, 1e3, "s", &BondParams::formationTime},
};

}  // namespace

ParamSchema materialSchema() {
  ParamSchema s;
  for (const auto& m : std::vector<std::string>{"soil", "soybean", "red_bean", "kidney_bean", "sphere", "steel", "acrylic"}) {
    s.optionalReal(fmt::format("material.{}.density_kg_m3", m), 0.0, 1e5, "kg/m^3",
                   fmt::format("density of {} (unset = data.materials)", m), true);
    s.optionalReal(fmt::format("material.{}.shear_modulus_Pa", m), 0.0, 1e13, "Pa",
                   fmt::format("shear modulus of {}", m), true);
    s.optionalReal(fmt::format("material.{}.poisson", m), 0.0, 0.4999, "1", fmt::format("Poisson ratio of {}", m));
  }
  for (const auto& [a, b] : knownPairs())
    for (const auto& k : cInteractionKeys)
      s.optionalReal(fmt::format("interaction.{}-{}.{}", a, b, k.key), k.lo, k.hi, k.unit,
                     fmt::format("{} of the {}-{} pair (unset = data.materials)", k.key, a, b), k.loExclusive);
  for (const auto& k : cBondKeys)
    s.optionalReal(fmt::format("interaction.soil-soil.bond.{}", k.key), k.lo, k.hi, k.unit,
                   fmt::format("soil-soil bond {} (unset = data.materials)", k.key));
  return s;
}

ParamSchema seedSchema() {
  ParamSchema s;
  s.integer("seed.spheres", 0, 0, 200, "spheres per seed clump (0 = the paper's 9, 9 and 17)");
  s.boolean("seed.aspect_spread", false, "draw seed L/W from Table 1's spread instead of identical seeds");
  s.real("seed.diameter_m", 0.006, 1e-4, 0.1, "m", "diameter of the check sphere (run.seed_kind = sphere)", true);
  s.choice("seed.orientation", "random", {"random", "fixed"}, "seed orientation: uniformly random or template axes");
  return s;
}

ParamSchema engineSchema() {
  ParamSchema s;
  s.choice("engine.multi_contact", "none", {"none", "average", "overlap_weighted", "damping_mass", "merge"},
           "multi-sphere contact correction (physics.md 4; none = EDEM)");
  s.choice("engine.coulomb", "elastic_only", {"elastic_only", "total_normal", "include_damping"},
           "Coulomb limit variant (physics.md 1.3: A, B, C)");
  s.choice("engine.rolling_model", "constant_torque", {"none", "constant_torque", "epsd"},
           "rolling resistance: none, EDEM type A (constant torque) or type C (EPSD)");
  s.boolean("engine.tensile_clipping", false, "clip the normal force at zero (physics.md 1.2)");
  s.real("engine.air_drag_cd", 0.0, 0.0, 10.0, "1", "air drag coefficient Cd of every moving body, F = 1/2 rho Cd A v^2 (0 = no drag)");
  s.real("engine.air_density_kg_m3", 1.204, 0.0, 1e4, "kg/m^3", "air density of the drag");
  return s;
}

ParamSchema rigBaseSchema() {
  ParamSchema s = commonSchema();
  s.merge(materialSchema()).merge(seedSchema()).merge(engineSchema());
  return s;
}

std::expected<particles::MaterialDb, std::string> loadMaterials(const ParamSet& params,
                                                                const std::vector<std::string>& particleMaterials,
                                                                const std::vector<std::string>& wallMaterials) {
  const std::string path = params.text("data.materials");
  auto db = particles::MaterialDb::load(path);
  if (!db) return std::unexpected(db.error());
  // The check sphere: soybean's material unless set otherwise, and soybean's interactions.
  if (!db->material("sphere")) {
    auto soy = db->material("soybean");
    Material sphere = soy ? *soy : Material{"sphere", 1370.0, 1.768e7, 0.4};
    sphere.name = "sphere";
    if (auto r = db->setMaterial(sphere); !r) return std::unexpected(r.error());
    for (const auto& other : std::vector<std::string>{"soil", "sphere"}) {
      std::string partner = other == "sphere" ? "soybean" : other;
      if (auto p = db->interaction("soybean", partner))
        if (auto r = db->setInteraction("sphere", other, *p); !r) return std::unexpected(r.error());
    }
  }
  db->addWallDefaults();
  for (auto it = params.json().begin(); it != params.json().end(); ++it) {
    if (it.value().is_null()) continue;
    const std::string& key = it.key();
    const double v = it.value().is_number() ? it.value().get<double>() : 0.0;
    if (key.rfind("material.", 0) == 0) {
      auto dot = key.find('.', 9);
      std::string name = key.substr(9, dot - 9), field = key.substr(dot + 1);
      auto m = db->material(name);
      if (!m) return std::unexpected(fmt::format("{}: {}", key, m.error()));
      if (field == "density_kg_m3") m->density = v;
      else if (field == "shear_modulus_Pa") m->shearModulus = v;
      else if (field == "poisson") m->poisson = v;
      if (auto r = db->setMaterial(*m); !r) return std::unexpected(fmt::format("{}: {}", key, r.error()));
    } else if (key.rfind("interaction.", 0) == 0) {
      auto dot = key.find('.', 12);
      std::string pair = key.substr(12, dot - 12), field = key.substr(dot + 1);
      std::string a, b;
      for (const auto& [pa, pb] : knownPairs())
        if (pa + "-" + pb == pair) a = pa, b = pb;
      if (a.empty()) return std::unexpected(fmt::format("{}: unknown material pair '{}'", key, pair));
      auto p = db->interaction(a, b);
      if (!p) return std::unexpected(fmt::format("{}: {}", key, p.error()));
      bool done = false;
      for (const auto& k : cInteractionKeys)
        if (field == k.key) (*p).*(k.field) = v, done = true;
      if (!done && field.rfind("bond.", 0) == 0) {
        if (!p->bond) p->bond = BondParams{};
        for (const auto& k : cBondKeys)
          if (field.substr(5) == k.key) (*p->bond).*(k.field) = v, done = true;
      }
      if (!done) return std::unexpected(fmt::format("{}: unknown interaction field '{}'", key, field));
      if (auto r = db->setInteraction(a, b, *p); !r) return std::unexpected(fmt::format("{}: {}", key, r.error()));
    }
  }
  // engine.rolling_model other than the default replaces every pair's rolling law.
  if (params.has("engine.rolling_model") && params.text("engine.rolling_model") != "constant_torque") {
    const std::string rm = params.text("engine.rolling_model");
    for (const auto& [a, b] : knownPairs())
      if (auto p = db->interaction(a, b)) {
        p->rolling = rm == "epsd" ? RollingModel::Epsd : RollingModel::None;
        if (auto r = db->setInteraction(a, b, *p); !r) return std::unexpected("engine.rolling_model: " + r.error());
      }
  }
  if (auto ok = db->validatePairs(particleMaterials, wallMaterials); !ok) return std::unexpected(ok.error());
  return db;
}

std::map<std::string, MaterialId> registerMaterials(World& world, const particles::MaterialDb& db,
                                                    const std::vector<std::string>& names) {
  std::map<std::string, MaterialId> ids;
  for (const auto& n : names) {
    if (ids.contains(n)) continue;
    ids[n] = world.addMaterial(*db.material(n));
  }
  for (const auto& [a, ia] : ids)
    for (const auto& [b, ib] : ids) {
      if (ib < ia) continue;
      if (auto p = db.interaction(a, b)) world.setInteraction(ia, ib, *p);
    }
  return ids;
}

WorldSettings worldSettings(const ParamSet& p) {
  WorldSettings ws;
  long long threads = p.integer("run.threads");
  ws.threads = threads > 0 ? static_cast<int>(threads) : 0;
  if (ws.threads == 0) ws.threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::string mc = p.has("engine.multi_contact") ? p.text("engine.multi_contact") : "none";
  ws.multiContact = mc == "average"            ? MultiContact::Average
                    : mc == "overlap_weighted" ? MultiContact::OverlapWeighted
                    : mc == "damping_mass"     ? MultiContact::DampingMass
                    : mc == "merge"            ? MultiContact::Merge
                                               : MultiContact::None;
  const std::string cv = p.has("engine.coulomb") ? p.text("engine.coulomb") : "elastic_only";
  ws.coulomb = cv == "total_normal"      ? CoulombVariant::TotalNormal
               : cv == "include_damping" ? CoulombVariant::IncludeDamping
                                         : CoulombVariant::ElasticOnly;
  if (p.has("engine.tensile_clipping")) ws.tensileClipping = p.boolean("engine.tensile_clipping");
  if (p.has("engine.air_drag_cd")) {
    ws.airDragCd = p.real("engine.air_drag_cd");
    ws.airDrag = ws.airDragCd > 0.0;
  }
  if (p.has("engine.air_density_kg_m3")) ws.airDensity = p.real("engine.air_density_kg_m3");
  return ws;
}

std::expected<double, std::string> chooseTimeStep(const ParamSet& p, const std::vector<Material>& materials,
                                                  double minRadius, double maxStableFraction) {
  double rayleigh = 1e300;
  for (const auto& m : materials) rayleigh = std::min(rayleigh, rayleighTimeStep(m, minRadius));
  double dt = p.real("engine.time_step_s");
  if (dt == 0.0) return p.real("engine.time_step_fraction") * rayleigh;
  if (dt > maxStableFraction * rayleigh)
    return std::unexpected(fmt::format(
        "engine.time_step_s = {:.3g} s exceeds {:.2g} x the Rayleigh step {:.3g} s of the smallest sphere "
        "(radius {:.3g} mm); use at most {:.3g} s",
        dt, maxStableFraction, rayleigh, minRadius * 1e3, maxStableFraction * rayleigh));
  return dt;
}

std::expected<SeedModel, std::string> seedModel(const ParamSet& p, const std::filesystem::path& dataDir) {
  SeedModel m;
  m.kind = p.text("run.seed_kind");
  m.material = m.kind;
  if (m.kind == "sphere") {
    double r = 0.5 * p.real("seed.diameter_m");
    m.variants.push_back(ClumpTemplate{"sphere", {Vec3::Zero()}, {r}});
    m.minRadius = r;
    m.length = 2 * r;
    return m;
  }
  auto cat = particles::SeedCatalogue::load((dataDir / "paper" / "seeds.csv").string());
  if (!cat) return std::unexpected(cat.error());
  const int n = static_cast<int>(p.integer("seed.spheres"));
  auto spec = cat->find(m.kind);
  if (!spec) return std::unexpected(spec.error());
  m.length = spec->length;
  if (p.boolean("seed.aspect_spread")) {
    auto v = cat->seedVariants(m.kind, particles::AspectSpread{}, n);
    if (!v) return std::unexpected(v.error());
    m.variants = std::move(*v);
  } else {
    auto t = cat->seedTemplate(m.kind, n);
    if (!t) return std::unexpected(t.error());
    m.variants.push_back(std::move(*t));
  }
  m.minRadius = 1e300;
  for (const auto& t : m.variants)
    for (double r : t.radii) m.minRadius = std::min(m.minRadius, r);
  return m;
}

std::expected<void, std::string> checkSeedOnSoil(const ParamSet& p, const std::filesystem::path& dataDir,
                                                 const std::string& liveRefusal) {
  if (p.text("run.bed") == "live") return std::unexpected(liveRefusal);
  auto seed = seedModel(p, dataDir);
  if (!seed) return std::unexpected(seed.error());
  if (auto db = loadMaterials(p, {seed->material, "soil"}, {}); !db) return std::unexpected(db.error());
  return {};
}

int addBedPlane(World& world, MaterialId soil, const std::string& name) {
  WallDef plane;
  plane.shape = std::make_shared<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
  plane.material = soil;
  plane.name = name;
  return world.addWall(std::move(plane));
}

namespace {

/// Settles one patch of bed over [lo, hi] (z from 0) and returns its spheres; surfaceZ unset.
std::expected<SoilBed, std::string> settleBedPatch(const Vec3& lo, const Vec3& hi, const Material& soil,
                                                   const InteractionParams& soilSoil, int layers, std::uint64_t seed,
                                                   int threads) {
  // Templates: the six shapes at the middle size; sizes are drawn by volume during insertion.
  std::vector<particles::InsertionTemplate> templates;
  particles::ShapeMix mix;
  for (auto shape : particles::cSoilShapes) {
    auto t = particles::soilTemplate(shape, 2.7e-3);
    if (!t) return std::unexpected(t.error());
    templates.push_back(particles::makeInsertionTemplate(*t, soil.density, mix.probability(shape)));
  }
  particles::InsertionOptions opt;
  opt.seed = seed;
  // Volume scale for sizes 2.4-3.0 mm about 2.7 mm: (size/2.7)^3, normal in volume (the paper's method).
  const double qlo = std::pow(2.4 / 2.7, 3.0), qhi = std::pow(3.0 / 2.7, 3.0);
  opt.volumeScale = particles::TruncatedNormal{0.5 * (qlo + qhi), (qhi - qlo) / 6.0, qlo, qhi};
  const double layerHeight = 3.0e-3;
  particles::BoxRegion region{Vec3(lo.x(), lo.y(), 0.0), Vec3(hi.x(), hi.y(), 2.5 * layers * layerHeight)};
  // Loose fill at about 30 % solid fraction of the region; it compacts to `layers` layers.
  auto target = particles::InsertionTarget::bulkDensity(0.3 * soil.density);
  auto ins = particles::insertParticles(templates, region, target, opt);
  if (!ins) return std::unexpected(ins.error());

  WorldSettings ws;
  ws.threads = std::max(1, threads);
  World world(ws);
  MaterialId id = world.addMaterial(soil);
  InteractionParams settle = soilSoil;
  settle.surfaceEnergy = 0.0;  // cohesion is irrelevant to where a frozen bed comes to rest
  settle.bond.reset();
  world.setInteraction(id, id, settle);
  addBedPlane(world, id);
  // Side walls keep the bed on its footprint while it settles.
  for (int axis = 0; axis < 2; ++axis)
    for (int side = 0; side < 2; ++side) {
      WallDef w;
      btVector3 n(0, 0, 0);
      n[axis] = side == 0 ? 1.0 : -1.0;
      double c = side == 0 ? lo[axis] : -hi[axis];
      w.shape = std::make_shared<btStaticPlaneShape>(n, c);
      w.material = id;
      w.name = "bed_side";
      world.addWall(std::move(w));
    }
  double minR = 1e300;
  for (const auto& pl : ins->placements) {
    const auto& t = templates[static_cast<std::size_t>(pl.templateIndex)];
    ClumpTemplate scaled = t.clump;
    for (auto& c : scaled.centres) c *= pl.scale;
    for (auto& r : scaled.radii) {
      r *= pl.scale;
      minR = std::min(minR, r);
    }
    world.addClump(scaled, id, pl.pose);
  }
  auto dt = rayleighTimeStep(soil, minR) * 0.2;
  if (auto ok = world.setTimeStep(dt); !ok) return std::unexpected(ok.error());
  // Settle until the bed is still (kinetic energy per particle below 1e-9 J) or 0.5 s.
  const double tMax = 0.5;
  while (world.time() < tMax) {
    if (auto r = world.advance(0.01); !r) return std::unexpected("settling the bed: " + r.error().message);
    double ke = world.energy().kinetic() / std::max<std::size_t>(1, world.bodyCount());
    if (world.time() > 0.05 && ke < 1e-9) break;
  }
  SoilBed bed;
  bed.settleTime = world.time();
  bed.bodies = world.bodyCount();
  auto v = world.view();
  for (std::size_t i = 0; i < v.spheres.size(); ++i) {
    bed.centres.push_back(v.spheres.position[i]);
    bed.radii.push_back(v.spheres.radius[i]);
  }
  return bed;
}

}  // namespace

std::expected<SoilBed, std::string> prepareFrozenBed(const Vec3& lo, const Vec3& hi, const Material& soil,
                                                     const InteractionParams& soilSoil, int layers, std::uint64_t seed,
                                                     int threads) {
  // A footprint longer than cBedTileMax on a side is covered by copies of one settled tile: the
  // settling cost stays that of one tile (a 2 m bed of 100 000 spheres would take hours), and a
  // frozen bed only has to be a realistic surface. Copies abut at the tile's settling walls.
  const int tilesX = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cBedTileMax - 1e-9)));
  const int tilesY = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cBedTileMax - 1e-9)));
  const Vec3 tile((hi.x() - lo.x()) / tilesX, (hi.y() - lo.y()) / tilesY, 0.0);
  auto patch = settleBedPatch(lo, Vec3(lo.x() + tile.x(), lo.y() + tile.y(), hi.z()), soil, soilSoil, layers, seed, threads);
  if (!patch) return patch;
  SoilBed bed;
  bed.settleTime = patch->settleTime;
  bed.tiles = tilesX * tilesY;
  bed.bodies = patch->bodies * static_cast<std::size_t>(bed.tiles);
  bed.centres.reserve(patch->centres.size() * static_cast<std::size_t>(bed.tiles));
  bed.radii.reserve(bed.centres.capacity());
  for (int ty = 0; ty < tilesY; ++ty)
    for (int tx = 0; tx < tilesX; ++tx) {
      const Vec3 shift(tx * tile.x(), ty * tile.y(), 0.0);
      for (std::size_t i = 0; i < patch->centres.size(); ++i) {
        bed.centres.push_back(patch->centres[i] + shift);
        bed.radii.push_back(patch->radii[i]);
      }
    }
  // Surface height: mean over 5 mm cells of the highest sphere top in each cell.
  const double cell = 5e-3;
  const int nx = std::max(1, static_cast<int>((hi.x() - lo.x()) / cell));
  const int ny = std::max(1, static_cast<int>((hi.y() - lo.y()) / cell));
  std::vector<double> top(static_cast<std::size_t>(nx * ny), 0.0);
  for (std::size_t i = 0; i < bed.centres.size(); ++i) {
    int ix = std::clamp(static_cast<int>((bed.centres[i].x() - lo.x()) / cell), 0, nx - 1);
    int iy = std::clamp(static_cast<int>((bed.centres[i].y() - lo.y()) / cell), 0, ny - 1);
    auto& t = top[static_cast<std::size_t>(iy * nx + ix)];
    t = std::max(t, bed.centres[i].z() + bed.radii[i]);
  }
  double sum = 0.0;
  for (double t : top) sum += t;
  bed.surfaceZ = sum / static_cast<double>(top.size());
  return bed;
}

void addFrozenBed(World& world, const SoilBed& bed, MaterialId soil) {
  for (std::size_t i = 0; i < bed.centres.size(); ++i) world.addSphere(bed.centres[i], bed.radii[i], soil, Vec3::Zero(), true);
}

}  // namespace dem::rigs
