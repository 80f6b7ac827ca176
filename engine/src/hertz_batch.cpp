// The batched Hertz-Mindlin kernel (models/hertz_batch.hpp). One loop over the lanes, written so
// that the compiler vectorises it (#pragma omp simd; every branch of the scalar sub-models is a
// select here; the pair filter hands over the geometry in the lanes, and the other sphere data are
// gathered by index inside the loop). Compiled for AVX-512, AVX2
// and the x86-64 baseline, picked at load time (target_clones): the same lane arithmetic (IEEE
// +, *, /, sqrt, no contraction into FMA) on every clone, so a run's bits do not depend on the
// clone or on a contact's lane.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "models/cohesion_jkr.hpp"
#include "models/contact_law.hpp"
#include "models/hertz_batch.hpp"
#include "models/rolling_cdt.hpp"
#include "simd8.hpp"

namespace dem::models {

void HertzParamColumns::build(const std::vector<PairParams>& params) {
  for (auto* c : {&eStar, &gStar, &dampFactor, &tangentialDampRatio, &mu, &muR, &totalNormal, &clip, &rescale, &torqueCap})
    c->clear();
  gamma.clear();
  for (const PairParams& q : params) {
    eStar.push_back(q.eStar);
    gStar.push_back(q.gStar);
    dampFactor.push_back(q.dampFactor);
    tangentialDampRatio.push_back(q.tangentialDampRatio);
    mu.push_back(q.mu);
    muR.push_back(q.law == LawId::HertzCdt || q.law == LawId::HertzJkrCdt ? q.muR : 0.0);
    gamma.push_back(isJkrLaw(q.law) ? q.gamma : 0.0);
    totalNormal.push_back(q.coulomb == Coulomb::TotalNormal ? 1.0 : 0.0);
    clip.push_back(q.clip ? 1.0 : 0.0);
    rescale.push_back(q.rescale ? 1.0 : 0.0);
    torqueCap.push_back(q.torqueCap ? 1.0 : 0.0);
  }
}

namespace {

/// The JKR lanes' contact radii (b.jkrA: in, the warm starts; out, the radii), lane by lane the
/// iteration of models::jkrContactRadius: the same operations in the same order, its branches as
/// selects, all lanes stepping together until the last has stopped. The overlap and R* are computed
/// as in the lane loop. Cold starts (a cube root) are set lane by lane; a lane whose iterates pass
/// the turning point calls jkrContactRadius, which throws its error.
template <bool Uniform>
[[gnu::always_inline]] inline void jkrRadii(HertzBatch& b, int n, const double* gammaC, const double* eStarC) {
  constexpr int cLanes = HertzBatch::cLanes;
  alignas(64) double x[cLanes], cr[cLanes], rd[cLanes], live[cLanes], deltaL[cLanes], rStarL[cLanes];
  const int q0 = b.p[0];
  double cold = 0.0;
#pragma omp simd reduction(+ : cold)
  for (int l = 0; l < n; ++l) {
    const int q = Uniform ? q0 : b.p[l];
    const double gamma = gammaC[q], eStar = eStarC[q];
    const double ri = b.ri[l], rj = b.rj[l], rsum = ri + rj;
    const double delta = rsum - std::sqrt(b.r2[l]), rStar = ri * rj / rsum;
    // R* f and R* f' of jkrContactRadius: f(x) = x^4 - c R* x - R* delta.
    const double c = std::sqrt(4.0 * std::numbers::pi * gamma / eStar) * rStar, d = rStar * delta;
    const double start = b.jkrA[l], warm = jkrWarmStart(start, c, d);
    const bool jkr = gamma > 0.0;
    x[l] = start > 0.0 ? warm : 0.0;
    cr[l] = c, rd[l] = d, deltaL[l] = delta, rStarL[l] = rStar;
    live[l] = jkr ? 1.0 : 0.0;
    cold += (jkr && !(x[l] > 0.0)) ? 1.0 : 0.0;
  }
  if (cold > 0.0) {
    for (int l = 0; l < n; ++l) {
      if (live[l] == 0.0 || x[l] > 0.0) continue;
      const int q = Uniform ? q0 : b.p[l];
      x[l] = jkrColdStart(deltaL[l], JkrParams{gammaC[q], eStarC[q], rStarL[l]});
    }
  }
  for (int it = 0; it < 200; ++it) {  // jkrContactRadius's cMaxIterations
    double moving = 0.0, bad = 0.0;
#pragma omp simd reduction(+ : moving, bad)
    for (int l = 0; l < n; ++l) {
      const double xl = x[l], x2 = xl * xl;
      const double fx = x2 * x2 - cr[l] * xl - rd[l], dx = 4.0 * xl * xl * xl - cr[l];
      const bool on = live[l] != 0.0;
      const bool done = !(fx > 0.0);
      const bool pastTurn = !done && !(dx > 0.0);
      const double next = xl - fx / dx;
      const bool step = on && !done && !pastTurn && next < xl;
      const bool small = xl - next < 1e-9 * xl;
      x[l] = step ? next : xl;
      live[l] = (step && !small) ? 1.0 : 0.0;
      moving += (step && !small) ? 1.0 : 0.0;
      bad += (on && pastTurn) ? 1.0 : 0.0;
    }
    if (bad > 0.0) {
      for (int l = 0; l < n; ++l) {
        const int q = Uniform ? q0 : b.p[l];
        if (gammaC[q] > 0.0) (void)jkrContactRadius(deltaL[l], JkrParams{gammaC[q], eStarC[q], rStarL[l]}, b.jkrA[l]);  // throws
      }
    }
    if (moving == 0.0) break;
  }
  for (int l = 0; l < n; ++l) {
    const int q = Uniform ? q0 : b.p[l];
    if (gammaC[q] > 0.0) b.jkrA[l] = x[l] * x[l];
  }
}

/// The lane loop. Uniform: every lane has the parameters of lane 0 (one material pair, the common
/// case), so they are loaded once instead of gathered per lane. Lone: every sphere is a lone sphere
/// (comOffset = 0), so the lever arms need no comOffset loads (0 + x is x: the same bits).
/// Wall: j is a wall (evaluateHertzWallBatch): the normal, the overlap and the wall's velocity at
/// the contact point come in the lanes, R* = r_i, and j takes no torque.
/// Jkr: some lanes have a JKR law (gamma > 0; never with Wall).
template <bool Uniform, bool Lone, bool Wall, bool Jkr>
[[gnu::always_inline]] inline void hertzLanes(HertzBatch& b, int n, const HertzBatchData& d, double dt) {
  const double invDt = 1.0 / dt;
  constexpr double eps = CdtRolling::cOmegaEpsilon;
  const HertzParamColumns& pc = *d.params;
  const double *eStarC = pc.eStar.data(), *gStarC = pc.gStar.data(), *dampC = pc.dampFactor.data();
  const double *tdrC = pc.tangentialDampRatio.data(), *muC = pc.mu.data(), *muRC = pc.muR.data();
  const double *totalC = pc.totalNormal.data(), *clipC = pc.clip.data(), *rescaleC = pc.rescale.data();
  const double* capC = pc.torqueCap.data();
  const double* gammaC = pc.gamma.data();
  if constexpr (Jkr) jkrRadii<Uniform>(b, n, gammaC, eStarC);
  // The motion records of the lanes' spheres i and j, one row per field: v at 0, omega at 3,
  // |omega| at 6, 1/|omega| at 7.
  alignas(64) double mi[8][HertzBatch::cLanes], mj[8][HertzBatch::cLanes];
  simd::loadRecordRows(d.motion->velocity.data(), b.i, n, mi);
  if constexpr (!Wall) simd::loadRecordRows(d.motion->velocity.data(), b.j, n, mj);
  const double* O = d.comOffset;
  const double* S = d.spring;
  const int ss = d.springStride;
  const int q0 = b.p[0];
#pragma omp simd
  for (int l = 0; l < n; ++l) {
    const int i3 = 3 * b.i[l], i = b.i[l], q = Uniform ? q0 : b.p[l], s0 = ss * b.k[l];
    const int j = Wall ? 0 : b.j[l], j3 = 3 * j;
    // Geometry (physics.md 0): unit normal j -> i, overlap, effective radius, contact arms.
    const double ri = b.ri[l], rj = Wall ? 0.0 : b.rj[l];
    double nx, ny, nz, delta, rStar;
    if constexpr (Wall) {
      nx = b.nx[l], ny = b.ny[l], nz = b.nz[l], delta = b.delta[l], rStar = ri;
    } else {
      const double dx = b.dx[l], dy = b.dy[l], dz = b.dz[l];
      const double dist = std::sqrt(b.r2[l]);
      const double inv = 1.0 / dist;
      nx = dx * inv, ny = dy * inv, nz = dz * inv;
      const double rsum = ri + rj;
      delta = rsum - dist;
      rStar = ri * rj / rsum;
    }
    const double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
    const double rcix = -ai * nx, rciy = -ai * ny, rciz = -ai * nz;
    const double rcjx = aj * nx, rcjy = aj * ny, rcjz = aj * nz;
    // Relative velocity of the contact points, i minus j.
    const double wix = mi[3][l], wiy = mi[4][l], wiz = mi[5][l];
    const double wjx = Wall ? 0.0 : mj[3][l], wjy = Wall ? 0.0 : mj[4][l], wjz = Wall ? 0.0 : mj[5][l];
    const double vcix = mi[0][l] + (wiy * rciz - wiz * rciy);
    const double vciy = mi[1][l] + (wiz * rcix - wix * rciz);
    const double vciz = mi[2][l] + (wix * rciy - wiy * rcix);
    const double vcjx = Wall ? b.vwx[l] : mj[0][l] + (wjy * rcjz - wjz * rcjy);
    const double vcjy = Wall ? b.vwy[l] : mj[1][l] + (wjz * rcjx - wjx * rcjz);
    const double vcjz = Wall ? b.vwz[l] : mj[2][l] + (wjx * rcjy - wjy * rcjx);
    const double vrx = vcix - vcjx, vry = vciy - vcjy, vrz = vciz - vcjz;
    const double mStar = 1.0 / b.invMassSum[l];
    const double vn = vrx * nx + vry * ny + vrz * nz;
    const double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;

    // Hertz normal with EDEM damping (normal_hertz.hpp).
    const double dd = std::max(delta, 0.0);
    const double sqrtRd = std::sqrt(rStar * dd);
    const double fnEl = (4.0 / 3.0) * eStarC[q] * sqrtRd * dd;
    const double sn = 2.0 * eStarC[q] * sqrtRd;
    const double cn = dampC[q] * std::sqrt(sn * mStar);
    const double fnRaw = fnEl - cn * vn;
    const double fnHertz = clipC[q] != 0.0 ? std::max(fnRaw, 0.0) : fnRaw;
    const double st = 8.0 * gStarC[q] * sqrtRd;
    // JKR (cohesion_jkr.hpp, JkrCohesion): F_JKR(a) replaces the elastic force, the damping stays,
    // and the Coulomb limit and the rolling torque take F_rep(a). The Hertz lanes keep theirs.
    double fnLimit = fnEl, fn = fnHertz;
    if constexpr (Jkr) {
      const bool jkr = gammaC[q] > 0.0;
      const double a = jkr ? b.jkrA[l] : 0.0, a3 = a * a * a;
      const double fJkr = -4.0 * std::sqrt(std::numbers::pi * gammaC[q] * eStarC[q] * a3) + 4.0 * eStarC[q] * a3 / (3.0 * rStar);
      const double fRep = 4.0 * eStarC[q] * a * a * a / (3.0 * rStar);
      fnLimit = jkr ? fRep : fnEl;
      fn = jkr ? fJkr + (fnHertz - fnEl) : fnHertz;
    }

    // Mindlin spring (tangential_mindlin.hpp): project onto the tangent plane, rescale, add vt dt.
    double xx = S[s0], xy = S[s0 + 1], xz = S[s0 + 2];
    const double old2 = xx * xx + xy * xy + xz * xz;
    const bool hasSpring = old2 != 0.0;
    const double along = xx * nx + xy * ny + xz * nz;
    const double px = xx - along * nx, py = xy - along * ny, pz = xz - along * nz;
    const double old2s = hasSpring ? old2 : 1.0;
    const double x = along * along / old2s;
    const double new2 = px * px + py * py + pz * pz;
    const double exact = new2 > 0.0 ? std::sqrt(old2s / (new2 > 0.0 ? new2 : 1.0)) : 1.0;
    const double factor = rescaleC[q] == 0.0 ? 1.0 : (x < 1e-6 ? 1.0 + x * (0.5 + 0.375 * x) : exact);
    xx = hasSpring ? px * factor : xx;
    xy = hasSpring ? py * factor : xy;
    xz = hasSpring ? pz * factor : xz;
    xx += vtx * dt;
    xy += vty * dt;
    xz += vtz * dt;
    // Coulomb limit, variant A (elastic F_n) or B (total F_n).
    const double ct = cn * tdrC[q];
    const double fsx = -st * xx, fsy = -st * xy, fsz = -st * xz;
    const double limit = muC[q] * std::abs(totalC[q] != 0.0 ? fn : fnLimit);
    const double fs2 = fsx * fsx + fsy * fsy + fsz * fsz;
    const bool slide = fs2 > limit * limit;
    const double scale = limit / std::sqrt(slide ? fs2 : 1.0);
    const double ftx = slide ? fsx * scale : fsx - ct * vtx;
    const double fty = slide ? fsy * scale : fsy - ct * vty;
    const double ftz = slide ? fsz * scale : fsz - ct * vtz;
    // Sliding: the spring is set back to the limit, xi = -F_t / S_t = xi |F_t| / |S_t xi|, the
    // scale of the force (no division by S_t; sliding implies S_t > 0).
    b.xix[l] = slide ? xx * scale : xx;
    b.xiy[l] = slide ? xy * scale : xy;
    b.xiz[l] = slide ? xz * scale : xz;

    // Type A rolling torque on each body (rolling_cdt.hpp): lever = contact point to the body's
    // centre of mass (a lone sphere's comOffset is zero); capped so that one step cannot reverse
    // the spin.
    const double oix = Lone ? 0.0 : O[i3], oiy = Lone ? 0.0 : O[i3 + 1], oiz = Lone ? 0.0 : O[i3 + 2];
    const double ojx = Lone || Wall ? 0.0 : O[j3], ojy = Lone || Wall ? 0.0 : O[j3 + 1], ojz = Lone || Wall ? 0.0 : O[j3 + 2];
    const double lix = oix + rcix, liy = oiy + rciy, liz = oiz + rciz;
    const double ljx = ojx + rcjx, ljy = ojy + rcjy, ljz = ojz + rcjz;
    // A sphere centred on its body's centre of mass (every lone sphere) has the lever a_i, as in
    // the scalar path: no square root, and the same bits on either path of the template.
    const bool centredI = (oix == 0.0) & (oiy == 0.0) & (oiz == 0.0), centredJ = (ojx == 0.0) & (ojy == 0.0) & (ojz == 0.0);
    const double leverI = Lone || centredI ? ai : std::sqrt(lix * lix + liy * liy + liz * liz);
    const double leverJ = Lone || centredJ ? aj : std::sqrt(ljx * ljx + ljy * ljy + ljz * ljz);
    const double muFn = muRC[q] * std::abs(fnLimit);
    const double wMagI = mi[6][l], wMagJ = Wall ? 0.0 : mj[6][l], inI = d.inertia[i], inJ = Wall ? 0.0 : d.inertia[j];
    const double wInvI = mi[7][l], wInvJ = Wall ? 0.0 : mj[7][l];  // loaded unconditionally: selects, not branches
    double magI = muFn * leverI, magJ = muFn * leverJ;
    magI = (capC[q] != 0.0 && inI > 0.0) ? std::min(magI, inI * wMagI * invDt) : magI;
    magJ = (capC[q] != 0.0 && inJ > 0.0) ? std::min(magJ, inJ * wMagJ * invDt) : magJ;
    const double kI = (wMagI < eps || leverI <= 0.0) ? 0.0 : -magI * wInvI;
    const double kJ = (wMagJ < eps || leverJ <= 0.0) ? 0.0 : -magJ * wInvJ;

    // Force on i and torques about the centres.
    const double Fx = fn * nx + ftx, Fy = fn * ny + fty, Fz = fn * nz + ftz;
    b.fx[l] = Fx;
    b.fy[l] = Fy;
    b.fz[l] = Fz;
    b.tix[l] = (rciy * Fz - rciz * Fy) + wix * kI;
    b.tiy[l] = (rciz * Fx - rcix * Fz) + wiy * kI;
    b.tiz[l] = (rcix * Fy - rciy * Fx) + wiz * kI;
    if constexpr (!Wall) {
      b.tjx[l] = (rcjz * Fy - rcjy * Fz) + wjx * kJ;
      b.tjy[l] = (rcjx * Fz - rcjz * Fx) + wjy * kJ;
      b.tjz[l] = (rcjy * Fx - rcjx * Fy) + wjz * kJ;
      b.nx[l] = nx;
      b.ny[l] = ny;
      b.nz[l] = nz;
      b.delta[l] = delta;
    }
    b.ai[l] = ai;
    b.fn[l] = fn;
    b.ftx[l] = ftx;
    b.fty[l] = fty;
    b.ftz[l] = ftz;
  }
}

/// Picks the lane loop for the batch: one parameter column, lone spheres only (checked here
/// unless the caller said so).
template <bool Wall>
[[gnu::always_inline]] inline void dispatchLanes(HertzBatch& b, int n, const HertzBatchData& d, double dt) {
  bool uniform = d.uniform, lone = d.allLone;
  if (!uniform) {
    uniform = true;
    for (int l = 1; l < n; ++l) uniform &= b.p[l] == b.p[0];
  }
  if (!lone && d.simple) {
    lone = true;
    for (int l = 0; l < n; ++l) lone &= (d.simple[b.i[l]] & (Wall ? std::uint8_t{1} : d.simple[b.j[l]])) != 0;
  }
  if constexpr (!Wall) {  // JKR lanes (pairs only; the wall batch takes no JKR law)
    const double* gammaC = d.params->gamma.data();
    bool jkr = false;
    for (int l = 0; l < (uniform ? std::min(n, 1) : n); ++l) jkr |= gammaC[b.p[l]] > 0.0;
    if (jkr && uniform && lone) return hertzLanes<true, true, false, true>(b, n, d, dt);
    if (jkr && uniform) return hertzLanes<true, false, false, true>(b, n, d, dt);
    if (jkr && lone) return hertzLanes<false, true, false, true>(b, n, d, dt);
    if (jkr) return hertzLanes<false, false, false, true>(b, n, d, dt);
  }
  if (uniform && lone) return hertzLanes<true, true, Wall, false>(b, n, d, dt);
  if (uniform) return hertzLanes<true, false, Wall, false>(b, n, d, dt);
  if (lone) return hertzLanes<false, true, Wall, false>(b, n, d, dt);
  hertzLanes<false, false, Wall, false>(b, n, d, dt);
}

}  // namespace

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
[[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
void evaluateHertzBatch(HertzBatch& b, int n, const HertzBatchData& d, double dt) { dispatchLanes<false>(b, n, d, dt); }

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
[[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
void evaluateHertzWallBatch(HertzBatch& b, int n, const HertzBatchData& d, double dt) { dispatchLanes<true>(b, n, d, dt); }

}  // namespace dem::models
