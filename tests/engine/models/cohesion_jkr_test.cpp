// Tests of the JKR cohesion kernels (engine/models/cohesion_jkr.hpp) against independent
// expectations: the characteristic points of physics.md 2.3, a closed-form (Ferrari) solution of
// the contact-radius quartic, the Hertz limit, Johnson's force-equilibrium of a sphere on a plane
// solved by bisection here, and a load-controlled pull-off simulation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

// Relative path: engine/ (for "models/...") is a private include dir of seedlab_engine only.
#include "../../../engine/models/cohesion_jkr.hpp"

namespace {

using dem::models::JkrHistory;
using dem::models::JkrParams;
using dem::models::JkrVersion;

constexpr double cPi = std::numbers::pi;

/// A 2 mm glass-like seed on a soft plane: E* = 10 MPa, R* = 1 mm, gamma = 0.05 J/m^2.
JkrParams testParams() {
  auto p = dem::models::makeJkrParams(1.0e7, 1.0e-3, 0.05);
  REQUIRE(p.has_value());
  return *p;
}

/// Overlap scale (gamma^2 R* / E*^2)^{1/3} of the physics.md 2.3 table (unit: m).
double overlapScale(const JkrParams& p) {
  return std::cbrt(p.surfaceEnergy * p.surfaceEnergy * p.effectiveRadius /
                   (p.effectiveModulus * p.effectiveModulus));
}

/// Force scale pi gamma R* of the physics.md 2.3 table (unit: N).
double forceScale(const JkrParams& p) { return cPi * p.surfaceEnergy * p.effectiveRadius; }

/// Johnson's JKR force with Dupre work w = 2 gamma: F = 4E*a^3/(3R) - sqrt(8 pi w E* a^3).
double johnsonForce(double a, const JkrParams& p) {
  const double w = 2.0 * p.surfaceEnergy;
  return 4.0 * p.effectiveModulus * a * a * a / (3.0 * p.effectiveRadius) -
         std::sqrt(8.0 * cPi * w * p.effectiveModulus * a * a * a);
}

/// Johnson's JKR approach with w = 2 gamma: delta = a^2/R - sqrt(2 pi w a / E*).
double johnsonOverlap(double a, const JkrParams& p) {
  const double w = 2.0 * p.surfaceEnergy;
  return a * a / p.effectiveRadius - std::sqrt(2.0 * cPi * w * a / p.effectiveModulus);
}

/// Closed-form largest root of x^4 - cR x - R delta = 0 (x = sqrt(a)) by Ferrari's method:
/// (x^2 + m)^2 = 2m x^2 + cR x + R delta + m^2 is a perfect square when
/// m^3 + R delta m - c^2 R^2 / 8 = 0 (Cardano, written without cancellation), then
/// x = (sqrt(2m) + sqrt(4s - 2m)) / 2 with s = cR / (2 sqrt(2m)).
double ferrariContactRadius(double delta, const JkrParams& p) {
  const double r = p.effectiveRadius;
  const double c = std::sqrt(4.0 * cPi * p.surfaceEnergy / p.effectiveModulus);
  const double bigP = r * delta;
  const double bigQ = -c * c * r * r / 8.0;
  const double disc = bigQ * bigQ / 4.0 + bigP * bigP * bigP / 27.0;
  double m = 0.0;
  if (disc >= 0.0) {
    const double bigA = std::cbrt(-bigQ / 2.0 + std::sqrt(disc));
    const double bigB = -bigP / (3.0 * bigA);
    m = bigP >= 0.0 ? -bigQ / (bigA * bigA - bigA * bigB + bigB * bigB) : bigA + bigB;
  } else {
    const double arg = std::clamp(3.0 * bigQ / (2.0 * bigP) * std::sqrt(-3.0 / bigP), -1.0, 1.0);
    m = 2.0 * std::sqrt(-bigP / 3.0) * std::cos(std::acos(arg) / 3.0);
  }
  const double s = c * r / (2.0 * std::sqrt(2.0 * m));
  const double x = 0.5 * (std::sqrt(2.0 * m) + std::sqrt(std::max(0.0, 4.0 * s - 2.0 * m)));
  return x * x;
}

/// Golden-section minimum of a unimodal function on [lo, hi]; returns the argument.
double goldenMinimum(const std::function<double(double)>& f, double lo, double hi) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - g * (hi - lo);
  double x2 = lo + g * (hi - lo);
  double f1 = f(x1);
  double f2 = f(x2);
  for (int i = 0; i < 200 && hi - lo > 1e-15 * (std::abs(lo) + std::abs(hi)); ++i) {
    if (f1 < f2) {
      hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); f1 = f(x1);
    } else {
      lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); f2 = f(x2);
    }
  }
  return 0.5 * (lo + hi);
}

/// The V1 kernel's force at overlap delta (stateless in V1 apart from flags).
double v1Force(double delta, const JkrParams& p) {
  JkrHistory h;
  return dem::models::jkrNormalForce(delta, p, JkrVersion::V1, h).force;
}

}  // namespace

TEST_CASE("JKR parameters reject values out of range", "[model][engine]") {
  CHECK_FALSE(dem::models::makeJkrParams(0.0, 1e-3, 0.1).has_value());
  CHECK_FALSE(dem::models::makeJkrParams(1e7, -1e-3, 0.1).has_value());
  CHECK_FALSE(dem::models::makeJkrParams(1e7, 1e-3, -0.1).has_value());
  CHECK_FALSE(dem::models::makeJkrParams(1e7, 1e-3, std::nan("")).has_value());
  const auto bad = dem::models::makeJkrParams(1e7, 1e-3, -0.1);
  CHECK(bad.error().find("surface energy") != std::string::npos);
  CHECK(dem::models::makeJkrParams(1e7, 1e-3, 0.0).has_value());
  // Below the turning point there is no contact radius: a clear error, not a garbage value.
  const auto p = testParams();
  CHECK_THROWS_AS(dem::models::jkrContactRadius(1.01 * dem::models::jkrTurningOverlap(p), p), std::domain_error);
}

TEST_CASE("JKR characteristic points match physics.md 2.3", "[model][engine]") {
  const auto p = testParams();
  const double ds = overlapScale(p);
  const double fs = forceScale(p);
  const double lengthL = std::cbrt(cPi * p.surfaceEnergy * p.effectiveRadius * p.effectiveRadius / p.effectiveModulus);

  SECTION("first touch: u^3 = 4, delta = 0, F = -8/3 pi gamma R*") {
    const double a0 = dem::models::jkrContactRadius(0.0, p);
    CHECK(std::pow(a0 / lengthL, 3) == Approx(4.0).epsilon(1e-12));
    CHECK(dem::models::jkrForceFromRadius(a0, p) / fs == Approx(-8.0 / 3.0).epsilon(1e-12));
    CHECK(v1Force(0.0, p) / fs == Approx(-8.0 / 3.0).epsilon(1e-12));
  }
  SECTION("max attraction -3 pi gamma R* at delta = -1.2277 scale, found on the kernel's curve") {
    CHECK(dem::models::jkrMaxAttractionForce(p) / fs == Approx(-3.0).epsilon(1e-14));
    CHECK(dem::models::jkrMaxAttractionOverlap(p) / ds == Approx(-1.2277).margin(6e-5));
    const double deltaC = dem::models::jkrBreakOverlap(p);
    const double deltaMin = goldenMinimum([&](double d) { return v1Force(d, p); }, deltaC, 0.0);
    CHECK(v1Force(deltaMin, p) / fs == Approx(-3.0).epsilon(1e-10));
    CHECK(deltaMin / ds == Approx(-1.2277).margin(1e-4));
  }
  SECTION("turning point of delta(a): u^3 = 1/4, delta = -2.5538 scale, F = -5/3") {
    const double aTurn = goldenMinimum([&](double a) { return johnsonOverlap(a, p); }, 0.0, lengthL);
    CHECK(std::pow(aTurn / lengthL, 3) == Approx(0.25).epsilon(1e-6));
    CHECK(dem::models::jkrTurningOverlap(p) / ds == Approx(-2.5538).margin(6e-5));
    CHECK(dem::models::jkrTurningOverlap(p) == Approx(johnsonOverlap(aTurn, p)).epsilon(1e-12));
    CHECK(johnsonForce(aTurn, p) / fs == Approx(-5.0 / 3.0).epsilon(1e-6));
  }
  SECTION("EDEM break point a_c: u^3 = 0.19302, delta_c = -2.5449 scale, F(a_c) = -3/2 pi gamma R*") {
    const double ac = dem::models::jkrBreakRadius(p);
    CHECK(std::pow(ac / lengthL, 3) == Approx(0.19302).margin(1e-5));
    CHECK(dem::models::jkrForceFromRadius(ac, p) / fs == Approx(-1.5).epsilon(1e-12));
    CHECK(johnsonForce(ac, p) / fs == Approx(-1.5).epsilon(1e-12));
    const double deltaC = dem::models::jkrBreakOverlap(p);
    CHECK(deltaC / ds == Approx(-2.5449).margin(6e-5));
    CHECK(dem::models::jkrInteractionReach(p) == Approx(-deltaC).epsilon(1e-15));
    // a_c is on the unstable branch: the force just before detachment is the stable-branch value
    // at delta_c (about -1.83 pi gamma R*), then it drops to zero.
    const double stableA = ferrariContactRadius(deltaC, p);
    CHECK(stableA > lengthL * std::cbrt(0.25));  // beyond the turning point: the stable branch
    const double fBefore = v1Force(deltaC, p);
    CHECK(fBefore == Approx(johnsonForce(stableA, p)).epsilon(1e-9));
    CHECK(fBefore / fs == Approx(-1.83).margin(0.01));
    CHECK(v1Force(deltaC * (1.0 + 1e-9), p) == 0.0);
  }
}

TEST_CASE("JKR Newton contact radius agrees with the closed-form quartic root", "[model][engine]") {
  const auto p = testParams();
  const double deltaC = dem::models::jkrBreakOverlap(p);
  const double ds = overlapScale(p);
  std::vector<double> deltas;
  // From the break overlap through touch to deep overlap (1e5 overlap scales ~ 0.05 R*).
  for (int i = 0; i <= 200; ++i) deltas.push_back(deltaC * (1.0 - i / 200.0));
  for (int i = -12; i <= 20; ++i) deltas.push_back(ds * std::pow(10.0, i / 4.0));
  double worst = 0.0;
  for (double d : deltas) {
    const double aNewton = dem::models::jkrContactRadius(d, p);
    const double aClosed = ferrariContactRadius(d, p);
    worst = std::max(worst, std::abs(aNewton - aClosed) / aClosed);
    // The returned radius reproduces the overlap through eq. 2.1b.
    CHECK(johnsonOverlap(aNewton, p) == Approx(d).margin(1e-12 * ds).epsilon(1e-12));
  }
  INFO("worst relative difference Newton vs closed form: " << worst);
  CHECK(worst < 1e-12);

  SECTION("also for other parameter sets (stiff, large, sticky)") {
    for (const auto& q : {JkrParams{0.5, 1e9, 5e-3}, JkrParams{1e-3, 1e11, 1e-5}, JkrParams{2.0, 1e5, 2e-2}}) {
      const double dc = dem::models::jkrBreakOverlap(q);
      const double s = overlapScale(q);
      for (double d : {dc, 0.5 * dc, 0.0, s, 100.0 * s, 1e4 * s}) {
        const double aClosed = ferrariContactRadius(d, q);
        CHECK(dem::models::jkrContactRadius(d, q) == Approx(aClosed).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE("JKR contact radius warm-started from the last step agrees with the cold start and the closed form", "[model][engine]") {
  // A contact loaded from the break overlap to 3 |delta_c| and unloaded again, each step started
  // from the previous step's radius (ContactHistory::jkrRadius), in steps of 0.1 % to 5 % of
  // |delta_c|: the warm radius must agree with the cold start to a few ulp and with Ferrari's
  // closed form to 1e-12, from below (loading) and from above (unloading).
  for (const auto& q : {testParams(), JkrParams{4.436, 3.41e6, 6e-4}, JkrParams{0.5, 1e9, 5e-3}}) {
    const double dc = dem::models::jkrBreakOverlap(q);
    for (const double step : {1e-3, 1e-2, 5e-2}) {
      INFO("gamma " << q.surfaceEnergy << ", step " << step << " |delta_c|");
      std::vector<double> deltas;
      for (double f = -1.0; f <= 3.0; f += step) deltas.push_back(f * -dc);
      for (double f = 3.0; f >= -1.0; f -= step) deltas.push_back(f * -dc);
      double a = 0.0, worstCold = 0.0, worstClosed = 0.0;
      for (const double d : deltas) {
        a = dem::models::jkrContactRadius(d, q, a);
        const double cold = dem::models::jkrContactRadius(d, q);
        worstCold = std::max(worstCold, std::abs(a - cold) / cold);
        worstClosed = std::max(worstClosed, std::abs(a - ferrariContactRadius(d, q)) / cold);
      }
      INFO("worst against the cold start " << worstCold);
      CHECK(worstCold < 4e-15);
      CHECK(worstClosed < 1e-12);
    }
  }
  SECTION("a start far from the root, or on the unstable branch, still finds the stable root") {
    const auto q = testParams();
    const double dc = dem::models::jkrBreakOverlap(q), turn = dem::models::jkrLengthScale(q) * std::cbrt(0.25);
    for (const double d : {dc, 0.0, -10.0 * dc}) {
      const double root = ferrariContactRadius(d, q);
      for (const double start : {0.1 * turn, 0.9 * turn, 1.1 * turn, 0.5 * root, 10.0 * root})
        CHECK(dem::models::jkrContactRadius(d, q, start) == Approx(root).epsilon(1e-12));
    }
    // Just below the turning overlap there is no root, warm start or not.
    const double below = 1.001 * dem::models::jkrTurningOverlap(q);
    CHECK_THROWS_AS(dem::models::jkrContactRadius(below, q, ferrariContactRadius(dc, q)), std::domain_error);
    CHECK_THROWS_AS(dem::models::jkrContactRadius(below, q), std::domain_error);
  }
}

TEST_CASE("JKR with gamma = 0 is Hertz and tends to Hertz as gamma -> 0", "[model][engine]") {
  const double eStar = 1.0e7;
  const double rStar = 1.0e-3;
  const auto hertz = [&](double d) { return 4.0 / 3.0 * eStar * std::sqrt(rStar) * std::pow(d, 1.5); };
  const JkrParams p0{0.0, eStar, rStar};
  for (double d : {1e-8, 1e-6, 1e-5, 1e-4}) {
    CHECK(dem::models::jkrContactRadius(d, p0) == std::sqrt(rStar * d));
    CHECK(v1Force(d, p0) == Approx(hertz(d)).epsilon(1e-14));
    JkrHistory h;
    CHECK(dem::models::jkrNormalForce(d, p0, JkrVersion::V2, h).force == Approx(hertz(d)).epsilon(1e-14));
  }
  CHECK(dem::models::jkrBreakOverlap(p0) == 0.0);
  CHECK(dem::models::jkrInteractionReach(p0) == 0.0);
  CHECK(v1Force(-1e-9, p0) == 0.0);

  // Expansion in s = sqrt(4 pi gamma / E*) at fixed delta (ours, from 2.1): the O(s) terms of the
  // radius change and the adhesive term cancel, leaving F/F_H - 1 = -3 pi gamma R*^2 / (2 E* a_H^3)
  // + O(gamma^{3/2}), a_H = sqrt(R* delta): the deviation vanishes linearly in gamma.
  const double d = 1e-5;
  const double aHertz = std::sqrt(rStar * d);
  for (double gamma : {1e-4, 1e-6, 1e-8, 1e-10}) {
    const JkrParams p{gamma, eStar, rStar};
    const double dev = v1Force(d, p) / hertz(d) - 1.0;
    const double secondOrder = -3.0 * cPi * gamma * rStar * rStar / (2.0 * eStar * std::pow(aHertz, 3));
    INFO("gamma = " << gamma << " J/m^2: F/F_Hertz - 1 = " << dev);
    CHECK(dev == Approx(secondOrder).epsilon(gamma > 1e-5 ? 1e-2 : 1e-3).margin(1e-14));
  }
}

TEST_CASE("JKR V1 attracts on approach within reach and V2 is hysteretic and forgets", "[model][engine]") {
  const auto p = testParams();
  const double fs = forceScale(p);
  const double deltaC = dem::models::jkrBreakOverlap(p);
  const double step = -deltaC / 500.0;

  SECTION("V1: the same curve both ways, zero only below delta_c") {
    JkrHistory h;
    auto r = dem::models::jkrNormalForce(1.1 * deltaC, p, JkrVersion::V1, h);
    CHECK(r.force == 0.0);
    CHECK_FALSE(r.touching);
    r = dem::models::jkrNormalForce(0.5 * deltaC, p, JkrVersion::V1, h);
    CHECK(r.touching);
    CHECK(r.force < 0.0);
    CHECK(r.force == Approx(johnsonForce(ferrariContactRadius(0.5 * deltaC, p), p)).epsilon(1e-10));
    r = dem::models::jkrNormalForce(1.1 * deltaC, p, JkrVersion::V1, h);
    CHECK(r.broke);
    CHECK(r.force == 0.0);
  }

  SECTION("V2 sequence: approach, jump to the curve at touch, load, unload to delta_c, forget") {
    JkrHistory h;
    // Approach from outside the reach to just before touch: no force at all.
    for (double d = 1.5 * deltaC; d < 0.0; d += step) {
      const auto r = dem::models::jkrNormalForce(d, p, JkrVersion::V2, h);
      REQUIRE(r.force == 0.0);
      REQUIRE_FALSE(r.touching);
    }
    // Touch: the force jumps to -(8/9) f_c, f_c = 3 pi gamma R* (EDEM help, physics.md 2.4).
    auto r = dem::models::jkrNormalForce(0.0, p, JkrVersion::V2, h);
    CHECK(r.touching);
    CHECK(h.touched);
    CHECK(r.force == Approx(-8.0 / 9.0 * 3.0 * cPi * p.surfaceEnergy * p.effectiveRadius).epsilon(1e-12));
    // Load to a repulsive state and unload again: on the curve (same as V1) both ways.
    const double deltaMax = 20.0 * -deltaC;
    for (double d = 0.0; d <= deltaMax; d += 10.0 * step) {
      r = dem::models::jkrNormalForce(d, p, JkrVersion::V2, h);
      REQUIRE(r.force == Approx(johnsonForce(ferrariContactRadius(d, p), p)).margin(1e-12 * fs));
    }
    CHECK(r.force > 0.0);
    double minForce = 0.0;
    for (double d = deltaMax; d >= deltaC; d -= step) {
      r = dem::models::jkrNormalForce(d, p, JkrVersion::V2, h);
      REQUIRE(r.touching);
      REQUIRE_FALSE(r.broke);
      REQUIRE(r.force == Approx(v1Force(d, p)).margin(1e-12 * fs));
      minForce = std::min(minForce, r.force);
    }
    CHECK(minForce / fs == Approx(-3.0).epsilon(1e-5));  // passed the deepest attraction
    r = dem::models::jkrNormalForce(deltaC, p, JkrVersion::V2, h);
    CHECK(r.touching);
    CHECK(r.force / fs == Approx(-1.83).margin(0.01));
    // Below delta_c: detach once, and forget.
    r = dem::models::jkrNormalForce(deltaC - step, p, JkrVersion::V2, h);
    CHECK(r.broke);
    CHECK_FALSE(r.touching);
    CHECK(r.force == 0.0);
    CHECK_FALSE(h.touched);
    r = dem::models::jkrNormalForce(deltaC - 2.0 * step, p, JkrVersion::V2, h);
    CHECK_FALSE(r.broke);
    // Re-approach inside the reach: still no force until touch again (unlike V1).
    r = dem::models::jkrNormalForce(0.5 * deltaC, p, JkrVersion::V2, h);
    CHECK(r.force == 0.0);
    CHECK(v1Force(0.5 * deltaC, p) < 0.0);
    r = dem::models::jkrNormalForce(1e-3 * step, p, JkrVersion::V2, h);
    CHECK(r.touching);
    CHECK(r.force < -2.6 * fs);
  }

  SECTION("the repulsive part and contact radius are reported for the Coulomb limit") {
    JkrHistory h;
    const double d = 5.0 * -deltaC;
    const auto r = dem::models::jkrNormalForce(d, p, JkrVersion::V1, h);
    const double a = ferrariContactRadius(d, p);
    CHECK(r.contactRadius == Approx(a).epsilon(1e-12));
    CHECK(r.repulsiveForce == Approx(4.0 * p.effectiveModulus * a * a * a / (3.0 * p.effectiveRadius)).epsilon(1e-12));
    CHECK(r.repulsiveForce > r.force);
  }
}

TEST_CASE("JKR sphere resting on a plane under gravity has the equilibrium overlap", "[model][engine]") {
  // 2 mm diameter seed, density 1200 kg/m^3, on a plane (R* = R).
  const double radius = 1.0e-3;
  const double mass = 1200.0 * 4.0 / 3.0 * cPi * radius * radius * radius;
  const double weight = mass * 9.81;
  const auto p = *dem::models::makeJkrParams(1.0e7, radius, 0.05);

  // Independent solution: bisection on a along the stable branch (a above the max-attraction
  // radius, where Johnson's F(a) increases) for F(a) = m g.
  double lo = std::cbrt(2.25 * cPi * p.surfaceEnergy * radius * radius / p.effectiveModulus);
  double hi = 10.0 * lo;
  REQUIRE(johnsonForce(hi, p) > weight);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (johnsonForce(mid, p) < weight ? lo : hi) = mid;
  }
  const double aEq = 0.5 * (lo + hi);
  const double deltaEq = johnsonOverlap(aEq, p);
  JkrHistory h{true};
  const auto r = dem::models::jkrNormalForce(deltaEq, p, JkrVersion::V2, h);
  CHECK(r.force == Approx(weight).epsilon(1e-10));
  CHECK(r.contactRadius == Approx(aEq).epsilon(1e-10));

  SECTION("a damped drop from first touch settles at that overlap") {
    // Contact stiffness near touch ~ 2 E* a; period and damping from it.
    const double k = 2.0 * p.effectiveModulus * aEq;
    const double period = 2.0 * cPi * std::sqrt(mass / k);
    const double damping = 2.0 * 0.5 * std::sqrt(k * mass);
    const double dt = period / 100.0;
    double delta = 0.0;
    double rate = 0.0;  // d(delta)/dt, > 0 approaching
    JkrHistory hist;
    for (int i = 0; i < 6000; ++i) {
      const auto f = dem::models::jkrNormalForce(delta, p, JkrVersion::V2, hist);
      REQUIRE(f.touching);
      // The sphere moves down (+delta) under gravity; the JKR force pushes it up.
      const double accel = (weight - f.force - damping * rate) / mass;
      rate += accel * dt;
      delta += rate * dt;
    }
    CHECK(delta == Approx(deltaEq).epsilon(1e-6));
  }
}

TEST_CASE("JKR pull-off force of a sphere pulled from a plane is 3 pi gamma Rstar", "[model][engine]") {
  const auto p = testParams();
  const double fs = forceScale(p);
  const double deltaC = dem::models::jkrBreakOverlap(p);

  SECTION("quasi-static displacement sweep along the stable branch") {
    JkrHistory h{true};
    double maxTension = 0.0;
    const double deltaStart = 5.0 * -deltaC;
    const int n = 100000;
    for (int i = 0; i <= n; ++i) {
      const double d = deltaC + (deltaStart - deltaC) * (n - i) / n;
      const auto r = dem::models::jkrNormalForce(d, p, JkrVersion::V2, h);
      REQUIRE(r.touching);
      maxTension = std::max(maxTension, -r.force);
    }
    // Not EDEM's quoted 1.5 pi gamma R*, which is the force at a_c (physics.md 2.3).
    CHECK(maxTension / fs == Approx(3.0).epsilon(1e-6));
  }

  SECTION("dynamic pull by a soft spring (near load control)") {
    // Sphere of mass m held in contact; a spring (stiffness kS << contact stiffness) is pulled away
    // at constant speed. The spring tension at detachment is the pull-off force.
    const double mass = 1000.0 * 4.0 / 3.0 * cPi * std::pow(p.effectiveRadius, 3);
    const double kContact = 2.0 * p.effectiveModulus * dem::models::jkrTouchRadius(p);
    const double kS = 0.02 * kContact;
    const double period = 2.0 * cPi * std::sqrt(mass / kContact);
    const double dt = period / 40.0;
    const double damping = 2.0 * 0.7 * std::sqrt(kContact * mass);
    // Start at the zero-force state, F(a) = 0: a^3 = 9 pi gamma R*^2 / E*.
    const double a0 = std::cbrt(9.0 * cPi * p.surfaceEnergy * p.effectiveRadius * p.effectiveRadius / p.effectiveModulus);
    double delta = johnsonOverlap(a0, p);
    double velocityUp = 0.0;      // sphere velocity away from the plane (m/s)
    double springEnd = 0.0;       // displacement of the spring's pulled end (m)
    double sphereLift = 0.0;      // displacement of the sphere away from the plane (m)
    const double loadTime = 3000.0 * period;
    const double pullSpeed = 3.5 * fs / kS / loadTime;
    double maxTension = 0.0;
    bool broke = false;
    JkrHistory h{true};
    for (int i = 0; i < 200000 && !broke; ++i) {
      const auto r = dem::models::jkrNormalForce(delta, p, JkrVersion::V2, h);
      broke = r.broke;
      const double tension = kS * (springEnd - sphereLift);
      if (!broke) maxTension = std::max(maxTension, tension);
      // Up positive: JKR force (repulsive +) + spring tension - damping; semi-implicit Euler.
      velocityUp += (r.force + tension - damping * velocityUp) / mass * dt;
      sphereLift += velocityUp * dt;
      delta -= velocityUp * dt;
      springEnd += pullSpeed * dt;
    }
    REQUIRE(broke);
    INFO("pull-off / (pi gamma R*) = " << maxTension / fs);
    CHECK(maxTension / fs == Approx(3.0).epsilon(0.01));
  }
}
