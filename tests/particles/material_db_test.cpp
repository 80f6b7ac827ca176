// Materials database: Table 6 values, wall defaults, and one clear error per bad file.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "particles/material_db.hpp"

using namespace dem::particles;
using nlohmann::json;

namespace {

json table6() {
  std::ifstream in(std::string(SEEDLAB_SOURCE_DIR) + "/data/paper/materials.json");
  return json::parse(in);
}

/// Writes j to a temporary file and loads it.
std::expected<MaterialDb, std::string> loadModified(const json& j, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / ("seedlab_particles_" + name + ".json");
  std::ofstream(path) << j.dump(2);
  auto db = MaterialDb::load(path.string());
  std::filesystem::remove(path);
  return db;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("materials: Table 6 loads with its values", "[model]") {
  const auto db = MaterialDb::loadDefault(SEEDLAB_SOURCE_DIR);
  REQUIRE(db.has_value());
  // The paper's Table 6 as printed (reference-paper.md), not the data file the loader reads.
  struct Row {
    const char* name;
    double density, shearModulus, poisson;
  };
  const Row table[] = {{"soil", 1950.0, 2.73e6, 0.2},
                       {"kidney_bean", 1340.0, 4.535e7, 0.4},
                       {"red_bean", 1300.0, 1.414e7, 0.4},
                       {"soybean", 1370.0, 1.768e7, 0.4}};
  CHECK(table6().at("materials").size() == std::size(table));
  for (const Row& row : table) {
    INFO(row.name);
    const auto mat = db->material(row.name);
    REQUIRE(mat.has_value());
    CHECK(mat->density == Approx(row.density));
    CHECK(mat->shearModulus == Approx(row.shearModulus));
    CHECK(mat->poisson == Approx(row.poisson));
    CHECK(mat->youngsModulus() == Approx(2.0 * row.shearModulus * (1.0 + row.poisson)));
  }
  const auto ss = db->interaction("soil", "soil");
  REQUIRE(ss.has_value());
  CHECK(ss->surfaceEnergy == Approx(4.436));
  REQUIRE(ss->bond.has_value());
  CHECK(ss->bond->normalStiffnessPerArea == Approx(2.86e6));
  CHECK(ss->bond->shearStiffnessPerArea == Approx(5.54e5));
  CHECK(ss->bond->criticalNormalStress == Approx(1833));
  CHECK(ss->bond->criticalShearStress == Approx(3332));
  // Table 6's restitution, static and rolling friction of every pair the paper gives.
  struct Pair {
    const char *a, *b;
    double e, mu, muR;
  };
  const Pair pairs[] = {{"soil", "soil", 0.3, 0.5, 0.03},
                        {"kidney_bean", "kidney_bean", 0.45, 0.48, 0.0},
                        {"red_bean", "red_bean", 0.45, 0.48, 0.0},
                        {"soybean", "soybean", 0.45, 0.48, 0.04},
                        {"kidney_bean", "soil", 0.25, 0.5, 0.14},
                        {"soil", "red_bean", 0.25, 0.65, 0.14},  // either order
                        {"soybean", "soil", 0.25, 0.6, 0.10}};
  for (const Pair& p : pairs) {
    INFO(p.a << "-" << p.b);
    const auto ip = db->interaction(p.a, p.b);
    REQUIRE(ip.has_value());
    CHECK(ip->restitution == Approx(p.e));
    CHECK(ip->staticFriction == Approx(p.mu));
    CHECK(ip->rollingFriction == Approx(p.muR).margin(1e-12));
  }
  CHECK_FALSE(db->interaction("soil", "red_bean")->bond.has_value());
  const std::vector<std::string> seeds{"soybean", "red_bean", "kidney_bean"};
  for (const auto& s : seeds) {
    const std::vector<std::string> present{s, "soil"};
    CHECK(db->validatePairs(present).has_value());
  }
  // Seeds of different kinds never share a run in the paper, so their cross pairs are absent.
  const std::vector<std::string> mixed{"soybean", "red_bean"};
  CHECK_FALSE(db->validatePairs(mixed).has_value());
}

TEST_CASE("materials: walls are settings with defaults, a file's own values win", "[model]") {
  auto db = MaterialDb::loadDefault(SEEDLAB_SOURCE_DIR);
  REQUIRE(db.has_value());
  const std::vector<std::string> particles{"soybean", "soil"}, walls{"steel", "acrylic"};
  const auto before = db->validatePairs(particles, walls);
  REQUIRE_FALSE(before.has_value());
  CHECK(contains(before.error(), "steel"));
  REQUIRE(db->setMaterial({"steel", 7800.0, 7e10, 0.29}).has_value());
  REQUIRE(db->setInteraction("steel", "soybean", frictionPair(0.7, 0.3, 0.01)).has_value());
  WallDefaults defaults;
  db->addWallDefaults(defaults);
  CHECK(db->validatePairs(particles, walls).has_value());
  CHECK(db->material("steel")->density == 7800.0);                         // kept
  CHECK(db->interaction("soybean", "steel")->restitution == 0.7);           // kept
  CHECK(db->interaction("soil", "steel")->staticFriction == defaults.soilSteel.staticFriction);
  CHECK(db->interaction("acrylic", "kidney_bean")->restitution == defaults.seedAcrylic.restitution);
  CHECK(db->material("acrylic")->youngsModulus() == Approx(3.3e9));
  const std::string table = db->formatTable();
  for (const char* s : {"soybean", "soil-soil", "acrylic", "4.436", "2.86e+06", "red_bean-soil"})
    CHECK(contains(table, s));
}

TEST_CASE("materials: a bad file gives one clear error naming the pair and key", "[model]") {
  SECTION("missing pair") {
    json j = table6();
    j["interactions"].erase("soybean-soil");
    const auto db = loadModified(j, "missing");
    REQUIRE(db.has_value());  // a file may omit pairs; the run's materials decide
    const std::vector<std::string> present{"soybean", "soil"};
    const auto v = db->validatePairs(present);
    REQUIRE_FALSE(v.has_value());
    CHECK(contains(v.error(), "soybean-soil"));
    CHECK(contains(v.error(), "interactions.soybean-soil"));
    CHECK(contains(v.error(), "seedlab_particles_missing.json"));
  }
  SECTION("restitution 1.5") {
    json j = table6();
    j["interactions"]["red_bean-soil"]["restitution"] = 1.5;
    const auto db = loadModified(j, "restitution");
    REQUIRE_FALSE(db.has_value());
    CHECK(contains(db.error(), "red_bean-soil"));
    CHECK(contains(db.error(), "'restitution'"));
    CHECK(contains(db.error(), "1.5"));
    CHECK(contains(db.error(), "(0, 1]"));
  }
  SECTION("negative modulus") {
    json j = table6();
    j["materials"]["soil"]["shear_modulus"] = -2.73e6;
    const auto db = loadModified(j, "modulus");
    REQUIRE_FALSE(db.has_value());
    CHECK(contains(db.error(), "material 'soil'"));
    CHECK(contains(db.error(), "'shear_modulus'"));
    CHECK(contains(db.error(), "> 0"));
  }
  SECTION("unknown material") {
    json j = table6();
    j["interactions"]["soybean-clay"] = {{"restitution", 0.3}, {"static_friction", 0.5}, {"rolling_friction", 0.1}};
    const auto db = loadModified(j, "unknown");
    REQUIRE_FALSE(db.has_value());
    CHECK(contains(db.error(), "soybean-clay"));
    CHECK(contains(db.error(), "unknown material 'clay'"));
  }
  SECTION("unknown key") {
    json j = table6();
    j["interactions"]["soil-soil"]["restitutoin"] = 0.3;
    const auto db = loadModified(j, "key");
    REQUIRE_FALSE(db.has_value());
    CHECK(contains(db.error(), "soil-soil"));
    CHECK(contains(db.error(), "'restitutoin'"));
  }
  SECTION("poisson out of range and negative friction") {
    json j = table6();
    j["materials"]["soybean"]["poisson"] = 0.5;
    auto db = loadModified(j, "poisson");
    REQUIRE_FALSE(db.has_value());
    CHECK(contains(db.error(), "'poisson'"));
    j = table6();
    j["interactions"]["soybean-soybean"]["static_friction"] = -0.1;
    db = loadModified(j, "friction");
    REQUIRE_FALSE(db.has_value());
    CHECK(contains(db.error(), "soybean-soybean"));
    CHECK(contains(db.error(), "'static_friction'"));
  }
  SECTION("not JSON, missing file") {
    const auto path = std::filesystem::temp_directory_path() / "seedlab_particles_broken.json";
    std::ofstream(path) << "{ \"materials\": ";
    const auto db = MaterialDb::load(path.string());
    std::filesystem::remove(path);
    REQUIRE_FALSE(db.has_value());
    CHECK(contains(db.error(), "not valid JSON"));
    CHECK_FALSE(MaterialDb::load("/nonexistent/materials.json").has_value());
  }
}
