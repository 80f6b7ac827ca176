// Campaigns: a design of real rig runs, analysed, and reused on a second invocation.
// (The SIGKILL-and-resume check runs the real binary: tests/cli/cli_e2e_test.cpp.)
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "calib/campaign.hpp"
#include "store/run_store.hpp"

using namespace dem;
namespace fs = std::filesystem;

namespace {
calib::CampaignPlan dropPlan() {
  calib::CampaignPlan p;
  p.name = "test-drop";
  p.rig = "sphere_drop";
  p.response = "truth";
  p.design = "full_factorial";
  p.centrePoints = 2;
  p.jobs = 2;
  p.model = "2fi";
  p.factors = {{"drop.restitution", "e", 0.3, 0.7, {}}, {"drop.height_m", "H1", 0.05, 0.1, {}}};
  p.fixed = {{"engine.time_step_s", 5e-6}};
  return p;
}

calib::CampaignOptions options(const fs::path& dir) {
  calib::CampaignOptions o;
  o.outDir = dir;
  o.storePath = dir / "runs.sqlite";
  o.dataDir = fs::path(SEEDLAB_SOURCE_DIR) / "data";
  o.codeVersion = "test";
  return o;
}

fs::path scratch(const std::string& name) {
  auto d = fs::temp_directory_path() / ("seedlab-campaign-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("a factorial campaign of real rig runs fits the response the rig gives", "[calib][campaign]") {
  auto dir = scratch("fit");
  auto r = calib::runCampaign(dropPlan(), options(dir));
  REQUIRE(r);
  CHECK(r->ran == 6);
  CHECK(r->failed == 0);
  REQUIRE(r->analysis);
  // The rig returns the restitution it is given (physics.md 1.2): the fit's A coefficient is
  // the half range of e (0.2) and the drop height has no effect.
  const auto& coef = r->analysis->coefficients;
  auto find = [&](const std::string& t) {
    for (const auto& c : coef)
      if (c.term == t) return c.estimate;
    return std::nan("");
  };
  CHECK(find("A") == Approx(0.2).margin(0.01));
  CHECK(std::abs(find("B")) < 0.005);
  CHECK(fs::exists(dir / "report.md"));
  CHECK(fs::exists(dir / "results.csv"));
  // A second invocation reuses everything.
  auto again = calib::runCampaign(dropPlan(), options(dir));
  REQUIRE(again);
  CHECK(again->ran == 0);
  CHECK(again->reused == 6);
  // Another build reuses nothing: the point key holds the settings, not the code.
  auto other = options(dir);
  other.codeVersion = "another build";
  auto rebuilt = calib::runCampaign(dropPlan(), other);
  REQUIRE(rebuilt);
  CHECK(rebuilt->reused == 0);
  CHECK(rebuilt->ran == 6);
  // Each run's folder is named by its full point key (design point, replicate, settings hash)
  // and its build, so the first build's runs are still there beside the second's.
  std::set<std::string> folders;
  for (const auto& e : fs::directory_iterator(dir / "runs")) {
    CHECK(fs::exists(e.path() / "result.json"));
    folders.insert(e.path().filename().string());
  }
  CHECK(folders.size() == 12);
  for (const auto& p : rebuilt->points) {
    int withKey = 0;
    for (const auto& f : folders) withKey += f.rfind(p.pointKey + "-b", 0) == 0;
    CHECK(withKey == 2);
  }
}

TEST_CASE("seed_per_point gives every design run its own random seed; the default repeats one", "[calib][campaign]") {
  // The seeds the runs were resolved with, read back from their result.json files.
  auto seedsOf = [](const fs::path& dir) {
    std::multiset<long long> seeds;
    for (const auto& e : fs::recursive_directory_iterator(dir / "runs"))
      if (e.path().filename() == "result.json") {
        std::ifstream f(e.path());
        seeds.insert(nlohmann::json::parse(f)["params"]["run.random_seed"].get<long long>());
      }
    return seeds;
  };
  auto plan = dropPlan();
  plan.name = "test-seed-fixed";
  auto fixedDir = scratch("seed-fixed");
  REQUIRE(calib::runCampaign(plan, options(fixedDir)));
  const auto fixedSeeds = seedsOf(fixedDir);
  REQUIRE(fixedSeeds.size() == 6);
  CHECK(fixedSeeds.count(1) == 6);  // 4 corners + 2 centre points, all seed 1

  plan.name = "test-seed-per-point";
  plan.seedPerPoint = true;
  auto perDir = scratch("seed-per-point");
  REQUIRE(calib::runCampaign(plan, options(perDir)));
  const auto perSeeds = seedsOf(perDir);
  REQUIRE(perSeeds.size() == 6);
  CHECK(std::set<long long>(perSeeds.begin(), perSeeds.end()).size() == 6);
  CHECK(*perSeeds.begin() == 1);
  CHECK(*perSeeds.rbegin() == 6);

  auto parsed = calib::planFromJson({{"name", "x"}, {"rig", "sphere_drop"}, {"seed_per_point", "yes"}}, "plan.toml");
  REQUIRE_FALSE(parsed);
  CHECK(parsed.error().find("seed_per_point") != std::string::npos);
}

TEST_CASE("campaign plan: values of the wrong type or range are refused, naming the file and the key", "[calib]") {
  using nlohmann::json;
  const json factor = json::array({{{"key", "interaction.sphere-plate.restitution"}, {"low", 0.2}, {"high", 0.6}}});
  auto refused = [&](json doc, const std::string& key) {
    doc["name"] = "x";
    doc["rig"] = "sphere_drop";
    if (!doc.contains("factor")) doc["factor"] = factor;
    const auto p = calib::planFromJson(doc, "bad_plan.toml");
    INFO(doc.dump());
    REQUIRE_FALSE(p);
    INFO(p.error());
    CHECK(p.error().find("bad_plan.toml") != std::string::npos);
    CHECK(p.error().find(key) != std::string::npos);
  };
  refused({{"design", "path"}, {"path", json::array({json::array({"a"})})}}, "path");
  refused({{"design", "path"}, {"path", json::array({json::array({0.1, 0.2})})}}, "path");  // 2 values, 1 factor
  refused({{"design", "path"}, {"path", 3}}, "path");
  refused({{"design", "fractional"}, {"generators", json::array({3})}}, "generators");
  refused({{"design", "fractional"}, {"generators", "E=ABC"}}, "generators");
  refused({{"lab_mean", 0.3}, {"lab_band", -1.0}}, "lab_band");
  refused({{"lab_band", 0.1}}, "lab_band");  // a band without a lab value
  refused({{"set", json::array({1, 2})}}, "set");
  refused({{"factor", json::array({{{"key", "drop.height_m"}, {"name", 5}, {"low", 0.1}, {"high", 0.2}}})}}, "name");
  refused({{"factor", json::array({{{"key", "drop.height_m"}, {"levels", 0.1}}})}}, "levels");
  // Errors found when the plan is run name the file too.
  auto plan = calib::planFromJson({{"name", "x"}, {"rig", "no_such_rig"}, {"factor", factor}}, "bad_plan.toml");
  REQUIRE(plan);
  const auto r = calib::runCampaign(*plan, calib::CampaignOptions{});
  REQUIRE_FALSE(r);
  CHECK(r.error().find("bad_plan.toml") != std::string::npos);
  CHECK(r.error().find("sphere_drop") != std::string::npos);  // the rigs it could be
}
