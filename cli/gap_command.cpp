// `seedlab gap`: the sim-to-real gap diagnosis on the real rigs (gap/README.md).
//   gap convert   the paper's lab means -> a lab data file
//   gap baseline  a naive or the paper's baseline model file (TOML of rig settings) for a lab file
//   gap diagnose  where / which / how far, with report.md, diagnosis.json and PNG plots
//   gap blindtest hidden effects drawn from the priors, synthetic labs from the rigs, blind diagnoses
// The diagnosis and blind test run the rigs in-process (gap/rig_simulator.hpp), quick preset.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/config_loader.hpp"
#include "cli/paths.hpp"
#include "gap/blind_test.hpp"
#include "gap/diagnose.hpp"
#include "gap/paper_baselines.hpp"
#include "gap/rig_simulator.hpp"
#include "media/plot.hpp"
#include "rigs/rig.hpp"

namespace dem::cli {

namespace {

namespace fs = std::filesystem;

int fail(int code, const std::string& msg) {
  std::fprintf(stderr, "seedlab gap: error: %s\n", msg.c_str());
  return code;
}

/// The rig runs of a diagnosis or a blind test are kept in OUT/rig_runs.json (every finished run,
/// rewritten after each simulator call), and Ctrl-C stops them: the same command started again
/// resumes from that file. Returns the file (empty without an output folder).
std::expected<fs::path, std::string> makeResumable(gap::RigSimulatorOptions& so, const std::string& out) {
  installSignalHandlers();
  so.stop = &stopFlag();
  so.codeVersion = versionString();
  if (out.empty()) return fs::path();
  if (fs::exists(out) && !fs::is_directory(out)) return std::unexpected(fmt::format("--out {}: is a file, not a folder", out));
  so.cacheFile = fs::path(out) / "rig_runs.json";  // the folder is made with the first finished run
  return so.cacheFile;
}

/// The exit of a diagnosis or blind test that failed: interrupted (the finished rig runs are in
/// the cache file) or an error.
int failRun(const std::string& error, const fs::path& cacheFile) {
  if (!stopFlag().load()) return fail(cExitFailed, error);
  std::fprintf(stderr, "seedlab gap: interrupted; %s\n",
               cacheFile.empty() ? "no output folder, so nothing is kept"
                                 : fmt::format("the finished rig runs are kept in {}: the same command resumes", cacheFile.string()).c_str());
  return cExitInterrupted;
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ','))
    if (!tok.empty()) out.push_back(tok);
  return out;
}

int defaultJobs() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

std::expected<gap::EffectCatalogue, std::string> catalogue(const std::string& path) {
  if (!path.empty()) return gap::loadEffectCatalogue(path);
  return gap::loadEffectCatalogue(gap::defaultEffectCataloguePath(dataDir().parent_path()));
}

/// Model file: TOML of rig settings ("{seed}" allowed in keys), plus an optional [effects] table
/// of switched-on effects: name = [parameter values].
std::expected<gap::Model, std::string> loadModel(const fs::path& path) {
  auto doc = loadTomlDocument(path);
  if (!doc) return std::unexpected(doc.error());
  gap::Model m;
  nlohmann::json rest = *doc;
  if (rest.contains("effects")) {
    for (const auto& [name, values] : rest["effects"].items()) {
      std::vector<double> v;
      if (!values.is_array()) return std::unexpected(fmt::format("{}: effects.{}: give a list of parameter values", path.string(), name));
      for (const auto& x : values) {
        if (!x.is_number()) return std::unexpected(fmt::format("{}: effects.{}: values must be numbers", path.string(), name));
        v.push_back(x.get<double>());
      }
      m.effects.emplace_back(name, v);
    }
    rest.erase("effects");
  }
  m.baseParams = flattenJson(rest);
  return m;
}

std::string modelToml(const gap::Model& m, const std::string& title) {
  std::string s = fmt::format("# {}\n# seedlab gap model: rig settings (seedlab run RIG --help); unset settings are Table 6.\n", title);
  if (m.baseParams.contains("per_seed"))
    for (const auto& [seed, kv] : m.baseParams["per_seed"].items()) {
      s += fmt::format("\n[interaction.{}-soil]\n", seed);
      for (const auto& [k, v] : kv.items()) {
        const std::string field = k.rfind("materials.seed_soil.", 0) == 0 ? k.substr(20) : k;
        s += fmt::format("{} = {:.6g}\n", field, v.get<double>());
      }
    }
  return s;
}

std::expected<void, std::string> writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  if (!out) return std::unexpected(p.string() + ": cannot write");
  out << text;
  if (!out) return std::unexpected(p.string() + ": write failed");
  return {};
}

/// PNG bar charts of the diagnosis' plot specs; returns the file names written.
std::vector<std::string> writePlots(const gap::DiagnosisResult& r, const fs::path& outDir) {
  std::vector<std::string> files;
  int i = 0;
  for (const auto& spec : r.plots) {
    ++i;
    if (spec.categories.empty()) continue;
    media::Plot p;
    p.title = spec.title;
    p.xLabel = spec.xLabel;
    p.yLabel = spec.yLabel;
    p.width = std::max(900, static_cast<int>(spec.categories.size()) * 90);
    p.height = 600;
    p.categories = spec.categories;
    for (const auto& [name, values] : spec.series) {
      if (name == "2.5 %" || name == "97.5 %") continue;
      std::vector<double> x(values.size()), y(values.size());
      for (std::size_t k = 0; k < values.size(); ++k) {
        x[k] = static_cast<double>(k);
        y[k] = std::isfinite(values[k]) ? values[k] : 0.0;
      }
      auto& s = p.add(name, x, y, media::SeriesKind::Bars);
      if (spec.title == "effect ranking" && spec.series.size() == 3) {
        // Error bars: the larger side of the bootstrap interval.
        for (std::size_t k = 0; k < values.size(); ++k)
          s.yError.push_back(std::max(std::abs(values[k] - spec.series[1].second[k]), std::abs(spec.series[2].second[k] - values[k])));
      }
    }
    const std::string name = fmt::format("plot_{}.png", i);
    if (auto ok = p.savePng(outDir / name); ok) files.push_back(name);
    else std::fprintf(stderr, "seedlab gap: warning: plot '%s': %s\n", spec.title.c_str(), ok.error().c_str());
  }
  return files;
}

struct DiagnoseOpts {
  std::string lab, model, out, effects, catalogueFile;
  int budget = 10, jobs = defaultJobs(), reps = 3, bootstrap = 200;
  std::uint64_t seed = 1;
  bool withPiling = false, withShear = false, noSurrogate = false, truth = false;
  std::string leaveOut;  ///< held-out rig of a leave-one-rig-out check (empty: a plain diagnosis)
  std::string predict;   ///< comma-separated rigs the lab data lack, predicted per seed of the data
};

/// The canonical quantity of each rig in `rigs` for every seed of the lab data (the shear box's
/// for the soil). A rig the lab data already measure is refused: its gap is diagnosed, not predicted.
std::expected<std::vector<gap::Quantity>, std::string> predictQuantities(const gap::LabDataSet& lab, const std::vector<std::string>& rigs) {
  std::vector<gap::Quantity> qs;
  for (const auto& rig : rigs) {
    if (!rigs::findRig(rig)) {
      std::string names;
      for (const auto& info : rigs::rigRegistry()) names += (names.empty() ? "" : ", ") + info.name;
      return std::unexpected(fmt::format("--predict: unknown rig '{}' (one of: {})", rig, names));
    }
    for (const auto& o : lab.obs)
      if (o.q.rig == rig)
        return std::unexpected(fmt::format("--predict {}: the lab data measure it ({}); it is diagnosed, not predicted", rig, o.q.key()));
    for (auto& q : gap::canonicalQuantities(lab, rig)) qs.push_back(std::move(q));
  }
  return qs;
}

/// The lab observations of the slow rigs are set aside unless asked for.
gap::LabDataSet selectObservations(const gap::LabDataSet& lab, bool withPiling, bool withShear, std::vector<std::string>& notes) {
  gap::LabDataSet out = lab;
  out.obs.clear();
  for (const auto& o : lab.obs) {
    if (o.q.rig == "piling_box" && !withPiling) {
      notes.push_back(fmt::format("{} left out (the piling box takes minutes per run; --with-piling to include it)", o.q.key()));
      continue;
    }
    if (o.q.rig == "direct_shear" && !withShear) {
      notes.push_back(fmt::format("{} left out (the direct shear box takes minutes per run and no effect of the catalogue "
                                  "touches it, so its gap is the same for every model; --with-shear to include it)",
                                  o.q.key()));
      continue;
    }
    out.obs.push_back(o);
  }
  return out;
}

/// Leave-one-rig-out (docs/gap.md, withheld check): diagnose without o.leaveOut, then predict
/// it with the selected model, the baseline as given and the baseline refitted on the rest.
int leaveOutCommand(const DiagnoseOpts& o, const gap::Simulator& sim, const gap::EffectCatalogue& cat,
                    const gap::LabDataSet& lab, const gap::Model& model, const gap::DiagnosisOptions& d,
                    const gap::RigSimulatorStats& stats, std::chrono::steady_clock::time_point t0) {
  auto r = gap::leaveOneRigOut(sim, cat, lab, model, o.leaveOut, d);
  if (!r && stopFlag().load()) return failRun(r.error(), fs::path(o.out) / "rig_runs.json");
  if (!r) return fail(cExitUsage, fmt::format("--leave-out {}: {}", o.leaveOut, r.error()));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string effects;
  for (const auto& e : r->effects) effects += (effects.empty() ? "" : " + ") + e;
  if (effects.empty()) effects = "(none: the baseline refit)";
  nlohmann::json j = {{"held_out", r->heldOut},
                      {"effects_selected_without_it", r->effects},
                      {"chi2_baseline", r->chi2Baseline},
                      {"chi2_baseline_refit", r->chi2BaselineRefit},
                      {"chi2_predicted", r->chi2Predicted},
                      {"beats_baseline", r->beatsBaseline},
                      {"wall_s", wall},
                      {"rig_runs", stats.runs}};
  std::string md = fmt::format("# Leave-one-rig-out: {}\n\nDiagnosed on the other rigs ({} simulator calls, {} rig runs, "
                               "{:.0f} s wall); selected: {}.\n\n| model | held-out chi^2 |\n| --- | --- |\n"
                               "| baseline as given | {:.2f} |\n| {} | {:.2f} |\n"
                               "| selected effects, fitted without {} | {:.2f} |\n\n",
                               r->heldOut, stats.calls, stats.runs, wall, effects, r->chi2Baseline,
                               d.refitBaseline ? fmt::format("baseline refitted without {}", r->heldOut)
                                               : std::string("baseline refit (off: the diagnosis keeps the baseline fixed)"),
                               r->chi2BaselineRefit, r->heldOut, r->chi2Predicted);
  md += "| quantity | lab | predicted | gap | implausibility |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& g : r->predicted) {
    md += fmt::format("| {} | {:.4g} | {:.4g} | {:+.3g} ({:+.1f} %) | {:.2f} |\n", g.q.key(), g.value.lab, g.value.sim,
                      g.value.gap, 100.0 * g.value.relative, g.value.implausibility);
    j["predicted"].push_back({{"quantity", g.q.key()}, {"lab", g.value.lab}, {"sim", g.value.sim},
                              {"implausibility", g.value.implausibility}});
  }
  md += fmt::format("\nThe prediction {} the baseline's.\n", r->beatsBaseline ? "beats" : "does not beat");
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return fail(cExitFailed, fmt::format("{}: cannot create the folder: {}", o.out, ec.message()));
  if (auto ok = writeText(fs::path(o.out) / "leave_one_rig_out.json", j.dump(2) + "\n"); !ok) return fail(cExitFailed, ok.error());
  if (auto ok = writeText(fs::path(o.out) / "report.md", md); !ok) return fail(cExitFailed, ok.error());
  std::printf("leave-one-rig-out %s: selected %s; held-out chi^2 baseline %.2f, baseline refit %.2f, prediction %.2f -> %s\n",
              r->heldOut.c_str(), effects.c_str(), r->chi2Baseline, r->chi2BaselineRefit, r->chi2Predicted,
              r->beatsBaseline ? "beats the baseline" : "does not beat the baseline");
  std::printf("wall time %.0f s; report in %s/report.md\n", wall, o.out.c_str());
  return cExitOk;
}

int diagnoseCommand(const DiagnoseOpts& o) {
  const auto t0 = std::chrono::steady_clock::now();
  auto cat = catalogue(o.catalogueFile);
  if (!cat) return fail(cExitUsage, cat.error());
  auto labAll = gap::loadLabData(o.lab);
  if (!labAll) return fail(cExitUsage, labAll.error());
  auto model = loadModel(o.model);
  if (!model) return fail(cExitUsage, model.error());
  std::vector<std::string> notes;
  auto lab = selectObservations(*labAll, o.withPiling, o.withShear, notes);
  if (lab.obs.empty()) return fail(cExitUsage, o.lab + ": no observations left to diagnose");
  gap::DiagnosisOptions d;
  d.effects = splitList(o.effects);
  d.fitBudget = o.budget;
  d.fitStarts = 1;
  d.simReplicates = o.reps;
  d.historySamples = 0;
  d.bootstrap = o.bootstrap;
  d.useSurrogates = !o.noSurrogate;
  d.surrogateValidationCalls = 1;
  d.seed = o.seed;
  d.refitBaseline = false;
  if (!o.predict.empty()) {
    auto pq = predictQuantities(lab, splitList(o.predict));
    if (!pq) return fail(cExitUsage, pq.error());
    d.predictQuantities = std::move(*pq);
  }
  // The paper's SDs are assumed (10 % of the mean); the quick presets are not the paper's rigs.
  d.discrepancyCv = 0.0;
  auto stats = std::make_shared<gap::RigSimulatorStats>();
  gap::RigSimulatorOptions so;
  so.dataDir = dataDir();
  so.jobs = std::max(1, o.jobs);
  so.defaultReps = o.reps;
  so.truth = o.truth;
  so.log = [t0](const std::string& line) {
    std::printf("[%6.0f s]%s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), line.c_str());
    std::fflush(stdout);
  };
  auto cacheFile = makeResumable(so, o.out);
  if (!cacheFile) return fail(cExitFailed, cacheFile.error());
  gap::Simulator sim;
  try {
    sim = gap::makeRigSimulator(*cat, so, stats);
  } catch (const std::exception& e) {
    return fail(cExitUsage, e.what());
  }
  for (const auto& n : notes) std::printf("note: %s\n", n.c_str());
  std::printf("seedlab gap diagnose: %zu quantities, effects %s, budget %d per fit, %d sim replicates, %d jobs%s\n",
              lab.obs.size(), d.effects.empty() ? "all" : o.effects.c_str(), d.fitBudget, d.simReplicates, so.jobs,
              d.useSurrogates ? ", quadratic surrogates" : "");
  if (!o.leaveOut.empty()) return leaveOutCommand(o, sim, *cat, lab, *model, d, *stats, t0);
  auto r = gap::diagnose(sim, *cat, lab, *model, d);
  if (!r) return failRun(r.error(), *cacheFile);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& n : notes) r->notes.push_back(n);
  r->notes.push_back(fmt::format("real rigs (quick preset), {} simulator calls, {} rig runs ({} replicate runs served from the "
                                 "cache), {:.0f} s of rig runs, {:.0f} s wall on {} jobs",
                                 stats->calls, stats->runs, stats->cacheHits, stats->runSeconds, wall, so.jobs));
  if (stats->noRebound > 0)
    r->notes.push_back(fmt::format("{} drop-tower runs: the camera saw no rebound (read as e = 0)", stats->noRebound));
  if (stats->noSlip > 0)
    r->notes.push_back(fmt::format("{} tilting-box runs reached tilt.max_deg with no seed slipping (read as mu = "
                                   "tan(tilt.max_deg), the end of the box's range)",
                                   stats->noSlip));
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return fail(cExitFailed, fmt::format("{}: cannot create the folder: {}", o.out, ec.message()));
  if (auto ok = gap::writeDiagnosisReport(*r, o.out); !ok) return fail(cExitFailed, ok.error());
  const auto plots = writePlots(*r, o.out);
  std::string md = gap::diagnosisToMarkdown(*r);
  if (!plots.empty()) {
    md += "\n## Plot files\n\n";
    for (const auto& p : plots) md += fmt::format("![{}]({})\n", p, p);
  }
  if (auto ok = writeText(fs::path(o.out) / "report.md", md); !ok) return fail(cExitFailed, ok.error());
  std::printf("before: chi^2 %.1f; top effect: %s; best model %s: chi^2 %.1f (explained %.0f %%)\n", r->before.total,
              r->topEffect().c_str(), r->best.model.label().c_str(), r->best.after.total, 100.0 * r->best.explained);
  for (const auto& f : r->ranking)
    std::printf("  %-26s explained %6.1f %% [%6.1f, %6.1f]  score %7.3f  chi^2 %.1f\n", f.effects.front().c_str(),
                100.0 * f.explained, 100.0 * f.explainedLo, 100.0 * f.explainedHi, f.score, f.after.total);
  std::printf("wall time %.0f s; report in %s/report.md\n", wall, o.out.c_str());
  return cExitOk;
}

struct BlindOpts {
  int draws = 20, budget = 8, jobs = defaultJobs(), labReps = 5, reps = 3;
  std::uint64_t seed = 1;
  std::string rigs = "drop_tower,tilting_box,ramp_45", seeds = "soybean", effects, out, catalogueFile;
  std::string model;
  std::vector<std::string> drops{"", "drop_height=400mm"};  // the drop tower's conditions in the lab design
  std::vector<std::string> conditions;  // "RIG:key=value;key=value", appended to that rig's quantities
  double cv = gap::BlindTestOptions{}.measurementCv;
  bool noSurrogate = false, withPiling = false;
};

int blindCommand(const BlindOpts& o) {
  const auto t0 = std::chrono::steady_clock::now();
  auto cat = catalogue(o.catalogueFile);
  if (!cat) return fail(cExitUsage, cat.error());
  auto rigNames = splitList(o.rigs);
  if (o.withPiling && std::find(rigNames.begin(), rigNames.end(), "piling_box") == rigNames.end()) rigNames.push_back("piling_box");
  gap::BlindTestOptions b;
  if (!o.model.empty()) {
    // The baseline both the generator and the diagnoser start from (rig settings only).
    auto m = loadModel(o.model);
    if (!m) return fail(cExitUsage, m.error());
    if (!m->effects.empty()) return fail(cExitUsage, fmt::format("--model {}: the blind baseline must switch on no effects", o.model));
    b.baseline = *m;
  }
  for (const auto& seed : splitList(o.seeds))
    for (const auto& rig : rigNames) {
      if (rig == "piling_box" && !o.withPiling)
        return fail(cExitUsage, "--rigs: piling_box is slow (minutes per run); add --with-piling to use it");
      auto q = gap::canonicalQuantity(rig, seed);
      if (q.name.empty()) return fail(cExitUsage, fmt::format("--rigs: no quantity for rig '{}'", rig));
      if (rig != "drop_tower") {
        b.quantities.push_back(q);
        continue;
      }
      // The drop tower under each condition of the lab design ("" = the rig's default, 200 mm).
      for (const auto& c : o.drops) {
        q.condition = c;
        b.quantities.push_back(q);
      }
    }
  // The lab design's fixed settings of a rig (its camera, say): part of every condition there.
  for (const auto& c : o.conditions) {
    const auto colon = c.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == c.size())
      return fail(cExitUsage, fmt::format("--condition '{}': expected RIG:key=value[;key=value]", c));
    const std::string rig = c.substr(0, colon), items = c.substr(colon + 1);
    if (std::find(rigNames.begin(), rigNames.end(), rig) == rigNames.end())
      return fail(cExitUsage, fmt::format("--condition '{}': rig '{}' is not in --rigs", c, rig));
    for (auto& q : b.quantities)
      if (q.rig == rig) q.condition += (q.condition.empty() ? "" : ";") + items;
  }
  b.effects = splitList(o.effects);
  if (b.effects.empty())
    for (const auto& e : cat->effects)
      for (const auto& rig : rigNames)
        if (e.touches(rig)) {
          b.effects.push_back(e.name);
          break;
        }
  b.replicates = o.labReps;
  b.measurementCv = o.cv;
  b.diagnosis.fitBudget = o.budget;
  b.diagnosis.fitStarts = 1;
  b.diagnosis.simReplicates = o.reps;
  b.diagnosis.historySamples = 0;
  b.diagnosis.bootstrap = 0;
  b.diagnosis.parameterErrors = false;
  b.diagnosis.refitBaseline = false;
  b.diagnosis.useSurrogates = !o.noSurrogate;
  b.diagnosis.surrogateValidationCalls = 1;
  b.diagnosis.seed = o.seed * 1000003ULL + 17ULL;
  if (!o.out.empty()) b.workDir = fs::path(o.out) / "labs";
  auto stats = std::make_shared<gap::RigSimulatorStats>();
  gap::RigSimulatorOptions so;
  so.dataDir = dataDir();
  so.jobs = std::max(1, o.jobs);
  so.defaultReps = o.reps;
  auto cacheFile = makeResumable(so, o.out);
  if (!cacheFile) return fail(cExitFailed, cacheFile.error());
  std::printf("seedlab gap blindtest: %d draws over %zu effects, %zu quantities, %d lab replicates, budget %d per fit, %d jobs\n",
              o.draws, b.effects.size(), b.quantities.size(), b.replicates, o.budget, so.jobs);
  std::fflush(stdout);
  gap::SimulatorFactory factory;
  try {
    factory = gap::rigSimulatorFactory(*cat, so, stats, true);
  } catch (const std::exception& e) {
    return fail(cExitUsage, e.what());
  }
  b.onDraw = [t0](const gap::BlindDraw& d, int i) {
    std::string hp;
    for (double v : d.hiddenParams) hp += fmt::format("{}{:.4g}", hp.empty() ? "" : ", ", v);
    std::printf("[%6.0f s] draw %2d: hidden %-24s (%s)  diagnosed %-24s  strength %s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), i + 1, d.hidden.c_str(),
                hp.c_str(), d.diagnosed.c_str(),
                std::isfinite(d.strengthError)
                    ? fmt::format("{:.4g} (error {:.0f} %)", d.fittedStrength, 100.0 * d.strengthError).c_str()
                    : "-");
    std::fflush(stdout);
  };
  // One draw at a time, so that progress is visible; the seeds are those of a single call.
  auto r = gap::blindTest(factory, *cat, o.draws, o.seed, b);
  if (!r) return failRun(r.error(), *cacheFile);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s", r->text().c_str());
  std::printf("wall time: %.0f s (%ld rig runs, %ld cached)\n", wall, stats->runs, stats->cacheHits);
  if (!o.out.empty()) {
    auto j = r->toJson();
    j["wall_s"] = wall;
    j["rig_runs"] = stats->runs;
    if (auto ok = writeText(fs::path(o.out) / "blindtest.json", j.dump(2) + "\n"); !ok) return fail(cExitFailed, ok.error());
  }
  return cExitOk;
}

}  // namespace

void registerGapCommand(CLI::App& app) {
  auto* g = app.add_subcommand("gap", "Sim-to-real gap diagnosis on the rigs: convert, baseline, diagnose, blindtest");
  g->require_subcommand(1);

  auto conv = std::make_shared<std::pair<std::string, std::string>>("", "lab.json");
  auto cv = std::make_shared<double>(0.10);
  auto* c = g->add_subcommand("convert", "Convert the paper's lab_measurements.json into a lab data file");
  c->add_option("--paper", conv->first, "the paper's lab_measurements.json (default data/paper/lab_measurements.json)");
  c->add_option("--out", conv->second, "lab data file to write (.json)");
  c->add_option("--cv", *cv, "assumed CV of the paper's means (they state no SD)");
  c->callback([conv, cv] {
    const std::string in = conv->first.empty() ? (dataDir() / "paper" / "lab_measurements.json").string() : conv->first;
    auto lab = gap::convertPaperLabData(in, *cv);
    if (!lab) return setExitCode(fail(cExitUsage, lab.error()));
    if (auto ok = gap::saveLabData(*lab, conv->second); !ok) return setExitCode(fail(cExitFailed, ok.error()));
    std::printf("%zu observations written to %s\n", lab->obs.size(), conv->second.c_str());
    setExitCode(cExitOk);
  });

  auto bo = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"", "naive", "model.toml", ""});
  auto* b = g->add_subcommand("baseline", "Write a baseline model file: naive (the directly measured values) or paper (its calibration)");
  b->add_option("--lab", (*bo)[0], "lab data file (for the naive baseline)");
  b->add_option("--kind", (*bo)[1], "naive or paper")->check(CLI::IsMember({"naive", "paper"}));
  b->add_option("--out", (*bo)[2], "TOML model file to write");
  b->add_option("--paper", (*bo)[3], "lab_measurements.json (paper kind; default data/paper/lab_measurements.json)");
  b->callback([bo] {
    gap::Model m;
    std::string title;
    if ((*bo)[1] == "naive") {
      if ((*bo)[0].empty()) return setExitCode(fail(cExitUsage, "--lab is required for the naive baseline"));
      auto lab = gap::loadLabData((*bo)[0]);
      if (!lab) return setExitCode(fail(cExitUsage, lab.error()));
      m = gap::naiveBaseline(*lab);
      title = "naive baseline of " + (*bo)[0] + ": restitution = apparent e, static friction = tan(theta), rolling from the ramp";
    } else {
      const std::string in = (*bo)[3].empty() ? (dataDir() / "paper" / "lab_measurements.json").string() : (*bo)[3];
      auto pm = gap::paperCalibratedBaseline(in);
      if (!pm) return setExitCode(fail(cExitUsage, pm.error()));
      m = *pm;
      title = "the paper's calibrated (fudged) seed-soil parameters";
    }
    if (auto ok = writeText((*bo)[2], modelToml(m, title)); !ok) return setExitCode(fail(cExitFailed, ok.error()));
    std::printf("model written to %s\n", (*bo)[2].c_str());
    setExitCode(cExitOk);
  });

  auto d = std::make_shared<DiagnoseOpts>();
  auto* dg = g->add_subcommand("diagnose", "Where the rigs and the lab disagree, which effect explains it, how far the gap shrinks");
  dg->add_option("--lab", d->lab, "lab data file (.json or .csv)")->required();
  dg->add_option("--model", d->model, "baseline model: TOML of rig settings, optional [effects]")->required();
  dg->add_option("--out", d->out, "output folder (report.md, diagnosis.json, plot_*.png)")->required();
  dg->add_option("--effects", d->effects, "comma-separated effects to try (default: all of gap/effects.json)");
  dg->add_option("--budget", d->budget, "simulator calls per fit, the same for every effect");
  dg->add_option("--jobs", d->jobs, "concurrent rig runs");
  dg->add_option("--reps", d->reps, "simulated replicates per quantity");
  dg->add_option("--bootstrap", d->bootstrap, "bootstrap resamples of the intervals");
  dg->add_option("--seed", d->seed, "random seed of the simulated replicates");
  dg->add_option("--catalogue", d->catalogueFile, "effect catalogue (default gap/effects.json)");
  dg->add_flag("--with-piling", d->withPiling, "also simulate the lab's piling_box observations (minutes per run)");
  dg->add_flag("--with-shear", d->withShear, "also simulate the lab's direct_shear observations (minutes per run)");
  dg->add_flag("--no-surrogate", d->noSurrogate, "fit on real rig runs only (no quadratic response surfaces)");
  dg->add_flag("--truth", d->truth, "compare the rigs' engine-state truth instead of their instrument readings");
  dg->add_option("--leave-out", d->leaveOut,
                 "leave-one-rig-out: diagnose without this rig, then predict it (the piling box needs --with-piling)");
  dg->add_option("--predict", d->predict,
                 "comma-separated rigs the lab data lack (piling_box): predicted per seed by the baseline and the selected model");
  dg->callback([d] { setExitCode(diagnoseCommand(*d)); });

  auto bt = std::make_shared<BlindOpts>();
  auto* bl = g->add_subcommand("blindtest", "Blind synthetic check: hidden effects from the priors, diagnosed from the lab file alone");
  bl->add_option("--draws", bt->draws, "hidden draws");
  bl->add_option("--seed", bt->seed, "random seed of the draws");
  bl->add_option("--rigs", bt->rigs, "comma-separated rigs the synthetic lab measures");
  bl->add_option("--seeds", bt->seeds, "comma-separated seed kinds");
  bl->add_option("--effects", bt->effects, "comma-separated effects to draw from (default: those touching the rigs)");
  bl->add_option("--budget", bt->budget, "simulator calls per fit");
  bl->add_option("--jobs", bt->jobs, "concurrent rig runs");
  bl->add_option("--lab-reps", bt->labReps, "lab replicates per quantity");
  bl->add_option("--reps", bt->reps, "simulated replicates per quantity in the diagnosis");
  bl->add_option("--cv", bt->cv, "reading noise per lab replicate, CV (0 leaves a single sphere's replicates identical)")
      ->capture_default_str();
  bl->add_option("--model", bt->model, "baseline model TOML (rig settings) of the generator and the diagnoser (default: the rigs' defaults)");
  bl->add_option("--drop", bt->drops,
                 "a drop tower condition of the lab design, key=value[;key=value] (repeatable; default: the rig's "
                 "200 mm and drop_height=400mm), e.g. drop_height=2000mm or seed.orientation=fixed");
  bl->add_option("--condition", bt->conditions,
                 "fixed settings of one rig in the lab design, RIG:key=value[;key=value] (repeatable), e.g. "
                 "drop_tower:camera.reference=centroid");
  bl->add_option("--out", bt->out, "folder for the lab files and blindtest.json");
  bl->add_option("--catalogue", bt->catalogueFile, "effect catalogue (default gap/effects.json)");
  bl->add_flag("--with-piling", bt->withPiling, "allow the piling box (minutes per run)");
  bl->add_flag("--no-surrogate", bt->noSurrogate, "fit on real rig runs only");
  bl->callback([bt] { setExitCode(blindCommand(*bt)); });
}

}  // namespace dem::cli
