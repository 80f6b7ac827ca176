#pragma once
/// One recorded rig run, start to finish: staging folder, run store record, result.json,
/// atomic publication of the files. Shared by the CLI, calibration campaigns and diagnosis.
///
/// Output layout of a finished run in `outDir`:
///   config.json   the fully resolved parameters (with the random seed)
///   result.json   the fixed-layout result (RigResult::toJson), written last
///   ...           the rig's own files (CSV series, PNG frames, MP4)
/// While running, everything goes to `outDir/.staging-<pid>`; only a finished run moves its
/// files into `outDir`, so a failed or killed run never leaves a half-written result. Long rigs
/// keep their finished sub-runs in `outDir/.resume` (rigs/resume.hpp), which the next try with
/// the same settings and build goes on from; a finished run removes it.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <map>
#include <optional>
#include <string>

#include "rigs/rig.hpp"
#include "store/run_store.hpp"

namespace dem::rigs {

struct RunRequest {
  std::string rigName;                       ///< registry name
  ParamSet params;                           ///< resolved against the rig's schema
  std::filesystem::path outDir;              ///< created if missing; a finished run in it (result.json) is moved to outDir.run-N first, unless `replace`
  bool replace = false;                      ///< write over a finished run in outDir instead (campaign folders, whose runs have the same settings; demos)
  std::filesystem::path dataDir;
  store::RunStore* store = nullptr;          ///< null = not recorded
  std::string campaign, pointKey;            ///< campaign bookkeeping (empty for a lone run)
  std::string codeVersion;
  std::map<std::string, std::string> extraFiles;  ///< written into the run folder first (name -> text)
  Progress* progress = nullptr;
  const std::atomic<bool>* stop = nullptr;
};

struct RunOutcome {
  store::RunStatus status = store::RunStatus::Failed;
  std::int64_t runId = 0;                    ///< 0 if not recorded
  std::optional<RigResult> result;           ///< set when Done
  std::string message;                       ///< error / interruption message
  bool refused = false;                      ///< Rig::check() refused the settings: no folder, no record
  std::filesystem::path archived;            ///< where the finished run that was in outDir went (empty: there was none)
};

/// Runs the rig and records it. Never throws; errors come back in RunOutcome::message.
RunOutcome executeRun(const RunRequest& request);
/// The same with a rig made by the caller instead of the registry's (e.g. the rig on another
/// engine: liggghts::makeLiggghtsRig); null = the registry's. request.rigName names it in the store.
RunOutcome executeRun(const RunRequest& request, std::unique_ptr<Rig> rig);

}  // namespace dem::rigs
