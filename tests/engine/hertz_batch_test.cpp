// The batched Hertz-Mindlin kernel against the scalar sub-models it specialises
// (models::evaluateContact): random touching pairs of lone spheres and clump elements, sticking
// and sliding, every switch the batch accepts. The scalar composition is the reference the
// verification suite checks against closed forms; the batch must give the same forces, torques
// and spring to rounding.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "models/contact_law.hpp"
#include "models/hertz_batch.hpp"
#include "src/simd8.hpp"

namespace {

using dem::Vec3;
using namespace dem::models;

struct Sphere {
  Vec3 x, v, w, off;
  double r = 0.0, invMass = 0.0, inertia = 0.0;
  bool simple = true;
};

double wMag(const Sphere& s) { return s.w.norm(); }
double wInv(const Sphere& s) { return wMag(s) >= CdtRolling::cOmegaEpsilon ? 1.0 / wMag(s) : 0.0; }

/// The scalar reference, with the inputs built as the engine's pair loop builds them (physics.md 0).
ContactOutput reference(const PairParams& p, const Sphere& a, const Sphere& b, double dt, ContactHistory& h) {
  const Vec3 d = a.x - b.x;
  const double dist = d.norm();
  ContactInput in;
  in.n = d / dist;
  in.delta = a.r + b.r - dist;
  in.rStar = a.r * b.r / (a.r + b.r);
  const double ai = a.r - 0.5 * in.delta, aj = b.r - 0.5 * in.delta;
  const Vec3 rci = -ai * in.n, rcj = aj * in.n;
  in.omegaI = a.w;
  in.omegaJ = b.w;
  in.vRel = (a.v + a.w.cross(rci)) - (b.v + b.w.cross(rcj));
  in.mStar = 1.0 / (a.invMass + b.invMass);
  in.dt = dt;
  in.leverI = a.simple ? ai : (a.off + rci).norm();
  in.leverJ = b.simple ? aj : (b.off + rcj).norm();
  in.omegaMagI = wMag(a);
  in.omegaMagJ = wMag(b);
  in.omegaInvI = wInv(a);
  in.omegaInvJ = wInv(b);
  in.inertiaI = a.inertia;
  in.inertiaJ = b.inertia;
  ContactOutput out;
  evaluateContact(p, in, h, out);
  out.torqueI += rci.cross(out.fn * in.n + out.ft);
  out.torqueJ += rcj.cross(-(out.fn * in.n + out.ft));
  return out;
}

double relErr(const Vec3& got, const Vec3& want, double scale) { return (got - want).norm() / std::max(want.norm(), scale); }

/// A sphere's motion and mass (its radius already drawn), as both tests draw them for lane l: some
/// without spin, some with a tiny moment (the type A cap bites), clump elements off centre.
void drawMotion(Sphere& s, std::mt19937_64& rng, int l, bool simple) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  s.v = Vec3(u(rng), u(rng), u(rng)) * 0.5;
  s.w = (l % 7 == 0) ? Vec3(Vec3::Zero()) : Vec3(Vec3(u(rng), u(rng), u(rng)) * 50.0);
  const double m = 1e-4 * (1.0 + pos(rng));
  s.invMass = 1.0 / m;
  s.inertia = 0.4 * m * s.r * s.r * ((l % 5 == 0) ? 1e-4 : 1.0);
  s.simple = simple;
  s.off = s.simple ? Vec3(Vec3::Zero()) : Vec3(Vec3(u(rng), u(rng), u(rng)) * 2e-3);
}

/// A spring from earlier steps for lane l: sometimes far beyond the Coulomb limit (sliding),
/// sometimes none.
Vec3 drawSpring(std::mt19937_64& rng, int l) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  const double springLen = (l % 4 == 0) ? 0.0 : (l % 4 == 1 ? 1e-3 : 1e-7) * pos(rng);
  return Vec3(u(rng), u(rng), u(rng)) * springLen;
}

/// How many lanes the draw put in each regime the batch must get right, from the scalar result.
struct Regimes {
  int sliding = 0, capped = 0;
  /// Sphere a of the lane, its rolling lever `lever`.
  void count(const PairParams& p, const ContactOutput& want, const Sphere& a, double lever, double dt) {
    const double limit = p.mu * std::abs(p.coulomb == Coulomb::TotalNormal ? want.fn : want.fnLimit);
    if (want.ft.norm() >= limit * (1.0 - 1e-9)) ++sliding;
    if (p.torqueCap && p.law == LawId::HertzCdt && a.inertia > 0 && p.muR * want.fnLimit * lever > a.inertia * wMag(a) / dt && wMag(a) > 0)
      ++capped;
  }
};

/// The spheres' columns as the engine passes them to the batch (HertzBatchData).
struct SphereColumns {
  std::vector<Vec3> x, off;
  std::vector<SphereMotion> motion;
  std::vector<double> r, invMass, inertia;
  std::vector<std::uint8_t> simple;
  explicit SphereColumns(const std::vector<Sphere>& sp) {
    for (const Sphere& s : sp) {
      x.push_back(s.x);
      motion.push_back({s.v, s.w, wMag(s), wInv(s)});
      off.push_back(s.off);
      r.push_back(s.r);
      invMass.push_back(s.invMass);
      inertia.push_back(s.inertia);
      simple.push_back(s.simple ? 1 : 0);
    }
  }
  /// The batch's view of these columns, the parameter columns and the springs of `hist`.
  HertzBatchData data(const HertzParamColumns& params, std::vector<ContactHistory>& hist) const {
    HertzBatchData d;
    d.position = x.data()->data();
    d.motion = motion.data();
    d.comOffset = off.data()->data();
    d.radius = r.data();
    d.invMass = invMass.data();
    d.inertia = inertia.data();
    d.simple = simple.data();
    d.params = &params;
    d.spring = hist.data()->xi.data();
    d.springStride = static_cast<int>(sizeof(ContactHistory) / sizeof(double));
    return d;
  }
};

struct ParamTable {
  std::vector<PairParams> params;
  HertzParamColumns columns;
};

/// Parameter columns: the four switches of the batch in every combination, two rolling laws.
ParamTable paramTable(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(0.0, 1.0);
  std::vector<PairParams> table;
  for (int law = 0; law < 2; ++law)
    for (int bits = 0; bits < 16; ++bits) {
      PairParams p;
      p.eStar = 3e7 * (1.0 + pos(rng));
      p.gStar = 1e7 * (1.0 + pos(rng));
      p.dampFactor = restitutionDampingFactor(0.2 + 0.7 * pos(rng));
      p.tangentialDampRatio = std::sqrt(4.0 * p.gStar / p.eStar);
      p.mu = 0.1 + 0.6 * pos(rng);
      p.muR = 0.02 + 0.2 * pos(rng);
      p.law = law == 0 ? LawId::HertzCdt : LawId::HertzNoRolling;
      p.coulomb = (bits & 1) ? Coulomb::TotalNormal : Coulomb::ElasticOnly;
      p.clip = (bits & 2) != 0;
      p.rescale = (bits & 4) == 0;
      p.torqueCap = (bits & 8) == 0;
      REQUIRE(batchable(p));
      table.push_back(p);
    }
  ParamTable t{table, {}};
  t.columns.build(table);
  return t;
}

}  // namespace

TEST_CASE("simd transpose8: element k of vector l becomes element l of vector k", "[kernel][batch]") {
  dem::simd::V8 in[8], out[8];
  for (int l = 0; l < 8; ++l)
    for (int k = 0; k < 8; ++k) in[l][k] = 10.0 * l + k;
  dem::simd::transpose8(in, out);
  for (int k = 0; k < 8; ++k)
    for (int l = 0; l < 8; ++l) CHECK(out[k][l] == 10.0 * l + k);
}

TEST_CASE("hertz batch: every lane matches the scalar Hertz-Mindlin law with type A rolling", "[kernel][batch]") {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  const double dt = 2e-6;
  const ParamTable pt = paramTable(rng);
  const std::vector<PairParams>& table = pt.params;
  const HertzParamColumns& cols = pt.columns;

  // 32 pairs (one full batch) per round, sphere 2l and 2l+1; springs from earlier steps.
  constexpr int n = HertzBatch::cLanes;
  Regimes regimes;
  int frozen = 0, clumps = 0, checked = 0, uniformRounds = 0, loneRounds = 0;
  double worst = 0.0;
  for (int round = 0; round < 40; ++round) {
    std::vector<Sphere> sp(2 * n);
    std::vector<ContactHistory> hist(n), histRef(n);
    for (int l = 0; l < n; ++l) {
      Sphere& a = sp[static_cast<std::size_t>(2 * l)];
      Sphere& b = sp[static_cast<std::size_t>(2 * l + 1)];
      a.r = 1e-3 * (1.0 + 3.0 * pos(rng));
      b.r = 1e-3 * (1.0 + 3.0 * pos(rng));
      const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
      const double delta = (a.r + b.r) * 0.02 * pos(rng) + 1e-9;
      a.x = Vec3(u(rng), u(rng), u(rng)) * 0.1;
      b.x = a.x - dir * (a.r + b.r - delta);
      // Rounds 30-35: lone spheres only (the kernel's Lone path).
      for (Sphere* s : {&a, &b}) drawMotion(*s, rng, l, (l % 3 != 0) || (round >= 30 && round < 36));
      if (l % 11 == 0) {  // one side frozen
        b.invMass = 0.0;
        b.inertia = 0.0;
        ++frozen;
      }
      hist[static_cast<std::size_t>(l)].xi = drawSpring(rng, l);
      histRef[static_cast<std::size_t>(l)] = hist[static_cast<std::size_t>(l)];
      clumps += a.simple ? 0 : 1;
    }
    // Columns as the engine passes them.
    const SphereColumns columns(sp);
    const std::vector<std::uint8_t>& SIMPLE = columns.simple;
    HertzBatchData d = columns.data(cols, hist);
    // The callers' shortcuts: rounds 33-35 say that every sphere is lone (they all are), rounds
    // 34-38 that every lane has one parameter column (they have).
    d.allLone = round >= 33 && round < 36;
    d.uniform = round >= 34 && round < 39;
    HertzBatch b;
    for (int l = 0; l < n; ++l) {
      b.i[l] = 2 * l;
      b.j[l] = 2 * l + 1;
      b.k[l] = l;
      // Rounds 30-38: one parameter column for every lane (the kernel's Uniform path).
      b.p[l] = round >= 30 ? round % static_cast<int>(table.size()) : (round * n + l) % static_cast<int>(table.size());
    }
    // Partial batches too: the last round uses fewer lanes.
    const int lanes = round == 39 ? 13 : n;
    bool uniform = true, lone = true;
    for (int l = 0; l < lanes; ++l) {
      uniform &= b.p[l] == b.p[0];
      lone &= SIMPLE[static_cast<std::size_t>(b.i[l])] && SIMPLE[static_cast<std::size_t>(b.j[l])];
    }
    uniformRounds += uniform ? 1 : 0;
    loneRounds += lone ? 1 : 0;
    setGeometry(b, lanes, d);
    evaluateHertzBatch(b, lanes, d, dt);
    for (int l = 0; l < lanes; ++l) {
      const auto L = static_cast<std::size_t>(l);
      const PairParams& p = table[static_cast<std::size_t>(b.p[l])];
      const ContactOutput want = reference(p, sp[2 * L], sp[2 * L + 1], dt, histRef[L]);
      const Vec3 F(b.fx[l], b.fy[l], b.fz[l]);
      const Vec3 wantF = want.fn * (sp[2 * L].x - sp[2 * L + 1].x).normalized() + want.ft;
      const double fScale = 1e-12 * std::max(1.0, wantF.norm());
      const double tScale = 1e-12 * std::max(1e-3, wantF.norm() * sp[2 * L].r);
      const double eF = relErr(F, wantF, fScale);
      const double eTi = relErr(Vec3(b.tix[l], b.tiy[l], b.tiz[l]), want.torqueI, tScale);
      const double eTj = relErr(Vec3(b.tjx[l], b.tjy[l], b.tjz[l]), want.torqueJ, tScale);
      const double eXi = relErr(Vec3(b.xix[l], b.xiy[l], b.xiz[l]), histRef[L].xi, 1e-18);
      const double eFn = std::abs(b.fn[l] - want.fn) / std::max(std::abs(want.fn), 1e-12);
      INFO("round " << round << " lane " << l << " law " << static_cast<int>(p.law) << " coulomb "
                    << static_cast<int>(p.coulomb) << " clip " << p.clip << " rescale " << p.rescale << " cap "
                    << p.torqueCap);
      CHECK(eF < 1e-10);
      CHECK(eTi < 1e-10);
      CHECK(eTj < 1e-10);
      CHECK(eXi < 1e-10);
      CHECK(eFn < 1e-10);
      worst = std::max({worst, eF, eTi, eTj, eXi, eFn});
      regimes.count(p, want, sp[2 * L], sp[2 * L].r, dt);
      ++checked;
    }
  }
  INFO("worst relative difference " << worst);
  CHECK(checked == 39 * n + 13);
  // The kernel's fast paths ran too: one parameter column (rounds 30-39), lone spheres only (30-35).
  CHECK(uniformRounds == 10);
  CHECK(loneRounds == 6);
  // The draw exercised every regime.
  CHECK(regimes.sliding > 50);
  CHECK(regimes.capped > 10);
  CHECK(frozen > 10);
  CHECK(clumps > 100);
}

TEST_CASE("hertz wall batch: every lane matches the scalar law with the inputs of the sphere-wall path", "[kernel][batch]") {
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  const double dt = 2e-6;
  const ParamTable pt = paramTable(rng);
  const std::vector<PairParams>& table = pt.params;
  const HertzParamColumns& cols = pt.columns;
  constexpr int n = HertzBatch::cLanes;
  Regimes regimes;
  int clumps = 0, checked = 0;
  double worst = 0.0;
  for (int round = 0; round < 24; ++round) {
    std::vector<Sphere> sp(n);
    std::vector<ContactHistory> hist(n), histRef(n);
    std::vector<Vec3> normal(n), wallVelocity(n), wallOmega(n);
    std::vector<double> delta(n);
    for (int l = 0; l < n; ++l) {
      const auto L = static_cast<std::size_t>(l);
      Sphere& a = sp[L];
      a.r = 1e-3 * (1.0 + 3.0 * pos(rng));
      a.x = Vec3(u(rng), u(rng), u(rng)) * 0.1;
      drawMotion(a, rng, l, (l % 3 != 0) || round >= 18);  // rounds 18-23: lone spheres only
      normal[L] = Vec3(u(rng), u(rng), u(rng)).normalized();
      delta[L] = a.r * 0.02 * pos(rng) + 1e-9;
      // A moving, turning wall: its velocity at the contact point, and its spin (which the law
      // does not use for the sphere's torque).
      wallVelocity[L] = (l % 4 == 0) ? Vec3(Vec3::Zero()) : Vec3(Vec3(u(rng), u(rng), u(rng)) * 0.3);
      wallOmega[L] = (l % 2 == 0) ? Vec3(Vec3::Zero()) : Vec3(Vec3(u(rng), u(rng), u(rng)) * 5.0);
      hist[L].xi = drawSpring(rng, l);
      histRef[L] = hist[L];
      clumps += a.simple ? 0 : 1;
    }
    std::vector<Vec3> O;
    std::vector<SphereMotion> MO;
    std::vector<double> IN;
    std::vector<std::uint8_t> SIMPLE;
    for (const Sphere& s : sp) {
      MO.push_back({s.v, s.w, wMag(s), wInv(s)});
      O.push_back(s.off);
      IN.push_back(s.inertia);
      SIMPLE.push_back(s.simple ? 1 : 0);
    }
    HertzBatchData d;
    d.motion = MO.data();
    d.comOffset = O.data()->data();
    d.inertia = IN.data();
    d.simple = SIMPLE.data();
    d.params = &cols;
    d.spring = hist.data()->xi.data();
    d.springStride = static_cast<int>(sizeof(ContactHistory) / sizeof(double));
    d.allLone = round >= 21;  // the caller's shortcuts, where they hold
    d.uniform = round >= 12;
    HertzBatch b;
    const int lanes = round == 23 ? 19 : n;
    for (int l = 0; l < lanes; ++l) {
      const auto L = static_cast<std::size_t>(l);
      b.i[l] = l;
      b.k[l] = l;
      b.p[l] = round >= 12 ? round % static_cast<int>(table.size()) : (round * n + l) % static_cast<int>(table.size());
      b.nx[l] = normal[L].x(), b.ny[l] = normal[L].y(), b.nz[l] = normal[L].z();
      b.delta[l] = delta[L];
      b.ri[l] = sp[L].r;
      b.invMassSum[l] = sp[L].invMass;
      b.vwx[l] = wallVelocity[L].x(), b.vwy[l] = wallVelocity[L].y(), b.vwz[l] = wallVelocity[L].z();
    }
    evaluateHertzWallBatch(b, lanes, d, dt);
    for (int l = 0; l < lanes; ++l) {
      const auto L = static_cast<std::size_t>(l);
      const Sphere& a = sp[L];
      const PairParams& p = table[static_cast<std::size_t>(b.p[l])];
      // The inputs as the engine's sphere-wall path builds them.
      ContactInput in;
      in.n = normal[L];
      in.delta = delta[L];
      const double ai = a.r - 0.5 * in.delta;
      const Vec3 rci = -ai * in.n;
      in.omegaI = a.w;
      in.omegaMagI = wMag(a);
      in.omegaInvI = wInv(a);
      in.omegaJ = wallOmega[L];
      in.vRel = (a.v + a.w.cross(rci)) - wallVelocity[L];
      in.rStar = a.r;
      in.mStar = 1.0 / a.invMass;
      in.dt = dt;
      in.leverI = (a.off + rci).norm();
      in.leverJ = 0.0;
      in.inertiaI = a.inertia;
      ContactOutput want;
      evaluateContact(p, in, histRef[L], want);
      const Vec3 wantF = want.fn * in.n + want.ft;
      const Vec3 wantT = want.torqueI + rci.cross(wantF);
      const double fScale = 1e-12 * std::max(1.0, wantF.norm());
      const double tScale = 1e-12 * std::max(1e-3, wantF.norm() * a.r);
      const double eF = relErr(Vec3(b.fx[l], b.fy[l], b.fz[l]), wantF, fScale);
      const double eT = relErr(Vec3(b.tix[l], b.tiy[l], b.tiz[l]), wantT, tScale);
      const double eXi = relErr(Vec3(b.xix[l], b.xiy[l], b.xiz[l]), histRef[L].xi, 1e-18);
      const double eFn = std::abs(b.fn[l] - want.fn) / std::max(std::abs(want.fn), 1e-12);
      INFO("round " << round << " lane " << l << " law " << static_cast<int>(p.law) << " coulomb " << static_cast<int>(p.coulomb)
                    << " clip " << p.clip << " rescale " << p.rescale << " cap " << p.torqueCap);
      CHECK(eF < 1e-10);
      CHECK(eT < 1e-10);
      CHECK(eXi < 1e-10);
      CHECK(eFn < 1e-10);
      CHECK(b.ai[l] == ai);
      worst = std::max({worst, eF, eT, eXi, eFn});
      regimes.count(p, want, a, ai, dt);
      ++checked;
    }
  }
  INFO("worst relative difference " << worst);
  CHECK(checked == 23 * n + 19);
  CHECK(regimes.sliding > 30);
  CHECK(regimes.capped > 10);
  CHECK(clumps > 100);
}

TEST_CASE("hertz batch: JKR lanes match the scalar JKR law, within reach and in contact, warm and cold", "[kernel][batch][jkr]") {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  const double dt = 2e-6;
  // One table: the Hertz laws of paramTable() and their JKR twins (every switch, with and without
  // type A rolling), so that a batch mixes Hertz and JKR lanes as the engine's pair loop does.
  ParamTable pt = paramTable(rng);
  const std::size_t nHertz = pt.params.size();
  for (std::size_t q = 0; q < nHertz; ++q) {
    PairParams p = pt.params[q];
    p.law = p.law == LawId::HertzCdt ? LawId::HertzJkrCdt : LawId::HertzJkrNoRolling;
    p.gamma = 0.5 + 10.0 * pos(rng);
    REQUIRE(jkrBatchable(p));
    REQUIRE(!batchable(p));
    pt.params.push_back(p);
  }
  pt.columns.build(pt.params);
  const std::vector<PairParams>& table = pt.params;

  constexpr int n = HertzBatch::cLanes;
  int checked = 0, jkrLanes = 0, beyondTouch = 0, attracting = 0, warm = 0, sliding = 0;
  double worst = 0.0;
  for (int round = 0; round < 30; ++round) {
    std::vector<Sphere> sp(2 * n);
    std::vector<ContactHistory> hist(n), histRef(n);
    std::vector<int> param(n);
    for (int l = 0; l < n; ++l) {
      const auto L = static_cast<std::size_t>(l);
      Sphere& a = sp[2 * L];
      Sphere& b = sp[2 * L + 1];
      a.r = 1e-3 * (1.0 + 3.0 * pos(rng));
      b.r = 1e-3 * (1.0 + 3.0 * pos(rng));
      // Rounds 20-29: one JKR parameter column for every lane (the kernel's Uniform path).
      const bool jkr = round >= 20 || l % 3 != 0;
      param[L] = round >= 20 ? static_cast<int>(nHertz) + round % static_cast<int>(nHertz)
                             : static_cast<int>((jkr ? nHertz : 0) + (static_cast<std::size_t>(round * n + l) % nHertz));
      const PairParams& p = table[static_cast<std::size_t>(param[L])];
      const double rStar = a.r * b.r / (a.r + b.r);
      const JkrParams jp{p.gamma, p.eStar, rStar};
      // JKR lanes: a third beyond touch (delta_c < delta < 0, where only cohesion acts), the rest
      // from light to deep contact; Hertz lanes in contact.
      const double deltaC = jkrBreakOverlap(jp);
      const double delta = (jkr && l % 3 == 1) ? 0.97 * deltaC * pos(rng) : (a.r + b.r) * 0.02 * pos(rng) + 1e-9;
      const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
      a.x = Vec3(u(rng), u(rng), u(rng)) * 0.1;
      b.x = a.x - dir * (a.r + b.r - delta);
      for (Sphere* s : {&a, &b}) drawMotion(*s, rng, l, (l % 4 != 0) || round >= 25);
      hist[L].xi = drawSpring(rng, l);
      // Warm start: the radius of a step ago, at a slightly different overlap; or none.
      if (jkr && l % 2 == 0) hist[L].jkrRadius = jkrContactRadius(delta + 1e-3 * std::abs(deltaC) * u(rng), jp);
      histRef[L] = hist[L];
      jkrLanes += jkr ? 1 : 0;
      beyondTouch += (jkr && delta < 0.0) ? 1 : 0;
      warm += hist[L].jkrRadius > 0.0 ? 1 : 0;
    }
    const SphereColumns columns(sp);
    HertzBatchData d = columns.data(pt.columns, hist);
    d.uniform = round >= 22;
    d.allLone = round >= 27;
    HertzBatch b;
    const int lanes = round == 29 ? 11 : n;
    for (int l = 0; l < lanes; ++l) {
      b.i[l] = 2 * l;
      b.j[l] = 2 * l + 1;
      b.k[l] = l;
      b.p[l] = param[static_cast<std::size_t>(l)];
    }
    setGeometry(b, lanes, d);
    for (int l = 0; l < lanes; ++l) b.jkrA[l] = hist[static_cast<std::size_t>(l)].jkrRadius;
    evaluateHertzBatch(b, lanes, d, dt);
    for (int l = 0; l < lanes; ++l) {
      const auto L = static_cast<std::size_t>(l);
      const PairParams& p = table[static_cast<std::size_t>(b.p[l])];
      const ContactOutput want = reference(p, sp[2 * L], sp[2 * L + 1], dt, histRef[L]);
      const Vec3 wantF = want.fn * (sp[2 * L].x - sp[2 * L + 1].x).normalized() + want.ft;
      const double fScale = 1e-12 * std::max(1.0, wantF.norm());
      // Beyond touch the force is along the normal, and the torques (about the sphere centres,
      // whose arm is the normal too) are rounding of |F| r: measured against that scale.
      const double tScale = std::max(1e-15, wantF.norm() * sp[2 * L].r);
      const double eF = relErr(Vec3(b.fx[l], b.fy[l], b.fz[l]), wantF, fScale);
      const double eTi = relErr(Vec3(b.tix[l], b.tiy[l], b.tiz[l]), want.torqueI, tScale);
      const double eTj = relErr(Vec3(b.tjx[l], b.tjy[l], b.tjz[l]), want.torqueJ, tScale);
      const double eXi = relErr(Vec3(b.xix[l], b.xiy[l], b.xiz[l]), histRef[L].xi, 1e-18);
      const double eFn = std::abs(b.fn[l] - want.fn) / std::max(std::abs(want.fn), 1e-12);
      INFO("round " << round << " lane " << l << " law " << static_cast<int>(p.law) << " coulomb " << static_cast<int>(p.coulomb)
                    << " clip " << p.clip << " rescale " << p.rescale << " cap " << p.torqueCap << " delta " << b.delta[l]);
      CHECK(eF < 1e-10);
      CHECK(eTi < 1e-10);
      CHECK(eTj < 1e-10);
      CHECK(eXi < 1e-10);
      CHECK(eFn < 1e-10);
      if (isJkrLaw(p.law)) {
        // The radius the engine keeps for the next step's warm start.
        CHECK(std::abs(b.jkrA[l] - histRef[L].jkrRadius) <= 1e-12 * histRef[L].jkrRadius);
        attracting += want.fn < 0.0 ? 1 : 0;
      }
      const double limit = p.mu * std::abs(p.coulomb == Coulomb::TotalNormal ? want.fn : want.fnLimit);
      sliding += (want.ft.norm() >= limit * (1.0 - 1e-9) && limit > 0.0) ? 1 : 0;
      worst = std::max({worst, eF, eTi, eTj, eXi, eFn});
      ++checked;
    }
  }
  INFO("worst relative difference " << worst);
  CHECK(checked == 29 * n + 11);
  // The draw exercised the JKR regimes: cohesion alone beyond touch, net attraction, warm starts,
  // and sliding against the F_rep limit.
  CHECK(jkrLanes > 400);
  CHECK(beyondTouch > 100);
  CHECK(attracting > 100);
  CHECK(warm > 200);
  CHECK(sliding > 50);
}
