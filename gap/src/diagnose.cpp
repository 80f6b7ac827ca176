// The diagnosis: where, which, how far (docs/gap.md).
//
// Statistics used, in one place:
// - Where: each quantity's gap and history matching's implausibility I = |sim - lab| / sigma,
//   sigma^2 = sd_lab^2/n_lab + sd_sim^2/n_sim + sd_disc^2 (Craig et al. 1997; the discrepancy
//   term after Kennedy and O'Hagan 2001). The total gap is chi^2 = sum of squared standardised
//   gaps. History matching samples the baseline space by a seeded Latin hypercube and counts the
//   samples whose max I is within the cut-off (3, Pukelsheim's three-sigma rule); when none is,
//   no recalibration of the baseline can fit all rigs at once: the gap is structural.
// - Which: every effect is fitted (all its parameters within their prior, plus the baseline
//   space when refitting is on) by bounded Levenberg-Marquardt on the standardised gaps with the
//   same budget of simulator calls; the simulator is called with one fixed seed (common random
//   numbers), so the objective is deterministic. The explained fraction is 1 - chi2_after /
//   chi2_before; its interval comes from a paired bootstrap over replicates (Efron and
//   Tibshirani 1993): lab and simulated replicate values are resampled, chi^2 before and after
//   recomputed with the fitted models fixed. An effect is penalised by the chi^2 increases of
//   the rigs it makes worse.
// - Confusable effects: two effects whose fitted models change the observed quantities along
//   nearly the same direction (|cos| of the standardised change vectors) and fit about equally
//   well cannot be told apart by these data; probe quantities (rigs they declare that the data
//   lack) are simulated with both fitted models to name the run that would separate them.
// - Combinations: greedy forward selection, accepting an added effect only when chi^2 falls by
//   more than greedyMinGainPerParam per added parameter (AIC, Akaike 1974).
#include "gap/diagnose.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>

#include <Eigen/LU>
#include <boost/math/distributions/chi_squared.hpp>
#include <fmt/format.h>

#include "gap/surrogate.hpp"

namespace dem::gap {

void SimResult::summarise() {
  if (values.empty()) return;
  auto [m, s] = meanAndSd(values);
  mean = m;
  sd = s;
  n = static_cast<int>(values.size());
}

double EffectFit::strength(const std::string& effect) const {
  for (const auto& [n, v] : model.effects)
    if (n == effect && !v.empty()) return v[0];
  return std::numeric_limits<double>::quiet_NaN();
}

std::string DiagnosisResult::topEffect() const { return ranking.empty() ? std::string() : ranking.front().effects.front(); }

Quantity canonicalQuantity(const std::string& rig, const std::string& seed) {
  if (rig == "drop_tower" || rig == "sphere_drop") return {rig, seed, "", "restitution", "1"};
  if (rig == "tilting_box") return {rig, seed, "", "static_friction", "1"};
  if (rig == "ramp_45") return {rig, seed, "", "distance", "mm"};
  if (rig == "direct_shear") return {rig, "soil", "", "peak_shear_stress", "kPa"};
  if (rig == "piling_box") return {rig, seed, "", "angle_of_repose", "deg"};
  return {rig, seed, "", "", ""};
}

std::vector<Quantity> canonicalQuantities(const LabDataSet& lab, const std::string& rig) {
  if (rig == "direct_shear") return {canonicalQuantity(rig, "soil")};
  std::set<std::string> seeds;
  for (const auto& o : lab.obs)
    if (o.q.seed != "soil") seeds.insert(o.q.seed);
  std::vector<Quantity> qs;
  for (const auto& sd : seeds) qs.push_back(canonicalQuantity(rig, sd));
  return qs;
}

namespace {

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (x.empty()) return 0.0;
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  auto it = std::upper_bound(x.begin(), x.end(), at);
  const auto j = static_cast<std::size_t>(it - x.begin());
  const double f = (at - x[j - 1]) / (x[j] - x[j - 1]);
  return y[j - 1] * (1.0 - f) + y[j] * f;
}

}  // namespace

GapTable computeGapTable(const LabDataSet& lab, const std::vector<SimResult>& sim, double discrepancyCv) {
  GapTable t;
  for (std::size_t i = 0; i < lab.obs.size(); ++i) {
    const auto& o = lab.obs[i];
    const SimResult& s = sim[i];
    QuantityGap qg;
    qg.q = o.q;
    qg.value = computeGap(s.mean, s.sd, s.n, o.mean, o.sd, o.n, discrepancyCv * std::abs(o.mean));
    qg.gapLo = qg.gapHi = qg.value.gap;
    const double z2 = std::isfinite(qg.value.standardised) ? qg.value.standardised * qg.value.standardised : 1e12;
    t.total += z2;
    t.perRig[o.q.rig] += z2;
    t.maxImplausibility = std::max(t.maxImplausibility, qg.value.implausibility);
    t.gaps.push_back(qg);
    // Curves: the RMS standardised gap per named segment, sim interpolated onto the lab's x.
    for (const auto& lc : o.curves) {
      const Curve* sc = nullptr;
      for (const auto& c : s.curves)
        if (c.kind == lc.kind) sc = &c;
      if (!sc || sc->x.size() < 2) continue;
      CurveGap cg;
      cg.q = o.q;
      cg.kind = lc.kind;
      const auto segs = lc.segments.empty() ? defaultSegments(lc) : lc.segments;
      for (const auto& seg : segs) {
        double sum = 0.0;
        int cnt = 0;
        for (std::size_t k = 0; k < lc.x.size(); ++k) {
          if (lc.x[k] < seg.xFrom || lc.x[k] > seg.xTo) continue;
          const double ys = interpolate(sc->x, sc->y, lc.x[k]);
          double sd = lc.ySd.empty() ? lab.defaultCv * std::abs(lc.y[k]) : lc.ySd[k];
          if (!sc->ySd.empty()) sd = std::hypot(sd, interpolate(sc->x, sc->ySd, lc.x[k]));
          if (sd <= 0.0) sd = 1e-12 + 1e-6 * std::abs(lc.y[k]);
          sum += (ys - lc.y[k]) * (ys - lc.y[k]) / (sd * sd);
          ++cnt;
        }
        const double rms = cnt ? std::sqrt(sum / cnt) : 0.0;
        cg.segments.emplace_back(seg.name, rms);
        if (rms >= cg.worstGap) {
          cg.worstGap = rms;
          cg.worstSegment = seg.name;
        }
      }
      t.curves.push_back(cg);
    }
  }
  return t;
}

namespace {

Model withReps(const Model& m, const DiagnosisOptions& opt) {
  if (opt.simReplicates <= 0) return m;
  Model r = m;
  r.baseParams["run.reps"] = opt.simReplicates;
  return r;
}

// Shared machinery of one diagnosis.
struct Session {
  const Simulator& sim;
  const EffectCatalogue& cat;
  const LabDataSet& lab;
  const Model& baseline;
  const DiagnosisOptions& opt;
  std::vector<Quantity> qs;
  int calls = 0;

  std::vector<SimResult> run(const Model& m, const std::vector<Quantity>& q) {
    if (auto cfg = composeConfig(m, cat); !cfg) throw std::runtime_error(cfg.error());
    ++calls;
    auto r = sim(withReps(m, opt), q, opt.seed);
    if (r.size() != q.size())
      throw std::runtime_error(fmt::format("simulator returned {} results for {} quantities", r.size(), q.size()));
    for (auto& s : r)
      if (!s.values.empty()) s.summarise();
    return r;
  }
  std::vector<SimResult> run(const Model& m) { return run(m, qs); }
};

struct FitLayout {
  std::vector<const EffectSpec*> effects;
  std::vector<EffectParam> params;  // effect params then baseline params
  int baselineOffset = 0;
};

Model modelFromUnit(const Model& baseline, const FitLayout& lay, const Eigen::VectorXd& u) {
  Model m = baseline;
  int idx = 0;
  for (const auto* e : lay.effects) {
    std::vector<double> v;
    for (std::size_t k = 0; k < e->params.size(); ++k, ++idx)
      v.push_back(lay.params[static_cast<std::size_t>(idx)].fromUnit(std::clamp(u[idx], 0.0, 1.0)));
    m.effects.emplace_back(e->name, v);
  }
  for (; idx < static_cast<int>(lay.params.size()); ++idx)
    m.baseParams[lay.params[static_cast<std::size_t>(idx)].key] =
        lay.params[static_cast<std::size_t>(idx)].fromUnit(std::clamp(u[idx], 0.0, 1.0));
  return m;
}

Eigen::VectorXd residualsOf(const LabDataSet& lab, const std::vector<SimResult>& sim, double cv) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(lab.obs.size()));
  for (std::size_t i = 0; i < lab.obs.size(); ++i) {
    const auto& o = lab.obs[i];
    const auto g = computeGap(sim[i].mean, sim[i].sd, sim[i].n, o.mean, o.sd, o.n, cv * std::abs(o.mean));
    r[static_cast<Eigen::Index>(i)] = std::isfinite(g.standardised) ? g.standardised : 1e6;
  }
  return r;
}

double meanOfResample(const std::vector<double>& values, double mean, double sd, int n, std::mt19937_64& rng) {
  if (values.size() >= 2) {
    double s = 0.0;
    for (std::size_t k = 0; k < values.size(); ++k) s += values[rng() % values.size()];
    return s / static_cast<double>(values.size());
  }
  std::normal_distribution<double> z(0.0, 1.0);
  return mean + z(rng) * sd / std::sqrt(static_cast<double>(std::max(1, n)));
}

// Paired bootstrap of the explained fraction and of each quantity's gap (sim - lab).
void bootstrap(const LabDataSet& lab, const std::vector<SimResult>& before, const GapTable& tb,
               const std::vector<SimResult>& after, const GapTable& ta, int resamples, std::uint64_t seed,
               double* explainedLo, double* explainedHi, std::vector<QuantityGap>* gapsAfter) {
  if (resamples <= 0) return;
  std::mt19937_64 rng(seed);
  std::vector<double> ex;
  std::vector<std::vector<double>> gaps(lab.obs.size());
  for (int b = 0; b < resamples; ++b) {
    double cb = 0.0, ca = 0.0;
    for (std::size_t i = 0; i < lab.obs.size(); ++i) {
      const auto& o = lab.obs[i];
      const double l = meanOfResample(o.values, o.mean, o.sd, o.n, rng);
      const double sb = meanOfResample(before[i].values, before[i].mean, before[i].sd, before[i].n, rng);
      const double sa = meanOfResample(after[i].values, after[i].mean, after[i].sd, after[i].n, rng);
      const double zb = (sb - l) / std::max(tb.gaps[i].value.sigma, 1e-300);
      const double za = (sa - l) / std::max(ta.gaps[i].value.sigma, 1e-300);
      cb += zb * zb;
      ca += za * za;
      gaps[i].push_back(sa - l);
    }
    if (cb > 0.0) ex.push_back(1.0 - ca / cb);
  }
  if (explainedLo) *explainedLo = quantile(ex, 0.025);
  if (explainedHi) *explainedHi = quantile(ex, 0.975);
  if (gapsAfter)
    for (std::size_t i = 0; i < gapsAfter->size(); ++i) {
      (*gapsAfter)[i].gapLo = quantile(gaps[i], 0.025);
      (*gapsAfter)[i].gapHi = quantile(gaps[i], 0.975);
    }
}

std::expected<EffectFit, std::string> fitIn(Session& s, const std::vector<std::string>& effects,
                                            const GapTable& before, const std::vector<SimResult>& baselineSim,
                                            const Eigen::VectorXd* startUnit) {
  FitLayout lay;
  for (const auto& name : effects) {
    const EffectSpec* e = s.cat.find(name);
    if (!e) return std::unexpected(fmt::format("diagnosis: unknown effect '{}'", name));
    lay.effects.push_back(e);
    for (const auto& p : e->params) lay.params.push_back(p);
  }
  lay.baselineOffset = static_cast<int>(lay.params.size());
  if (s.opt.refitBaseline)
    for (const auto& p : s.opt.baselineSpace) lay.params.push_back(p);
  const int k = static_cast<int>(lay.params.size());
  Eigen::VectorXd start(k);
  for (int i = 0; i < k; ++i) {
    const auto& p = lay.params[static_cast<std::size_t>(i)];
    double u = 0.5;
    if (i >= lay.baselineOffset && s.baseline.baseParams.contains(p.key) && s.baseline.baseParams[p.key].is_number())
      u = p.toUnit(s.baseline.baseParams[p.key].get<double>());
    start[i] = std::clamp(u, 0.0, 1.0);
  }
  if (startUnit)
    for (int i = 0; i < std::min<int>(k, static_cast<int>(startUnit->size())); ++i) start[i] = (*startUnit)[i];
  EffectFit fit;
  fit.effects = effects;
  const Eigen::VectorXd lo = Eigen::VectorXd::Zero(k), hi = Eigen::VectorXd::Ones(k);
  std::uint64_t fitSeed = s.opt.seed * 1000003ULL + effects.size();
  for (const auto& e : effects)
    for (char c : e) fitSeed = fitSeed * 131ULL + static_cast<unsigned char>(c);
  BoundedFit bf;
  if (s.opt.useSurrogates && k > 0) {
    const int val = std::max(1, s.opt.surrogateValidationCalls);
    const int train = std::max(2 * QuadraticSurface::termCount(k), s.opt.fitBudget - val - 1);
    std::vector<EffectParam> unitParams(static_cast<std::size_t>(k));
    for (auto& p : unitParams) { p.lo = 0.0; p.hi = 1.0; }
    auto toModel = [&](const Eigen::VectorXd& u) { return modelFromUnit(s.baseline, lay, u); };
    Simulator counted = [&](const Model& m, const std::vector<Quantity>& q, std::uint64_t) { return s.run(m, q); };
    auto sur = fitSurrogate(counted, s.qs, unitParams, toModel, train, val, s.opt.seed);
    auto res = [&](const Eigen::VectorXd& u) { return residualsOf(s.lab, sur.predict(u), s.opt.discrepancyCv); };
    bf = boundedLeastSquares(res, lo, hi, 100000, s.opt.fitStarts, fitSeed, &start);
    bf.evaluations = sur.trainingCalls + sur.validationCalls + 1;
    fit.surrogate = true;
    fit.surrogateValidationRms = sur.validationRmsStandardised;
  } else {
    auto res = [&](const Eigen::VectorXd& u) {
      return residualsOf(s.lab, s.run(modelFromUnit(s.baseline, lay, u)), s.opt.discrepancyCv);
    };
    bf = boundedLeastSquares(res, lo, hi, s.opt.fitBudget, s.opt.fitStarts, fitSeed, &start);
  }
  fit.model = modelFromUnit(s.baseline, lay, bf.x);
  fit.evaluations = bf.evaluations;
  fit.sim = s.run(fit.model);
  fit.after = computeGapTable(s.lab, fit.sim, s.opt.discrepancyCv);
  if (s.opt.parameterErrors && k > 0) {
    // Gauss-Newton covariance in unit coordinates, forward differences stepping inwards.
    const Eigen::VectorXd r0 = residualsOf(s.lab, fit.sim, s.opt.discrepancyCv);
    Eigen::MatrixXd jac(r0.size(), k);
    for (int i = 0; i < k; ++i) {
      Eigen::VectorXd u = bf.x;
      const double h = u[i] + 1e-3 <= 1.0 ? 1e-3 : -1e-3;
      u[i] += h;
      jac.col(i) = (residualsOf(s.lab, s.run(modelFromUnit(s.baseline, lay, u)), s.opt.discrepancyCv) - r0) / h;
    }
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
    const bool ok = lu.isInvertible() && lu.rcond() > 1e-12;
    const Eigen::MatrixXd cov = ok ? Eigen::MatrixXd(lu.inverse()) : Eigen::MatrixXd::Zero(k, k);
    for (int i = 0; i < lay.baselineOffset; ++i) {
      const auto& p = lay.params[static_cast<std::size_t>(i)];
      const double x = p.fromUnit(bf.x[i]);
      const double dxdu = p.scale == ParamScale::Log ? x * std::log(p.hi / p.lo) : p.hi - p.lo;
      fit.paramSe.push_back(ok && cov(i, i) >= 0.0 ? std::sqrt(cov(i, i)) * std::abs(dxdu)
                                                   : std::numeric_limits<double>::quiet_NaN());
    }
  }
  fit.explained = before.total > 0.0 ? 1.0 - fit.after.total / before.total : 0.0;
  fit.explainedLo = fit.explainedHi = fit.explained;
  double inc = 0.0;
  for (const auto& [rig, c] : before.perRig) {
    const double a = fit.after.perRig.count(rig) ? fit.after.perRig.at(rig) : 0.0;
    // A rig counts as hurt or helped only beyond one unit of chi^2 (noise of a refit).
    if (a > c + 1.0) { inc += a - c; fit.rigsHurt.push_back(rig); }
    else if (a < c - 1.0) fit.rigsHelped.push_back(rig);
  }
  fit.penalty = before.total > 0.0 ? inc / before.total : 0.0;
  int effectParams = 0;
  // A switch (an effect without parameters) is a model choice: it is charged as one parameter.
  for (const auto* e : lay.effects) effectParams += std::max(1, static_cast<int>(e->params.size()));
  fit.score = fit.explained - s.opt.rigPenalty * fit.penalty -
              (before.total > 0.0 ? s.opt.paramPenalty * effectParams / before.total : 0.0);
  bootstrap(s.lab, baselineSim, before, fit.sim, fit.after, s.opt.bootstrap, fitSeed ^ 0xb007ULL, &fit.explainedLo,
            &fit.explainedHi, &fit.after.gaps);
  return fit;
}

Eigen::VectorXd unitOf(const EffectFit& f, const EffectCatalogue& cat) {
  std::vector<double> u;
  for (const auto& [n, v] : f.model.effects) {
    const EffectSpec* e = cat.find(n);
    for (std::size_t k = 0; k < v.size(); ++k) u.push_back(e->params[k].toUnit(v[k]));
  }
  return Eigen::Map<Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
}

std::vector<ConfusablePair> findConfusable(Session& s, const std::vector<EffectFit>& ranking, const GapTable& before,
                                           const EffectFit& refit) {
  std::vector<ConfusablePair> out;
  if (ranking.empty()) return out;
  // Only effects that help beyond recalibrating the baseline (by the AIC charge of their
  // parameters) are candidates; their changes are measured from the recalibrated baseline, so
  // that the shared recalibration does not make every pair look collinear.
  auto helps = [&](const EffectFit& f) {
    const double k = std::max(1.0, static_cast<double>(s.cat.find(f.effects.front())->params.size()));
    return refit.after.total - f.after.total > std::max(s.opt.paramPenalty, 1.0) * k;
  };
  const std::vector<SimResult>& baselineSim = refit.sim;
  std::set<std::string> labRigs;
  for (const auto& o : s.lab.obs) labRigs.insert(o.q.rig);
  for (std::size_t a = 0; a < ranking.size(); ++a) {
    for (std::size_t b = a + 1; b < ranking.size(); ++b) {
      const auto& fa = ranking[a];
      const auto& fb = ranking[b];
      if (!helps(fa) || !helps(fb)) continue;
      const auto n = static_cast<Eigen::Index>(s.lab.obs.size());
      Eigen::VectorXd da(n), db(n);
      for (Eigen::Index i = 0; i < n; ++i) {
        const double sg = std::max(before.gaps[static_cast<std::size_t>(i)].value.sigma, 1e-300);
        da[i] = (fa.sim[static_cast<std::size_t>(i)].mean - baselineSim[static_cast<std::size_t>(i)].mean) / sg;
        db[i] = (fb.sim[static_cast<std::size_t>(i)].mean - baselineSim[static_cast<std::size_t>(i)].mean) / sg;
      }
      const double na = da.norm(), nb = db.norm();
      if (na == 0.0 || nb == 0.0) continue;
      const double cosv = da.dot(db) / (na * nb);
      const double ca = fa.after.total, cb = fb.after.total;
      const double scale = std::max({ca, cb, static_cast<double>(n)});
      // "Fit equally well": within equalFitRatio of each other, or both within the replicate
      // noise (below the 95 % quantile of chi^2 with one degree of freedom per quantity).
      const double noise = boost::math::quantile(boost::math::chi_squared(static_cast<double>(n)), 0.95);
      const bool equal = std::abs(ca - cb) <= s.opt.equalFitRatio * scale || (ca <= noise && cb <= noise);
      if (std::abs(cosv) < s.opt.collinearCosine || !equal) continue;
      ConfusablePair p;
      p.a = fa.effects.front();
      p.b = fb.effects.front();
      p.cosine = cosv;
      p.chi2A = ca;
      p.chi2B = cb;
      // Probe quantities: the given ones, or one canonical quantity per declared rig not in the data.
      std::vector<Quantity> probes = s.opt.probeQuantities;
      if (probes.empty()) {
        std::set<std::string> rigs;
        for (const auto* e : {s.cat.find(p.a), s.cat.find(p.b)})
          for (const auto& r : e->rigs) rigs.insert(r);
        for (const auto& r : rigs)
          if (!labRigs.contains(r))
            for (auto& q : canonicalQuantities(s.lab, r)) probes.push_back(std::move(q));
      }
      if (!probes.empty()) {
        try {
          auto ra = s.run(fa.model, probes);
          auto rb = s.run(fb.model, probes);
          for (std::size_t i = 0; i < probes.size(); ++i) {
            const double m = 0.5 * (std::abs(ra[i].mean) + std::abs(rb[i].mean));
            const double na5 = std::max(1, ra[i].n), nb5 = std::max(1, rb[i].n);
            const double sig = std::sqrt(ra[i].sd * ra[i].sd / na5 + rb[i].sd * rb[i].sd / nb5 +
                                         std::pow(s.lab.defaultCv * m, 2) / 5.0);
            const double sep = sig > 0.0 ? std::abs(ra[i].mean - rb[i].mean) / sig : 0.0;
            if (sep > p.separation) {
              p.separation = sep;
              p.separatingQuantity = probes[i].key();
            }
          }
        } catch (const std::exception&) {
          // A probe the simulator cannot run names nothing.
        }
      }
      if (!p.separatingQuantity.empty() && p.separation >= 2.0)
        p.advice = fmt::format("run {} (predicted difference {:.1f} sigma with 5 lab replicates at the default CV)",
                               p.separatingQuantity, p.separation);
      else {
        std::vector<std::string> diff;
        const auto* ea = s.cat.find(p.a);
        const auto* eb = s.cat.find(p.b);
        for (const auto& r : ea->rigs) if (!eb->touches(r)) diff.push_back(r);
        for (const auto& r : eb->rigs) if (!ea->touches(r)) diff.push_back(r);
        std::string d;
        for (const auto& r : diff) d += (d.empty() ? "" : ", ") + r;
        p.advice = diff.empty()
                       ? "both effects touch the same rigs: add a condition that acts on one only (e.g. another drop height, tilt rate or normal load)"
                       : fmt::format("add a condition on {} (the rigs only one of them touches); no probe separated them by 2 sigma", d);
      }
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace

HistoryMatch historyMatch(const Simulator& sim, const LabDataSet& lab, const Model& baseline,
                          const DiagnosisOptions& options) {
  HistoryMatch h;
  h.cutoff = options.implausibilityCutoff;
  const auto qs = lab.quantities();
  const int dims = static_cast<int>(options.baselineSpace.size());
  const int n = dims == 0 ? 1 : std::max(1, options.historySamples);
  auto design = latinHypercube(n, dims, options.seed ^ 0x4157ULL);
  h.bestMaxImplausibility = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    Model m = baseline;
    for (int d = 0; d < dims; ++d) {
      const auto& p = options.baselineSpace[static_cast<std::size_t>(d)];
      m.baseParams[p.key] = p.fromUnit(design[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)]);
    }
    auto r = sim(withReps(m, options), qs, options.seed);
    for (auto& s : r)
      if (!s.values.empty()) s.summarise();
    const auto t = computeGapTable(lab, r, options.discrepancyCv);
    ++h.samples;
    if (t.maxImplausibility <= h.cutoff) ++h.nonImplausible;
    if (t.maxImplausibility < h.bestMaxImplausibility) {
      h.bestMaxImplausibility = t.maxImplausibility;
      h.bestParams = nlohmann::json::object();
      for (const auto& p : options.baselineSpace) h.bestParams[p.key] = m.baseParams[p.key];
      double worst = -1.0;
      for (const auto& g : t.gaps)
        if (g.value.implausibility > worst) {
          worst = g.value.implausibility;
          h.worstQuantityAtBest = g.q.key();
        }
    }
  }
  h.fraction = h.samples ? static_cast<double>(h.nonImplausible) / h.samples : 0.0;
  h.structural = h.nonImplausible == 0;
  return h;
}

std::expected<EffectFit, std::string> fitEffects(const Simulator& sim, const EffectCatalogue& catalogue,
                                                 const LabDataSet& lab, const Model& baseline,
                                                 const std::vector<std::string>& effects,
                                                 const DiagnosisOptions& options, const GapTable& before,
                                                 const std::vector<SimResult>& baselineSim) {
  Session s{sim, catalogue, lab, baseline, options, lab.quantities(), 0};
  try {
    return fitIn(s, effects, before, baselineSim, nullptr);
  } catch (const std::exception& e) {
    return std::unexpected(std::string("diagnosis: simulator failed: ") + e.what());
  }
}

std::expected<DiagnosisResult, std::string> diagnose(const Simulator& sim, const EffectCatalogue& catalogue,
                                                     const LabDataSet& lab, const Model& baseline,
                                                     const DiagnosisOptions& options) {
  if (lab.obs.empty()) return std::unexpected("diagnosis: the lab data set has no observations");
  if (options.fitBudget < 1) return std::unexpected("diagnosis: fitBudget must be >= 1");
  if (options.implausibilityCutoff <= 0.0) return std::unexpected("diagnosis: implausibilityCutoff must be > 0");
  for (const auto& p : options.baselineSpace)
    if (!(p.lo < p.hi)) return std::unexpected(fmt::format("diagnosis: baseline parameter '{}': need lo < hi", p.key));
  std::vector<std::string> names = options.effects;
  if (names.empty())
    for (const auto& e : catalogue.effects) names.push_back(e.name);
  for (const auto& n : names)
    if (!catalogue.find(n)) return std::unexpected(fmt::format("diagnosis: unknown effect '{}' in options.effects", n));
  Session s{sim, catalogue, lab, baseline, options, lab.quantities(), 0};
  DiagnosisResult r;
  r.labName = lab.name;
  r.baseline = baseline;
  try {
    // Where.
    r.baselineSim = s.run(baseline);
    r.before = computeGapTable(lab, r.baselineSim, options.discrepancyCv);
    {
      std::vector<QuantityGap> g = r.before.gaps;
      bootstrap(lab, r.baselineSim, r.before, r.baselineSim, r.before, options.bootstrap, options.seed ^ 0xbefULL,
                nullptr, nullptr, &g);
      r.before.gaps = g;
    }
    if (options.historySamples > 0) {
      r.history = historyMatch(sim, lab, baseline, options);
      s.calls += r.history.samples;
    }
    for (const auto& o : lab.obs)
      if (o.sdAssumed)
        r.notes.push_back(fmt::format("SD of {} assumed = {:.3g} (default CV {:.2f} x mean): not measured", o.q.key(),
                                      o.sd, lab.defaultCv));
    // Which.
    if (options.refitBaseline && !options.baselineSpace.empty()) {
      auto f = fitIn(s, {}, r.before, r.baselineSim, nullptr);
      if (!f) return std::unexpected(f.error());
      r.baselineRefit = *f;
    } else {
      r.baselineRefit.model = baseline;
      r.baselineRefit.sim = r.baselineSim;
      r.baselineRefit.after = r.before;
    }
    for (const auto& n : names) {
      auto f = fitIn(s, {n}, r.before, r.baselineSim, nullptr);
      if (!f) return std::unexpected(f.error());
      r.ranking.push_back(std::move(*f));
    }
    std::stable_sort(r.ranking.begin(), r.ranking.end(),
                     [](const EffectFit& a, const EffectFit& b) { return a.score > b.score; });
    r.confusable = findConfusable(s, r.ranking, r.before, r.baselineRefit);
    r.best = r.ranking.empty() ? r.baselineRefit : r.ranking.front();
    if (options.greedy && !r.ranking.empty() && r.ranking.front().score > 0.0) {
      r.greedySteps.push_back({r.best.effects, r.best.after.total, r.best.explained, true});
      std::vector<std::string> pool;
      for (std::size_t i = 1; i < r.ranking.size() && pool.size() < 5; ++i)
        if (r.ranking[i].score > 0.0) pool.push_back(r.ranking[i].effects.front());
      while (static_cast<int>(r.best.effects.size()) < options.maxCombination && !pool.empty()) {
        std::optional<EffectFit> bestNext;
        std::string added;
        Eigen::VectorXd st = unitOf(r.best, catalogue);
        for (const auto& cand : pool) {
          auto combo = r.best.effects;
          combo.push_back(cand);
          // Start from the current fit: its effect parameters, the new effect's prior centre,
          // and the current recalibrated baseline.
          const auto nNew = static_cast<Eigen::Index>(catalogue.find(cand)->params.size());
          const auto nBase = options.refitBaseline ? static_cast<Eigen::Index>(options.baselineSpace.size()) : 0;
          Eigen::VectorXd st2(st.size() + nNew + nBase);
          st2.head(st.size()) = st;
          st2.segment(st.size(), nNew).setConstant(0.5);
          for (Eigen::Index b = 0; b < nBase; ++b) {
            const auto& p = options.baselineSpace[static_cast<std::size_t>(b)];
            const auto& bp = r.best.model.baseParams;
            st2[st.size() + nNew + b] =
                bp.contains(p.key) && bp[p.key].is_number() ? std::clamp(p.toUnit(bp[p.key].get<double>()), 0.0, 1.0) : 0.5;
          }
          auto f = fitIn(s, combo, r.before, r.baselineSim, &st2);
          if (!f) return std::unexpected(f.error());
          if (!bestNext || f->after.total < bestNext->after.total) {
            bestNext = std::move(*f);
            added = cand;
          }
        }
        const double gain = r.best.after.total - bestNext->after.total;
        const double need =
            options.greedyMinGainPerParam * std::max(1.0, static_cast<double>(catalogue.find(added)->params.size()));
        const bool ok = gain > need;
        r.greedySteps.push_back({bestNext->effects, bestNext->after.total, bestNext->explained, ok});
        if (!ok) break;
        r.best = std::move(*bestNext);
        pool.erase(std::find(pool.begin(), pool.end(), added));
      }
    }
    // How far.
    r.remaining = r.best.after.gaps;
    if (!options.predictQuantities.empty()) {
      const auto base = s.run(baseline, options.predictQuantities);
      const auto sel = s.run(r.best.model, options.predictQuantities);
      for (std::size_t i = 0; i < options.predictQuantities.size(); ++i)
        r.predictions.push_back({options.predictQuantities[i], base[i], sel[i]});
    }
    if (r.history.structural && options.historySamples > 0)
      r.notes.push_back(fmt::format("history matching: none of {} baseline samples has max I <= {:.1f} (best {:.2f} at "
                                    "{}): the gap is structural, not a calibration error",
                                    r.history.samples, r.history.cutoff, r.history.bestMaxImplausibility,
                                    r.history.worstQuantityAtBest));
    if (options.useSurrogates)
      r.notes.push_back("effects were fitted on quadratic response surfaces of the simulator (validation error per "
                        "effect in the ranking), each optimum verified by a real run");
  } catch (const std::exception& e) {
    return std::unexpected(std::string("diagnosis: simulator failed: ") + e.what());
  }
  r.simulatorCalls = s.calls;
  // Plot hooks.
  {
    PlotSpec p{"gap per rig before and after", "bar", "rig", "chi^2 (sum of squared standardised gaps)", {}, {}};
    std::vector<double> b, a;
    for (const auto& [rig, c] : r.before.perRig) {
      p.categories.push_back(rig);
      b.push_back(c);
      a.push_back(r.best.after.perRig.count(rig) ? r.best.after.perRig.at(rig) : 0.0);
    }
    p.series = {{"before (" + baseline.label() + ")", b}, {"after (" + r.best.model.label() + ")", a}};
    r.plots.push_back(p);
    PlotSpec e{"effect ranking", "bar", "effect", "explained fraction of chi^2", {}, {}};
    std::vector<double> v, lo, hi;
    for (const auto& f : r.ranking) {
      e.categories.push_back(f.effects.front());
      v.push_back(f.explained);
      lo.push_back(f.explainedLo);
      hi.push_back(f.explainedHi);
    }
    e.series = {{"explained", v}, {"2.5 %", lo}, {"97.5 %", hi}};
    r.plots.push_back(e);
    PlotSpec q{"standardised gap per quantity", "bar", "quantity", "(sim - lab) / sigma", {}, {}};
    std::vector<double> qb, qa;
    for (std::size_t i = 0; i < r.before.gaps.size(); ++i) {
      q.categories.push_back(r.before.gaps[i].q.key());
      qb.push_back(r.before.gaps[i].value.standardised);
      qa.push_back(r.remaining[i].value.standardised);
    }
    q.series = {{"before", qb}, {"after", qa}};
    r.plots.push_back(q);
  }
  return r;
}

std::expected<LeaveOneRigOut, std::string> leaveOneRigOut(const Simulator& sim, const EffectCatalogue& catalogue,
                                                          const LabDataSet& lab, const Model& baseline,
                                                          const std::string& rig, const DiagnosisOptions& options) {
  LabDataSet train = lab, test = lab;
  train.obs.clear();
  test.obs.clear();
  for (const auto& o : lab.obs) (o.q.rig == rig ? test : train).obs.push_back(o);
  if (test.obs.empty()) return std::unexpected(fmt::format("leave-one-rig-out: the lab data has no '{}' observation", rig));
  if (train.obs.empty()) return std::unexpected(fmt::format("leave-one-rig-out: nothing is left without '{}'", rig));
  DiagnosisOptions o2 = options;
  o2.historySamples = 0;
  auto d = diagnose(sim, catalogue, train, baseline, o2);
  if (!d) return std::unexpected(d.error());
  LeaveOneRigOut out;
  out.heldOut = rig;
  out.effects = d->best.effects;
  const auto qs = test.quantities();
  auto chi2 = [&](const Model& m, std::vector<QuantityGap>* gaps) {
    auto r = sim(withReps(m, options), qs, options.seed);
    for (auto& s : r)
      if (!s.values.empty()) s.summarise();
    auto t = computeGapTable(test, r, options.discrepancyCv);
    if (gaps) *gaps = t.gaps;
    return t.total;
  };
  try {
    out.chi2Baseline = chi2(baseline, nullptr);
    out.chi2BaselineRefit = chi2(d->baselineRefit.model, nullptr);
    out.chi2Predicted = chi2(d->best.model, &out.predicted);
  } catch (const std::exception& e) {
    return std::unexpected(std::string("leave-one-rig-out: simulator failed: ") + e.what());
  }
  out.beatsBaseline = out.chi2Predicted < std::min(out.chi2Baseline, out.chi2BaselineRefit);
  return out;
}

}  // namespace dem::gap
