// The blind synthetic check. The generator and the diagnoser are two separate functions that
// get two separate simulators from the factory; the generator's only output is the lab file on
// disk, and the diagnoser's only input about the draw is that file (it is loaded by the same
// loadLabData() a user's file goes through). The hidden effect and strength stay in this
// function's local BlindDraw until the diagnosis has returned.
#include "gap/blind_test.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <fmt/format.h>
#include <unistd.h>

namespace dem::gap {

namespace {

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The diagnoser: reads the file, nothing else about the draw. Returns the effect it names and
// that effect's fitted strength (params[0]; NaN for a switch).
std::expected<std::pair<std::string, double>, std::string> diagnoseBlind(const SimulatorFactory& factory,
                                                                         const EffectCatalogue& catalogue,
                                                                         const std::filesystem::path& labFile,
                                                                         const BlindTestOptions& options) {
  auto lab = loadLabData(labFile);
  if (!lab) return std::unexpected(lab.error());
  DiagnosisOptions o = options.diagnosis;
  o.effects = options.effects;
  o.greedy = false;
  auto d = diagnose(factory(), catalogue, *lab, options.baseline, o);
  if (!d) return std::unexpected(d.error());
  const std::string named = d->topEffect();
  double strength = std::numeric_limits<double>::quiet_NaN();
  for (const auto& f : d->ranking)
    if (f.effects.size() == 1 && f.effects.front() == named) strength = f.strength(named);
  return std::pair{named, strength};
}

}  // namespace

std::expected<void, std::string> writeSyntheticLab(const Simulator& sim, const Model& hiddenModel,
                                                   const std::vector<Quantity>& quantities, int replicates,
                                                   double measurementCv, std::uint64_t seed,
                                                   const std::filesystem::path& path) {
  Model m = hiddenModel;
  m.baseParams["run.reps"] = replicates;
  std::vector<SimResult> res;
  try {
    res = sim(m, quantities, seed);
  } catch (const std::exception& e) {
    return std::unexpected(std::string("blind test generator: simulator failed: ") + e.what());
  }
  if (res.size() != quantities.size()) return std::unexpected("blind test generator: simulator returned the wrong count");
  std::mt19937_64 rng(splitmix(seed ^ 0x1ab0ULL));
  std::normal_distribution<double> z(0.0, 1.0);
  LabDataSet lab;
  lab.name = "synthetic blind lab";
  lab.source = "generated; the hidden effect is not recorded here";
  for (std::size_t i = 0; i < quantities.size(); ++i) {
    Observation o;
    o.q = quantities[i];
    o.values = res[i].values;
    if (o.values.empty()) return std::unexpected("blind test generator: the simulator returned no replicate values");
    for (auto& v : o.values) v *= 1.0 + measurementCv * z(rng);
    lab.obs.push_back(o);
  }
  completeSummaries(lab);
  return saveLabData(lab, path);
}

std::expected<BlindTestResult, std::string> blindTest(const SimulatorFactory& simulatorFactory,
                                                      const EffectCatalogue& catalogue, int draws,
                                                      std::uint64_t seed, const BlindTestOptions& options) {
  if (draws < 1) return std::unexpected(fmt::format("blind test: draws = {} must be >= 1", draws));
  if (options.replicates < 2) return std::unexpected("blind test: replicates must be >= 2");
  if (options.quantities.empty()) return std::unexpected("blind test: options.quantities is empty");
  if (options.measurementCv < 0.0) return std::unexpected("blind test: measurementCv must be >= 0");
  BlindTestResult out;
  out.effectNames = options.effects;
  if (out.effectNames.empty())
    for (const auto& e : catalogue.effects) out.effectNames.push_back(e.name);
  for (const auto& n : out.effectNames)
    if (!catalogue.find(n)) return std::unexpected(fmt::format("blind test: unknown effect '{}'", n));
  const std::size_t ne = out.effectNames.size();
  out.confusion.assign(ne, std::vector<int>(ne + 1, 0));  // last column: diagnosed outside the list
  std::filesystem::path dir = options.workDir;
  if (dir.empty())
    dir = std::filesystem::temp_directory_path() / fmt::format("seedlab-gap-blind-{}-{}", seed, static_cast<long>(::getpid()));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return std::unexpected(fmt::format("blind test: cannot create {}: {}", dir.string(), ec.message()));
  int hits = 0;
  std::vector<double> errors;
  for (int d = 0; d < draws; ++d) {
    std::mt19937_64 rng(splitmix(seed * 7919ULL + static_cast<std::uint64_t>(d)));
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    BlindDraw draw;
    const std::size_t ei = static_cast<std::size_t>(rng() % ne);
    const EffectSpec* e = catalogue.find(out.effectNames[ei]);
    draw.hidden = e->name;
    for (const auto& p : e->params) draw.hiddenParams.push_back(p.fromUnit(u01(rng)));
    Model hidden = options.baseline;
    hidden.effects.emplace_back(e->name, draw.hiddenParams);
    draw.labFile = (dir / fmt::format("blind_lab_{:03d}.json", d)).string();
    // Generator: its own simulator, its own replicate seed; writes only the file.
    {
      auto gen = simulatorFactory();
      if (auto ok = writeSyntheticLab(gen, hidden, options.quantities, options.replicates, options.measurementCv,
                                      splitmix(seed ^ (0xfeedULL + static_cast<std::uint64_t>(d))), draw.labFile);
          !ok)
        return std::unexpected(ok.error());
    }
    auto diag = diagnoseBlind(simulatorFactory, catalogue, draw.labFile, options);
    if (!diag) return std::unexpected(diag.error());
    draw.diagnosed = diag->first;
    draw.fittedStrength = diag->second;
    if (draw.diagnosed == draw.hidden) ++hits;
    // A switch (an effect without parameters) has no strength to recover. A draw whose effect was
    // misnamed has recovered no strength: its error is NaN and it counts as failed in the median.
    if (!draw.hiddenParams.empty()) {
      draw.strengthError = draw.diagnosed == draw.hidden
                               ? std::abs(draw.fittedStrength - draw.hiddenParams[0]) / std::abs(draw.hiddenParams[0])
                               : std::numeric_limits<double>::quiet_NaN();
      errors.push_back(std::isfinite(draw.strengthError) ? draw.strengthError : 1e9);
    } else {
      draw.strengthError = std::numeric_limits<double>::quiet_NaN();
    }
    auto it = std::find(out.effectNames.begin(), out.effectNames.end(), draw.diagnosed);
    out.confusion[ei][static_cast<std::size_t>(it - out.effectNames.begin())] += 1;
    out.draws.push_back(draw);
    if (options.onDraw) options.onDraw(out.draws.back(), d);
  }
  out.top1Accuracy = static_cast<double>(hits) / draws;
  out.medianStrengthError = errors.empty() ? std::numeric_limits<double>::quiet_NaN() : quantile(errors, 0.5);
  out.strengthDraws = static_cast<int>(errors.size());
  return out;
}

std::string BlindTestResult::text() const {
  std::string s = fmt::format("top-1 accuracy: {:.2f}\nmedian strength error: {:.3f} (over the {} draws of effects with a "
                              "strength parameter)\ndraws: {}\n",
                              top1Accuracy, medianStrengthError, strengthDraws, draws.size());
  s += "confusion matrix (rows: hidden effect, columns: diagnosed effect)\n";
  std::size_t w = 6;
  for (const auto& n : effectNames) w = std::max(w, n.size());
  s += fmt::format("{:<{}}", "", w);
  for (std::size_t j = 0; j < effectNames.size(); ++j) s += fmt::format(" {:>3}", j + 1);
  s += "  other\n";
  for (std::size_t i = 0; i < effectNames.size(); ++i) {
    s += fmt::format("{:<{}}", fmt::format("{} {}", i + 1, effectNames[i]), w + 3);
    for (std::size_t j = 0; j <= effectNames.size(); ++j) s += fmt::format(" {:>3}", confusion[i][j]);
    s += "\n";
  }
  return s;
}

nlohmann::json BlindTestResult::toJson() const {
  nlohmann::json j;
  j["top1_accuracy"] = top1Accuracy;
  j["median_strength_error"] = std::isfinite(medianStrengthError) ? nlohmann::json(medianStrengthError) : nlohmann::json(nullptr);
  j["strength_draws"] = strengthDraws;
  j["effects"] = effectNames;
  j["confusion"] = confusion;
  j["draws"] = nlohmann::json::array();
  for (const auto& d : draws)
    j["draws"].push_back({{"hidden", d.hidden}, {"hidden_params", d.hiddenParams}, {"diagnosed", d.diagnosed},
                          {"fitted_strength", std::isfinite(d.fittedStrength) ? nlohmann::json(d.fittedStrength) : nlohmann::json(nullptr)},
                          {"strength_error", std::isfinite(d.strengthError) ? nlohmann::json(d.strengthError) : nlohmann::json(nullptr)},
                          {"lab_file", d.labFile}});
  return j;
}

}  // namespace dem::gap
