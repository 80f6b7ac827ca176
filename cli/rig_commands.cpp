// `seedlab sweep` and `seedlab demo` (registered by registerRigCommands).
//
// sweep: rigs::runSweep runs the points (parallel, each recorded in the run store under one
// campaign), then this file matches the table against the lab band (calib::matchSweep: calib
// depends on rigs, so the two meet here) and writes sweep.csv, sweep.png/.svg and sweep.md.
// demo: rigs::runDemo for one rig or for every rig with a script ("all").
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "calib/sweep_matching.hpp"
#include "cli/commands.hpp"
#include "cli/config_loader.hpp"
#include "cli/paths.hpp"
#include "rigs/demo.hpp"
#include "rigs/rig.hpp"
#include "rigs/sweep.hpp"
#include "store/atomic_file.hpp"
#include "store/run_store.hpp"

namespace dem::cli {

namespace fs = std::filesystem;

namespace {

int fail(int code, const std::string& message) {
  std::fprintf(stderr, "seedlab: error: %s\n", message.c_str());
  return code;
}

std::string rigNames() {
  std::vector<std::string> names;
  for (const auto& r : rigs::rigRegistry()) names.push_back(r.name);
  return fmt::format("{}", fmt::join(names, ", "));
}

/// data.materials: empty = the paper's Table 6; the file must exist.
std::expected<void, std::string> resolveMaterials(rigs::ParamSet& params) {
  if (!params.has("data.materials")) return {};
  std::string p = params.text("data.materials");
  if (p.empty()) p = (dataDir() / "paper" / "materials.json").string();
  if (!fs::exists(p))
    return std::unexpected(fmt::format("data.materials: file '{}' does not exist (give an existing materials JSON file)", p));
  params.set("data.materials", fs::absolute(p).string());
  return {};
}

/// "0.1,0.2,0.3" -> numbers; the error names the bad item.
std::expected<std::vector<double>, std::string> parseValues(const std::vector<std::string>& items) {
  std::vector<double> out;
  for (const auto& item : items) {
    std::stringstream ss(item);
    std::string tok;
    while (std::getline(ss, tok, ',')) {
      if (tok.empty()) continue;
      try {
        std::size_t used = 0;
        double v = std::stod(tok, &used);
        if (used != tok.size()) throw std::invalid_argument(tok);
        out.push_back(v);
      } catch (const std::exception&) {
        return std::unexpected(fmt::format("--values: '{}' is not a number (give numbers separated by commas)", tok));
      }
    }
  }
  if (out.empty()) return std::unexpected(std::string("--values: give at least one number, e.g. --values 0.1,0.2,0.3"));
  return out;
}

// -------------------------------------------------------------------------------- sweep
struct SweepOptions {
  std::string rig, param, config, seedKind, preset, bed, out, store, labFile;
  std::vector<std::string> values, sets;
  long long jobs = 2;
  std::optional<long long> reps, randomSeed;  ///< unset: the config's value
  double band = 0.10;
  bool video = false;
};

std::string markdownSummary(const rigs::SweepResult& s, const std::optional<rigs::LabReference>& lab,
                            const std::optional<calib::SweepMatch>& match, const std::string& seedKind, double band,
                            const fs::path& labFile) {
  std::string md = fmt::format("# Sweep of {} over {}\n\n", s.rig, s.key);
  md += fmt::format("Seed: {}. {} points, {} done, {:.1f} s wall-clock.\n\n", seedKind, s.points.size(), s.doneCount(),
                    s.wallSeconds);
  md += fmt::format("| {} | n | instrument mean | instrument SD | truth mean | inside lab band |\n|---|---|---|---|---|---|\n", s.key);
  for (std::size_t i = 0, k = 0; i < s.points.size(); ++i) {
    const auto& p = s.points[i];
    if (!p.result) {
      md += fmt::format("| {:g} | 0 | {} | | | |\n", p.value, store::toString(p.status));
      continue;
    }
    std::string inside = match ? (match->inside[k] ? "yes" : "no") : "-";
    md += fmt::format("| {:g} | {} | {:.4g} | {:.2g} | {:.4g} | {} |\n", p.value, p.result->instrument.values.size(),
                      p.result->instrument.mean(), p.result->instrument.sd(), p.result->truth.mean(), inside);
    ++k;
  }
  md += "\n";
  if (!lab) {
    md += fmt::format("No lab value for this rig and seed in {}: no matching.\n", labFile.string());
    return md;
  }
  md += fmt::format("Lab: {} = {:.4g} {} ({}); band +/- {:.0f} % of the lab mean = +/- {:.3g} (the paper states no SD; "
                    "the band is the setting --band).\n\n",
                    s.quantity, lab->mean, s.unit == "1" ? "" : s.unit, lab->source, 100 * band, lab->band);
  if (match) {
    if (match->matchingLevels.empty())
      md += "Matching level: none of the levels lies inside the lab band.\n";
    else
      md += fmt::format("Matching level(s) inside the band: {}.\n", fmt::join(match->matchingLevels, ", "));
    if (match->crossingLevel)
      md += fmt::format("The simulated curve crosses the lab mean at {} = {:.4g} (linear interpolation).\n", s.key,
                        *match->crossingLevel);
    else
      md += "The simulated curve does not cross the lab mean within the sweep.\n";
    if (match->closestIndex >= 0) md += fmt::format("Closest level: {:g}.\n", match->closestLevel);
  }
  return md;
}

int sweepCommand(const SweepOptions& o) {
  const rigs::RigInfo* info = rigs::findRig(o.rig);
  if (!info)
    return fail(cExitUsage, fmt::format("unknown rig '{}'; available rigs: {} (see 'seedlab rigs')", o.rig, rigNames()));
  auto values = parseValues(o.values);
  if (!values) return fail(cExitUsage, values.error());
  if (o.jobs < 1) return fail(cExitUsage, fmt::format("--jobs = {}: give at least 1", o.jobs));
  if (!(o.band >= 0.0 && o.band <= 1.0)) return fail(cExitUsage, fmt::format("--band = {}: give a fraction in [0, 1]", o.band));
  auto schema = info->make()->schema();
  nlohmann::json shortcuts = nlohmann::json::object();
  if (!o.seedKind.empty()) shortcuts["run.seed_kind"] = o.seedKind;
  if (o.reps) shortcuts["run.reps"] = *o.reps;  // checked against the schema's range below
  if (!o.preset.empty()) shortcuts["run.preset"] = o.preset;
  if (!o.bed.empty()) shortcuts["run.bed"] = o.bed;
  if (o.randomSeed) shortcuts["run.random_seed"] = *o.randomSeed;
  shortcuts["video.enabled"] = o.video;
  auto params = loadConfig(schema, o.config, o.sets, shortcuts);
  if (!params) return fail(cExitUsage, params.error());
  if (auto r = resolveMaterials(*params); !r) return fail(cExitUsage, r.error());

  auto storePath = o.store.empty() ? defaultStorePath() : fs::path(o.store);
  {
    auto st = store::RunStore::open(storePath.string());
    if (!st) return fail(cExitFailed, st.error());
    (void)st->reapDead();
  }
  // The lab file is read after the runs: check now that it is there and is JSON.
  fs::path labFile = o.labFile.empty() ? dataDir() / "paper" / "lab_measurements.json" : fs::path(o.labFile);
  {
    std::ifstream in(labFile);
    if (!in) return fail(cExitUsage, fmt::format("--lab {}: cannot open the file", labFile.string()));
    if (nlohmann::json::parse(in, nullptr, false).is_discarded())
      return fail(cExitUsage, fmt::format("--lab {}: not valid JSON", labFile.string()));
  }
  const std::string stamp = store::utcNow();
  fs::path outDir = o.out.empty() ? fs::path("runs") / fmt::format("sweep-{}-{}", o.rig, stamp) : fs::path(o.out);
  rigs::Progress progress(stderr, false);
  installSignalHandlers();
  rigs::SweepRequest req{.rigName = o.rig,
                         .base = *params,
                         .key = o.param,
                         .values = *values,
                         .outDir = outDir,
                         .dataDir = dataDir(),
                         .storePath = storePath.string(),
                         .campaign = fmt::format("sweep-{}-{}-{}", o.rig, o.param, stamp),
                         .codeVersion = versionString(),
                         .jobs = static_cast<int>(o.jobs),
                         .progress = &progress,
                         .stop = &stopFlag()};
  progress.note(fmt::format("sweep {} over {} = {} with {} job(s); campaign {}", o.rig, o.param, fmt::join(*values, ", "),
                            o.jobs, req.campaign));
  auto sweep = rigs::runSweep(req);
  if (!sweep) return fail(cExitUsage, sweep.error());
  if (stopFlag().load()) {
    std::fprintf(stderr, "seedlab: sweep interrupted; finished points are in %s\n", outDir.string().c_str());
  }

  const std::string seedKind = params->has("run.seed_kind") ? params->text("run.seed_kind") : "";
  auto lab = rigs::labReference(labFile, o.rig, seedKind, sweep->unit, o.band);
  std::optional<calib::SweepMatch> match;
  if (lab && sweep->doneCount() > 0) {
    std::vector<calib::SweepLevel> levels;
    for (const auto& p : sweep->points)
      if (p.result) levels.push_back({p.value, p.result->instrument.mean(), p.result->instrument.sd()});
    auto m = calib::matchSweep(levels, {lab->mean, lab->band});
    if (m) match = std::move(*m);
  }
  if (auto ok = store::writeFileAtomic(outDir / "sweep.csv", rigs::sweepCsv(*sweep)); !ok) return fail(cExitFailed, ok.error());
  if (sweep->doneCount() > 0) {
    auto plot = rigs::sweepPlot(*sweep, lab);
    if (auto ok = plot.savePng(outDir / "sweep.png"); !ok) return fail(cExitFailed, "sweep.png: " + ok.error());
    if (auto ok = plot.saveSvg(outDir / "sweep.svg"); !ok) return fail(cExitFailed, "sweep.svg: " + ok.error());
  }
  if (auto ok = store::writeFileAtomic(outDir / "sweep.md", markdownSummary(*sweep, lab, match, seedKind, o.band, labFile)); !ok)
    return fail(cExitFailed, ok.error());
  for (const auto& p : sweep->points) {
    if (p.result)
      std::printf("%s = %g: %s = %.4g +/- %.2g (truth %.4g), %s\n", o.param.c_str(), p.value,
                  p.result->quantity.c_str(), p.result->instrument.mean(), p.result->instrument.sd(), p.result->truth.mean(),
                  p.reused ? "reused from an earlier sweep into this folder" : fmt::format("run {}", p.runId).c_str());
    else
      std::printf("%s = %g: %s: %s\n", o.param.c_str(), p.value, store::toString(p.status), p.message.c_str());
  }
  if (match && match->crossingLevel) std::printf("crosses the lab mean at %s = %.4g\n", o.param.c_str(), *match->crossingLevel);
  std::printf("sweep: %zu/%zu points done in %.1f s; files in %s\n", sweep->doneCount(), sweep->points.size(),
              sweep->wallSeconds, outDir.string().c_str());
  if (stopFlag().load()) return cExitInterrupted;
  if (sweep->doneCount() == 0) return fail(cExitFailed, fmt::format("no point of the sweep finished (first: {})",
                                                                    sweep->points.front().message));
  return sweep->doneCount() == sweep->points.size() ? cExitOk : cExitFailed;
}

// --------------------------------------------------------------------------------- demo
struct DemoOptions {
  std::string rig, out, store;
  std::vector<std::string> sets;
  bool noStore = false;
};

int demoCommand(const DemoOptions& o) {
  std::vector<std::string> which;
  if (o.rig == "all") {
    which = rigs::demoRigs();
  } else {
    if (!rigs::findRig(o.rig))
      return fail(cExitUsage, fmt::format("unknown rig '{}'; available rigs: {} or all (see 'seedlab rigs')", o.rig, rigNames()));
    if (!rigs::demoScript(o.rig)) return fail(cExitUsage, fmt::format("rig '{}' has no demo", o.rig));
    which.push_back(o.rig);
  }
  nlohmann::json overrides = nlohmann::json::object();
  for (const auto& s : o.sets) {
    auto kv = parseOverride(s);
    if (!kv) return fail(cExitUsage, kv.error());
    overrides[kv->first] = kv->second;
  }
  std::optional<store::RunStore> st;
  if (!o.noStore) {
    auto storePath = o.store.empty() ? defaultStorePath() : fs::path(o.store);
    auto s = store::RunStore::open(storePath.string());
    if (!s) return fail(cExitFailed, s.error());
    (void)s->reapDead();
    st.emplace(std::move(*s));
  }
  rigs::Progress progress(stderr, ::isatty(::fileno(stderr)) != 0);
  installSignalHandlers();
  int code = cExitOk;
  for (const auto& rig : which) {
    fs::path outDir = o.out.empty() ? fs::path("demos") / rig : (which.size() > 1 ? fs::path(o.out) / rig : fs::path(o.out));
    rigs::DemoRequest req{.rigName = rig,
                          .outDir = outDir,
                          .dataDir = dataDir(),
                          .overrides = overrides,
                          .store = st ? &*st : nullptr,
                          .codeVersion = versionString(),
                          .cardSeconds = 3.0,
                          .resultSeconds = 4.0,
                          .progress = &progress,
                          .stop = &stopFlag()};
    auto d = rigs::runDemo(req);
    if (stopFlag().load()) return cExitInterrupted;
    if (!d) {
      code = fail(cExitFailed, fmt::format("demo {}: {}", rig, d.error()));
      continue;
    }
    std::printf("demo %s: %s (%lld frames, %lld of the rig's film) in %.1f s; %s = %.4g %s\n", rig.c_str(),
                d->video.string().c_str(), d->frames, d->rigFrames, d->wallSeconds, d->result.quantity.c_str(),
                d->result.instrument.mean(), d->result.unit == "1" ? "" : d->result.unit.c_str());
  }
  return code;
}

}  // namespace

void registerRigCommands(CLI::App& app) {
  auto so = std::make_shared<SweepOptions>();
  auto* sweep = app.add_subcommand("sweep", "Single-factor sweep of one setting, in parallel, plotted against the lab value");
  sweep->add_option("rig", so->rig, "rig name (see 'seedlab rigs')")->required();
  sweep->add_option("--param", so->param, "the setting to sweep, e.g. interaction.soybean-soil.restitution")->required();
  sweep->add_option("--values", so->values, "its values, comma-separated: --values 0.1,0.15,0.2")->required();
  sweep->add_option("--reps", so->reps, "replicates per value (= run.reps)");
  sweep->add_option("--seed", so->seedKind, "particle: soybean, red_bean, kidney_bean or sphere (= run.seed_kind)");
  sweep->add_option("--preset", so->preset, "quick or paper (= run.preset)");
  sweep->add_option("--bed", so->bed, "plane, frozen or live (= run.bed)");
  sweep->add_option("--random-seed", so->randomSeed, "random seed (= run.random_seed)");
  sweep->add_option("--config", so->config, "TOML file of settings (checked against the rig's schema)");
  sweep->add_option("--set", so->sets, "override one setting: --set key=value (repeatable)")->take_all();
  sweep->add_option("--out", so->out, "output folder (default runs/sweep-RIG-TIME)");
  sweep->add_option("--jobs", so->jobs, "concurrent runs, each single-threaded (default 2)");
  sweep->add_option("--band", so->band, "half-width of the lab band as a fraction of the lab mean (default 0.10)");
  sweep->add_option("--lab", so->labFile, "lab measurements JSON (default data/paper/lab_measurements.json)");
  sweep->add_flag("--video", so->video, "write an MP4 for every run (off by default)");
  sweep->add_option("--store", so->store, "run store database (default $SEEDLAB_STORE or ~/.local/share/seedlab/runs.sqlite)");
  sweep->callback([so] { setExitCode(sweepCommand(*so)); });

  auto dopt = std::make_shared<DemoOptions>();
  auto* demo = app.add_subcommand("demo", "Teaching video of a rig: title cards, the captioned run, the result");
  demo->add_option("rig", dopt->rig, "rig name (see 'seedlab rigs'), or all")->required();
  demo->add_option("--out", dopt->out, "output folder (default demos/RIG)");
  demo->add_option("--set", dopt->sets, "override one setting of the demo run: --set key=value (repeatable)")->take_all();
  demo->add_option("--store", dopt->store, "run store database (default $SEEDLAB_STORE or ~/.local/share/seedlab/runs.sqlite)");
  demo->add_flag("--no-store", dopt->noStore, "do not record the demo run");
  demo->callback([dopt] { setExitCode(demoCommand(*dopt)); });
}

}  // namespace dem::cli
