#pragma once
/// Single-factor sweeps (the paper's Figs 10, 12 and 14): one rig run per value of one
/// setting, run in parallel (each run single-threaded), every run recorded in the run store
/// through executeRun under one campaign name; the table of instrument and truth mean +/- SD
/// per value, the lab's value and band from lab_measurements.json, and the plot.
///
/// The matching against the lab band (calib::matchSweep) lives in calib, which depends on
/// rigs; the CLI (`seedlab sweep`) joins the two.
#include <atomic>
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "media/plot.hpp"
#include "rigs/rig.hpp"
#include "rigs/run_pipeline.hpp"

namespace dem::rigs {

/// What to sweep.
struct SweepRequest {
  std::string rigName;                 ///< registry name
  ParamSet base;                       ///< resolved parameters shared by every point
  std::string key;                     ///< the swept setting (a real or integer key of the rig's schema)
  std::vector<double> values;          ///< its values, in sweep order (unit: the key's)
  std::filesystem::path outDir;        ///< each point runs into outDir/point-<i>
  std::filesystem::path dataDir;       ///< the project's data folder
  std::string storePath;               ///< run store database; empty = not recorded
  std::string campaign;                ///< campaign name of every run (e.g. "sweep-drop_tower-<time>")
  std::string codeVersion;             ///< recorded with every run
  int jobs = 1;                        ///< concurrent runs (>= 1); each run uses run.threads = 1
  Progress* progress = nullptr;        ///< notes, one line per finished point (null = silent)
  const std::atomic<bool>* stop = nullptr;  ///< Ctrl-C: running points are interrupted, no new ones start
};

/// One point of a sweep.
struct SweepPoint {
  double value = 0.0;                   ///< the swept setting's value (unit: the key's)
  std::filesystem::path dir;            ///< the run's folder
  store::RunStatus status = store::RunStatus::Failed;
  std::int64_t runId = 0;               ///< 0 if not recorded
  std::string message;                  ///< error / interruption message ("not run: ..." for a point never started)
  std::optional<RigResult> result;      ///< set when the run is done
  bool reused = false;                  ///< finished by an earlier sweep into the same folder, with the same settings
  double wallSeconds = 0.0;             ///< wall-clock time of the run (unit: s)
};

/// The whole sweep.
struct SweepResult {
  std::string rig, key;
  std::string quantity, unit;           ///< of the rig's result (from the first done point)
  std::vector<SweepPoint> points;       ///< in sweep order
  double wallSeconds = 0.0;             ///< wall-clock time of the sweep (unit: s)
  /// Points that finished.
  std::size_t doneCount() const;
};

/// Runs every point. Errors before anything runs (unknown rig, key not in the schema or not
/// numeric, a value out of range, no values, jobs < 1) are one clear line; a point that fails
/// is reported in its SweepPoint and does not stop the others.
std::expected<SweepResult, std::string> runSweep(const SweepRequest& request);

/// The lab's value of a rig's quantity for one seed kind, with a band for the plot.
struct LabReference {
  double mean = 0.0;                    ///< lab mean in the rig's unit
  double band = 0.0;                    ///< half-width of the band (unit: the rig's)
  std::string label;                    ///< e.g. "lab (soybean) 0.193 +/- 10 %"
  std::string source;                   ///< where it came from (file and key)
};

/// Looks up lab_measurements.json: drop_tower -> apparent_restitution, tilting_box ->
/// apparent_static_friction (converted to degrees, atan(mu), when the rig's unit is "deg"),
/// ramp_45 -> horizontal_distance_mm (converted to m when the unit is "m"), per seed kind.
/// `bandFraction` gives the band as a fraction of the lab mean (the paper states no SD).
/// nullopt when the file has no value for that rig and seed (e.g. sphere_drop, the sphere).
std::optional<LabReference> labReference(const std::filesystem::path& labFile, const std::string& rig,
                                         const std::string& seedKind, const std::string& unit, double bandFraction);

/// sweep.csv: value, n, instrument mean and SD, truth mean and SD, status, run id, folder, wall time.
std::string sweepCsv(const SweepResult& sweep);

/// The plot: instrument mean +/- SD per value (and truth, dashed), the lab band and mean.
media::Plot sweepPlot(const SweepResult& sweep, const std::optional<LabReference>& lab);

}  // namespace dem::rigs
