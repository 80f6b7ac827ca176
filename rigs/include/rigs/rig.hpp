#pragma once
/// The rig interface and registry. A rig is the virtual twin of one lab apparatus: it builds
/// its walls and particles in a dem::World, drives the moving parts, and reads its quantity the
/// way the lab instrument does, beside the exact value from engine state ("truth").
#include <atomic>
#include <expected>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rigs/params.hpp"
#include "rigs/progress.hpp"

namespace dem::rigs {

/// Everything a rig run gets from its caller (the CLI, a test, a campaign).
struct RunContext {
  ParamSet params;                          ///< resolved and validated against the rig's schema
  std::filesystem::path outDir;             ///< folder to write files into (a staging folder)
  std::filesystem::path dataDir;            ///< the project's data folder (data/paper/...)
  Progress* progress = nullptr;             ///< never null while running (may be silent)
  const std::atomic<bool>* stop = nullptr;  ///< set when the user asks to stop (SIGINT)
  /// Where a long rig keeps its finished sub-runs so that an interrupted run can go on from them
  /// (rigs/resume.hpp; executeRun sets it to outDir/.resume); empty = keep nothing.
  std::filesystem::path resumeDir = {};
  bool stopRequested() const { return stop && stop->load(std::memory_order_relaxed); }
};

/// Values of one measured quantity over the replicates.
struct Series {
  std::vector<double> values;
  double mean() const;
  double sd() const;  ///< sample standard deviation (n - 1); 0 for fewer than 2 values
};

/// The outcome of a rig run. `toJson` gives result.json's fixed layout.
struct RigResult {
  std::string rig;
  std::string quantity;            ///< e.g. "restitution"
  std::string unit;                ///< e.g. "1", "deg", "mm", "kPa"
  Series instrument;               ///< what the lab instrument reads, per replicate
  Series truth;                    ///< the exact value from engine state, per replicate
  std::string preset;
  std::string engine = "seedlab";
  nlohmann::json extra = nlohmann::json::object();  ///< rig-specific details (per replicate data ...)
  std::vector<std::string> files;  ///< files written into RunContext::outDir (relative names)
  /// How the number came out beyond quantity = value, one line each (the demo's result card).
  std::vector<std::string> readingNotes;
  nlohmann::json toJson(const ParamSet& params) const;
  /// Reads back what toJson() wrote (result.json; a null value is NaN). The error names what is
  /// missing.
  static std::expected<RigResult, std::string> fromJson(const nlohmann::json& j);
};

/// Thrown inside a rig when RunContext::stopRequested() is seen; the caller records 'interrupted'.
struct Interrupted {};

/// One apparatus.
class Rig {
 public:
  virtual ~Rig() = default;
  /// Declares every setting the rig reads (the CLI validates against it).
  virtual ParamSchema schema() const = 0;
  /// Runs all replicates; errors are one clear line.
  virtual std::expected<RigResult, std::string> run(RunContext& ctx) = 0;
  /// The set-up errors a run would stop on at once (a settings combination the rig refuses, a
  /// materials file that does not load or lacks a pair), found without building anything:
  /// executeRun() calls it before it creates the run's folder or its record. The default loads
  /// data.materials, if the rig has it.
  virtual std::expected<void, std::string> check(const ParamSet& params, const std::filesystem::path& dataDir) const;
};

/// A registry entry.
struct RigInfo {
  std::string name;         ///< command-line name, e.g. "drop_tower"
  std::string description;  ///< one line
  std::function<std::unique_ptr<Rig>()> make;
};

/// Every registered rig, in display order.
const std::vector<RigInfo>& rigRegistry();
/// The entry for a name, or null.
const RigInfo* findRig(const std::string& name);

/// Settings every rig shares (run.*, engine.*, video.*), merged into each rig's schema.
ParamSchema commonSchema();

}  // namespace dem::rigs
