// Campaign runner. Runs go through rigs::executeRun, so each is an ordinary recorded run
// (staging folder, result.json, run store) that merely carries a campaign name and point key.
#include "calib/campaign.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <mutex>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "calib/design_generators.hpp"
#include "calib/optimiser.hpp"
#include "calib/plots.hpp"
#include "calib/report.hpp"
#include "calib/response_surface.hpp"
#include "calib/sweep_matching.hpp"
#include "rigs/rig.hpp"
#include "rigs/run_pipeline.hpp"
#include "store/atomic_file.hpp"
#include "store/run_store.hpp"

namespace dem::calib {

namespace fs = std::filesystem;

namespace {

std::string shortName(const std::string& key) {
  auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

/// FNV-1a of a string: a stable, platform-independent hash for point keys.
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

/// Seconds between the campaign's lines while its runs are in progress.
constexpr int cHeartbeatSeconds = 30;

/// A campaign run's folder under runs/: its point key and 8 hex digits of the build that ran it.
std::string runFolder(const std::string& pointKey, const std::string& codeVersion) {
  return fmt::format("{}-b{:08x}", pointKey, fnv1a(codeVersion) & 0xffffffffULL);
}

std::optional<double> responseOf(const nlohmann::json& measured, const std::string& which) {
  auto key = which == "truth" ? "truth_mean" : "instrument_mean";
  if (!measured.is_object() || !measured.contains(key) || !measured[key].is_number()) return std::nullopt;
  return measured[key].get<double>();
}

}  // namespace

std::expected<Design, std::string> campaignDesign(const CampaignPlan& plan) {
  std::vector<Factor> factors;
  for (const auto& f : plan.factors) factors.push_back({f.name.empty() ? shortName(f.key) : f.name, f.low, f.high});
  const std::string& d = plan.design;
  if (factors.empty()) return std::unexpected(fmt::format("{}: at least one [[factor]] is needed", plan.source));
  if (d == "full_factorial") return fullFactorial2(factors, plan.centrePoints);
  if (d == "fractional") return fractionalFactorial(factors, plan.generators, plan.centrePoints);
  if (d == "plackett_burman") return plackettBurman(factors, plan.plackettBurmanRuns, plan.centrePoints);
  if (d == "box_behnken") return boxBehnken(factors, plan.centrePoints);
  if (d == "central_composite") return centralComposite(factors, CcdOptions{.alphaKind = CcdAlpha::Rotatable, .alpha = 1.0, .centrePoints = plan.centrePoints});
  if (d == "sweep") {
    if (plan.factors.size() != 1) return std::unexpected(fmt::format("{}: design 'sweep' takes exactly one factor", plan.source));
    return singleFactorSweep(factors[0].name, plan.factors[0].levels, 1);
  }
  if (d == "path") {
    Eigen::MatrixXd nat(static_cast<Eigen::Index>(plan.pathPoints.size()), static_cast<Eigen::Index>(factors.size()));
    for (std::size_t i = 0; i < plan.pathPoints.size(); ++i) {
      if (plan.pathPoints[i].size() != factors.size())
        return std::unexpected(fmt::format("{}: path point {} has {} values for {} factors", plan.source, i + 1,
                                           plan.pathPoints[i].size(), factors.size()));
      for (std::size_t j = 0; j < factors.size(); ++j)
        nat(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = plan.pathPoints[i][j];
    }
    return designFromNatural("path of steepest ascent (given)", factors, nat);
  }
  return std::unexpected(fmt::format(
      "{}: design '{}' is not one of full_factorial, fractional, plackett_burman, box_behnken, central_composite, "
      "sweep, path",
      plan.source, d));
}

std::expected<CampaignResult, std::string> runCampaign(const CampaignPlan& plan, const CampaignOptions& opt) {
  const rigs::RigInfo* info = rigs::findRig(plan.rig);
  if (!info) {
    std::string names;
    for (const auto& r : rigs::rigRegistry()) names += (names.empty() ? "" : ", ") + r.name;
    return std::unexpected(fmt::format("{}: key 'rig': unknown rig '{}' (one of: {})", plan.source, plan.rig, names));
  }
  auto design = campaignDesign(plan);
  if (!design) return std::unexpected(design.error());
  const auto probe = info->make();
  const auto schema = probe->schema();

  // Resolve every run's parameters before running anything: a bad plan fails here.
  struct Job {
    CampaignPoint point;
    rigs::ParamSet params;
  };
  std::vector<Job> jobs;
  const Eigen::MatrixXd natural = design->natural();
  for (int i = 0; i < design->runCount(); ++i) {
    for (int r = 0; r < plan.replicates; ++r) {
      nlohmann::json values = plan.fixed;
      CampaignPoint pt;
      pt.index = i;
      pt.replicate = r;
      for (std::size_t j = 0; j < plan.factors.size(); ++j) {
        double v = natural(i, static_cast<Eigen::Index>(j));
        pt.natural.push_back(v);
        values[plan.factors[j].key] = v;
      }
      values["run.random_seed"] =
          static_cast<long long>(plan.seed) + (plan.seedPerPoint ? static_cast<long long>(i) * plan.replicates : 0) + r;
      if (!values.contains("run.threads")) values["run.threads"] = 1;
      if (!values.contains("video.enabled")) values["video.enabled"] = false;
      auto params = rigs::resolveParams(schema, values, fmt::format("{} (plan '{}'), design point {}", plan.source, plan.name, i + 1));
      if (!params) return std::unexpected(params.error());
      if (params->has("data.materials") && params->text("data.materials").empty())
        params->set("data.materials", (opt.dataDir / "paper" / "materials.json").string());
      // What the rig would refuse at once (a bed it does not build, a broken materials file)
      // fails the plan here, not every run.
      if (auto ok = probe->check(*params, opt.dataDir); !ok)
        return std::unexpected(fmt::format("{} (plan '{}'), design point {}: {}", plan.source, plan.name, i + 1, ok.error()));
      pt.pointKey = fmt::format("p{:03d}-r{}-{:016x}", i + 1, r, fnv1a(params->json().dump()));
      jobs.push_back({pt, *params});
    }
  }

  auto store = store::RunStore::open(opt.storePath.string());
  if (!store) return std::unexpected(store.error());
  (void)store->reapDead();
  CampaignResult result;
  result.design = *design;
  std::vector<std::size_t> todo;
  int otherVersion = 0;  // points done only by another build: run again
  std::string otherVersionName;
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    auto done = store->list({.rig = plan.rig, .status = store::RunStatus::Done, .campaign = plan.name,
                             .pointKey = jobs[k].point.pointKey});
    if (!done) return std::unexpected(done.error());
    // A finished run is reused only if this build made it: the point key holds the settings, not
    // the code, and an engine change moves the numbers.
    auto same = std::find_if(done->begin(), done->end(), [&](const store::RunRecord& r) { return r.codeVersion == opt.codeVersion; });
    if (same != done->end()) {
      jobs[k].point.reused = true;
      jobs[k].point.runId = same->id;
      jobs[k].point.response = responseOf(same->measured, plan.response);
      ++result.reused;
    } else {
      if (!done->empty()) {
        ++otherVersion;
        otherVersionName = done->front().codeVersion;
      }
      todo.push_back(k);
    }
  }

  auto silent = rigs::Progress::silent();
  rigs::Progress& progress = opt.progress ? *opt.progress : silent;
  progress.note(fmt::format("[campaign {}] {} runs: {} already done, {} to run ({})", plan.name, jobs.size(),
                            result.reused, todo.size(), design->kind));
  if (otherVersion > 0)
    progress.note(fmt::format("[campaign {}] {} of them were done by another build ({}), not this one ({}): they run again",
                              plan.name, otherVersion, otherVersionName, opt.codeVersion));
  const auto t0 = std::chrono::steady_clock::now();
  int workers = plan.jobs > 0 ? plan.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  workers = std::max(1, std::min<int>(workers, static_cast<int>(todo.size())));
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{0};
  std::mutex mutex;
  std::string storeError;
  std::set<std::string> running;  // the runs in progress (guarded by mutex)
  auto worker = [&] {
    auto own = store::RunStore::open(opt.storePath.string());
    if (!own) {
      std::lock_guard lock(mutex);
      storeError = own.error();
      return;
    }
    for (;;) {
      if (opt.stop && opt.stop->load()) return;
      std::size_t n = next.fetch_add(1);
      if (n >= todo.size()) return;
      Job& job = jobs[todo[n]];
      const std::string label = fmt::format("point {} rep {}", job.point.index + 1, job.point.replicate + 1);
      {
        std::lock_guard lock(mutex);
        running.insert(label);
      }
      rigs::RunRequest req{.rigName = plan.rig,
                           .params = job.params,
                           // The full key and the build: a folder holds the run of these exact
                           // settings by this code, so a run redone there (its store record
                           // lost) is the same run, and another build's run is left as it is.
                           .outDir = opt.outDir / "runs" / runFolder(job.point.pointKey, opt.codeVersion),
                           .replace = true,
                           .dataDir = opt.dataDir,
                           .store = &*own,
                           .campaign = plan.name,
                           .pointKey = job.point.pointKey,
                           .codeVersion = opt.codeVersion,
                           .extraFiles = {},
                           .progress = nullptr,
                           .stop = opt.stop};
      auto out = rigs::executeRun(req);
      std::lock_guard lock(mutex);
      running.erase(label);
      job.point.runId = out.runId;
      if (out.status == store::RunStatus::Done) {
        job.point.response = plan.response == "truth" ? out.result->truth.mean() : out.result->instrument.mean();
        ++result.ran;
      } else if (out.status == store::RunStatus::Interrupted) {
        result.interrupted = true;
      } else {
        job.point.error = out.message;
        ++result.failed;
      }
      int f = ++finished;
      double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      double eta = wall / f * static_cast<double>(todo.size() - static_cast<std::size_t>(f));
      // "done" counts the finished runs only (reused, ran); a failed or interrupted one is named.
      progress.note(fmt::format("[campaign {}] {}/{} runs done, point {} rep {}: {}  ({:.0f} s, ETA {:.0f} s)", plan.name,
                                result.ran + result.reused, jobs.size(), job.point.index + 1, job.point.replicate + 1,
                                job.point.response ? fmt::format("{:.4g}", *job.point.response)
                                                   : (job.point.error.empty() ? "interrupted" : "failed: " + job.point.error),
                                wall, eta));
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) pool.emplace_back(worker);
  {
    // A line every 30 s while runs are in progress: a run of the shear box takes minutes, and
    // the per-run lines only come when one finishes.
    std::jthread heartbeat([&](std::stop_token stop) {
      auto last = std::chrono::steady_clock::now();
      while (!stop.stop_requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        if (std::chrono::steady_clock::now() - last < std::chrono::seconds(cHeartbeatSeconds)) continue;
        last = std::chrono::steady_clock::now();
        std::lock_guard lock(mutex);
        if (running.empty()) continue;
        const double wall = std::chrono::duration<double>(last - t0).count();
        progress.note(fmt::format("[campaign {}] {}/{} runs done, running: {} ({:.0f} s)", plan.name, result.ran + result.reused,
                                  jobs.size(), fmt::join(running, ", "), wall));
      }
    });
    for (auto& t : pool) t.join();
  }
  result.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!storeError.empty()) return std::unexpected(storeError);
  for (auto& j : jobs) result.points.push_back(j.point);
  if (result.interrupted || (opt.stop && opt.stop->load())) {
    result.interrupted = true;
    return result;
  }

  // Analysis: per design row, the mean response over replicates.
  fs::create_directories(opt.outDir);
  std::string csv = "run";
  for (const auto& f : design->factors) csv += "," + f.name;
  csv += ",replicate,response,run_id,point_key\n";
  Eigen::VectorXd y = Eigen::VectorXd::Constant(design->runCount(), std::nan(""));
  std::vector<std::vector<double>> perRow(static_cast<std::size_t>(design->runCount()));
  for (const auto& p : result.points) {
    csv += fmt::format("{}", p.index + 1);
    for (double v : p.natural) csv += fmt::format(",{:.6g}", v);
    csv += fmt::format(",{},{},{},{}\n", p.replicate + 1, p.response ? fmt::format("{:.6g}", *p.response) : "",
                       p.runId, p.pointKey);
    if (p.response) perRow[static_cast<std::size_t>(p.index)].push_back(*p.response);
  }
  bool complete = true;
  for (int i = 0; i < design->runCount(); ++i) {
    const auto& v = perRow[static_cast<std::size_t>(i)];
    if (v.empty()) {
      complete = false;
      continue;
    }
    double s = 0.0;
    for (double x : v) s += x;
    y(i) = s / static_cast<double>(v.size());
  }
  if (auto w = store::writeFileAtomic(opt.outDir / "results.csv", csv); !w) return std::unexpected(w.error());
  if (auto w = store::writeFileAtomic(opt.outDir / "design.csv", design->toCsv()); !w) return std::unexpected(w.error());

  std::string md = fmt::format("# Campaign `{}`\n\nRig `{}`, response: {} mean of the rig's quantity. Design: {} ({} "
                               "points x {} replicates = {} runs; {} run now, {} reused from the run store, {} failed). "
                               "Wall time of this invocation: {:.1f} s.\n\n",
                               plan.name, plan.rig, plan.response, design->kind, design->runCount(), plan.replicates,
                               jobs.size(), result.ran, result.reused, result.failed, result.wallSeconds);
  md += "| run |";
  for (const auto& f : design->factors) md += " " + f.name + " |";
  md += " response (mean) | n |\n|---|";
  for (std::size_t j = 0; j < design->factors.size(); ++j) md += "---|";
  md += "---|---|\n";
  for (int i = 0; i < design->runCount(); ++i) {
    md += fmt::format("| {} |", i + 1);
    for (Eigen::Index j = 0; j < natural.cols(); ++j) md += fmt::format(" {:.4g} |", natural(i, j));
    md += fmt::format(" {} | {} |\n", std::isnan(y(i)) ? std::string("-") : fmt::format("{:.4g}", y(i)),
                      perRow[static_cast<std::size_t>(i)].size());
  }
  md += "\n";
  if (!complete) {
    md += "Some points have no response (failed runs); no model was fitted.\n";
  } else if (plan.design == "sweep") {
    std::vector<SweepLevel> levels;
    for (int i = 0; i < design->runCount(); ++i) {
      const auto& v = perRow[static_cast<std::size_t>(i)];
      double m = y(i), sd = 0.0;
      for (double x : v) sd += (x - m) * (x - m);
      sd = v.size() > 1 ? std::sqrt(sd / static_cast<double>(v.size() - 1)) : 0.0;
      levels.push_back({natural(i, 0), m, sd});
    }
    if (plan.labMean) {
      LabBand lab{*plan.labMean, plan.labBand};
      if (auto m = matchSweep(levels, lab)) {
        md += fmt::format("Lab value {:.4g} +/- {:.4g}. Levels whose simulated mean falls inside the band: ", lab.mean, lab.band);
        if (m->matchingLevels.empty()) md += "none";
        for (std::size_t k = 0; k < m->matchingLevels.size(); ++k) md += fmt::format("{}{:.4g}", k ? ", " : "", m->matchingLevels[k]);
        md += ".\n";
        if (m->crossingLevel) md += fmt::format("The simulated curve crosses the lab mean at {:.4g} (linear interpolation).\n", *m->crossingLevel);
        md += fmt::format("Closest level: {:.4g}.\n\n![sweep](sweep.svg)\n", m->closestLevel);
        (void)writeTextFile((opt.outDir / "sweep.svg").string(), sweepMatchSvg(levels, lab, *m, design->factors[0].name, "response"));
      }
    }
  } else {
    auto order = parseModelOrder(plan.model);
    if (!order) return std::unexpected(order.error());
    auto surface = fitResponseSurface(*design, y, *order);
    if (!surface) {
      md += fmt::format("No {} model could be fitted: {}\n", plan.model, surface.error());
    } else if (auto analysis = analyseResponseSurface(*surface)) {
      ReportContent content;
      content.title = "Response surface";
      content.responseName = "response";
      OptimisationOptions oo;
      if (auto best = optimiseSurface(*surface, oo)) content.optima.push_back({"maximise", *best});
      if (plan.target) {
        oo.goal = OptimisationGoal::Target;
        oo.target = *plan.target;
        if (auto t = optimiseSurface(*surface, oo)) content.optima.push_back({fmt::format("target {:.4g}", *plan.target), *t});
      }
      md += writeMarkdownReport(*analysis, content);
      md += "\n![predicted vs actual](predicted_vs_actual.svg)\n";
      (void)writeTextFile((opt.outDir / "predicted_vs_actual.svg").string(), predictedVsActualSvg(*analysis, "response"));
      result.analysis = *analysis;
    }
  }
  result.report = opt.outDir / "report.md";
  if (auto w = store::writeFileAtomic(result.report, md); !w) return std::unexpected(w.error());
  return result;
}

std::expected<CampaignPlan, std::string> planFromJson(const nlohmann::json& doc, const std::string& source) {
  CampaignPlan p;
  p.source = source;
  auto fail = [&](const std::string& m) { return std::unexpected(fmt::format("{}: {}", source, m)); };
  static const std::vector<std::string> known = {"name", "rig", "response", "design", "centre_points",
                                                 "plackett_burman_runs", "generators", "replicates", "jobs", "model",
                                                 "target", "factor", "path", "set", "seed", "seed_per_point", "lab_mean",
                                                 "lab_band"};
  for (auto it = doc.begin(); it != doc.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end())
      return fail(fmt::format("unknown key '{}' (allowed: name, rig, design, factor, set, replicates, jobs, ...)", it.key()));
  auto str = [&](const char* k, std::string& out) -> std::expected<void, std::string> {
    if (!doc.contains(k)) return {};
    if (!doc[k].is_string()) return std::unexpected(fmt::format("{}: key '{}' must be a string", source, k));
    out = doc[k].get<std::string>();
    return {};
  };
  auto integer = [&](const char* k, int& out, int lo, int hi) -> std::expected<void, std::string> {
    if (!doc.contains(k)) return {};
    if (!doc[k].is_number_integer() || doc[k].get<long long>() < lo || doc[k].get<long long>() > hi)
      return std::unexpected(fmt::format("{}: key '{}' = {} must be an integer in [{}, {}]", source, k, doc[k].dump(), lo, hi));
    out = doc[k].get<int>();
    return {};
  };
  for (auto r : {str("name", p.name), str("rig", p.rig), str("response", p.response), str("design", p.design),
                 str("model", p.model), integer("centre_points", p.centrePoints, 0, 100),
                 integer("plackett_burman_runs", p.plackettBurmanRuns, 8, 24), integer("replicates", p.replicates, 1, 1000),
                 integer("jobs", p.jobs, 0, 256)})
    if (!r) return std::unexpected(r.error());
  if (p.name.empty()) return fail("key 'name' is required (the campaign's name in the run store)");
  if (p.rig.empty()) return fail("key 'rig' is required");
  if (p.response != "instrument" && p.response != "truth") return fail("key 'response' must be 'instrument' or 'truth'");
  if (doc.contains("seed")) {
    if (!doc["seed"].is_number_integer() || doc["seed"].get<long long>() < 0) return fail("key 'seed' must be an integer >= 0");
    p.seed = doc["seed"].get<std::uint64_t>();
  }
  if (doc.contains("seed_per_point")) {
    if (!doc["seed_per_point"].is_boolean()) return fail("key 'seed_per_point' must be true or false");
    p.seedPerPoint = doc["seed_per_point"].get<bool>();
  }
  for (auto k : {"target", "lab_mean", "lab_band"}) {
    if (!doc.contains(k)) continue;
    if (!doc[k].is_number()) return fail(fmt::format("key '{}' must be a number", k));
  }
  if (doc.contains("target")) p.target = doc["target"].get<double>();
  if (doc.contains("lab_mean")) p.labMean = doc["lab_mean"].get<double>();
  if (doc.contains("lab_band")) {
    p.labBand = doc["lab_band"].get<double>();
    if (!(p.labBand >= 0.0) || !std::isfinite(p.labBand))
      return fail(fmt::format("key 'lab_band' = {} must be a finite number >= 0 (the lab band's half width)", doc["lab_band"].dump()));
    if (!doc.contains("lab_mean")) return fail("key 'lab_band' needs 'lab_mean' (the lab value the band is around)");
  }
  if (doc.contains("generators")) {
    if (!doc["generators"].is_array())
      return fail("key 'generators' must be a list of strings (the fractional factorial's generators, e.g. [\"E = ABC\"])");
    for (const auto& g : doc["generators"]) {
      if (!g.is_string())
        return fail(fmt::format("key 'generators': {} is not a string (e.g. \"E = ABC\")", g.dump()));
      p.generators.push_back(g.get<std::string>());
    }
  }
  if (!doc.contains("factor") || !doc["factor"].is_array() || doc["factor"].empty())
    return fail("at least one [[factor]] table is required (key, low, high or levels)");
  int idx = 0;
  for (const auto& f : doc["factor"]) {
    ++idx;
    CampaignFactor cf;
    if (!f.is_object() || !f.contains("key") || !f["key"].is_string())
      return fail(fmt::format("factor {}: key 'key' (a rig parameter) is required", idx));
    cf.key = f["key"].get<std::string>();
    for (auto it = f.begin(); it != f.end(); ++it)
      if (it.key() != "key" && it.key() != "name" && it.key() != "levels" && it.key() != "low" && it.key() != "high")
        return fail(fmt::format("factor {} ('{}'): unknown key '{}' (allowed: key, name, levels, low, high; in TOML a key "
                                "written after a [[factor]] table belongs to that table: move top-level keys above it)",
                                idx, cf.key, it.key()));
    if (f.contains("name") && !f["name"].is_string())
      return fail(fmt::format("factor {} ('{}'): key 'name' must be a string", idx, cf.key));
    cf.name = f.value("name", shortName(cf.key));
    if (f.contains("levels")) {
      if (!f["levels"].is_array()) return fail(fmt::format("factor {} ('{}'): levels must be a list of numbers", idx, cf.key));
      for (const auto& v : f["levels"]) {
        if (!v.is_number()) return fail(fmt::format("factor {} ('{}'): levels must be numbers", idx, cf.key));
        cf.levels.push_back(v.get<double>());
      }
      if (cf.levels.size() < 2) return fail(fmt::format("factor {} ('{}'): at least 2 levels", idx, cf.key));
      cf.low = *std::min_element(cf.levels.begin(), cf.levels.end());
      cf.high = *std::max_element(cf.levels.begin(), cf.levels.end());
    } else {
      if (!f.contains("low") || !f.contains("high") || !f["low"].is_number() || !f["high"].is_number())
        return fail(fmt::format("factor {} ('{}'): give low and high (numbers) or levels", idx, cf.key));
      cf.low = f["low"].get<double>();
      cf.high = f["high"].get<double>();
      if (cf.low == cf.high) return fail(fmt::format("factor {} ('{}'): low and high must differ", idx, cf.key));
    }
    p.factors.push_back(cf);
  }
  if (doc.contains("path")) {
    if (!doc["path"].is_array()) return fail("key 'path' must be a list of points, each a list of numbers (one per factor)");
    int row = 0;
    for (const auto& pt : doc["path"]) {
      ++row;
      if (!pt.is_array() || pt.size() != p.factors.size())
        return fail(fmt::format("key 'path', point {}: {} must be a list of {} numbers (one per factor, natural units)", row,
                                pt.dump(), p.factors.size()));
      std::vector<double> v;
      for (const auto& x : pt) {
        if (!x.is_number()) return fail(fmt::format("key 'path', point {}: {} is not a number", row, x.dump()));
        v.push_back(x.get<double>());
      }
      p.pathPoints.push_back(v);
    }
  }
  if (doc.contains("set") && !doc["set"].is_object())
    return fail("key 'set' must be a table of rig parameters (key = value)");
  if (p.design == "path" && p.pathPoints.empty())
    return fail("design = 'path' needs a top-level 'path' list of points (one value per factor, natural units)");
  if (doc.contains("set")) p.fixed = doc["set"];
  return p;
}

}  // namespace dem::calib
