#pragma once
/// Calibration campaigns: an experimental design over rig runs, run in parallel, recorded in
/// the run store, resumable, and analysed into a report.
///
/// Resume: every run of a campaign carries the campaign name and a point key that encodes the
/// design point (its index, replicate and every parameter value of the run). A restarted
/// campaign asks the store which keys are already 'done' and runs only the others, so after a
/// kill at any moment each design point ends up run to completion exactly once.
#include <atomic>
#include <cstdint>
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/anova.hpp"
#include "calib/design.hpp"
#include "rigs/progress.hpp"

namespace dem::calib {

/// One factor of a campaign: a rig parameter and its range (or explicit levels).
struct CampaignFactor {
  std::string key;              ///< rig parameter key, e.g. "interaction.soybean-soil.restitution"
  std::string name;             ///< short column name (default: the key's last part)
  double low = 0.0, high = 1.0; ///< natural values at coded -1 / +1
  std::vector<double> levels;   ///< explicit levels (sweep design)
};

/// What to run (the content of PLAN.toml, see README "Calibration campaigns").
struct CampaignPlan {
  std::string name;                    ///< campaign name (store key)
  std::string rig;                     ///< registry name of the rig
  std::string response = "instrument"; ///< "instrument" or "truth" mean of the rig's quantity
  std::string design = "box_behnken";  ///< full_factorial | fractional | plackett_burman | box_behnken |
                                       ///< central_composite | sweep | path
  int centrePoints = 3;
  int plackettBurmanRuns = 12;
  std::vector<std::string> generators; ///< fractional factorial generators ("D=AB")
  int replicates = 1;                  ///< rig runs per design point (different random seeds)
  int jobs = 0;                        ///< concurrent rig runs (0 = all cores)
  std::string model = "quadratic";     ///< response-surface order for the analysis
  std::optional<double> target;        ///< also report the optimum for this target value
  std::vector<CampaignFactor> factors;
  std::vector<std::vector<double>> pathPoints;  ///< design = path: natural values per point
  nlohmann::json fixed = nlohmann::json::object();  ///< settings for every run (flat key -> value)
  std::uint64_t seed = 1;              ///< base random seed (point replicate r uses seed + r)
  /// Each design run gets its own random seed (point i, replicate r: seed + i * replicates + r),
  /// so that repeated points (centre points) sample the scatter of the packing or pose as pure
  /// error instead of repeating one run bit for bit, and no factor is confounded with it.
  bool seedPerPoint = false;
  std::optional<double> labMean;       ///< sweep: the lab value to match
  double labBand = 0.0;                ///< sweep: half-width of the lab band
  std::string source = "plan";         ///< the file the plan was read from (named in its errors)
};

struct CampaignOptions {
  std::filesystem::path outDir;        ///< campaign folder (runs/, report.md, results.csv)
  std::filesystem::path storePath;     ///< run store database
  std::filesystem::path dataDir;
  std::string codeVersion;
  rigs::Progress* progress = nullptr;
  const std::atomic<bool>* stop = nullptr;
};

/// One rig run of the campaign.
struct CampaignPoint {
  int index = 0;                       ///< design row (standard order)
  int replicate = 0;
  std::vector<double> natural;         ///< factor values
  std::string pointKey;
  std::optional<double> response;      ///< the run's response, once done
  std::int64_t runId = 0;
  bool reused = false;                 ///< finished in an earlier invocation
  std::string error;                   ///< failure message
};

struct CampaignResult {
  Design design;
  std::vector<CampaignPoint> points;
  int ran = 0, reused = 0, failed = 0;
  bool interrupted = false;
  double wallSeconds = 0.0;
  std::optional<ResponseSurfaceAnalysis> analysis;  ///< when the design supports a fit
  std::filesystem::path report;        ///< report.md
};

/// The design a plan asks for.
std::expected<Design, std::string> campaignDesign(const CampaignPlan& plan);

/// Runs (or resumes) a campaign and writes its report. Errors in the plan (unknown rig, a
/// factor key the rig does not know, a value out of range) come back before any run starts.
std::expected<CampaignResult, std::string> runCampaign(const CampaignPlan& plan, const CampaignOptions& options);

/// Reads a plan from the JSON form of PLAN.toml (nested: tables are objects, [[factor]] an
/// array); `set` must already be flattened to dotted keys. `source` names the file for errors.
std::expected<CampaignPlan, std::string> planFromJson(const nlohmann::json& doc, const std::string& source);

}  // namespace dem::calib
