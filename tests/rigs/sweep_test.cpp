// Sweep: three values of the sphere drop's restitution give three runs whose readings rise
// with e (e_read = sqrt(H2/H1) tracks the contact's e, a closed form), every run recorded
// under the sweep's campaign, and the plot is written.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "rigs/sweep.hpp"

using namespace dem;
using namespace dem::rigs;

TEST_CASE("sweep of sphere_drop over drop.restitution is monotone and plotted", "[rig][sweep]") {
  const auto* info = findRig("sphere_drop");
  REQUIRE(info);
  auto schema = info->make()->schema();
  auto params = resolveParams(schema, {{"video.enabled", false}, {"drop.height_m", 0.05}, {"run.reps", 1}}, "test");
  REQUIRE(params);
  auto dir = std::filesystem::temp_directory_path() / "seedlab-sweep-test";
  std::filesystem::remove_all(dir);
  SweepRequest req;
  req.rigName = "sphere_drop";
  req.base = *params;
  req.key = "drop.restitution";
  req.values = {0.3, 0.5, 0.7};
  req.outDir = dir;
  req.dataDir = SEEDLAB_SOURCE_DIR "/data";
  req.storePath = (dir / "runs.sqlite").string();
  req.campaign = "sweep-test";
  req.jobs = 2;
  std::filesystem::create_directories(dir);
  auto s = runSweep(req);
  INFO((s ? std::string() : s.error()));
  REQUIRE(s);
  REQUIRE(s->doneCount() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    // e read from the rebound height stays within 0.02 of the contact's e.
    CHECK(std::abs(s->points[i].result->instrument.mean() - req.values[i]) < 0.02);
    CHECK(s->points[i].runId > 0);
  }
  CHECK(s->points[0].result->instrument.mean() < s->points[1].result->instrument.mean());
  CHECK(s->points[1].result->instrument.mean() < s->points[2].result->instrument.mean());
  auto st = store::RunStore::open(req.storePath);
  REQUIRE(st);
  auto runs = st->list({.rig = "sphere_drop", .status = std::nullopt, .campaign = "sweep-test", .pointKey = {}, .limit = 100});
  REQUIRE(runs);
  CHECK(runs->size() == 3);

  auto plot = sweepPlot(*s, std::nullopt);
  REQUIRE(plot.savePng(dir / "sweep.png"));
  CHECK(std::filesystem::file_size(dir / "sweep.png") > 1000);
  auto csv = sweepCsv(*s);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 4);

  SECTION("a sweep into the same folder reuses the points it finished, with the same numbers") {
    req.values = {0.3, 0.5, 0.7, 0.9};
    auto again = runSweep(req);
    REQUIRE(again);
    REQUIRE(again->doneCount() == 4);
    for (std::size_t i = 0; i < 3; ++i) {
      CHECK(again->points[i].reused);
      CHECK(again->points[i].result->instrument.values == s->points[i].result->instrument.values);
      CHECK(again->points[i].result->truth.values == s->points[i].result->truth.values);
    }
    CHECK_FALSE(again->points[3].reused);
    auto all = st->list({.rig = "sphere_drop", .status = std::nullopt, .campaign = "sweep-test", .pointKey = {}, .limit = 100});
    REQUIRE(all);
    CHECK(all->size() == 4);  // one new run
  }
  SECTION("a sweep with other settings into that folder is refused, and the finished run is left as it was") {
    auto read = [&] {
      std::ifstream in(dir / "point-00" / "result.json");
      return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const std::string before = read();
    req.values = {0.4};
    auto other = runSweep(req);
    REQUIRE_FALSE(other);
    CHECK(other.error().find("point-00") != std::string::npos);
    CHECK(read() == before);
  }
  SECTION("points a stopped sweep never started read as not run") {
    std::atomic<bool> stop{true};
    req.stop = &stop;
    req.outDir = dir / "stopped";
    auto stopped = runSweep(req);
    REQUIRE(stopped);
    CHECK(stopped->doneCount() == 0);
    for (const auto& p : stopped->points) {
      CHECK(p.status == store::RunStatus::Interrupted);
      CHECK(p.message.find("not run") != std::string::npos);
    }
  }
}

TEST_CASE("a rig result reads back from its result.json", "[rig][sweep]") {
  RigResult r;
  r.rig = "sphere_drop";
  r.quantity = "restitution";
  r.unit = "1";
  r.instrument.values = {0.25, std::nan(""), 0.5};
  r.truth.values = {0.26, 0.27, 0.49};
  r.extra["k"] = 3;
  r.files = {"a.png"};
  const auto* info = findRig("sphere_drop");
  auto params = resolveParams(info->make()->schema(), {{"video.enabled", false}}, "test");
  REQUIRE(params);
  // Through text, as the file holds it.
  const auto back = RigResult::fromJson(nlohmann::json::parse(r.toJson(*params).dump(2)));
  REQUIRE(back);
  CHECK(back->rig == r.rig);
  CHECK(back->quantity == r.quantity);
  CHECK(back->unit == r.unit);
  REQUIRE(back->instrument.values.size() == 3);
  CHECK(back->instrument.values[0] == 0.25);
  CHECK(std::isnan(back->instrument.values[1]));  // NaN is written as null
  CHECK(back->truth.values == r.truth.values);
  CHECK(back->extra == r.extra);
  CHECK(back->files == r.files);
  auto broken = r.toJson(*params);
  broken.erase("truth");
  const auto bad = RigResult::fromJson(broken);
  REQUIRE_FALSE(bad);
  CHECK(bad.error().find("truth") != std::string::npos);
}

TEST_CASE("sweep refuses bad requests before running anything", "[rig][sweep]") {
  const auto* info = findRig("sphere_drop");
  auto params = resolveParams(info->make()->schema(), {{"video.enabled", false}}, "test");
  REQUIRE(params);
  SweepRequest req;
  req.rigName = "sphere_drop";
  req.base = *params;
  req.outDir = std::filesystem::temp_directory_path() / "seedlab-sweep-bad";
  req.key = "drop.restitutoin";
  req.values = {0.5};
  auto s = runSweep(req);
  REQUIRE_FALSE(s);
  CHECK(s.error().find("drop.restitution") != std::string::npos);  // the did-you-mean hint
  req.key = "drop.restitution";
  req.values = {1.5};
  s = runSweep(req);
  REQUIRE_FALSE(s);
  CHECK(s.error().find("drop.restitution") != std::string::npos);
  req.values = {};
  CHECK_FALSE(runSweep(req));
}

TEST_CASE("lab reference of a sweep follows the rig's unit", "[rig][sweep]") {
  const std::filesystem::path lab = SEEDLAB_SOURCE_DIR "/data/paper/lab_measurements.json";
  auto d = labReference(lab, "drop_tower", "soybean", "1", 0.1);
  REQUIRE(d);
  CHECK(d->mean == Approx(0.193));
  CHECK(d->band == Approx(0.0193));
  auto t = labReference(lab, "tilting_box", "red_bean", "deg", 0.1);
  REQUIRE(t);
  CHECK(t->mean == Approx(std::atan(0.518) * 180.0 / M_PI));
  auto tm = labReference(lab, "tilting_box", "red_bean", "1", 0.1);
  REQUIRE(tm);
  CHECK(tm->mean == Approx(0.518));
  auto r = labReference(lab, "ramp_45", "kidney_bean", "m", 0.1);
  REQUIRE(r);
  CHECK(r->mean == Approx(0.0131));
  CHECK_FALSE(labReference(lab, "sphere_drop", "sphere", "1", 0.1));
  CHECK_FALSE(labReference(lab, "drop_tower", "sphere", "1", 0.1));
}
