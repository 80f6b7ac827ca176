#include "cli/commands.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cli/config_loader.hpp"
#include "cli/paths.hpp"
#include "liggghts/rigs.hpp"
#include "rigs/rig.hpp"
#include "rigs/run_pipeline.hpp"
#include "store/run_store.hpp"

namespace dem::cli {

namespace fs = std::filesystem;

namespace {

int gExitCode = cExitOk;

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "seedlab: error: %s\n", message.c_str());
  return code;
}

std::string rigNames() {
  std::vector<std::string> names;
  for (const auto& r : rigs::rigRegistry()) names.push_back(r.name);
  return fmt::format("{}", fmt::join(names, ", "));
}

// ---------------------------------------------------------------------------------- run
struct RunOptions {
  std::string rig;
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  std::string seedKind;
  std::optional<long long> reps;  ///< unset: the config's value
  std::string preset;
  std::string bed;
  std::optional<long long> randomSeed;
  std::optional<long long> threads;
  bool video = false, noVideo = false;
  std::string store;
  std::string engine = "seedlab";          // seedlab (ours) or liggghts
  liggghts::LaunchOptions liggghts;        // --np, --mpi-args, --hostfile, --allow-approx
};

/// Resolves data.materials (empty = the paper's Table 6) and checks that the file exists.
std::expected<void, std::string> resolveDataFiles(rigs::ParamSet& params) {
  if (!params.has("data.materials")) return {};
  std::string p = params.text("data.materials");
  if (p.empty()) p = (dataDir() / "paper" / "materials.json").string();
  if (!fs::exists(p))
    return std::unexpected(fmt::format("data.materials: file '{}' does not exist (give an existing materials JSON file)", p));
  params.set("data.materials", fs::absolute(p).string());
  return {};
}

int runCommand(const RunOptions& o) {
  const rigs::RigInfo* info = rigs::findRig(o.rig);
  if (!info)
    return fail(cExitUsage, fmt::format("unknown rig '{}'; available rigs: {} (see 'seedlab rigs')", o.rig, rigNames()));
  auto rig = info->make();
  std::unique_ptr<rigs::Rig> engineRig;  // the rig on another engine (null = ours)
  if (o.engine == "liggghts") {
    auto r = liggghts::makeLiggghtsRig(o.rig, o.liggghts);
    if (!r) return fail(cExitUsage, r.error());
    engineRig = std::move(*r);
  } else if (o.engine != "seedlab") {
    return fail(cExitUsage, fmt::format("--engine '{}': expected seedlab or liggghts", o.engine));
  }
  auto schema = engineRig ? engineRig->schema() : rig->schema();

  nlohmann::json shortcuts = nlohmann::json::object();
  if (!o.seedKind.empty()) shortcuts["run.seed_kind"] = o.seedKind;
  if (o.reps) shortcuts["run.reps"] = *o.reps;  // checked against the schema's range below
  if (!o.preset.empty()) shortcuts["run.preset"] = o.preset;
  if (!o.bed.empty()) shortcuts["run.bed"] = o.bed;
  if (o.randomSeed) shortcuts["run.random_seed"] = *o.randomSeed;
  if (o.threads) shortcuts["run.threads"] = *o.threads;
  if (o.video) shortcuts["video.enabled"] = true;
  if (o.noVideo) shortcuts["video.enabled"] = false;

  auto params = loadConfig(schema, o.config, o.sets, shortcuts);
  if (!params) return fail(cExitUsage, params.error());
  if (auto r = resolveDataFiles(*params); !r) return fail(cExitUsage, r.error());

  auto storePath = o.store.empty() ? defaultStorePath() : fs::path(o.store);
  auto store = store::RunStore::open(storePath.string());
  if (!store) return fail(cExitFailed, store.error());
  (void)store->reapDead();

  fs::path outDir = o.out.empty() ? fs::path("runs") / fmt::format("{}-{}", o.rig, store::utcNow()) : fs::path(o.out);
  rigs::Progress progress(stderr, ::isatty(::fileno(stderr)) != 0);
  installSignalHandlers();
  rigs::RunRequest req{.rigName = o.rig,
                       .params = *params,
                       .outDir = outDir,
                       .dataDir = dataDir(),
                       .store = &*store,
                       .campaign = {},
                       .pointKey = {},
                       .codeVersion = versionString(),
                       .extraFiles = {{"config.toml", toToml(*params)}},
                       .progress = &progress,
                       .stop = &stopFlag()};
  auto outcome = rigs::executeRun(req, std::move(engineRig));
  switch (outcome.status) {
    case store::RunStatus::Done: {
      const auto& r = *outcome.result;
      std::printf("%s: %s = %.4g +/- %.2g %s (instrument, n = %zu); truth %.4g +/- %.2g\n", o.rig.c_str(),
                  r.quantity.c_str(), r.instrument.mean(), r.instrument.sd(), r.unit == "1" ? "" : r.unit.c_str(),
                  r.instrument.values.size(), r.truth.mean(), r.truth.sd());
      std::printf("run %lld done; files in %s\n", static_cast<long long>(outcome.runId), outDir.string().c_str());
      if (!outcome.archived.empty())
        std::printf("the finished run that was in %s is now in %s\n", outDir.string().c_str(), outcome.archived.string().c_str());
      return cExitOk;
    }
    case store::RunStatus::Interrupted:
      // The pipeline's message says whether finished sub-runs were kept to go on from.
      std::fprintf(stderr, "seedlab: run %lld interrupted; no result was written to %s (%s)\n",
                   static_cast<long long>(outcome.runId), outDir.string().c_str(), outcome.message.c_str());
      return cExitInterrupted;
    default:
      if (outcome.refused)  // a usage error: the settings, not the run
        return fail(cExitUsage, fmt::format("rig '{}' refuses the settings ({}): {}", o.rig,
                                            o.config.empty() ? "defaults and --set" : o.config + ", --set", outcome.message));
      return fail(cExitFailed, fmt::format("rig '{}' failed: {}", o.rig, outcome.message));
  }
}

// ---------------------------------------------------------------------------------- runs
struct RunsOptions {
  std::string rig, status, campaign, store;
  long long limit = 20;
  bool json = false;
};

int runsCommand(const RunsOptions& o) {
  auto storePath = o.store.empty() ? defaultStorePath() : fs::path(o.store);
  if (!fs::exists(storePath)) {
    std::printf("no runs recorded yet (store %s does not exist)\n", storePath.string().c_str());
    return cExitOk;
  }
  auto store = store::RunStore::open(storePath.string());
  if (!store) return fail(cExitFailed, store.error());
  store::RunFilter filter{.rig = o.rig, .status = std::nullopt, .campaign = o.campaign, .pointKey = {}, .limit = o.limit};
  if (!o.status.empty()) {
    filter.status = store::parseRunStatus(o.status);
    if (!filter.status)
      return fail(cExitUsage, fmt::format("--status '{}': expected one of running, done, failed, interrupted", o.status));
  }
  auto runs = store->list(filter);
  if (!runs) return fail(cExitFailed, runs.error());
  if (o.json) {
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& r : *runs)
      arr.push_back({{"id", r.id}, {"rig", r.rig}, {"status", store::toString(r.effectiveStatus())},
                     {"stored_status", store::toString(r.status)}, {"process_alive", r.processAlive},
                     {"seed", r.seed}, {"code_version", r.codeVersion}, {"started_at", r.startedAt},
                     {"ended_at", r.endedAt}, {"measured", r.measured}, {"files", r.files}, {"out_dir", r.outDir},
                     {"campaign", r.campaign}, {"point_key", r.pointKey}, {"message", r.message},
                     {"params", r.params}});
    std::cout << arr.dump(2) << "\n";
    return cExitOk;
  }
  std::printf("%-6s %-16s %-28s %-24s %-30s %s\n", "id", "rig", "status", "started (UTC)", "measured", "output");
  for (const auto& r : *runs) {
    std::string status = store::toString(r.status);
    if (r.status == store::RunStatus::Running)
      status = r.processAlive ? "running" : fmt::format("interrupted (pid {} gone)", r.pid);
    std::string measured = "-";
    if (r.measured.is_object() && r.measured.contains("instrument_mean") && r.measured["instrument_mean"].is_number())
      measured = fmt::format("{} = {:.4g}", r.measured.value("quantity", "?"), r.measured["instrument_mean"].get<double>());
    std::printf("%-6lld %-16s %-28s %-24s %-30s %s\n", static_cast<long long>(r.id), r.rig.c_str(), status.c_str(),
                r.startedAt.c_str(), measured.c_str(), r.outDir.c_str());
  }
  return cExitOk;
}

}  // namespace

int commandExitCode() { return gExitCode; }
void setExitCode(int code) { gExitCode = code; }

void registerCommands(CLI::App& app) {
  // rigs
  auto* rigsCmd = app.add_subcommand("rigs", "List the rigs (virtual apparatus), one per line");
  rigsCmd->callback([] {
    for (const auto& r : rigs::rigRegistry()) std::printf("%-16s %s\n", r.name.c_str(), r.description.c_str());
    setExitCode(cExitOk);
  });

  // run
  auto ro = std::make_shared<RunOptions>();
  auto* run = app.add_subcommand("run", "Run one rig and record it in the run store");
  run->add_option("rig", ro->rig, "rig name (see 'seedlab rigs')")->required();
  run->add_option("--config", ro->config, "TOML file of settings (checked against the rig's schema)");
  run->add_option("--set", ro->sets, "override one setting: --set key=value (repeatable)")->take_all();
  run->add_option("--out", ro->out, "output folder (default runs/RIG-TIME)");
  run->add_option("--seed", ro->seedKind, "particle: soybean, red_bean, kidney_bean or sphere (= run.seed_kind)");
  run->add_option("--reps", ro->reps, "number of replicates (= run.reps)");
  run->add_option("--preset", ro->preset, "quick or paper (= run.preset)");
  run->add_option("--bed", ro->bed, "plane, frozen or live (= run.bed)");
  run->add_option("--random-seed", ro->randomSeed, "random seed (= run.random_seed)");
  run->add_option("--threads", ro->threads, "OpenMP threads, 0 = all cores (= run.threads)");
  run->add_flag("--video", ro->video, "write an MP4 (= video.enabled=true)");
  run->add_flag("--no-video", ro->noVideo, "skip the MP4 (= video.enabled=false)");
  run->add_option("--store", ro->store, "run store database (default $SEEDLAB_STORE or ~/.local/share/seedlab/runs.sqlite)");
  run->add_option("--engine", ro->engine, "DEM engine: seedlab (ours, default) or liggghts (LIGGGHTS 3.8 via mpirun)");
  run->add_option("--np", ro->liggghts.np, "MPI ranks of --engine liggghts (mpirun -np)");
  run->add_option("--mpi-args", ro->liggghts.mpiArgs, "extra mpirun arguments of --engine liggghts, e.g. \"--oversubscribe\"");
  run->add_option("--hostfile", ro->liggghts.hostfile, "mpirun hostfile of --engine liggghts");
  run->add_flag("--allow-approx", ro->liggghts.allowApprox,
                "--engine liggghts: map JKR onto sjkr (stated equivalence) instead of refusing; marks the result approximate");
  run->callback([ro] { setExitCode(runCommand(*ro)); });

  // runs
  auto rs = std::make_shared<RunsOptions>();
  auto* runs = app.add_subcommand("runs", "List and filter the recorded runs");
  runs->add_option("--rig", rs->rig, "only this rig");
  runs->add_option("--status", rs->status, "only runs with this status: running, done, failed, interrupted");
  runs->add_option("--campaign", rs->campaign, "only runs of this campaign");
  runs->add_option("--limit", rs->limit, "at most this many, newest first (0 = all)");
  runs->add_flag("--json", rs->json, "print JSON instead of a table");
  runs->add_option("--store", rs->store, "run store database");
  runs->callback([rs] { setExitCode(runsCommand(*rs)); });

  registerExtraCommands(app);
  registerRigCommands(app);
  registerGalleryCommand(app);
  registerVerifyCommand(app);
  registerGapCommand(app);
}

}  // namespace dem::cli
