#pragma once
/// The diagnosis of docs/gap.md: where the simulation and the lab disagree (per-quantity
/// standardised gaps, curve segments, history matching), which effect explains it (each effect
/// fitted within its prior, ranked by explained gap with bootstrap intervals, penalised when it
/// helps one rig and hurts another, confusable pairs named, greedy combinations), and how far the
/// gap shrinks. gap/ composes models and calls the Simulator; it never touches a rig's output.
#include <cstdint>
#include <expected>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gap/effects.hpp"
#include "gap/lab_data.hpp"
#include "gap/simulator.hpp"
#include "gap/statistics.hpp"

namespace dem::gap {

/// Settings of a diagnosis. Defaults suit a synthetic or quick-preset simulator.
struct DiagnosisOptions {
  /// Baseline parameters that history matching samples and that may be refitted with every
  /// effect (keys are Model::baseParams keys, ranges are the calibration ranges).
  std::vector<EffectParam> baselineSpace;
  bool refitBaseline = true;   ///< refit baselineSpace together with each effect (same budget for all)
  int fitBudget = 200;         ///< simulator calls per fit, the same for every effect and combination
  int fitStarts = 3;           ///< multi-starts per fit (budget shared)
  double discrepancyCv = 0.0;  ///< model-discrepancy SD as a fraction of |lab mean| (unit: 1)
  double implausibilityCutoff = 3.0;  ///< history matching cut-off on max I (unit: 1)
  int historySamples = 128;    ///< Latin hypercube samples of baselineSpace (0: skip history matching)
  int bootstrap = 200;         ///< bootstrap resamples of replicates for intervals (0: none)
  double rigPenalty = 1.0;     ///< weight of a rig's gap increase in the score (unit: 1)
  double paramPenalty = 2.0;   ///< chi^2 charged per fitted effect parameter in the score (2: AIC), so a more flexible effect must fit better, not just fit noise
  int simReplicates = 0;       ///< replicates per simulated quantity, set as "run.reps" on every model (0: as the model says)
  double collinearCosine = 0.95;  ///< |cos| of predicted-change vectors (from the recalibrated baseline) above which two effects are confusable; only effects that lower chi^2 beyond the recalibration by paramPenalty per parameter are compared
  double equalFitRatio = 0.25; ///< and whose remaining chi^2 differ by less than this fraction (or both lie within the replicate noise, chi^2 95 % quantile)
  bool greedy = true;          ///< run greedy forward selection of combinations
  int maxCombination = 3;      ///< largest combination tried
  double greedyMinGainPerParam = 2.0;  ///< an added effect must lower the total chi^2 by this per parameter (AIC)
  std::vector<std::string> effects;    ///< effects to try (empty: the whole catalogue)
  std::vector<Quantity> probeQuantities;  ///< extra rigs/conditions that may separate confusable effects (empty: one canonical quantity per declared rig not in the data)
  std::vector<Quantity> predictQuantities;  ///< quantities the lab data lack (the piling angle) predicted with the baseline and the selected model
  bool parameterErrors = true; ///< compute EffectFit::paramSe
  bool useSurrogates = false;  ///< fit on quadratic surrogates of the simulator, then verify with a real run
  int surrogateValidationCalls = 4;  ///< held-out real calls per surrogate
  std::uint64_t seed = 1;      ///< seed of the simulator replicates (common random numbers) and of the designs
};

/// The gap of one quantity, with an interval from the replicates.
struct QuantityGap {
  Quantity q;                ///< the quantity
  GapValue value;            ///< sim vs lab
  double gapLo = 0.0;        ///< 2.5 % bootstrap quantile of sim - lab (unit: quantity)
  double gapHi = 0.0;        ///< 97.5 % bootstrap quantile of sim - lab (unit: quantity)
};

/// The gap of a curve per named segment.
struct CurveGap {
  Quantity q;                     ///< the observation the curve belongs to
  std::string kind;               ///< curve kind
  std::vector<std::pair<std::string, double>> segments;  ///< (segment, RMS standardised gap over it)
  std::string worstSegment;       ///< the segment with the largest gap
  double worstGap = 0.0;          ///< its RMS standardised gap (unit: 1)
};

/// The "where" part for one model.
struct GapTable {
  std::vector<QuantityGap> gaps;   ///< one per lab observation
  std::vector<CurveGap> curves;    ///< for observations with curves (lab and sim)
  double total = 0.0;              ///< sum of squared standardised gaps (chi^2, unit: 1)
  std::map<std::string, double> perRig;  ///< chi^2 per rig
  double maxImplausibility = 0.0;  ///< max I over quantities
};

/// History matching over the baseline space.
struct HistoryMatch {
  int samples = 0;            ///< Latin hypercube samples run
  int nonImplausible = 0;     ///< samples with max I <= cut-off
  double fraction = 0.0;      ///< nonImplausible / samples
  double cutoff = 3.0;        ///< the cut-off used
  bool structural = false;    ///< no sample fits every quantity at once: the gap is structural
  double bestMaxImplausibility = 0.0;   ///< smallest max I found
  nlohmann::json bestParams = nlohmann::json::object();  ///< baseline values of that sample
  std::string worstQuantityAtBest;      ///< key of the quantity that is worst there
};

/// One model fitted to the lab data (an effect, a combination, or the baseline refitted alone).
struct EffectFit {
  std::vector<std::string> effects;  ///< switched-on effects (empty: baseline refit)
  Model model;                       ///< the fitted model
  GapTable after;                    ///< gaps with the fitted model
  std::vector<SimResult> sim;        ///< its simulated replicates
  double explained = 0.0;            ///< 1 - chi2_after / chi2_before (unit: 1)
  double explainedLo = 0.0;          ///< 2.5 % bootstrap quantile
  double explainedHi = 0.0;          ///< 97.5 % bootstrap quantile
  double penalty = 0.0;              ///< sum over rigs of chi^2 increases / chi2_before (unit: 1)
  double score = 0.0;                ///< explained - rigPenalty * penalty - paramPenalty * k / chi2_before (the ranking key)
  std::vector<std::string> rigsHelped;  ///< rigs whose chi^2 fell
  std::vector<std::string> rigsHurt;    ///< rigs whose chi^2 rose
  int evaluations = 0;               ///< simulator calls used by the fit
  /// Standard errors of the fitted effect parameters (in Model::effects order, unit: each
  /// parameter's) from the Gauss-Newton covariance (J^T J)^-1 of the standardised gaps at the
  /// optimum, all fitted parameters (baseline too) included; NaN where J^T J is singular.
  /// Costs one extra simulator call per fitted parameter (outside the fit budget).
  std::vector<double> paramSe;
  bool surrogate = false;            ///< fitted on a surrogate (then verified by a real run)
  double surrogateValidationRms = 0.0;  ///< the surrogate's validation error (standardised RMS)
  /// Fitted value of each effect's strength (params[0]) by effect name.
  double strength(const std::string& effect) const;
};

/// Two effects the data cannot tell apart.
struct ConfusablePair {
  std::string a, b;               ///< the effects
  double cosine = 0.0;            ///< cosine of their predicted-change vectors on the observed quantities
  double chi2A = 0.0, chi2B = 0.0;  ///< their remaining chi^2
  std::string separatingQuantity; ///< key of the probe quantity (rig/seed/condition) that separates them best ("" if none)
  double separation = 0.0;        ///< |difference of their predictions| / sigma there (unit: 1)
  std::string advice;             ///< a sentence: which extra rig or condition to run
};

/// A step of greedy forward selection.
struct CombinationStep {
  std::vector<std::string> effects;  ///< the combination after this step
  double chi2 = 0.0;                 ///< its remaining chi^2
  double explained = 0.0;            ///< its explained fraction
  bool accepted = false;             ///< whether the step passed the AIC gain test
};

/// A plot the media library will draw later: a title and named series.
struct PlotSpec {
  std::string title;   ///< e.g. "gap per rig before and after"
  std::string kind;    ///< "bar" | "line"
  std::string xLabel, yLabel;  ///< axis labels with units
  std::vector<std::string> categories;  ///< x categories for bar plots
  std::vector<std::pair<std::string, std::vector<double>>> series;  ///< (name, values)
};

/// A quantity the lab data do not hold, predicted by the baseline and by the selected model.
struct Prediction {
  Quantity q;         ///< the predicted quantity
  SimResult baseline; ///< replicates with the baseline as given
  SimResult selected; ///< replicates with the selected model (DiagnosisResult::best)
};

/// Everything the diagnosis finds.
struct DiagnosisResult {
  std::string labName;             ///< LabDataSet::name
  Model baseline;                  ///< the model as given
  GapTable before;                 ///< where: baseline gaps
  std::vector<SimResult> baselineSim;  ///< baseline replicates
  HistoryMatch history;            ///< joint fit check of the baseline space
  EffectFit baselineRefit;         ///< the baseline parameters refitted alone (same budget)
  std::vector<EffectFit> ranking;  ///< single effects, best score first
  std::vector<ConfusablePair> confusable;  ///< effects the data cannot tell apart
  std::vector<CombinationStep> greedySteps;  ///< greedy forward selection
  EffectFit best;                  ///< the selected model (best single effect or accepted combination)
  std::vector<QuantityGap> remaining;  ///< how far: gaps of `best` with intervals
  std::vector<Prediction> predictions; ///< options.predictQuantities, baseline vs selected model
  std::vector<PlotSpec> plots;     ///< plot hooks
  std::vector<std::string> notes;  ///< assumptions (assumed SDs, surrogates used, ...)
  int simulatorCalls = 0;          ///< calls made in all
  /// The top effect's name ("" if there is none).
  std::string topEffect() const;
};

/// The gaps of simulated results against the lab data (discrepancy as a CV of |lab|).
GapTable computeGapTable(const LabDataSet& lab, const std::vector<SimResult>& sim, double discrepancyCv = 0.0);

/// History matching of the baseline space: a seeded Latin hypercube through the simulator,
/// max implausibility per sample; structural when no sample has max I <= cut-off.
HistoryMatch historyMatch(const Simulator& sim, const LabDataSet& lab, const Model& baseline,
                          const DiagnosisOptions& options);

/// Fits one model: the effects in `effects` (all their parameters within the prior) plus, when
/// options.refitBaseline, the baseline space, with options.fitBudget simulator calls.
std::expected<EffectFit, std::string> fitEffects(const Simulator& sim, const EffectCatalogue& catalogue,
                                                 const LabDataSet& lab, const Model& baseline,
                                                 const std::vector<std::string>& effects,
                                                 const DiagnosisOptions& options, const GapTable& before,
                                                 const std::vector<SimResult>& baselineSim);

/// The whole diagnosis.
std::expected<DiagnosisResult, std::string> diagnose(const Simulator& sim, const EffectCatalogue& catalogue,
                                                     const LabDataSet& lab, const Model& baseline,
                                                     const DiagnosisOptions& options);

/// The canonical quantity a rig measures (restitution, static_friction, distance,
/// peak_shear_stress, angle_of_repose) for a seed.
Quantity canonicalQuantity(const std::string& rig, const std::string& seed);
/// The rig's canonical quantity for every seed the lab data measure (sorted; the soil for the
/// shear box): what a rig missing from the data would be asked to predict.
std::vector<Quantity> canonicalQuantities(const LabDataSet& lab, const std::string& rig);

/// Leave-one-rig-out check.
struct LeaveOneRigOut {
  std::string heldOut;                 ///< the held-out rig
  std::vector<std::string> effects;    ///< effects selected without it
  double chi2Baseline = 0.0;           ///< held-out chi^2 of the baseline as given
  double chi2BaselineRefit = 0.0;      ///< of the baseline refitted on the other rigs
  double chi2Predicted = 0.0;          ///< of the selected model fitted on the other rigs
  bool beatsBaseline = false;          ///< chi2Predicted < min(chi2Baseline, chi2BaselineRefit)
  std::vector<QuantityGap> predicted;  ///< held-out gaps of the prediction
};

/// Diagnoses without `rig`, then predicts it with the selected model and with the baseline.
std::expected<LeaveOneRigOut, std::string> leaveOneRigOut(const Simulator& sim, const EffectCatalogue& catalogue,
                                                          const LabDataSet& lab, const Model& baseline,
                                                          const std::string& rig, const DiagnosisOptions& options);

/// The JSON of a diagnosis (the file programs read).
nlohmann::json diagnosisToJson(const DiagnosisResult& result);
/// The Markdown report (the file people read).
std::string diagnosisToMarkdown(const DiagnosisResult& result);
/// Writes diagnosis.md and diagnosis.json into outDir (created).
std::expected<void, std::string> writeDiagnosisReport(const DiagnosisResult& result, const std::filesystem::path& outDir);

}  // namespace dem::gap
