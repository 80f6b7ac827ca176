#pragma once
/// The run store: one SQLite database that records every rig run (docs: README "Run records").
///
/// Every write is one SQLite transaction in WAL mode, so a process killed at any instant leaves
/// the database consistent: finished runs stay intact, and the killed run stays 'running' with
/// a dead process, which `list()` reports as `Interrupted` (see RunRecord::processAlive).
#include <cstdint>
#include <expected>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem::store {

/// Life cycle of a run.
enum class RunStatus { Running, Done, Failed, Interrupted };

/// "running", "done", "failed", "interrupted".
const char* toString(RunStatus s);
/// Inverse of toString; nullopt for an unknown word.
std::optional<RunStatus> parseRunStatus(const std::string& s);

/// What a run is when it starts.
struct NewRun {
  std::string rig;                  ///< registry name of the rig
  nlohmann::json params;            ///< fully resolved parameters (flat key -> value)
  std::uint64_t seed = 0;           ///< random seed of the run
  std::string codeVersion;          ///< version and git commit
  std::string outDir;               ///< output folder
  std::string campaign;             ///< campaign name, empty for a lone run
  std::string pointKey;             ///< design-point key inside a campaign (for resume)
};

/// One stored run.
struct RunRecord {
  std::int64_t id = 0;
  std::string rig;
  nlohmann::json params;
  std::uint64_t seed = 0;
  std::string codeVersion;
  std::string startedAt;            ///< ISO 8601 UTC
  std::string endedAt;              ///< ISO 8601 UTC, empty while running
  RunStatus status = RunStatus::Running;   ///< as stored
  nlohmann::json measured;          ///< measured quantities (object), null until done
  std::vector<std::string> files;   ///< paths of the run's output files
  std::string outDir;
  std::string campaign;
  std::string pointKey;
  std::string message;              ///< error or interruption message
  std::int64_t pid = 0;             ///< process that ran it
  std::int64_t pidStartTicks = 0;   ///< that process's start time (guards against pid reuse)
  bool processAlive = false;        ///< for Running: is that process still alive now?
  /// Status as a user should read it: a 'running' record whose process is gone is Interrupted.
  RunStatus effectiveStatus() const {
    return status == RunStatus::Running && !processAlive ? RunStatus::Interrupted : status;
  }
};

/// Filter for list(); empty fields match everything.
struct RunFilter {
  std::string rig;
  std::optional<RunStatus> status;  ///< compared with effectiveStatus()
  std::string campaign;
  std::string pointKey;
  std::int64_t limit = 0;           ///< 0 = no limit (newest first)
};

/// Handle on the SQLite run database. Not thread-safe: one per thread.
class RunStore {
 public:
  /// Opens (and creates if needed) the database at `path`, creating its folder.
  static std::expected<RunStore, std::string> open(const std::string& path);

  RunStore(RunStore&&) noexcept;
  RunStore& operator=(RunStore&&) noexcept;
  ~RunStore();

  /// Records a new run as 'running' by this process; returns its id.
  std::expected<std::int64_t, std::string> begin(const NewRun& run);
  /// Marks a run done/failed/interrupted with its measurements and files (one transaction).
  std::expected<void, std::string> finish(std::int64_t id, RunStatus status,
                                          const nlohmann::json& measured,
                                          const std::vector<std::string>& files,
                                          const std::string& message = {});
  /// The runs recorded in folder `from` now live in `to` (the folder was renamed): their out_dir
  /// and the paths of their files under `from` are rewritten (one transaction); returns how many.
  std::expected<int, std::string> relocate(const std::string& from, const std::string& to);
  /// Runs matching the filter, newest first.
  std::expected<std::vector<RunRecord>, std::string> list(const RunFilter& filter = {}) const;
  /// One run by id.
  std::expected<RunRecord, std::string> get(std::int64_t id) const;
  /// Marks every 'running' record whose process is gone as 'interrupted'; returns how many.
  std::expected<int, std::string> reapDead();
  /// SQLite's integrity check: "ok" or the problems found.
  std::string integrityCheck() const;
  /// Path of the database file.
  const std::string& path() const { return mPath; }

 private:
  struct Impl;
  RunStore(std::unique_ptr<Impl> impl, std::string path);
  std::unique_ptr<Impl> mImpl;
  std::string mPath;
};

/// Current UTC time as ISO 8601 with milliseconds ("2026-12-14T16:42:48.123Z").
std::string utcNow();
/// True if process `pid` exists and started at `startTicks` (0 = don't check).
bool processAlive(std::int64_t pid, std::int64_t startTicks);
/// Start time of the current process in clock ticks since boot (from /proc/self/stat).
std::int64_t selfStartTicks();

}  // namespace dem::store
