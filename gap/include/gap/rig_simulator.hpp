#pragma once
/// The real Simulator: runs each asked quantity's rig (drop_tower, tilting_box, ramp_45,
/// piling_box, direct_shear, sphere_drop) in-process through the rigs' Rig API with the model's
/// configuration (baseline settings + the effects' settings of gap/effects.json), at a preset
/// (quick by default), one rig run per replicate (run.reps = 1, run.random_seed = seed + r, as
/// a rig numbers its replicates), and returns the instrument's values (what the lab reads). A
/// drop-tower run whose camera sees no rebound at all reads e = 0 (counted in the stats).
///
/// Configuration keys (Model::baseParams and the composed effect keys) are the rigs' own
/// settings (`seedlab run RIG --help`). A key is passed to every rig whose schema has it; keys
/// no rig knows are an error naming the key. Three conveniences:
///   - "{seed}" in a key is the seed kind of the quantity ("interaction.{seed}-soil.restitution");
///   - "RIG:key" sets the key on that rig only ("drop_tower:camera.fps");
///   - "per_seed": {"soybean": {key: value}} sets keys for one seed kind only, and the baselines
///     of paper_baselines.hpp' "materials.seed_soil.<field>" means "interaction.{seed}-soil.<field>".
/// Integer settings get the rounded value. A quantity's condition is a list of "key=value" items
/// (';' or ',' separated) of rig settings, plus "drop_height=<v><unit>" for drop.height_m.
///
/// Results are cached in memory by (rig, resolved settings, random seed): an effect that does not
/// change a rig's settings reuses that rig's runs. Runs execute on `jobs` threads (each rig run
/// single-threaded; no fork, so OpenMP is safe).
#include <atomic>
#include <cstdint>
#include <expected>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "gap/effects.hpp"
#include "gap/simulator.hpp"

namespace dem::gap {

/// Settings of the rig simulator.
struct RigSimulatorOptions {
  std::filesystem::path dataDir;      ///< the project's data folder (data/paper/...)
  std::string preset = "quick";       ///< run.preset of every run
  int jobs = 1;                       ///< concurrent rig runs (>= 1)
  int defaultReps = 3;                ///< replicates when the model sets no run.reps
  bool truth = false;                 ///< return the engine-state truth instead of the instrument reading
  std::filesystem::path scratchDir;   ///< rig runs write their files here, removed after (empty: system temp)
  std::function<void(const std::string&)> log;  ///< one line per simulator call (null: silent)
  const std::atomic<bool>* stop = nullptr;      ///< Ctrl-C
  /// Finished rig runs are kept in this file: read when the simulator is made, rewritten
  /// (atomically) after every call that ran something, also when a run of the call failed or was
  /// interrupted. A second invocation with the same file therefore resumes where the first
  /// stopped. Empty: memory only.
  std::filesystem::path cacheFile;
  std::string codeVersion;  ///< the build: a cache file written by another build (or with another truth/preset) is not used
};

/// Counters of a rig simulator (all calls of all copies).
struct RigSimulatorStats {
  long calls = 0;        ///< simulator calls
  long runs = 0;         ///< rig runs executed (one replicate each)
  long cacheHits = 0;    ///< replicate runs served from the cache
  double runSeconds = 0.0;  ///< wall time spent inside rig runs, summed over threads (unit: s)
  long noRebound = 0;    ///< drop-tower runs whose camera saw no rebound: read as e = 0 (H2 = 0)
  long noSlip = 0;       ///< tilting-box runs that reached tilt.max_deg without a slip: read as tan(max_deg)
};

/// The rig settings (overrides, before the rig's defaults) of one quantity under a composed
/// configuration; errors name the key. Exposed for the tests.
std::expected<nlohmann::json, std::string> rigOverrides(const nlohmann::json& composedConfig, const Quantity& q,
                                                        const std::string& preset = "quick");

/// A rig simulator over `catalogue` (copied). `stats`, if given, is updated by every call.
Simulator makeRigSimulator(const EffectCatalogue& catalogue, const RigSimulatorOptions& options,
                           std::shared_ptr<RigSimulatorStats> stats = nullptr);

/// A factory of rig simulators for the blind test. With shareCache = false each simulator has
/// its own cache. With shareCache = true they share one memo of rig runs keyed by (rig, every
/// resolved setting, random seed): it holds only deterministic outputs of the rigs for settings
/// a caller asked for, and the generator and the diagnoser use different random seeds, so no
/// information about a hidden draw passes through it; it saves re-running the same baseline
/// and switch effects for every draw.
SimulatorFactory rigSimulatorFactory(const EffectCatalogue& catalogue, const RigSimulatorOptions& options,
                                     std::shared_ptr<RigSimulatorStats> stats = nullptr, bool shareCache = false);

}  // namespace dem::gap
