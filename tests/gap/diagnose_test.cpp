// The diagnosis on the synthetic analytic simulator: where, history matching, which, how far,
// confusable effects, greedy combinations, leave-one-rig-out, surrogates, and the report.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>

#include "gap/blind_test.hpp"
#include "gap/diagnose.hpp"
#include "synthetic_simulator.hpp"

using namespace dem::gap;

namespace {

std::filesystem::path tmpDir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / "seedlab-gap-diagnose-test" / name;
  std::filesystem::create_directories(d);
  return d;
}

// A synthetic lab of `hidden` written to a file and loaded back, as a user's would be.
LabDataSet makeLab(const EffectCatalogue& cat, const Model& hidden, const std::string& name,
                   std::vector<Quantity> qs = test::syntheticQuantities(), int replicates = 5) {
  const auto path = tmpDir("labs") / (name + ".json");
  auto ok = writeSyntheticLab(test::makeSyntheticSimulator(cat), hidden, qs, replicates, 0.01, 5, path);
  REQUIRE(ok.has_value());
  auto lab = loadLabData(path);
  REQUIRE(lab.has_value());
  return *lab;
}

DiagnosisOptions options() {
  DiagnosisOptions o;
  o.baselineSpace = test::syntheticBaselineSpace();
  o.historySamples = 0;
  o.bootstrap = 100;
  o.fitBudget = 150;
  o.simReplicates = 20;
  o.seed = 11;
  return o;
}

Model with(const std::string& effect, std::vector<double> v) {
  Model m = test::syntheticBaseline();
  m.effects.emplace_back(effect, std::move(v));
  return m;
}

}  // namespace

TEST_CASE("where: the gap lies on the rigs the hidden effect touches, with the sign of its physics", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  const auto lab = makeLab(cat, with("air_drag", {1.2}), "where_drag");
  auto d = diagnose(sim, cat, lab, test::syntheticBaseline(), [] { auto o = options(); o.greedy = false; return o; }());
  REQUIRE(d.has_value());
  // Drag lowers the rebound: the drag-free baseline overpredicts every drop quantity.
  for (const auto& g : d->before.gaps)
    if (g.q.rig == "drop_tower") {
      CHECK(g.value.gap > 0.0);
      CHECK(g.gapLo <= g.value.gap);
      CHECK(g.gapHi >= g.value.gap);
    }
  // The drop tower carries most of the gap; the untouched rigs are at the replicate noise level
  // (chi^2 with 3 degrees of freedom: below 16 with probability > 0.999).
  CHECK(d->before.perRig.at("drop_tower") > 0.5 * d->before.total);
  CHECK(d->before.perRig.at("tilting_box") < 16.0);
  CHECK(d->before.perRig.at("piling_box") < 16.0);
  // Lab SDs came from the replicates, not from a default.
  for (const auto& o : lab.obs) CHECK_FALSE(o.sdAssumed);
}

TEST_CASE("where: the curve segment with the largest gap is named", "[gap]") {
  LabDataSet lab;
  Observation o;
  o.q = {"direct_shear", "soil", "normal_load=100kPa", "peak_shear_stress", "kPa"};
  o.values = {42.0, 43.0, 42.8};
  Curve c{"shear", "displacement", "mm", "shear_stress", "kPa", {0, 1, 2, 3, 4, 5, 6}, {0, 20, 38, 42.6, 40, 36, 35},
          {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5}, {}};
  o.curves.push_back(c);
  lab.obs.push_back(o);
  completeSummaries(lab);
  SimResult s;
  s.values = {50.0, 51.0, 50.5};
  s.summarise();
  Curve sc = c;
  sc.y = {0, 20, 40, 50.5, 41, 36, 35};  // too strong at the peak only
  sc.ySd.clear();
  s.curves.push_back(sc);
  const auto t = computeGapTable(lab, {s});
  REQUIRE(t.curves.size() == 1);
  CHECK(t.curves[0].worstSegment == "peak");
  // By hand: the peak is at x = 3, the segments reach 0.15 of the span (0.9 mm) either side of
  // it, so "peak" holds x = 3 alone, "pre-peak" x = 0, 1, 2 and "residual" x = 4, 5, 6. Each is
  // the RMS of (y_sim - y_lab) / sd over its points, with sd = 0.5.
  CHECK(t.curves[0].worstGap == Approx((50.5 - 42.6) / 0.5).epsilon(1e-12));
  REQUIRE(t.curves[0].segments.size() == 3);
  for (const auto& [name, gap] : t.curves[0].segments) {
    if (name == "pre-peak") CHECK(gap == Approx(std::sqrt((2.0 / 0.5) * (2.0 / 0.5) / 3.0)).epsilon(1e-12));
    else if (name == "residual") CHECK(gap == Approx(std::sqrt((1.0 / 0.5) * (1.0 / 0.5) / 3.0)).epsilon(1e-12));
    else CHECK(name == "peak");
  }
}

TEST_CASE("history matching: a recalibrated baseline fits; a missing effect makes the gap structural", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  auto o = options();
  o.historySamples = 1500;
  SECTION("lab from the baseline model with other parameters inside the ranges") {
    Model other = test::syntheticBaseline();
    other.baseParams["materials.seed_soil.restitution"] = 0.31;
    other.baseParams["materials.seed_soil.static_friction"] = 0.52;
    other.baseParams["materials.seed_soil.rolling_friction"] = 0.12;
    const auto lab = makeLab(cat, other, "hm_calibration");
    const auto h = historyMatch(sim, lab, test::syntheticBaseline(), o);
    CHECK(h.samples == 1500);
    CHECK(h.nonImplausible > 0);
    CHECK_FALSE(h.structural);
    CHECK(h.bestParams["materials.seed_soil.restitution"].get<double>() == Approx(0.31).epsilon(0.15));
  }
  SECTION("lab with a strong rolling model that no (e, mu, mu_r) can mimic") {
    const auto lab = makeLab(cat, with("rolling_model", {1.0, 0.7}), "hm_structural");
    const auto h = historyMatch(sim, lab, test::syntheticBaseline(), o);
    CHECK(h.nonImplausible == 0);
    CHECK(h.structural);
    CHECK(h.bestMaxImplausibility > 3.0);
  }
}

TEST_CASE("which: the diagnosis names the hidden effect and recovers its strength", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  struct Case { std::string effect; std::vector<double> params; };
  for (const auto& c : {Case{"air_drag", {1.0}}, Case{"bed_roughness", {2.0}}, Case{"moist_adhesion", {0.15}}}) {
    INFO(c.effect);
    // A well-replicated lab (10 replicates per quantity) pins the strength down.
    const auto lab = makeLab(cat, with(c.effect, c.params), "which_" + c.effect, test::syntheticQuantities(), 10);
    auto o = options();
    o.greedy = false;
    auto d = diagnose(sim, cat, lab, test::syntheticBaseline(), o);
    REQUIRE(d.has_value());
    INFO(diagnosisToMarkdown(*d));
    CHECK(d->topEffect() == c.effect);
    CHECK(d->ranking.front().strength(c.effect) == Approx(c.params[0]).epsilon(0.25));
    // The reported standard error covers the true strength (within 4 SE).
    REQUIRE_FALSE(d->ranking.front().paramSe.empty());
    const double se = d->ranking.front().paramSe[0];
    CHECK(se > 0.0);
    CHECK(std::abs(d->ranking.front().strength(c.effect) - c.params[0]) < 4.0 * se);
    CHECK(d->ranking.front().explained > 0.7);
    // Bootstrap percentile interval of the explained fraction.
    CHECK(d->ranking.front().explainedLo < d->ranking.front().explainedHi);
    CHECK(d->ranking.front().explainedLo > 0.5);
    CHECK(d->ranking.size() == cat.effects.size());
    // How far: the total gap shrinks, and the hidden effect does better than recalibration alone.
    CHECK(d->best.after.total < d->before.total);
    CHECK(d->best.after.total < d->baselineRefit.after.total);
    // Every fit used the same budget.
    for (const auto& f : d->ranking) CHECK(f.evaluations <= o.fitBudget);
  }
}

TEST_CASE("which: two effects the data cannot tell apart are named, with the rig that separates them", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  // Only the drop tower at one height: plasticity and drag both just lower e.
  std::vector<Quantity> qs;
  for (const char* s : {"soybean", "red_bean", "kidney_bean"}) qs.push_back({"drop_tower", s, "", "restitution", "1"});
  const auto lab = makeLab(cat, with("bed_plasticity", {1.35}), "confusable", qs);
  auto o = options();
  o.refitBaseline = false;
  o.greedy = false;
  o.effects = {"air_drag", "bed_plasticity", "bed_roughness"};
  auto d = diagnose(sim, cat, lab, test::syntheticBaseline(), o);
  REQUIRE(d.has_value());
  INFO(diagnosisToMarkdown(*d));
  REQUIRE_FALSE(d->confusable.empty());
  const auto& p = d->confusable.front();
  CHECK(((p.a == "air_drag" && p.b == "bed_plasticity") || (p.a == "bed_plasticity" && p.b == "air_drag")));
  CHECK(p.cosine > 0.95);
  CHECK(p.chi2A < 7.82);  // both fits within the replicate noise (chi^2, 3 dof, 95 %)
  CHECK(p.chi2B < 7.82);
  // Plasticity also touches the ramp, drag does not: the ramp is the run that separates them.
  CHECK(p.advice.find("ramp_45") != std::string::npos);
  // Bed roughness does not touch the drop tower: it explains nothing here.
  for (const auto& f : d->ranking)
    if (f.effects.front() == "bed_roughness") CHECK(f.explained == Approx(0.0).margin(1e-9));
}

TEST_CASE("which: an effect that helps one rig and hurts another is penalised", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  // Hidden moist adhesion raises the tilt friction; bed roughness can raise it too, but it also
  // shortens the ramp distance, which the lab does not show (adhesion's ramp change is small here).
  const auto lab = makeLab(cat, with("moist_adhesion", {0.25}), "penalty");
  auto o = options();
  o.refitBaseline = false;
  o.greedy = false;
  auto d = diagnose(sim, cat, lab, test::syntheticBaseline(), o);
  REQUIRE(d.has_value());
  INFO(diagnosisToMarkdown(*d));
  bool sawHurt = false;
  for (const auto& f : d->ranking) {
    CHECK(f.score <= f.explained + 1e-12);
    if (!f.rigsHurt.empty()) {
      sawHurt = true;
      CHECK(f.penalty > 0.0);
      CHECK(f.score < f.explained);
    }
  }
  CHECK(sawHurt);
  CHECK(d->topEffect() == "moist_adhesion");
}

TEST_CASE("greedy forward selection finds a combination of two hidden effects", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  Model hidden = test::syntheticBaseline();
  hidden.effects.push_back({"air_drag", {1.2}});
  hidden.effects.push_back({"bed_roughness", {2.5}});
  const auto lab = makeLab(cat, hidden, "greedy");
  auto o = options();
  o.fitBudget = 250;
  auto d = diagnose(sim, cat, lab, test::syntheticBaseline(), o);
  REQUIRE(d.has_value());
  INFO(diagnosisToMarkdown(*d));
  REQUIRE(d->best.effects.size() >= 2);
  CHECK(std::find(d->best.effects.begin(), d->best.effects.end(), "air_drag") != d->best.effects.end());
  CHECK(std::find(d->best.effects.begin(), d->best.effects.end(), "bed_roughness") != d->best.effects.end());
  CHECK(d->greedySteps.size() >= 2);
  CHECK(d->greedySteps[1].accepted);
  CHECK(d->best.after.total < d->ranking.front().after.total);
}

TEST_CASE("leave-one-rig-out: effects found without the piling box predict it better than the baseline", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  const auto lab = makeLab(cat, with("multi_contact_correction", {0.9}), "loro");
  auto o = options();
  o.greedy = false;
  auto r = leaveOneRigOut(sim, cat, lab, test::syntheticBaseline(), "piling_box", o);
  REQUIRE(r.has_value());
  CHECK(r->heldOut == "piling_box");
  REQUIRE_FALSE(r->effects.empty());
  CHECK(r->effects.front() == "multi_contact_correction");
  CHECK(r->predicted.size() == 3);
  CHECK(r->beatsBaseline);
  CHECK(r->chi2Predicted < r->chi2Baseline);
  CHECK(leaveOneRigOut(sim, cat, lab, test::syntheticBaseline(), "sphere_drop", o).error().find("no 'sphere_drop'") !=
        std::string::npos);
}

TEST_CASE("predictions: the piling angle the lab data lack, by the baseline and by the selected model", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  const Model hidden = with("multi_contact_correction", {0.9});
  std::vector<Quantity> measured, piling;
  for (const auto& q : test::syntheticQuantities()) (q.rig == "piling_box" ? piling : measured).push_back(q);
  REQUIRE(piling.size() == 3);
  const auto lab = makeLab(cat, hidden, "predict", measured);
  auto o = options();
  o.greedy = false;
  o.predictQuantities = piling;
  auto d = diagnose(sim, cat, lab, test::syntheticBaseline(), o);
  REQUIRE(d.has_value());
  REQUIRE(d->topEffect() == "multi_contact_correction");
  REQUIRE(d->predictions.size() == piling.size());
  // Independent expectation: the simulator's own piling angles of the baseline and of the hidden
  // truth (noise-free: many replicates). The selected model's prediction lies nearer the truth.
  const auto truth = sim(hidden, piling, 99), base = sim(test::syntheticBaseline(), piling, 99);
  for (std::size_t i = 0; i < piling.size(); ++i) {
    const auto& p = d->predictions[i];
    INFO(p.q.key());
    CHECK(p.q.key() == piling[i].key());
    CHECK(p.baseline.n == o.simReplicates);
    auto mean = [](const SimResult& r) { return std::accumulate(r.values.begin(), r.values.end(), 0.0) / r.values.size(); };
    CHECK(p.baseline.mean == Approx(mean(base[i])).margin(0.5));
    CHECK(std::abs(p.selected.mean - mean(truth[i])) < std::abs(p.baseline.mean - mean(truth[i])));
  }
  const auto dir = tmpDir("predict");
  REQUIRE(writeDiagnosisReport(*d, dir).has_value());
  std::ifstream jin(dir / "diagnosis.json");
  CHECK(nlohmann::json::parse(jin)["predictions"].size() == piling.size());
  std::ifstream min(dir / "diagnosis.md");
  const std::string md((std::istreambuf_iterator<char>(min)), std::istreambuf_iterator<char>());
  CHECK(md.find("## Predictions (not in the lab data)") != std::string::npos);
}

TEST_CASE("surrogates: fitted on a quadratic surface, validated on held-out real calls", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  int calls = 0;
  const auto sim = test::makeSyntheticSimulator(cat, &calls);
  const auto lab = makeLab(cat, with("bed_roughness", {2.0}), "surrogate");
  auto o = options();
  o.refitBaseline = false;
  o.greedy = false;
  o.useSurrogates = true;
  o.effects = {"bed_roughness", "air_drag", "moist_adhesion"};
  auto d = diagnose(sim, cat, lab, test::syntheticBaseline(), o);
  REQUIRE(d.has_value());
  CHECK(d->topEffect() == "bed_roughness");
  CHECK(d->ranking.front().surrogate);
  CHECK(d->ranking.front().strength("bed_roughness") == Approx(2.0).epsilon(0.25));
  // The surrogate's error on held-out real runs is reported and small against the replicate error.
  CHECK(d->ranking.front().surrogateValidationRms < 1.0);
  CHECK(std::any_of(d->notes.begin(), d->notes.end(), [](const std::string& n) { return n.find("response surfaces") != std::string::npos; }));
  CHECK(d->simulatorCalls == calls);
}

TEST_CASE("report: Markdown and JSON with where, which, how far and plot hooks", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  const auto lab = makeLab(cat, with("air_drag", {1.0}), "report");
  auto o = options();
  o.historySamples = 32;
  auto d = diagnose(sim, cat, lab, test::syntheticBaseline(), o);
  REQUIRE(d.has_value());
  const auto dir = tmpDir("report");
  REQUIRE(writeDiagnosisReport(*d, dir).has_value());
  std::ifstream jin(dir / "diagnosis.json");
  const auto j = nlohmann::json::parse(jin);
  CHECK(j["format"] == "seedlab-gap-diagnosis/1");
  CHECK(j["ranking"].size() == cat.effects.size());
  CHECK(j["where"]["quantities"].size() == lab.obs.size());
  CHECK(j["how_far"]["chi2_after"].get<double>() < j["how_far"]["chi2_before"].get<double>());
  CHECK(j["plots"].size() >= 3);
  CHECK(j["history_matching"]["samples"] == 32);
  std::ifstream min(dir / "diagnosis.md");
  const std::string md((std::istreambuf_iterator<char>(min)), std::istreambuf_iterator<char>());
  for (const char* s : {"## Where", "## Which", "## How far", "History matching", "air_drag"}) CHECK(md.find(s) != std::string::npos);
}

TEST_CASE("diagnosis refuses bad options with a message naming them", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  const auto lab = makeLab(cat, test::syntheticBaseline(), "bad");
  auto o = options();
  o.effects = {"warp_drive"};
  CHECK(diagnose(sim, cat, lab, test::syntheticBaseline(), o).error().find("warp_drive") != std::string::npos);
  o = options();
  o.fitBudget = 0;
  CHECK(diagnose(sim, cat, lab, test::syntheticBaseline(), o).error().find("fitBudget") != std::string::npos);
  CHECK(diagnose(sim, cat, LabDataSet{}, test::syntheticBaseline(), options()).error().find("no observations") != std::string::npos);
}

TEST_CASE("determinism: the same inputs give the same diagnosis, bit for bit", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  const auto sim = test::makeSyntheticSimulator(cat);
  const auto lab = makeLab(cat, with("instrument", {2.0, 100.0}), "determinism");
  auto o = options();
  o.historySamples = 16;
  o.effects = {"instrument", "bed_roughness"};
  auto a = diagnose(sim, cat, lab, test::syntheticBaseline(), o);
  auto b = diagnose(sim, cat, lab, test::syntheticBaseline(), o);
  REQUIRE(a.has_value());
  REQUIRE(b.has_value());
  CHECK(diagnosisToJson(*a).dump() == diagnosisToJson(*b).dump());
}
