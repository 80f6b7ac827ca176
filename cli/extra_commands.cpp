// Subcommands built on the later libraries: doe (calib/), and the ones wired as their
// libraries land (materials, verify, bench).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bench/memory_bench.hpp"
#include "bench/render_bench.hpp"
#include "bench/scaling_bench.hpp"
#include "bench/settle_bench.hpp"
#include "calib/campaign.hpp"
#include "calib/design_table.hpp"
#include "calib/response_surface.hpp"
#include "cli/commands.hpp"
#include "cli/config_loader.hpp"
#include "cli/paths.hpp"
#include "particles/material_db.hpp"
#include "rigs/progress.hpp"
#include "rigs/rig.hpp"
#include "rigs/run_pipeline.hpp"

namespace dem::cli {

namespace {

struct DoeAnalyzeOptions {
  std::string file, model = "quadratic", response;
  std::vector<std::string> factors;
  double target = 0.0;
  bool hasTarget = false, minimise = false, sphere = false;
};

int doeAnalyze(const DoeAnalyzeOptions& o) {
  auto order = calib::parseModelOrder(o.model);
  if (!order) {
    std::fprintf(stderr, "seedlab: error: --model '%s': expected linear, 2fi or quadratic\n", o.model.c_str());
    return cExitUsage;
  }
  calib::AnalyzeOptions opt;
  opt.response = o.response;
  opt.model = *order;
  opt.factors = o.factors;
  if (o.hasTarget) opt.target = o.target;
  opt.minimise = o.minimise;
  opt.region = o.sphere ? calib::OptimisationRegion::Sphere : calib::OptimisationRegion::Cube;
  auto report = calib::analyzeDesignTable(o.file, opt);
  if (!report) {
    std::fprintf(stderr, "seedlab: error: %s\n", report.error().c_str());
    return cExitUsage;
  }
  std::fputs(report->c_str(), stdout);
  return cExitOk;
}

struct CalibrateOptions {
  std::string plan, out, store;
  long long jobs = -1;
};

int calibrate(const CalibrateOptions& o) {
  auto doc = loadTomlDocument(o.plan);
  if (!doc) {
    std::fprintf(stderr, "seedlab: error: %s\n", doc.error().c_str());
    return cExitUsage;
  }
  if (doc->contains("set")) (*doc)["set"] = flattenJson((*doc)["set"]);
  auto plan = calib::planFromJson(*doc, o.plan);
  if (!plan) {
    std::fprintf(stderr, "seedlab: error: %s\n", plan.error().c_str());
    return cExitUsage;
  }
  if (o.jobs >= 0) plan->jobs = static_cast<int>(o.jobs);
  rigs::Progress progress(stderr, ::isatty(::fileno(stderr)) != 0);
  installSignalHandlers();
  calib::CampaignOptions opt{.outDir = o.out.empty() ? std::filesystem::path("campaigns") / plan->name : std::filesystem::path(o.out),
                             .storePath = o.store.empty() ? defaultStorePath() : std::filesystem::path(o.store),
                             .dataDir = dataDir(),
                             .codeVersion = versionString(),
                             .progress = &progress,
                             .stop = &stopFlag()};
  auto result = calib::runCampaign(*plan, opt);
  if (!result) {
    std::fprintf(stderr, "seedlab: error: %s\n", result.error().c_str());
    return cExitUsage;
  }
  if (result->interrupted) {
    std::fprintf(stderr, "seedlab: campaign '%s' interrupted; run the same command again to finish it\n", plan->name.c_str());
    return cExitInterrupted;
  }
  std::printf("campaign %s: %d runs now, %d reused, %d failed in %.1f s; report %s\n", plan->name.c_str(), result->ran,
              result->reused, result->failed, result->wallSeconds, result->report.string().c_str());
  return result->failed > 0 ? cExitFailed : cExitOk;
}

/// Runs the drop tower (soybean, quick, video on) and prints the share of its wall time that
/// went to rendering and encoding.
int filmShare() {
  const rigs::RigInfo* info = rigs::findRig("drop_tower");
  if (!info) return cExitFailed;
  auto schema = info->make()->schema();
  nlohmann::json o = {{"run.seed_kind", "soybean"}, {"video.enabled", true},
                      {"data.materials", (dataDir() / "paper" / "materials.json").string()}};
  auto params = rigs::resolveParams(schema, o, "bench");
  if (!params) {
    std::fprintf(stderr, "seedlab: error: %s\n", params.error().c_str());
    return cExitFailed;
  }
  auto dir = std::filesystem::temp_directory_path() / fmt::format("seedlab-bench-film-{}", ::getpid());
  rigs::RunRequest req{.rigName = "drop_tower", .params = *params, .outDir = dir, .dataDir = dataDir(),
                       .store = nullptr, .campaign = {}, .pointKey = {}, .codeVersion = versionString(),
                       .extraFiles = {}, .progress = nullptr, .stop = nullptr};
  auto out = rigs::executeRun(req);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (out.status != store::RunStatus::Done) {
    std::fprintf(stderr, "seedlab: error: drop_tower: %s\n", out.message.c_str());
    return cExitFailed;
  }
  const auto& x = out.result->extra;
  double film = x.value("film_seconds", 0.0), wall = x.value("wall_seconds", 0.0);
  std::printf("drop_tower (soybean, quick, %lld video frames at %lldx%lld): filming %.2f s of %.2f s wall = %.0f %% of the run\n",
              x.value("video_frames", 0LL), params->integer("video.width"), params->integer("video.height"), film, wall,
              wall > 0 ? 100.0 * film / wall : 0.0);
  return cExitOk;
}

}  // namespace

void registerExtraCommands(CLI::App& app) {
  // materials
  auto matFile = std::make_shared<std::string>();
  auto* mat = app.add_subcommand("materials", "Print the resolved materials and interactions table (Table 6 by default)");
  mat->add_option("--file", *matFile, "materials JSON file (default data/paper/materials.json)");
  mat->callback([matFile] {
    std::string path = matFile->empty() ? (dataDir() / "paper" / "materials.json").string() : *matFile;
    auto db = particles::MaterialDb::load(path);
    if (!db) {
      std::fprintf(stderr, "seedlab: error: %s\n", db.error().c_str());
      setExitCode(cExitUsage);
      return;
    }
    db->addWallDefaults();
    std::fputs(db->formatTable().c_str(), stdout);
    setExitCode(cExitOk);
  });

  // bench
  auto* bench = app.add_subcommand("bench", "Benchmarks: engine throughput (settle), its scaling with size and threads (scaling), rendering (render), host memory (memory)");
  bench->require_subcommand(1);
  auto so = std::make_shared<bench::SettleBenchOptions>();
  auto* settle = bench->add_subcommand("settle", "Settle the peer lattice and time particle-steps/s, beside LIGGGHTS");
  settle->add_option("--lattice", so->lattice, "lattice_N*.xyz written by ../shared/bench/peers/gen_lattice.py")
      ->required()->check(CLI::ExistingFile);
  settle->add_option("--threads", so->threads, "OpenMP threads of our engine");
  settle->add_option("--steps", so->steps, "steps per timed block (0 = as the peer scripts)");
  settle->add_option("--blocks", so->blocks, "timed blocks (the median is reported)");
  settle->add_option("--settle-steps", so->settleSteps, "settling steps before timing");
  settle->add_option("--particle", so->particle, "sphere, clump9 (9-sphere clumps) or bonded (lattice neighbours bonded at t = 0)");
  settle->add_option("--order", so->order, "cells: sort the bodies into cells along the bed's axes (World::sortBodies) before settling; file: the lattice's order")
      ->check(CLI::IsMember({"cells", "file"}));
  settle->add_option("--peer-ranks", so->peerRanks, "MPI ranks for LIGGGHTS");
  settle->add_option("--repeat", so->repeats, "rounds of ours and LIGGGHTS, alternating; medians printed last")->check(CLI::Range(1, 20));
  auto noPeer = std::make_shared<bool>(false);
  settle->add_flag("--no-peer", *noPeer, "do not run LIGGGHTS beside ours");
  settle->callback([so, noPeer] {
    so->runPeer = !*noPeer;
    setExitCode(bench::runSettleBench(*so));
  });
  auto sc = std::make_shared<bench::ScalingBenchOptions>();
  auto* scaling = bench->add_subcommand("scaling", "Time settled beds of several sizes and thread counts in interleaved blocks: cost growth and speed-up");
  // The ranges are checked by runScalingBench, which names the option and its range.
  scaling->add_option("--lattice", sc->lattices, "lattice_N*.xyz files, smallest first (1-8; gen_lattice.py)")->required()->check(CLI::ExistingFile);
  scaling->add_option("--threads", sc->threads, "OpenMP thread counts, every bed run with each (1-256)");
  scaling->add_option("--rounds", sc->rounds, "rounds of one block per bed and thread count (1-50)");
  scaling->add_option("--block-particle-steps", sc->blockParticleSteps, "particle-steps per block, the same for every bed (1e4-1e10)");
  scaling->add_option("--settle-steps", sc->settleSteps, "settling steps before timing (0-1000000)");
  scaling->add_option("--particle", sc->particle, "sphere, clump9 or bonded, as bench settle");
  scaling->add_option("--order", sc->order, "cells or file, as bench settle")->check(CLI::IsMember({"cells", "file"}));
  scaling->add_option("--plot", sc->plot, "also write a PNG of every bed's cost, round by round");
  scaling->callback([sc] { setExitCode(bench::runScalingBench(*sc)); });
  auto ro = std::make_shared<bench::RenderBenchOptions>();
  auto* render = bench->add_subcommand("render", "Time rendering and H.264 encoding at 1280x720");
  render->add_option("--spheres", ro->sphereCounts, "sphere counts to time");
  render->add_option("--frames", ro->frames, "frames per count");
  render->add_option("--width", ro->width, "frame width");
  render->add_option("--height", ro->height, "frame height");
  auto noRig = std::make_shared<bool>(false);
  render->add_flag("--no-rig", *noRig, "skip the drop-tower run that measures the share of filming in a rig run");
  render->callback([ro, noRig] {
    int rc = bench::runRenderBench(*ro);
    if (rc == cExitOk && !*noRig) rc = filmShare();
    setExitCode(rc);
  });

  auto mo = std::make_shared<bench::MemoryBenchOptions>();
  auto* memory = bench->add_subcommand("memory", "Time one core's streaming bandwidth from cache-sized to memory-sized working sets");
  // The ranges are checked by runMemoryBench, which names the option and its range.
  memory->add_option("--sizes", mo->sizesMiB, "working sets (MiB, the three arrays together; 0.0625-16384)");
  memory->add_option("--repeats", mo->repeats, "timed rounds per size, the median printed (1-100)");
  memory->add_option("--threads", mo->threads, "OpenMP threads (1-256)");
  memory->callback([mo] { setExitCode(bench::runMemoryBench(*mo)); });

  auto co = std::make_shared<CalibrateOptions>();
  auto* cal = app.add_subcommand("calibrate", "Run (or resume) a calibration campaign from a PLAN.toml");
  cal->add_option("plan", co->plan, "campaign plan (TOML): rig, design, [[factor]] tables, [set] settings")
      ->required()->check(CLI::ExistingFile);
  cal->add_option("--out", co->out, "campaign folder (default campaigns/NAME)");
  cal->add_option("--store", co->store, "run store database");
  cal->add_option("--jobs", co->jobs, "concurrent rig runs (0 = all cores)");
  cal->callback([co] { setExitCode(calibrate(*co)); });

  auto* doe = app.add_subcommand("doe", "Design of experiments: analyse a design table");
  doe->require_subcommand(1);
  auto da = std::make_shared<DoeAnalyzeOptions>();
  auto* analyze = doe->add_subcommand("analyze", "Fit a response surface to a CSV design table and print the ANOVA");
  analyze->add_option("file", da->file, "CSV file: a header row, factor columns and the response column")
      ->required()->check(CLI::ExistingFile);
  analyze->add_option("--model", da->model, "linear, 2fi or quadratic (default quadratic)");
  analyze->add_option("--response", da->response, "response column")->required();
  analyze->add_option("--factors", da->factors, "factor columns (default: all other columns but a run column)");
  auto* t = analyze->add_option("--target", da->target, "also report the optimum for this target value");
  analyze->add_flag("--minimise", da->minimise, "also report the minimum");
  analyze->add_flag("--sphere", da->sphere, "optimise within the design's sphere instead of the cube");
  analyze->callback([da, t] {
    da->hasTarget = t->count() > 0;
    setExitCode(doeAnalyze(*da));
  });
}

}  // namespace dem::cli
