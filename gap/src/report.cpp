// Diagnosis reports: a JSON file for programs and a Markdown file for people. Plots are left as
// specs (title, axes, series) for the media library's Plot to draw.
#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "gap/diagnose.hpp"

namespace dem::gap {

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json modelJson(const Model& m) {
  nlohmann::json j;
  j["base_params"] = m.baseParams;
  j["effects"] = nlohmann::json::array();
  for (const auto& [n, v] : m.effects) j["effects"].push_back({{"name", n}, {"params", v}});
  return j;
}

nlohmann::json gapsJson(const std::vector<QuantityGap>& gaps) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& g : gaps)
    a.push_back({{"quantity", g.q.key()}, {"unit", g.q.unit}, {"sim", num(g.value.sim)}, {"lab", num(g.value.lab)},
                 {"gap", num(g.value.gap)}, {"gap_lo", num(g.gapLo)}, {"gap_hi", num(g.gapHi)},
                 {"relative", num(g.value.relative)}, {"sigma", num(g.value.sigma)},
                 {"implausibility", num(g.value.implausibility)}, {"standardised", num(g.value.standardised)}});
  return a;
}

nlohmann::json tableJson(const GapTable& t) {
  nlohmann::json j;
  j["chi2"] = num(t.total);
  j["max_implausibility"] = num(t.maxImplausibility);
  j["per_rig_chi2"] = nlohmann::json::object();
  for (const auto& [r, c] : t.perRig) j["per_rig_chi2"][r] = num(c);
  j["quantities"] = gapsJson(t.gaps);
  j["curves"] = nlohmann::json::array();
  for (const auto& c : t.curves) {
    nlohmann::json s = nlohmann::json::object();
    for (const auto& [n, v] : c.segments) s[n] = num(v);
    j["curves"].push_back({{"quantity", c.q.key()}, {"kind", c.kind}, {"segments", s},
                           {"worst_segment", c.worstSegment}, {"worst_gap", num(c.worstGap)}});
  }
  return j;
}

nlohmann::json seJson(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(num(x));
  return a;
}

nlohmann::json fitJson(const EffectFit& f) {
  return {{"effects", f.effects},         {"model", modelJson(f.model)},     {"explained", num(f.explained)},
          {"explained_lo", num(f.explainedLo)}, {"explained_hi", num(f.explainedHi)}, {"penalty", num(f.penalty)},
          {"score", num(f.score)},        {"rigs_helped", f.rigsHelped},     {"rigs_hurt", f.rigsHurt},
          {"evaluations", f.evaluations}, {"surrogate", f.surrogate}, {"param_se", seJson(f.paramSe)},
          {"surrogate_validation_rms", num(f.surrogateValidationRms)}, {"after", tableJson(f.after)}};
}

std::string fmtParams(const Model& m, const std::vector<double>& se = {}) {
  std::string s;
  std::size_t k = 0;
  for (const auto& [n, v] : m.effects) {
    s += (s.empty() ? "" : "; ") + n + " (";
    for (std::size_t i = 0; i < v.size(); ++i, ++k) {
      s += fmt::format("{}{:.4g}", i ? ", " : "", v[i]);
      if (k < se.size() && std::isfinite(se[k])) s += fmt::format(" +/- {:.2g}", se[k]);
    }
    s += ")";
  }
  return s.empty() ? "none" : s;
}

}  // namespace

nlohmann::json diagnosisToJson(const DiagnosisResult& r) {
  nlohmann::json j;
  j["format"] = "seedlab-gap-diagnosis/1";
  j["lab"] = r.labName;
  j["baseline"] = modelJson(r.baseline);
  j["where"] = tableJson(r.before);
  j["history_matching"] = {{"samples", r.history.samples}, {"non_implausible", r.history.nonImplausible},
                           {"fraction", num(r.history.fraction)}, {"cutoff", num(r.history.cutoff)},
                           {"structural", r.history.structural},
                           {"best_max_implausibility", num(r.history.bestMaxImplausibility)},
                           {"best_params", r.history.bestParams}, {"worst_quantity_at_best", r.history.worstQuantityAtBest}};
  j["baseline_refit"] = fitJson(r.baselineRefit);
  j["ranking"] = nlohmann::json::array();
  for (const auto& f : r.ranking) j["ranking"].push_back(fitJson(f));
  j["confusable"] = nlohmann::json::array();
  for (const auto& p : r.confusable)
    j["confusable"].push_back({{"a", p.a}, {"b", p.b}, {"cosine", num(p.cosine)}, {"chi2_a", num(p.chi2A)},
                               {"chi2_b", num(p.chi2B)}, {"separating_quantity", p.separatingQuantity},
                               {"separation", num(p.separation)}, {"advice", p.advice}});
  j["greedy"] = nlohmann::json::array();
  for (const auto& st : r.greedySteps)
    j["greedy"].push_back({{"effects", st.effects}, {"chi2", num(st.chi2)}, {"explained", num(st.explained)},
                           {"accepted", st.accepted}});
  j["best"] = fitJson(r.best);
  j["how_far"] = {{"chi2_before", num(r.before.total)}, {"chi2_after", num(r.best.after.total)},
                  {"explained", num(r.best.explained)}, {"explained_lo", num(r.best.explainedLo)},
                  {"explained_hi", num(r.best.explainedHi)}, {"remaining", gapsJson(r.remaining)}};
  j["predictions"] = nlohmann::json::array();
  for (const auto& p : r.predictions)
    j["predictions"].push_back({{"quantity", p.q.key()}, {"unit", p.q.unit},
                                {"baseline", {{"mean", num(p.baseline.mean)}, {"sd", num(p.baseline.sd)}, {"n", p.baseline.n}}},
                                {"selected", {{"mean", num(p.selected.mean)}, {"sd", num(p.selected.sd)}, {"n", p.selected.n}}}});
  j["plots"] = nlohmann::json::array();
  for (const auto& p : r.plots) {
    nlohmann::json s = nlohmann::json::array();
    for (const auto& [n, v] : p.series) {
      nlohmann::json vals = nlohmann::json::array();
      for (double x : v) vals.push_back(num(x));
      s.push_back({{"name", n}, {"values", vals}});
    }
    j["plots"].push_back({{"title", p.title}, {"kind", p.kind}, {"x_label", p.xLabel}, {"y_label", p.yLabel},
                          {"categories", p.categories}, {"series", s}});
  }
  j["notes"] = r.notes;
  j["simulator_calls"] = r.simulatorCalls;
  return j;
}

std::string diagnosisToMarkdown(const DiagnosisResult& r) {
  std::string md;
  md += fmt::format("# Sim-to-real gap diagnosis: {}\n\n", r.labName.empty() ? "lab data" : r.labName);
  md += fmt::format("Baseline: {}. Total gap chi^2 = {:.2f} over {} quantities (max implausibility {:.2f}).\n\n",
                    r.baseline.label(), r.before.total, r.before.gaps.size(), r.before.maxImplausibility);
  md += "## Where\n\n| quantity | lab | sim | gap (95 % interval) | relative | I |\n|---|---|---|---|---|---|\n";
  for (const auto& g : r.before.gaps)
    md += fmt::format("| {} [{}] | {:.4g} | {:.4g} | {:+.4g} ({:+.3g} .. {:+.3g}) | {:+.1f} % | {:.2f} |\n", g.q.key(),
                      g.q.unit, g.value.lab, g.value.sim, g.value.gap, g.gapLo, g.gapHi, 100.0 * g.value.relative,
                      g.value.implausibility);
  for (const auto& c : r.before.curves)
    md += fmt::format("\nCurve {} ({}): largest gap in segment '{}' (RMS standardised {:.2f}).\n", c.q.key(), c.kind,
                      c.worstSegment, c.worstGap);
  if (r.history.samples > 0)
    md += fmt::format("\nHistory matching: {} of {} baseline samples are not implausible (max I <= {:.1f}), fraction "
                      "{:.3f}; best max I {:.2f} (worst there: {}). {}\n",
                      r.history.nonImplausible, r.history.samples, r.history.cutoff, r.history.fraction,
                      r.history.bestMaxImplausibility, r.history.worstQuantityAtBest,
                      r.history.structural ? "**No baseline parameter set fits all rigs at once: the gap is structural.**"
                                           : "Some baseline parameter set fits all rigs: recalibration may suffice.");
  md += fmt::format("\nBaseline refitted alone (same budget): chi^2 {:.2f} (explained {:.1f} %).\n",
                    r.baselineRefit.after.total, 100.0 * r.baselineRefit.explained);
  md += "\n## Which\n\n| rank | effect | fitted parameters | explained (95 % interval) | chi^2 gain over refit | penalty | score | hurt rigs |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.ranking.size(); ++i) {
    const auto& f = r.ranking[i];
    std::string hurt;
    for (const auto& h : f.rigsHurt) hurt += (hurt.empty() ? "" : ", ") + h;
    md += fmt::format("| {} | {}{} | {} | {:.1f} % ({:.1f} .. {:.1f}) | {:.2f} | {:.3f} | {:.3f} | {} |\n", i + 1,
                      f.effects.front(),
                      f.surrogate ? fmt::format(" (surrogate, validation RMS {:.2f} SE)", f.surrogateValidationRms) : "",
                      fmtParams(f.model, f.paramSe), 100.0 * f.explained, 100.0 * f.explainedLo,
                      100.0 * f.explainedHi, r.baselineRefit.after.total - f.after.total, f.penalty, f.score,
                      hurt.empty() ? "-" : hurt);
  }
  if (!r.confusable.empty()) {
    md += "\nEffects these data cannot tell apart:\n\n";
    for (const auto& p : r.confusable)
      md += fmt::format("- {} and {} (cosine {:.3f}, chi^2 {:.2f} vs {:.2f}): {}\n", p.a, p.b, p.cosine, p.chi2A, p.chi2B,
                        p.advice);
  }
  if (!r.greedySteps.empty()) {
    md += "\nGreedy forward selection:\n\n";
    for (const auto& st : r.greedySteps) {
      std::string e;
      for (const auto& x : st.effects) e += (e.empty() ? "" : " + ") + x;
      md += fmt::format("- {}: chi^2 {:.2f}, explained {:.1f} % {}\n", e, st.chi2, 100.0 * st.explained,
                        st.accepted ? "(accepted)" : "(rejected: gain below the AIC threshold)");
    }
  }
  md += fmt::format("\n## How far\n\nSelected model: {} ({}). chi^2 {:.2f} -> {:.2f}: {:.1f} % of the gap explained "
                    "(95 % interval {:.1f} .. {:.1f} %).\n\n",
                    r.best.model.label(), fmtParams(r.best.model, r.best.paramSe), r.before.total, r.best.after.total,
                    100.0 * r.best.explained, 100.0 * r.best.explainedLo, 100.0 * r.best.explainedHi);
  md += "| quantity | gap before | gap after (95 % interval) | I before | I after |\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.remaining.size(); ++i) {
    const auto& b = r.before.gaps[i];
    const auto& a = r.remaining[i];
    md += fmt::format("| {} [{}] | {:+.4g} | {:+.4g} ({:+.3g} .. {:+.3g}) | {:.2f} | {:.2f} |\n", a.q.key(), a.q.unit,
                      b.value.gap, a.value.gap, a.gapLo, a.gapHi, b.value.implausibility, a.value.implausibility);
  }
  md += "\nPer rig (chi^2 before -> after):";
  for (const auto& [rig, c] : r.before.perRig)
    md += fmt::format(" {} {:.2f} -> {:.2f};", rig, c, r.best.after.perRig.count(rig) ? r.best.after.perRig.at(rig) : 0.0);
  md += "\n";
  std::string remain;
  for (const auto& a : r.remaining)
    if (a.value.implausibility > 3.0) remain += fmt::format("{}{} (I = {:.1f})", remain.empty() ? "" : ", ", a.q.key(), a.value.implausibility);
  md += remain.empty() ? "\nNo quantity remains implausible (I > 3).\n" : "\nStill implausible (I > 3): " + remain + ".\n";
  if (!r.predictions.empty()) {
    md += fmt::format("\n## Predictions (not in the lab data)\n\nThe selected model ({}) against the baseline on "
                      "quantities the lab file does not hold: what the lab should see if the diagnosis is right.\n\n"
                      "| quantity | baseline (mean +/- SD, n) | selected model | change |\n|---|---|---|---|\n",
                      r.best.model.label());
    for (const auto& p : r.predictions)
      md += fmt::format("| {} [{}] | {:.4g} +/- {:.2g} ({}) | {:.4g} +/- {:.2g} ({}) | {:+.3g} |\n", p.q.key(), p.q.unit,
                        p.baseline.mean, p.baseline.sd, p.baseline.n, p.selected.mean, p.selected.sd, p.selected.n,
                        p.selected.mean - p.baseline.mean);
  }
  if (!r.notes.empty()) {
    md += "\n## Notes\n\n";
    for (const auto& n : r.notes) md += "- " + n + "\n";
  }
  md += "\n## Plots\n\nPlot specs (drawn by the media library later): ";
  for (std::size_t i = 0; i < r.plots.size(); ++i) md += (i ? ", " : "") + r.plots[i].title;
  md += fmt::format(".\n\nSimulator calls: {}.\n", r.simulatorCalls);
  return md;
}

std::expected<void, std::string> writeDiagnosisReport(const DiagnosisResult& result, const std::filesystem::path& outDir) {
  std::error_code ec;
  std::filesystem::create_directories(outDir, ec);
  if (ec) return std::unexpected(fmt::format("{}: cannot create the folder: {}", outDir.string(), ec.message()));
  auto write = [](const std::filesystem::path& p, const std::string& text) -> std::expected<void, std::string> {
    const auto tmp = p.string() + ".tmp";
    {
      std::ofstream out(tmp);
      if (!out) return std::unexpected(tmp + ": cannot write");
      out << text;
      if (!out) return std::unexpected(tmp + ": write failed");
    }
    std::error_code e;
    std::filesystem::rename(tmp, p, e);
    if (e) return std::unexpected(fmt::format("{}: cannot rename into place: {}", p.string(), e.message()));
    return {};
  };
  if (auto ok = write(outDir / "diagnosis.json", diagnosisToJson(result).dump(2) + "\n"); !ok) return ok;
  return write(outDir / "diagnosis.md", diagnosisToMarkdown(result));
}

}  // namespace dem::gap
