#pragma once
/// The blind synthetic check (docs/gap.md, "Withheld check"): a generator draws a hidden effect
/// and strength from the priors, runs a fresh simulator with it, adds realistic replicate noise
/// and writes ONLY a lab file; a diagnoser with another fresh simulator reads that file alone and
/// must name the effect and its strength. Generator and diagnoser share nothing but the file.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gap/diagnose.hpp"

namespace dem::gap {

struct BlindDraw;

/// Settings of the blind test.
struct BlindTestOptions {
  Model baseline;                     ///< the model both sides start from (public, not hidden)
  std::vector<Quantity> quantities;   ///< what the synthetic lab measures
  int replicates = 5;                 ///< lab replicates per quantity
  /// Reading noise added to each lab replicate, CV (unit: 1). Not 0 by default: without it a
  /// deterministic quantity (a single sphere's drop) has identical replicates, SD 0, and a gap
  /// that cannot be standardised, so a fit of it cannot move.
  double measurementCv = 0.01;
  std::vector<std::string> effects;   ///< effects to draw from (empty: the whole catalogue)
  DiagnosisOptions diagnosis;         ///< the diagnoser's settings
  std::filesystem::path workDir;      ///< where lab files go (empty: a folder under the system temp dir)
  std::function<void(const BlindDraw&, int)> onDraw;  ///< called after each draw with it and its index (null: none)
};

/// One hidden draw.
struct BlindDraw {
  std::string hidden;                 ///< hidden effect
  std::vector<double> hiddenParams;   ///< its hidden parameters
  std::string diagnosed;              ///< top-ranked effect of the blind diagnosis
  double fittedStrength = 0.0;        ///< fitted params[0] of the diagnosed effect (NaN for a switch)
  double strengthError = 0.0;         ///< |fitted - hidden| / |hidden| of params[0] (unit: 1; NaN for a switch, or where the effect was misnamed)
  std::string labFile;                ///< the only thing the diagnoser read
};

/// Outcome of the blind test.
struct BlindTestResult {
  std::vector<BlindDraw> draws;          ///< every draw
  double top1Accuracy = 0.0;             ///< fraction of draws whose top effect is the hidden one
  double medianStrengthError = 0.0;      ///< median strengthError over the draws of effects with parameters, a misnamed draw counted as failed (unit: 1; NaN if none)
  int strengthDraws = 0;                 ///< draws that had a strength to recover
  std::vector<std::string> effectNames;  ///< rows/columns of the confusion matrix
  std::vector<std::vector<int>> confusion;  ///< confusion[hidden][diagnosed] counts
  /// Text: "top-1 accuracy: 0.85", "median strength error: 0.07", then the confusion matrix.
  std::string text() const;
  /// JSON of the result.
  nlohmann::json toJson() const;
};

/// Runs `draws` hidden draws. Errors on bad options (names the option).
std::expected<BlindTestResult, std::string> blindTest(const SimulatorFactory& simulatorFactory,
                                                      const EffectCatalogue& catalogue, int draws,
                                                      std::uint64_t seed, const BlindTestOptions& options);

/// The generator half alone: makes a lab data set from the model with a hidden effect
/// (replicates from `sim` with `seed`, plus measurementCv noise) and writes it to `path`.
std::expected<void, std::string> writeSyntheticLab(const Simulator& sim, const Model& hiddenModel,
                                                   const std::vector<Quantity>& quantities, int replicates,
                                                   double measurementCv, std::uint64_t seed,
                                                   const std::filesystem::path& path);

}  // namespace dem::gap
