#include "rigs/run_pipeline.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdlib>

#include <fmt/format.h>

#include "rigs/resume.hpp"
#include "store/atomic_file.hpp"

namespace dem::rigs {

namespace fs = std::filesystem;

namespace {

nlohmann::json summary(const RigResult& r) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"quantity", r.quantity},
          {"unit", r.unit},
          {"instrument_mean", num(r.instrument.mean())},
          {"instrument_sd", num(r.instrument.sd())},
          {"truth_mean", num(r.truth.mean())},
          {"truth_sd", num(r.truth.sd())},
          {"n", r.instrument.values.size()}};
}

}  // namespace

RunOutcome executeRun(const RunRequest& req) { return executeRun(req, nullptr); }

RunOutcome executeRun(const RunRequest& req, std::unique_ptr<Rig> custom) {
  RunOutcome out;
  const RigInfo* info = findRig(req.rigName);
  if (!info) {
    out.message = fmt::format("unknown rig '{}'", req.rigName);
    return out;
  }
  // Settings the rig would refuse at once stop the run here, before a folder or a record exists.
  {
    std::unique_ptr<Rig> probe = custom ? nullptr : info->make();
    const Rig& rig = custom ? *custom : *probe;
    if (auto ok = rig.check(req.params, req.dataDir); !ok) {
      out.message = ok.error();
      out.refused = true;
      return out;
    }
  }
  std::error_code ec;
  // A finished run is never overwritten: the folder that holds it is renamed to DIR.run-N (N its
  // run id, or the first free number), and its store record follows it, so that its files and
  // its record still agree. The new run then gets DIR.
  if (!req.replace && fs::exists(req.outDir / "result.json", ec)) {
    const std::string recorded = fs::absolute(req.outDir).string();  // as begin() below records it
    const fs::path dir = fs::absolute(req.outDir).lexically_normal();
    const fs::path here = dir.filename().empty() ? dir.parent_path() : dir;
    std::int64_t id = 0;
    if (req.store)
      if (auto runs = req.store->list(); runs)
        for (const auto& r : *runs)
          if ((r.outDir == recorded || r.outDir == here.string()) && r.effectiveStatus() == store::RunStatus::Done) {
            id = r.id;
            break;  // newest first
          }
    fs::path archive;
    for (std::int64_t n = id > 0 ? id : 1;; ++n) {
      archive = here.parent_path() / fmt::format("{}.run-{}", here.filename().string(), n);
      if (!fs::exists(archive, ec)) break;
    }
    fs::rename(here, archive, ec);
    if (ec) {
      out.message = fmt::format("output folder '{}' holds a finished run that could not be moved to '{}': {}",
                                req.outDir.string(), archive.string(), ec.message());
      return out;
    }
    if (req.store)
      for (const auto& from : {recorded, here.string()}) {
        if (auto moved = req.store->relocate(from, archive.string()); !moved) {
          out.message = fmt::format("moved the finished run in '{}' to '{}', but its record was not updated: {}",
                                    req.outDir.string(), archive.string(), moved.error());
          return out;
        }
        if (recorded == here.string()) break;
      }
    out.archived = archive;
    if (req.progress) req.progress->note(fmt::format("the finished run in {} was moved to {}", req.outDir.string(), archive.string()));
  }
  fs::create_directories(req.outDir, ec);
  if (ec) {
    out.message = fmt::format("cannot create output folder '{}': {}", req.outDir.string(), ec.message());
    return out;
  }
  // Staging folders of runs whose process is gone (killed) are debris: clear them.
  for (const auto& e : fs::directory_iterator(req.outDir, ec)) {
    auto name = e.path().filename().string();
    if (name.rfind(".staging-", 0) != 0) continue;
    long pid = std::strtol(name.c_str() + 9, nullptr, 10);
    if (pid > 0 && pid != ::getpid() && !store::processAlive(pid, 0)) fs::remove_all(e.path(), ec);
  }
  const fs::path staging = req.outDir / fmt::format(".staging-{}", ::getpid());
  fs::remove_all(staging, ec);
  fs::create_directories(staging, ec);
  if (ec) {
    out.message = fmt::format("cannot create staging folder '{}': {}", staging.string(), ec.message());
    return out;
  }

  if (req.store) {
    store::NewRun nr{.rig = req.rigName,
                     .params = req.params.json(),
                     .seed = static_cast<std::uint64_t>(req.params.integer("run.random_seed")),
                     .codeVersion = req.codeVersion,
                     .outDir = fs::absolute(req.outDir).string(),
                     .campaign = req.campaign,
                     .pointKey = req.pointKey};
    auto id = req.store->begin(nr);
    if (!id) {
      fs::remove_all(staging, ec);
      out.message = id.error();
      return out;
    }
    out.runId = *id;
  }

  auto finish = [&](store::RunStatus st, const nlohmann::json& measured, const std::vector<std::string>& files) {
    out.status = st;
    if (req.store && out.runId > 0) {
      if (auto r = req.store->finish(out.runId, st, measured, files, out.message); !r) {
        out.message += (out.message.empty() ? "" : "; ") + r.error();
        if (st == store::RunStatus::Done) out.status = store::RunStatus::Failed;
      }
    }
  };

  auto writeStaged = [&](const std::string& name, const std::string& text) -> bool {
    if (auto r = store::writeFileAtomic(staging / name, text); !r) {
      out.message = r.error();
      return false;
    }
    return true;
  };

  if (!writeStaged("config.json", req.params.json().dump(2) + "\n")) {
    fs::remove_all(staging, ec);
    finish(store::RunStatus::Failed, nullptr, {});
    return out;
  }
  for (const auto& [name, text] : req.extraFiles) {
    if (!writeStaged(name, text)) {
      fs::remove_all(staging, ec);
      finish(store::RunStatus::Failed, nullptr, {});
      return out;
    }
  }

  auto silent = Progress::silent();
  Progress* progress = req.progress ? req.progress : &silent;
  // The finished sub-runs of an interrupted try with the same rig, build and settings.
  const fs::path resumeDir = req.outDir / ".resume";
  const nlohmann::json stamp = {{"rig", req.rigName}, {"code_version", req.codeVersion}, {"config", req.params.json()}};
  const auto kept = openResumeDir(resumeDir, stamp);
  if (!kept)
    progress->note(kept.error() + "; this run keeps no sub-runs to resume from");
  else if (*kept > 0)
    progress->note(fmt::format("resuming: an interrupted run with these settings kept {} record(s) of finished sub-runs and checkpoints in {}", *kept,
                               resumeDir.string()));
  RunContext ctx{.params = req.params,
                 .outDir = staging,
                 .dataDir = req.dataDir,
                 .progress = progress,
                 .stop = req.stop,
                 .resumeDir = kept ? resumeDir : fs::path{}};
  std::expected<RigResult, std::string> result = std::unexpected(std::string("not run"));
  const auto wallStart = std::chrono::steady_clock::now();
  try {
    auto rig = custom ? std::move(custom) : info->make();
    result = rig->run(ctx);
  } catch (const Interrupted&) {
    fs::remove_all(staging, ec);
    out.message = "interrupted by the user";
    if (const int n = keptSubRuns(resumeDir); n > 0)
      out.message += fmt::format("; {} record(s) of finished sub-runs and checkpoints are kept in {}: the same command goes on from them", n, resumeDir.string());
    finish(store::RunStatus::Interrupted, nullptr, {});
    return out;
  } catch (const std::exception& e) {
    result = std::unexpected(std::string(e.what()));
  }
  if (!result) {
    fs::remove_all(staging, ec);
    out.message = result.error();
    finish(store::RunStatus::Failed, nullptr, {});
    return out;
  }

  // Publish: the rig's files and the config first, result.json last.
  result->rig = req.rigName;
  result->extra["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  std::vector<std::string> files = {"config.json"};
  for (const auto& [name, text] : req.extraFiles) files.push_back(name);
  for (const auto& f : result->files) files.push_back(f);
  result->files = files;
  if (!writeStaged("result.json", result->toJson(req.params).dump(2) + "\n")) {
    fs::remove_all(staging, ec);
    finish(store::RunStatus::Failed, nullptr, {});
    return out;
  }
  files.push_back("result.json");
  // The files reach the disk before their names do (a crash of the machine, not only of the
  // process, leaves no published name on a file that was never written out).
  for (const auto& f : files) {
    if (auto ok = store::syncFile(staging / f); !ok) {
      out.message = ok.error();
      fs::remove_all(staging, ec);
      finish(store::RunStatus::Failed, nullptr, {});
      return out;
    }
  }
  std::vector<std::string> published;
  for (const auto& f : files) {
    fs::path dst = req.outDir / f;
    fs::create_directories(dst.parent_path(), ec);
    fs::rename(staging / f, dst, ec);
    if (ec) {
      out.message = fmt::format("cannot move '{}' into '{}': {}", f, req.outDir.string(), ec.message());
      fs::remove_all(staging, ec);
      finish(store::RunStatus::Failed, nullptr, published);
      return out;
    }
    published.push_back(fs::absolute(dst).string());
  }
  fs::remove_all(staging, ec);
  fs::remove_all(resumeDir, ec);  // the run is whole: nothing to resume
  (void)store::syncFile(req.outDir);  // the renames (best effort)
  out.result = std::move(*result);
  finish(store::RunStatus::Done, summary(*out.result), published);
  return out;
}

}  // namespace dem::rigs
