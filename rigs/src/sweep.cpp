// Single-factor sweeps: a small pool of worker threads, each with its own run store handle
// (RunStore is one per thread), takes the points in order; every run is single-threaded so
// that J concurrent runs use J cores and each result is the same bits as a lone run.
#include "rigs/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <thread>

#include <fmt/format.h>

namespace dem::rigs {

namespace fs = std::filesystem;

std::size_t SweepResult::doneCount() const {
  std::size_t n = 0;
  for (const auto& p : points) n += p.result ? 1 : 0;
  return n;
}

namespace {

/// The run already in `dir`: nullopt if there is none (no result.json), a null result if its
/// settings are not `params`, else the result read back.
std::optional<std::optional<RigResult>> finishedRun(const fs::path& dir, const ParamSet& params) {
  std::ifstream in(dir / "result.json");
  if (!in) return std::nullopt;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("params") || j["params"] != params.json()) return std::optional<RigResult>{};
  auto r = RigResult::fromJson(j);
  if (!r) return std::optional<RigResult>{};
  return std::optional<RigResult>{std::move(*r)};
}

}  // namespace

std::expected<SweepResult, std::string> runSweep(const SweepRequest& req) {
  const RigInfo* info = findRig(req.rigName);
  if (!info) return std::unexpected(fmt::format("unknown rig '{}'", req.rigName));
  if (req.values.empty()) return std::unexpected(std::string("--values: give at least one value"));
  if (req.jobs < 1) return std::unexpected(fmt::format("--jobs = {}: give at least 1", req.jobs));
  const auto schema = info->make()->schema();
  const ParamSpec* spec = schema.find(req.key);
  if (!spec) {
    auto hint = schema.closestKey(req.key);
    return std::unexpected(fmt::format("--param {}: rig '{}' has no such setting{}", req.key, req.rigName,
                                       hint.empty() ? "" : fmt::format(" (did you mean {}?)", hint)));
  }
  if (spec->type != ParamType::Real && spec->type != ParamType::Int)
    return std::unexpected(fmt::format("--param {}: only numeric settings can be swept", req.key));

  SweepResult out;
  out.rig = req.rigName;
  out.key = req.key;
  std::vector<ParamSet> params;
  for (std::size_t i = 0; i < req.values.size(); ++i) {
    const double v = req.values[i];
    nlohmann::json value = v;
    if (spec->type == ParamType::Int) {
      if (v != std::floor(v)) return std::unexpected(fmt::format("--values: {} = {} is not an integer", req.key, v));
      value = static_cast<long long>(v);
    }
    auto checked = spec->check(value);
    if (!checked) return std::unexpected(checked.error());
    ParamSet ps = req.base;
    ps.set(req.key, *checked);
    ps.set("run.threads", 1);
    params.push_back(std::move(ps));
    SweepPoint pt;
    pt.status = store::RunStatus::Interrupted;
    pt.message = "not run: the sweep stopped before this point";
    pt.value = v;
    pt.dir = req.outDir / fmt::format("point-{:02d}", i);
    out.points.push_back(std::move(pt));
  }
  // A point finished by an earlier sweep into this folder, with these very settings, is reused
  // (the same settings and seed give the same bits). A folder that holds a run with other
  // settings stops the sweep before anything is written: that run is left as it is.
  std::vector<std::optional<RigResult>> reuse(out.points.size());
  for (std::size_t i = 0; i < out.points.size(); ++i) {
    auto done = finishedRun(out.points[i].dir, params[i]);
    if (!done) continue;
    if (!*done)
      return std::unexpected(fmt::format("--out {}: {} holds a finished run with other settings (left as it is): give the "
                                         "sweep another --out",
                                         req.outDir.string(), out.points[i].dir.string()));
    reuse[i] = std::move(*done);
  }
  std::error_code ec;
  fs::create_directories(req.outDir, ec);
  if (ec) return std::unexpected(fmt::format("--out {}: {}", req.outDir.string(), ec.message()));

  std::mutex mutex;  // guards req.progress and the next-point counter
  std::size_t next = 0, finished = 0;
  std::string storeError;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    std::optional<store::RunStore> st;
    if (!req.storePath.empty()) {
      auto s = store::RunStore::open(req.storePath);
      if (!s) {
        std::lock_guard lock(mutex);
        storeError = s.error();
        return;
      }
      st.emplace(std::move(*s));
    }
    Progress silent = Progress::silent();
    for (;;) {
      std::size_t i;
      {
        std::lock_guard lock(mutex);
        if (next >= out.points.size() || (req.stop && req.stop->load())) return;
        i = next++;
      }
      auto& pt = out.points[i];
      if (reuse[i]) {
        pt.status = store::RunStatus::Done;
        pt.result = std::move(reuse[i]);
        pt.reused = true;
        pt.message = "reused: finished by an earlier sweep into this folder";
        std::lock_guard lock(mutex);
        ++finished;
        if (req.progress)
          req.progress->note(fmt::format("sweep {}/{}: {} = {:g}: {}", finished, out.points.size(), req.key, pt.value, pt.message));
        continue;
      }
      RunRequest rr{.rigName = req.rigName,
                    .params = params[i],
                    .outDir = pt.dir,
                    .dataDir = req.dataDir,
                    .store = st ? &*st : nullptr,
                    .campaign = req.campaign,
                    .pointKey = fmt::format("{}={}", req.key, pt.value),
                    .codeVersion = req.codeVersion,
                    .extraFiles = {},
                    .progress = &silent,
                    .stop = req.stop};
      const auto tp = std::chrono::steady_clock::now();
      auto outcome = executeRun(rr);
      pt.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
      pt.status = outcome.status;
      pt.runId = outcome.runId;
      pt.message = outcome.message;
      pt.result = std::move(outcome.result);
      std::lock_guard lock(mutex);
      ++finished;
      if (req.progress) {
        if (pt.result)
          req.progress->note(fmt::format("sweep {}/{}: {} = {:g}: {} = {:.4g} +/- {:.2g} (truth {:.4g}) in {:.1f} s",
                                         finished, out.points.size(), req.key, pt.value, pt.result->quantity,
                                         pt.result->instrument.mean(), pt.result->instrument.sd(),
                                         pt.result->truth.mean(), pt.wallSeconds));
        else
          req.progress->note(fmt::format("sweep {}/{}: {} = {:g}: {}", finished, out.points.size(), req.key, pt.value,
                                         pt.message));
      }
    }
  };
  const int nThreads = std::min<int>(req.jobs, static_cast<int>(out.points.size()));
  if (nThreads == 1) {
    worker();
  } else {
    std::vector<std::jthread> pool;
    for (int j = 0; j < nThreads; ++j) pool.emplace_back(worker);
  }
  if (!storeError.empty()) return std::unexpected("run store: " + storeError);
  out.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& pt : out.points)
    if (pt.result) {
      out.quantity = pt.result->quantity;
      out.unit = pt.result->unit;
      break;
    }
  return out;
}

std::optional<LabReference> labReference(const fs::path& labFile, const std::string& rig, const std::string& seedKind,
                                         const std::string& unit, double bandFraction) {
  std::ifstream in(labFile);
  if (!in) return std::nullopt;
  nlohmann::json lab = nlohmann::json::parse(in, nullptr, false);
  if (lab.is_discarded()) return std::nullopt;
  std::string section, key;
  if (rig == "drop_tower") {
    section = "drop_tower";
    key = "apparent_restitution";
  } else if (rig == "tilting_box") {
    section = "tilting_soil_box";
    key = "apparent_static_friction";
  } else if (rig == "ramp_45") {
    section = "ramp_45";
    key = "horizontal_distance_mm";
  } else {
    return std::nullopt;
  }
  if (!lab.contains(section) || !lab[section].contains(key) || !lab[section][key].contains(seedKind) ||
      !lab[section][key][seedKind].is_number())
    return std::nullopt;
  const double raw = lab[section][key][seedKind].get<double>();
  LabReference r;
  r.source = fmt::format("{} {}.{}.{}", labFile.filename().string(), section, key, seedKind);
  if (rig == "tilting_box" && unit == "deg") {
    // The rig reads an angle; the lab's mu = tan(theta).
    r.mean = std::atan(raw) * 180.0 / M_PI;
    r.band = bandFraction * r.mean;
    r.label = fmt::format("lab ({}) atan({:.3g}) = {:.3g} deg +/- {:.0f} %", seedKind, raw, r.mean, 100 * bandFraction);
    return r;
  }
  r.mean = raw;
  std::string shown = fmt::format("{:.3g}", raw);
  if (rig == "ramp_45") {
    if (unit == "m") r.mean = raw * 1e-3;
    shown += " mm";
  }
  r.band = bandFraction * r.mean;
  r.label = fmt::format("lab ({}) {} +/- {:.0f} %", seedKind, shown, 100 * bandFraction);
  return r;
}

std::string sweepCsv(const SweepResult& s) {
  std::string csv = fmt::format("{},n,instrument_mean,instrument_sd,truth_mean,truth_sd,unit,status,run_id,wall_s,folder\n", s.key);
  for (const auto& p : s.points) {
    if (p.result) {
      const auto& r = *p.result;
      csv += fmt::format("{:g},{},{:.6g},{:.6g},{:.6g},{:.6g},{},done,{},{:.2f},{}\n", p.value, r.instrument.values.size(),
                         r.instrument.mean(), r.instrument.sd(), r.truth.mean(), r.truth.sd(), r.unit, p.runId,
                         p.wallSeconds, p.dir.string());
    } else {
      csv += fmt::format("{:g},0,,,,,,{},{},{:.2f},{}\n", p.value, store::toString(p.status), p.runId, p.wallSeconds,
                         p.dir.string());
    }
  }
  return csv;
}

media::Plot sweepPlot(const SweepResult& s, const std::optional<LabReference>& lab) {
  media::Plot plot;
  plot.title = fmt::format("{}: {} against {}", s.rig, s.quantity.empty() ? "result" : s.quantity, s.key);
  plot.xLabel = s.key;
  plot.yLabel = s.unit.empty() || s.unit == "1" ? s.quantity : fmt::format("{} ({})", s.quantity, s.unit);
  std::vector<double> x, y, e, yt;
  for (const auto& p : s.points)
    if (p.result) {
      x.push_back(p.value);
      y.push_back(p.result->instrument.mean());
      e.push_back(p.result->instrument.sd());
      yt.push_back(p.result->truth.mean());
    }
  if (lab) {
    media::Band b;
    b.yLow = lab->mean - lab->band;
    b.yHigh = lab->mean + lab->band;
    b.label = lab->label;
    b.color = {0.9, 0.5, 0.1, 0.25};
    b.yCentre = lab->mean;
    plot.bands.push_back(b);
  }
  // Head room above the data for the legend (top right).
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < y.size(); ++i) {
    lo = std::min({lo, y[i] - e[i], yt[i]});
    hi = std::max({hi, y[i] + e[i], yt[i]});
  }
  if (lab) {
    lo = std::min(lo, lab->mean - lab->band);
    hi = std::max(hi, lab->mean + lab->band);
  }
  if (hi > lo) {
    plot.yMin = lo - 0.05 * (hi - lo);
    plot.yMax = hi + 0.35 * (hi - lo);
  }
  auto& inst = plot.add("instrument, mean +/- SD", x, y, media::SeriesKind::LineMarkers);
  inst.yError = e;
  auto& tr = plot.add("truth (engine state), mean", x, yt, media::SeriesKind::LineMarkers);
  tr.dashed = true;
  tr.marker = media::MarkerShape::Square;
  tr.markerSize = 6.0;
  return plot;
}

}  // namespace dem::rigs
