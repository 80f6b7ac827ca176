#pragma once
/// The finished sub-runs of a rig run that takes minutes or hours (the shear box's loads and
/// replicates, the piling box's replicates and the checkpoints of the one in progress), kept so
/// that an interrupted or killed run, started again into the same folder with the same settings
/// and build, goes on from where it stopped instead of from the start.
///
/// They live in `outDir/.resume/` (RunContext::resumeDir), beside the staging folder but not
/// inside it, so that they survive the staging folder's removal. `stamp.json` there names the
/// rig, the build and the resolved settings: a folder written by other settings or another
/// build is cleared before the run starts (openResumeDir), and a finished run removes it.
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem::rigs {

/// Makes `dir` hold the sub-runs of exactly this run: a stamp that differs (or cannot be read)
/// clears the folder first. Returns how many records it holds from an earlier try (keptSubRuns).
std::expected<int, std::string> openResumeDir(const std::filesystem::path& dir, const nlohmann::json& stamp);
/// How many records (finished sub-runs, checkpoint states) `dir` holds (0 if none, or no such folder).
int keptSubRuns(const std::filesystem::path& dir);

/// One rig run's view of its resume folder; an empty folder path keeps nothing (rigs run
/// outside executeRun, e.g. in tests).
class ResumeCache {
 public:
  explicit ResumeCache(std::filesystem::path dir) : mDir(std::move(dir)) {}

  bool enabled() const { return !mDir.empty(); }
  /// The record `name` saved by an earlier try, or nothing (none, or not readable JSON).
  std::optional<nlohmann::json> load(const std::string& name) const;
  /// Saves the record `name` (atomically: a kill leaves the old record or the new one).
  std::expected<void, std::string> save(const std::string& name, const nlohmann::json& record) const;
  /// Keeps a copy of the finished file `file` (a film of the sub-run) under its file name.
  std::expected<void, std::string> keepFile(const std::filesystem::path& file) const;
  /// keepFile() of the files `names` in `dir`, up to the first that fails.
  std::expected<void, std::string> keepFiles(const std::vector<std::string>& names, const std::filesystem::path& dir) const;
  /// Copies the kept file `fileName` to `dst`; false if none was kept or the copy failed.
  bool restoreFile(const std::string& fileName, const std::filesystem::path& dst) const;
  /// restoreFile() of every name in the JSON list `names` into `dir`; false if `names` is not a
  /// list of strings or a file was not kept.
  bool restoreFiles(const nlohmann::json& names, const std::filesystem::path& dir) const;
  /// Where the file `fileName` of the folder lies (for files the rig writes itself, such as an
  /// engine checkpoint).
  std::filesystem::path path(const std::string& fileName) const { return mDir / fileName; }
  /// Removes the kept file `fileName` (a record is `name + ".json"`), if there is one.
  void remove(const std::string& fileName) const;

 private:
  std::filesystem::path mDir;
};

}  // namespace dem::rigs
