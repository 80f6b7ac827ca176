#pragma once
// Shared by the rig tests: run a rig in-process on the paper's materials, without video, into
// a fresh temporary folder.
#include <atomic>
#include <expected>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "rigs/params.hpp"
#include "rigs/progress.hpp"
#include "rigs/rig.hpp"
#include "rigs/run_pipeline.hpp"

namespace dem::rigs::test {

/// Runs `rig` through the pipeline (staging, resume folder, publication) into `dir`, unrecorded,
/// with the build "test"; `stop` as Ctrl-C would set it.
inline RunOutcome executeInto(const std::string& rig, const std::filesystem::path& dir, const ParamSet& params,
                              Progress* progress = nullptr, const std::atomic<bool>* stop = nullptr) {
  RunRequest req;
  req.rigName = rig;
  req.params = params;
  req.outDir = dir;
  req.dataDir = SEEDLAB_SOURCE_DIR "/data";
  req.codeVersion = "test";
  req.progress = progress;
  req.stop = stop;
  return executeRun(req);
}

/// The output folder of runRig(..., name).
inline std::filesystem::path runDir(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("seedlab_rig_test_" + name);
}

inline std::filesystem::path tempDir(const std::string& name) {
  auto d = runDir(name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// Resolves `overrides` against the rig's schema (paper materials, no video, one thread) and
/// runs it into tempDir(name).
template <class RigT>
std::expected<RigResult, std::string> runRig(nlohmann::json overrides, const std::string& name) {
  RigT rig;
  overrides["data.materials"] = SEEDLAB_SOURCE_DIR "/data/paper/materials.json";
  overrides["video.enabled"] = false;
  overrides["run.threads"] = 1;
  auto params = resolveParams(rig.schema(), overrides, "test");
  if (!params) return std::unexpected(params.error());
  Progress progress = Progress::silent();
  RunContext ctx;
  ctx.params = *params;
  ctx.outDir = tempDir(name);
  ctx.dataDir = SEEDLAB_SOURCE_DIR "/data";
  ctx.progress = &progress;
  return rig.run(ctx);
}

/// A small piling box (issue 6's test case): ~160 spheres of 6 mm, rolling resistance 0.3 so that
/// lone spheres can stand in a heap at all, a plane bed, paper materials, no video, one thread.
inline nlohmann::json pilingSmallCase() {
  return {{"data.materials", SEEDLAB_SOURCE_DIR "/data/paper/materials.json"},
          {"video.enabled", false},
          {"run.threads", 1},
          {"run.seed_kind", "sphere"},
          {"run.bed", "plane"},
          {"seed.diameter_m", 0.006},
          {"piling.box_length_m", 0.14},
          {"piling.box_depth_m", 0.018},
          {"piling.box_height_m", 0.12},
          {"piling.charge_length_m", 0.045},
          {"piling.charge_height_m", 0.045},
          {"piling.seed_count", 0},
          {"piling.volume_sd", 0.0},
          {"piling.rest_s", 0.1},
          {"piling.settle_max_s", 0.4},
          {"piling.max_time_s", 2.0},
          {"piling.still_speed_m_s", 0.01},
          // Rolling resistance so that spheres can stand in a heap at all.
          {"interaction.sphere-sphere.rolling_friction", 0.3},
          {"interaction.sphere-soil.rolling_friction", 0.3},
          {"interaction.sphere-sphere.static_friction", 0.6},
          {"interaction.sphere-soil.static_friction", 0.6}};
}

}  // namespace dem::rigs::test
