// Piling box: the angle of repose read from the front photograph agrees with the same fit on
// the seed spheres' positions (issue 6 acceptance: within 1 degree), and replicates with
// different random seeds give a reported SD. A small case: ~200 spheres on a plane bed.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "rigs/piling_box.hpp"
#include "rigs/rig_common.hpp"
#include "rig_test_helpers.hpp"

using namespace dem;
using namespace dem::rigs;

namespace {

std::filesystem::path tempDir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("seedlab-piling-" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("piling box: photograph angle agrees with the particle angle within 1 degree", "[rig][piling]") {
  PilingBox rig;
  auto o = test::pilingSmallCase();
  o["run.reps"] = 2;
  auto params = resolveParams(rig.schema(), o, "test");
  REQUIRE(params);
  auto progress = Progress::silent();
  auto dir = tempDir("accept");
  RunContext ctx{*params, dir, SEEDLAB_SOURCE_DIR "/data", &progress, nullptr};
  const auto t0 = std::chrono::steady_clock::now();
  auto r = rig.run(ctx);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO((r ? std::string("ok") : r.error()));
  REQUIRE(r);
  REQUIRE(r->instrument.values.size() == 2);
  REQUIRE(r->truth.values.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    INFO("replicate " << i << ": image " << r->instrument.values[i] << " deg, particles " << r->truth.values[i]
                      << " deg, wall " << wall << " s");
    CHECK(std::abs(r->instrument.values[i] - r->truth.values[i]) <= 1.0);
    // A heap, not a flat layer and not a column: the angle lies between the extremes.
    CHECK(r->truth.values[i] > 5.0);
    CHECK(r->truth.values[i] < 70.0);
  }
  // Different random seeds give different heaps: the SD is reported and is not zero.
  CHECK(r->instrument.sd() > 0.0);
  CHECK(r->quantity == "angle_of_repose");
  CHECK(r->unit == "deg");
  for (const auto& f : {"heap_profile.csv", "piling_replicates.csv", "heap_photo_r0.png", "heap_photo_r1.png"})
    CHECK(std::filesystem::exists(dir / f));
  CHECK(r->extra["replicates"][0]["random_seed"] != r->extra["replicates"][1]["random_seed"]);
}

TEST_CASE("piling box refuses what it cannot run, naming the setting", "[rig][piling]") {
  PilingBox rig;
  auto progress = Progress::silent();
  auto dir = tempDir("errors");
  {
    auto o = test::pilingSmallCase();
    o["run.bed"] = "live";
    auto params = resolveParams(rig.schema(), o, "test");
    REQUIRE(params);
    RunContext ctx{*params, dir, SEEDLAB_SOURCE_DIR "/data", &progress, nullptr};
    auto r = rig.run(ctx);
    REQUIRE_FALSE(r);
    CHECK(r.error().find("run.bed") != std::string::npos);
  }
  {
    auto o = test::pilingSmallCase();
    o["piling.charge_length_m"] = 0.13;
    auto params = resolveParams(rig.schema(), o, "test");
    REQUIRE(params);
    RunContext ctx{*params, dir, SEEDLAB_SOURCE_DIR "/data", &progress, nullptr};
    auto r = rig.run(ctx);
    REQUIRE_FALSE(r);
    CHECK(r.error().find("piling.charge_length_m") != std::string::npos);
  }
  {
    auto o = test::pilingSmallCase();
    o["piling.seed_count"] = 100000;
    auto params = resolveParams(rig.schema(), o, "test");
    REQUIRE(params);
    RunContext ctx{*params, dir, SEEDLAB_SOURCE_DIR "/data", &progress, nullptr};
    auto r = rig.run(ctx);
    REQUIRE_FALSE(r);
    CHECK(r.error().find("piling.seed_count") != std::string::npos);
  }
}

TEST_CASE("piling box quick preset (soybean, frozen bed): photograph and particles agree", "[.slow][piling_quick]") {
  PilingBox rig;
  auto params = resolveParams(rig.schema(),
                              {{"data.materials", SEEDLAB_SOURCE_DIR "/data/paper/materials.json"},
                               {"video.enabled", false},
                               {"run.threads", 2}},
                              "test");
  REQUIRE(params);
  auto progress = Progress(stderr, false);
  auto dir = tempDir("quick");
  RunContext ctx{*params, dir, SEEDLAB_SOURCE_DIR "/data", &progress, nullptr};
  const auto t0 = std::chrono::steady_clock::now();
  auto r = rig.run(ctx);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO((r ? std::string("ok") : r.error()));
  REQUIRE(r);
  WARN("quick preset: image " << r->instrument.values[0] << " deg, particles " << r->truth.values[0] << " deg, "
                              << r->extra["replicates"][0]["seeds"] << " seeds, wall " << wall << " s");
  CHECK(std::abs(r->instrument.values[0] - r->truth.values[0]) <= 1.0);
}

TEST_CASE("A frozen bed longer than one tile is copies of one settled tile, without overlaps at the seams", "[rig][piling][bed]") {
  auto db = particles::MaterialDb::load(SEEDLAB_SOURCE_DIR "/data/paper/materials.json");
  REQUIRE(db.has_value());
  const Material soil = *db->material("soil");
  const InteractionParams soilSoil = *db->interaction("soil", "soil");
  // 0.62 m long: three tiles of 0.2067 m (cBedTileMax = 0.3 m); 12 mm deep, one layer.
  const double length = 0.62, depth = 0.012;
  auto bed = prepareFrozenBed(Vec3(0, 0, 0), Vec3(length, depth, 0), soil, soilSoil, 1, 3, 1);
  REQUIRE(bed.has_value());
  REQUIRE(bed->tiles == 3);
  const double tile = length / 3.0;
  const std::size_t perTile = bed->centres.size() / 3;
  REQUIRE(bed->centres.size() == 3 * perTile);
  REQUIRE(perTile > 300);  // 2.4-3 mm soil over 207 x 12 mm
  for (std::size_t i = 0; i < perTile; ++i) {
    // Copy k is tile 0 shifted by k tile lengths along x.
    for (std::size_t k = 1; k < 3; ++k) {
      const Vec3 d = bed->centres[k * perTile + i] - bed->centres[i];
      REQUIRE(d.x() == Approx(static_cast<double>(k) * tile).margin(1e-12));
      REQUIRE(d.y() == 0.0);
      REQUIRE(d.z() == 0.0);
    }
  }
  // Every sphere lies on the footprint and above the floor (the settling walls held it).
  double worst = 0.0;
  for (std::size_t i = 0; i < bed->centres.size(); ++i) {
    const Vec3& c = bed->centres[i];
    const double r = bed->radii[i];
    REQUIRE(c.x() - r > -0.05 * r);
    REQUIRE(c.x() + r < length + 0.05 * r);
    REQUIRE(c.z() - r > -0.05 * r);
    // Across a seam, spheres of neighbouring copies may touch but not overlap more than the
    // settled contacts inside a tile do.
    for (std::size_t j = i + 1; j < bed->centres.size(); ++j) {
      if (std::abs(bed->centres[j].x() - c.x()) > 7e-3 || i / perTile == j / perTile) continue;
      const double overlap = r + bed->radii[j] - (bed->centres[j] - c).norm();
      worst = std::max(worst, overlap / std::min(r, bed->radii[j]));
    }
  }
  CHECK(worst < 0.05);
  // The surface is that of the tile: one layer of 2.4-3 mm particles, about 3 mm high.
  CHECK(bed->surfaceZ > 2.0e-3);
  CHECK(bed->surfaceZ < 4.5e-3);
}


TEST_CASE("piling box: an interrupted run goes on from its kept replicate and its checkpoint, to the same bits",
          "[rig][piling]") {
  PilingBox rig;
  auto o = test::pilingSmallCase();
  o["run.reps"] = 2;
  o["piling.max_time_s"] = 0.8;          // the heap need not come to rest for the bits to be compared
  o["piling.checkpoint_wall_s"] = 0.0;   // a checkpoint at every check of the heap
  auto params = resolveParams(rig.schema(), o, "test");
  REQUIRE(params);
  auto silent = Progress::silent();
  const auto whole = tempDir("resume-whole"), cut = tempDir("resume-cut");
  const RunOutcome a = test::executeInto("piling_box", whole, *params, &silent);
  INFO(a.message);
  REQUIRE(a.status == store::RunStatus::Done);
  CHECK_FALSE(std::filesystem::exists(whole / ".resume"));

  // Stopped (as by Ctrl-C) once the first replicate is kept and the second has a checkpoint
  // taken after its plate began to lift (the plate's motion is not in the engine's checkpoint:
  // the rig sets it again).
  const auto state = cut / ".resume" / "piling_box-rep1-state.json";
  auto lifted = [&] {
    std::ifstream in(state);
    const auto j = nlohmann::json::parse(in, nullptr, false);
    return !j.is_discarded() && j.contains("lift_at") && j["lift_at"].is_number() && j["lift_at"].get<double>() >= 0.0;
  };
  std::atomic<bool> stop{false};
  std::thread watcher([&] {
    for (int i = 0; i < 300000 && !lifted(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stop = true;
  });
  const RunOutcome b1 = test::executeInto("piling_box", cut, *params, &silent, &stop);
  watcher.join();
  REQUIRE(b1.status == store::RunStatus::Interrupted);
  REQUIRE(std::filesystem::exists(cut / ".resume" / "piling_box-rep0.json"));
  REQUIRE(std::filesystem::exists(state));

  // Started again: what it says it took, and every reading the uninterrupted run's to the bit.
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* log = open_memstream(&text, &size);
  REQUIRE(log);
  Progress told(log, false);
  const RunOutcome b2 = test::executeInto("piling_box", cut, *params, &told);
  std::fclose(log);
  const std::string said(text, size);
  std::free(text);
  INFO(said);
  REQUIRE(b2.status == store::RunStatus::Done);
  CHECK_THAT(said, Catch::Contains("rep 1/2: kept from the interrupted run"));
  CHECK_THAT(said, Catch::Contains("rep 2/2: going on from the checkpoint"));
  REQUIRE(a.result);
  REQUIRE(b2.result);
  CHECK(b2.result->instrument.values == a.result->instrument.values);
  CHECK(b2.result->truth.values == a.result->truth.values);
  CHECK(b2.result->extra.at("replicates") == a.result->extra.at("replicates"));
  CHECK(b2.result->files == a.result->files);
  for (const auto& f : {"heap_profile.csv", "piling_replicates.csv"}) {
    std::ifstream x(whole / f), y(cut / f);
    const std::string sx((std::istreambuf_iterator<char>(x)), {}), sy((std::istreambuf_iterator<char>(y)), {});
    CHECK(sx == sy);
  }
  CHECK_FALSE(std::filesystem::exists(cut / ".resume"));
}
