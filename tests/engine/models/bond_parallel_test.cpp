// Tests of the parallel-bond kernels (engine/models/bond_parallel.hpp) against independent
// expectations: beam-section stiffnesses S_n A, S_t A, S_t J, S_n I with the section properties
// of a disc, failure at sigma_c A and tau_c A (and the bending/twist equivalents), rigid rotation
// of a loaded bond, and the oscillation period of a two-body bond (k_b = S_n A).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

// Relative path: engine/ (for "models/...") is a private include dir of seedlab_engine only.
#include "../../../engine/models/bond_parallel.hpp"

namespace {

using dem::Vec3;
using dem::models::BondFailureRule;
using dem::models::BondFrameMode;
using dem::models::BondGeometry;
using dem::models::BondState;

constexpr double cPi = std::numbers::pi;
constexpr double cBondRadius = 1.0e-3;  // R_B (m): two 2 mm spheres, radius scale 1

dem::BondParams testParams() {
  dem::BondParams p;
  p.normalStiffnessPerArea = 1.0e10;  // S_n (N/m^3)
  p.shearStiffnessPerArea = 4.0e9;    // S_t (N/m^3)
  p.criticalNormalStress = 1.0e6;     // sigma_c (Pa)
  p.criticalShearStress = 2.0e6;      // tau_c (Pa)
  p.radiusScale = 1.0;
  return p;
}

// Disc section computed here from R_B (independent of the kernel's geometry builder).
const double cArea = cPi * cBondRadius * cBondRadius;
const double cPolar = cPi * std::pow(cBondRadius, 4) / 2.0;
const double cBending = cPi * std::pow(cBondRadius, 4) / 4.0;

BondGeometry testGeometry() {
  auto g = dem::models::makeBondGeometry(testParams(), cBondRadius, 2.0 * cBondRadius);
  REQUIRE(g.has_value());
  return *g;
}

/// An oblique unit normal and two unit vectors spanning its tangent plane.
const Vec3 cNormal = Vec3(1.0, 2.0, 2.0) / 3.0;
const Vec3 cTangent = Vec3(2.0, 1.0, -2.0) / 3.0;
const Vec3 cBinormal = cNormal.cross(cTangent);

struct Ramp {
  int steps = 0;          ///< updates done while intact
  double lastLoad = 0.0;  ///< |load component| after the last intact update
  bool broke = false;
  double sigmaAtBreak = 0.0;
  double tauAtBreak = 0.0;
};

/// Drives the bond with constant rates until it breaks (or maxSteps); measures `measure(state)`.
template <class Measure>
Ramp rampToFailure(BondState& s, const Vec3& vRel, const Vec3& omegaRel, double dt, int maxSteps, Measure measure,
                   BondFailureRule rule = BondFailureRule::TensionPositive) {
  const auto p = testParams();
  const auto g = testGeometry();
  Ramp out;
  for (int i = 0; i < maxSteps; ++i) {
    const auto load = dem::models::updateBond(s, p, g, cNormal, vRel, omegaRel, dt, BondFrameMode::Reproject, rule);
    if (load.brokeNow) {
      out.broke = true;
      out.sigmaAtBreak = load.stresses.sigmaMax;
      out.tauAtBreak = load.stresses.tauMax;
      break;
    }
    ++out.steps;
    out.lastLoad = measure(load);
  }
  return out;
}

}  // namespace

TEST_CASE("bond geometry is the disc section and bad input is rejected", "[model][engine]") {
  const auto g = testGeometry();
  CHECK(g.radius == Approx(cBondRadius).epsilon(1e-15));  // V2: scale * min(R_i, R_j)
  CHECK(g.area == Approx(cArea).epsilon(1e-15));
  CHECK(g.polarInertia == Approx(cPolar).epsilon(1e-15));
  CHECK(g.inertia == Approx(cBending).epsilon(1e-15));
  auto p = testParams();
  p.radiusScale = 0.5;
  CHECK(dem::models::makeBondGeometry(p, 3e-3, 2e-3)->radius == Approx(1e-3).epsilon(1e-15));
  CHECK_FALSE(dem::models::makeBondGeometry(0.0).has_value());
  CHECK_FALSE(dem::models::makeBondGeometry(p, -1.0, 1.0).has_value());
  CHECK(dem::models::checkBondParams(testParams()).has_value());
  auto bad = testParams();
  bad.criticalShearStress = 0.0;
  const auto r = dem::models::checkBondParams(bad);
  REQUIRE_FALSE(r.has_value());
  CHECK(r.error().find("tau_c") != std::string::npos);
}

TEST_CASE("bond stiffnesses are S_n A and S_t A and S_t J and S_n I", "[model][engine]") {
  const auto p = testParams();
  const auto g = testGeometry();
  const double dt = 1e-6;
  const int k = 400;
  const Vec3 zero = Vec3::Zero();

  SECTION("axial: steady separation gives tension S_n A * displacement, compression the opposite") {
    const double v = 0.05;  // m/s, separating (vRel.n > 0)
    BondState s;
    dem::models::BondLoad load;
    for (int i = 0; i < k; ++i) load = dem::models::updateBond(s, p, g, cNormal, v * cNormal, zero, dt);
    const double displacement = k * v * dt;
    CHECK(load.force.dot(cNormal) == Approx(-p.normalStiffnessPerArea * cArea * displacement).epsilon(1e-12));
    CHECK((load.force - load.force.dot(cNormal) * cNormal).norm() < 1e-12 * load.force.norm());
    CHECK(load.moment.norm() == 0.0);
    CHECK(load.stresses.sigmaMax == Approx(p.normalStiffnessPerArea * displacement).epsilon(1e-12));
    BondState c;
    for (int i = 0; i < k; ++i) load = dem::models::updateBond(c, p, g, cNormal, -v * cNormal, zero, dt);
    // Approach pushes i away from j (along +n).
    CHECK(load.force.dot(cNormal) == Approx(p.normalStiffnessPerArea * cArea * displacement).epsilon(1e-12));
  }
  SECTION("shear: tangential slip gives S_t A * slip opposing it") {
    const double v = 0.02;
    BondState s;
    dem::models::BondLoad load;
    for (int i = 0; i < k; ++i) load = dem::models::updateBond(s, p, g, cNormal, v * cTangent, zero, dt);
    const Vec3 expected = -p.shearStiffnessPerArea * cArea * (k * v * dt) * cTangent;
    CHECK((load.force - expected).norm() < 1e-12 * expected.norm());
    CHECK(load.stresses.tauMax == Approx(p.shearStiffnessPerArea * k * v * dt).epsilon(1e-12));
  }
  SECTION("twist: relative spin about n gives S_t J * angle") {
    const double w = 3.0;  // rad/s
    BondState s;
    dem::models::BondLoad load;
    for (int i = 0; i < k; ++i) load = dem::models::updateBond(s, p, g, cNormal, zero, w * cNormal, dt);
    const Vec3 expected = -p.shearStiffnessPerArea * cPolar * (k * w * dt) * cNormal;
    CHECK((load.moment - expected).norm() < 1e-12 * expected.norm());
    CHECK(load.force.norm() == 0.0);
  }
  SECTION("bending: relative rotation about a tangent gives S_n I * angle") {
    const double w = 3.0;
    BondState s;
    dem::models::BondLoad load;
    for (int i = 0; i < k; ++i) load = dem::models::updateBond(s, p, g, cNormal, zero, w * cBinormal, dt);
    const Vec3 expected = -p.normalStiffnessPerArea * cBending * (k * w * dt) * cBinormal;
    CHECK((load.moment - expected).norm() < 1e-12 * expected.norm());
    CHECK(load.stresses.sigmaMax == Approx(expected.norm() * cBondRadius / cBending).epsilon(1e-12));
  }
}

TEST_CASE("bond breaks at the critical loads", "[model][engine]") {
  const auto p = testParams();
  // Rates chosen so that failure takes about 1000 steps (0.1 % per step), off the step lattice.
  const double dt = 1e-6;
  const Vec3 zero = Vec3::Zero();
  const auto forceNorm = [](const dem::models::BondLoad& l) { return l.force.norm(); };
  const auto momentNorm = [](const dem::models::BondLoad& l) { return l.moment.norm(); };

  SECTION("pure tension at sigma_c A") {
    const double v = p.criticalNormalStress / p.normalStiffnessPerArea / (997.3 * dt);
    BondState s;
    const auto r = rampToFailure(s, v * cNormal, zero, dt, 5000, forceNorm);
    REQUIRE(r.broke);
    CHECK(r.lastLoad == Approx(p.criticalNormalStress * cArea).epsilon(0.01));
    CHECK(r.sigmaAtBreak == Approx(p.criticalNormalStress).epsilon(0.01));
    CHECK(r.sigmaAtBreak > p.criticalNormalStress);
    CHECK(s.broken);
    CHECK(s.normalForce.norm() == 0.0);
  }
  SECTION("pure shear at tau_c A") {
    const double v = p.criticalShearStress / p.shearStiffnessPerArea / (997.3 * dt);
    BondState s;
    const auto r = rampToFailure(s, v * cTangent, zero, dt, 5000, forceNorm);
    REQUIRE(r.broke);
    CHECK(r.lastLoad == Approx(p.criticalShearStress * cArea).epsilon(0.01));
    CHECK(r.tauAtBreak == Approx(p.criticalShearStress).epsilon(0.01));
  }
  SECTION("pure bending at sigma_c I / R_B, pure twist at tau_c J / R_B") {
    const double wBend = p.criticalNormalStress / cBondRadius / p.normalStiffnessPerArea / (997.3 * dt);
    BondState s;
    auto r = rampToFailure(s, zero, wBend * cTangent, dt, 5000, momentNorm);
    REQUIRE(r.broke);
    CHECK(r.lastLoad == Approx(p.criticalNormalStress * cBending / cBondRadius).epsilon(0.01));
    const double wTwist = p.criticalShearStress / cBondRadius / p.shearStiffnessPerArea / (997.3 * dt);
    BondState t;
    r = rampToFailure(t, zero, wTwist * cNormal, dt, 5000, momentNorm);
    REQUIRE(r.broke);
    CHECK(r.lastLoad == Approx(p.criticalShearStress * cPolar / cBondRadius).epsilon(0.01));
  }
  SECTION("tension and bending add: half sigma_c in tension leaves half for bending") {
    const auto g = testGeometry();
    const double halfDisplacement = 0.5 * p.criticalNormalStress / p.normalStiffnessPerArea;
    BondState s;
    dem::models::updateBond(s, p, g, cNormal, (halfDisplacement / dt) * cNormal, zero, dt);
    REQUIRE_FALSE(s.broken);
    const double wBend = p.criticalNormalStress / cBondRadius / p.normalStiffnessPerArea / (997.3 * dt);
    const auto r = rampToFailure(s, zero, wBend * cTangent, dt, 5000, momentNorm);
    REQUIRE(r.broke);
    CHECK(r.lastLoad == Approx(0.5 * p.criticalNormalStress * cBending / cBondRadius).epsilon(0.01));
  }
  SECTION("compression does not break under the default rule, but does under edem_example_abs") {
    const double v = p.criticalNormalStress / p.normalStiffnessPerArea / (997.3 * dt);
    BondState s;
    auto r = rampToFailure(s, -v * cNormal, zero, dt, 10000, forceNorm);
    CHECK_FALSE(r.broke);
    CHECK(r.lastLoad == Approx(p.normalStiffnessPerArea * cArea * 10000 * v * dt).epsilon(1e-9));
    CHECK(r.lastLoad > 10.0 * p.criticalNormalStress * cArea);
    BondState e;
    r = rampToFailure(e, -v * cNormal, zero, dt, 10000, forceNorm, BondFailureRule::EdemExampleAbs);
    REQUIRE(r.broke);
    CHECK(r.lastLoad == Approx(p.criticalNormalStress * cArea).epsilon(0.01));
  }
  SECTION("a broken bond stays broken and carries nothing") {
    const double v = p.criticalNormalStress / p.normalStiffnessPerArea / (10.0 * dt);
    BondState s;
    REQUIRE(rampToFailure(s, v * cNormal, zero, dt, 100, forceNorm).broke);
    const auto g = testGeometry();
    for (int i = 0; i < 50; ++i) {
      const auto load = dem::models::updateBond(s, p, g, cNormal, -v * cNormal, zero, dt);
      REQUIRE(load.force.norm() == 0.0);
      REQUIRE_FALSE(load.brokeNow);
    }
    CHECK(s.broken);
  }
}

TEST_CASE("a loaded bond in rigid rotation keeps its loads in the default frame mode", "[model][engine]") {
  // A bonded pair rotating rigidly has vRel = 0 and omegaRel = 0 (physics.md 0), so the bond
  // loads must rotate with the pair: same magnitudes, normal parts along the new n.
  const auto p = testParams();
  const auto g = testGeometry();
  const double dt = 1e-6;
  const Vec3 zero = Vec3::Zero();
  BondState s;
  // Load: tension, shear, twist and bending, each well below failure.
  dem::models::updateBond(s, p, g, cNormal, (0.2 * p.criticalNormalStress / p.normalStiffnessPerArea / dt) * cNormal,
                          zero, dt);
  dem::models::updateBond(s, p, g, cNormal, (0.2 * p.criticalShearStress / p.shearStiffnessPerArea / dt) * cTangent,
                          zero, dt);
  dem::models::updateBond(s, p, g, cNormal, zero, (0.02 / dt) * (cNormal + cBinormal), dt);
  REQUIRE_FALSE(s.broken);
  const BondState start = s;
  BondState raw = s;
  // Rotate the pair by 90 degrees about an axis oblique to n, in 30 steps of 3 degrees.
  const Vec3 axis = (cTangent + 0.5 * cNormal).normalized();
  Vec3 n = cNormal;
  dem::models::BondLoad load;
  const int steps = 30;
  for (int i = 0; i < steps; ++i) {
    n = Eigen::AngleAxisd(0.5 * cPi / steps, axis) * n;
    load = dem::models::updateBond(s, p, g, n, zero, zero, dt);
    dem::models::updateBond(raw, p, g, n, zero, zero, dt, BondFrameMode::EdemRawVectors);
  }
  REQUIRE_FALSE(s.broken);
  CHECK(s.normalForce.norm() == Approx(start.normalForce.norm()).epsilon(1e-12));
  CHECK(s.shearForce.norm() == Approx(start.shearForce.norm()).epsilon(1e-12));
  CHECK(s.twistMoment.norm() == Approx(start.twistMoment.norm()).epsilon(1e-12));
  CHECK(s.bendMoment.norm() == Approx(start.bendMoment.norm()).epsilon(1e-12));
  CHECK(load.force.norm() == Approx((start.normalForce + start.shearForce).norm()).epsilon(1e-12));
  // Tension stays tension along the new normal; shear stays in the new tangent plane.
  CHECK(s.normalForce.dot(n) == Approx(-s.normalForce.norm()).epsilon(1e-12));
  CHECK(std::abs(s.shearForce.dot(n)) < 1e-12 * s.shearForce.norm());
  CHECK(std::abs(s.bendMoment.dot(n)) < 1e-12 * s.bendMoment.norm());
  // The EDEM-example mode keeps the raw global vectors: unchanged, so no longer aligned with n.
  CHECK(raw.normalForce == start.normalForce);
  CHECK(raw.shearForce == start.shearForce);
  CHECK(std::abs(raw.normalForce.normalized().dot(n)) < 0.9);
}

TEST_CASE("a two-body bond oscillates with k_b = S_n A and the stable dt helper is stable", "[model][engine]") {
  auto p = testParams();
  p.criticalNormalStress = 1e30;  // elastic only: the blow-up below must not end in breakage
  p.criticalShearStress = 1e30;
  const auto g = testGeometry();
  const double massI = 4.0e-6;  // kg (~2 mm seeds)
  const double massJ = 1.2e-5;
  const double mStar = massI * massJ / (massI + massJ);
  const double dtMax = dem::models::bondMaxStableTimeStep(p, g, mStar);
  const double periodExpected = 2.0 * cPi * std::sqrt(mStar / (p.normalStiffnessPerArea * cArea));
  CHECK(dtMax == Approx(0.1 * periodExpected).epsilon(1e-12));

  // Axial two-body motion along n (x_i - x_j direction), semi-implicit Euler; returns the
  // measured period (from upward zero crossings of the separation change) and max |velocity|.
  const auto simulate = [&](double dt, int steps, double& maxSpeed) {
    BondState s;
    const Vec3 n = Vec3::UnitX();
    double vI = 0.01;
    double vJ = -0.01 * massI / massJ;  // zero total momentum
    double sep = 0.0;
    double firstCrossing = -1.0;
    double lastCrossing = -1.0;
    int crossings = 0;
    maxSpeed = 0.0;
    for (int i = 0; i < steps; ++i) {
      const auto load = dem::models::updateBond(s, p, g, n, (vI - vJ) * n, Vec3::Zero(), dt);
      if (s.broken) break;
      vI += load.force.x() / massI * dt;
      vJ -= load.force.x() / massJ * dt;
      const double sepNew = sep + (vI - vJ) * dt;
      if (sep < 0.0 && sepNew >= 0.0) {
        const double t = (i + sep / (sep - sepNew)) * dt;
        if (firstCrossing < 0.0) firstCrossing = t;
        lastCrossing = t;
        ++crossings;
      }
      sep = sepNew;
      maxSpeed = std::max(maxSpeed, std::abs(vI - vJ));
    }
    return crossings > 1 ? (lastCrossing - firstCrossing) / (crossings - 1) : 0.0;
  };
  double maxSpeed = 0.0;
  // Fine step: the measured period is the analytic one.
  const double period = simulate(dtMax / 20.0, 20000, maxSpeed);
  CHECK(period == Approx(periodExpected).epsilon(1e-3));
  // At the helper's dt the explicit integration stays bounded (no growth over 1000 periods)...
  simulate(dtMax, 10000, maxSpeed);
  CHECK(maxSpeed < 1.1 * (0.01 + 0.01 * massI / massJ));
  // ...while beyond the integrator's limit (dt > T/pi = 3.18 dtMax) it blows up.
  simulate(3.3 * dtMax, 200, maxSpeed);
  CHECK(maxSpeed > 100.0 * (0.01 + 0.01 * massI / massJ));
}
