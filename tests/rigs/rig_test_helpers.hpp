#pragma once
// Shared by the rig tests: run a rig in-process on the paper's materials, without video, into
// a fresh temporary folder.
#include <expected>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "rigs/params.hpp"
#include "rigs/progress.hpp"
#include "rigs/rig.hpp"

namespace dem::rigs::test {

inline std::filesystem::path tempDir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("seedlab_rig_test_" + name);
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

}  // namespace dem::rigs::test
