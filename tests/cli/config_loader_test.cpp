// Config parsing and validation: TOML files, --set overrides, schema checks, error messages.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "calib/campaign.hpp"
#include "cli/config_loader.hpp"
#include "rigs/params.hpp"

using namespace dem;
namespace fs = std::filesystem;

namespace {
rigs::ParamSchema testSchema() {
  rigs::ParamSchema s;
  s.real("drop.height_m", 0.2, 0.0, 10.0, "m", "drop height", true);
  s.real("engine.time_step_s", 0.0, 0.0, 1e-3, "s", "time step");
  s.integer("run.reps", 1, 1, 100, "replicates");
  s.choice("run.bed", "plane", {"plane", "frozen", "live"}, "bed");
  s.boolean("video.enabled", true, "video");
  s.realList("sweep.values", {0.1, 0.2}, 0.0, 1.0, "1", "levels");
  s.text("data.materials", "", "file");
  return s;
}

fs::path writeTemp(const std::string& name, const std::string& text) {
  auto dir = fs::temp_directory_path() / ("seedlab-cfg-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST_CASE("a TOML file and overrides resolve over the defaults", "[cli]") {
  auto f = writeTemp("ok.toml", "[drop]\nheight_m = 0.35\n[run]\nreps = 5\nbed = \"frozen\"\n[sweep]\nvalues = [0.1, 0.3, 0.5]\n");
  auto p = cli::loadConfig(testSchema(), f, {"run.reps=7", "video.enabled=false"}, nlohmann::json::object());
  REQUIRE(p);
  CHECK(p->real("drop.height_m") == 0.35);
  CHECK(p->integer("run.reps") == 7);  // --set wins over the file
  CHECK(p->text("run.bed") == "frozen");
  CHECK_FALSE(p->boolean("video.enabled"));
  CHECK(p->realList("sweep.values") == std::vector<double>{0.1, 0.3, 0.5});
  CHECK(p->real("engine.time_step_s") == 0.0);  // default filled in
}

TEST_CASE("a misspelt key names the file, the key and a suggestion", "[cli]") {
  auto f = writeTemp("typo.toml", "[drop]\nhieght_m = 0.35\n");
  auto p = cli::loadConfig(testSchema(), f, {}, nlohmann::json::object());
  REQUIRE_FALSE(p);
  CHECK_THAT(p.error(), Catch::Contains(f.string()));
  CHECK_THAT(p.error(), Catch::Contains("unknown key 'drop.hieght_m'"));
  CHECK_THAT(p.error(), Catch::Contains("did you mean 'drop.height_m'"));
}

TEST_CASE("out-of-range values name key, value and the allowed range", "[cli]") {
  auto p = cli::loadConfig(testSchema(), {}, {"engine.time_step_s=-1e-6"}, nlohmann::json::object());
  REQUIRE_FALSE(p);
  CHECK_THAT(p.error(), Catch::Contains("--set"));
  CHECK_THAT(p.error(), Catch::Contains("engine.time_step_s"));
  CHECK_THAT(p.error(), Catch::Contains("-1e-06"));
  CHECK_THAT(p.error(), Catch::Contains("[0, 0.001]"));

  auto q = cli::loadConfig(testSchema(), {}, {"drop.height_m=0"}, nlohmann::json::object());
  REQUIRE_FALSE(q);
  CHECK_THAT(q.error(), Catch::Contains("(0, 10]"));  // exclusive lower bound

  auto c = cli::loadConfig(testSchema(), {}, {"run.bed=sand"}, nlohmann::json::object());
  REQUIRE_FALSE(c);
  CHECK_THAT(c.error(), Catch::Contains("one of plane, frozen, live"));

  auto i = cli::loadConfig(testSchema(), {}, {"run.reps=2.5"}, nlohmann::json::object());
  REQUIRE_FALSE(i);
  CHECK_THAT(i.error(), Catch::Contains("an integer"));

  auto l = cli::loadConfig(testSchema(), {}, {"sweep.values=[0.1, 2.0]"}, nlohmann::json::object());
  REQUIRE_FALSE(l);
  CHECK_THAT(l.error(), Catch::Contains("sweep.values"));
}

TEST_CASE("syntax errors and missing files name the file", "[cli]") {
  auto f = writeTemp("bad.toml", "[drop\nheight_m = 1\n");
  auto p = cli::loadConfig(testSchema(), f, {}, nlohmann::json::object());
  REQUIRE_FALSE(p);
  CHECK_THAT(p.error(), Catch::Contains(f.string() + ":1:"));
  auto m = cli::loadConfig(testSchema(), "/no/such/config.toml", {}, nlohmann::json::object());
  REQUIRE_FALSE(m);
  CHECK_THAT(m.error(), Catch::Contains("/no/such/config.toml"));
}

TEST_CASE("override values parse as TOML, bare words as strings", "[cli]") {
  auto a = cli::parseOverride("x.y=3");
  REQUIRE(a);
  CHECK(a->second.is_number_integer());
  auto b = cli::parseOverride("x.y=frozen");
  REQUIRE(b);
  CHECK(b->second == "frozen");
  auto c = cli::parseOverride("x.y=[1, 2.5]");
  REQUIRE(c);
  CHECK(c->second.size() == 2);
  CHECK_FALSE(cli::parseOverride("novalue"));
}

TEST_CASE("the resolved config written as TOML loads back to the same values", "[cli]") {
  auto p = cli::loadConfig(testSchema(), {}, {"drop.height_m=0.123456789", "run.bed=live"}, nlohmann::json::object());
  REQUIRE(p);
  auto f = writeTemp("resolved.toml", cli::toToml(*p));
  auto back = cli::loadConfig(testSchema(), f, {}, nlohmann::json::object());
  REQUIRE(back);
  CHECK(back->json() == p->json());
}

TEST_CASE("every shipped campaign plan parses and gives the design's standard run count", "[cli][calib]") {
  // Box-Behnken with k factors: 2k(k-1) edge runs + centre points; a given path: its points; a
  // single-factor sweep: its levels.
  int plans = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(SEEDLAB_SOURCE_DIR) / "calib" / "plans")) {
    if (e.path().extension() != ".toml") continue;
    ++plans;
    INFO(e.path().string());
    auto doc = dem::cli::loadTomlDocument(e.path());
    REQUIRE(doc);
    auto plan = dem::calib::planFromJson(*doc, e.path().string());
    REQUIRE(plan);
    auto design = dem::calib::campaignDesign(*plan);
    REQUIRE(design);
    const auto k = static_cast<int>(plan->factors.size());
    const int runs = design->runCount();
    if (plan->design == "box_behnken") CHECK(runs == 2 * k * (k - 1) + plan->centrePoints);
    if (plan->design == "path") CHECK(runs == static_cast<int>(plan->pathPoints.size()));
    if (plan->design == "sweep") CHECK(runs == static_cast<int>(plan->factors.front().levels.size()));
    CHECK(runs > 0);
  }
  CHECK(plans >= 11);
}

TEST_CASE("a plan key written after a [[factor]] table is refused with the TOML explanation", "[cli][calib]") {
  const auto path = std::filesystem::temp_directory_path() / ("seedlab_plan_" + std::to_string(::getpid()) + ".toml");
  {
    std::ofstream f(path);
    f << "name = \"p\"\nrig = \"drop_tower\"\ndesign = \"path\"\n[[factor]]\nkey = \"a.b\"\nlow = 0\nhigh = 1\npath = [[0.5]]\n";
  }
  auto doc = dem::cli::loadTomlDocument(path);
  REQUIRE(doc);
  auto plan = dem::calib::planFromJson(*doc, path.string());
  REQUIRE_FALSE(plan);
  CHECK(plan.error().find("unknown key 'path'") != std::string::npos);
  CHECK(plan.error().find("belongs to that table") != std::string::npos);
  std::filesystem::remove(path);
}
