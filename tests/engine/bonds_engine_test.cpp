// Parallel bonds in the engine (physics.md 3): break in tension at sigma_c and in shear (twist)
// at tau_c within 1 %, and elastic with the analytic stiffness while intact.
#include <catch2/catch.hpp>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

const Material cRock = materialE("rock", 1e8, 0.25, 2500);
constexpr double cR = 0.002;

BondParams bondParams() {
  BondParams b;
  b.normalStiffnessPerArea = 1e10;
  b.shearStiffnessPerArea = 5e9;
  b.criticalNormalStress = 2e5;
  b.criticalShearStress = 1e5;
  b.radiusScale = 1.0;
  b.contactRadiusScale = 1.1;
  b.formationTime = 0.0;
  return b;
}

struct Pair {
  World world;
  BodyIndex a, b;
};

/// Two spheres along x, a gap `gap` apart (bonded through it), no gravity.
Pair bondedPair(double gap) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = 1e-7;
  World w(s);
  const MaterialId id = w.addMaterial(cRock);
  InteractionParams ip;
  ip.restitution = 0.5;
  ip.staticFriction = 0.5;
  ip.rollingFriction = 0.0;
  ip.bond = bondParams();
  w.setInteraction(id, id, ip);
  const BodyIndex a = w.addSphere(Vec3(-cR - 0.5 * gap, 0, 0), cR, id);
  const BodyIndex b = w.addSphere(Vec3(cR + 0.5 * gap, 0, 0), cR, id);
  return {std::move(w), a, b};
}

}  // namespace

TEST_CASE("An intact bond is elastic with the analytic axial stiffness k = S_n A", "[engine]") {
  const double gap = 1e-4;
  Pair p = bondedPair(gap);
  const double area = M_PI * cR * cR;
  const double k = bondParams().normalStiffnessPerArea * area;
  const double mStar = 0.5 * sphereMass(cRock.density, cR);
  const double v = 0.01;  // small: amplitude v sqrt(m*/k) well below the gap and the strength
  p.world.setBodyVelocity(p.a, Vec3(-v, 0, 0), Vec3::Zero());
  p.world.setBodyVelocity(p.b, Vec3(v, 0, 0), Vec3::Zero());
  REQUIRE(p.world.step());
  REQUIRE(p.world.bondCount() == 1);
  // Time of the first reversal of the relative velocity = half a period pi sqrt(m*/k).
  double prev = 2 * v, tHalf = -1.0, maxGap = 0.0;
  for (int n = 0; n < 200000 && tHalf < 0.0; ++n) {
    REQUIRE(p.world.step());
    const auto view = p.world.view();
    const double vr = view.bodies.velocity[1].x() - view.bodies.velocity[0].x();
    maxGap = std::max(maxGap, view.bodies.position[1].x() - view.bodies.position[0].x() - 2 * cR - gap);
    if (prev > 0.0 && vr <= 0.0) tHalf = p.world.time();
    prev = vr;
  }
  // Relative motion x_rel'' = -k/m* x_rel: quarter period to max stretch, amplitude 2v sqrt(m*/k).
  CHECK(tHalf == Approx(0.5 * M_PI * std::sqrt(mStar / k)).epsilon(0.01));
  CHECK(maxGap == Approx(2 * v * std::sqrt(mStar / k)).epsilon(0.01));
  CHECK(p.world.brokenBondCount() == 0);
}

TEST_CASE("A two-sphere bond breaks in tension at the critical normal stress", "[engine]") {
  // Pulled apart at +-v, the bond force peaks at 2 v sqrt(k m*) (energy balance); it breaks when
  // that peak exceeds sigma_c A, i.e. for 2v above sigma_c A / sqrt(k m*).
  const double area = M_PI * cR * cR;
  const double k = bondParams().normalStiffnessPerArea * area;
  const double mStar = 0.5 * sphereMass(cRock.density, cR);
  const double vCrit = bondParams().criticalNormalStress * area / std::sqrt(k * mStar) / 2.0;
  for (double f : {0.99, 1.01}) {
    Pair p = bondedPair(1e-4);
    p.world.setBodyVelocity(p.a, Vec3(-f * vCrit, 0, 0), Vec3::Zero());
    p.world.setBodyVelocity(p.b, Vec3(f * vCrit, 0, 0), Vec3::Zero());
    REQUIRE(p.world.advance(2.0 * M_PI * std::sqrt(mStar / k)));
    INFO("v / v_crit = " << f);
    REQUIRE(p.world.bondCount() == 1);
    CHECK(p.world.brokenBondCount() == (f > 1.0 ? 1u : 0u));
  }
}

TEST_CASE("A two-sphere bond breaks in shear (twist) at the critical shear stress", "[engine]") {
  // Counter-rotating about the bond axis at +-w: twisting moment peaks at 2 w sqrt(S_t J I*),
  // tau = M R_B / J; the bond breaks when that exceeds tau_c.
  const double J = M_PI * std::pow(cR, 4) / 2.0;
  const double I = 0.4 * sphereMass(cRock.density, cR) * cR * cR;
  const double kt = bondParams().shearStiffnessPerArea * J;
  const double iStar = 0.5 * I;
  const double wCrit = bondParams().criticalShearStress * J / cR / std::sqrt(kt * iStar) / 2.0;
  for (double f : {0.99, 1.01}) {
    Pair p = bondedPair(1e-4);
    p.world.setBodyVelocity(p.a, Vec3::Zero(), Vec3(-f * wCrit, 0, 0));
    p.world.setBodyVelocity(p.b, Vec3::Zero(), Vec3(f * wCrit, 0, 0));
    REQUIRE(p.world.advance(2.0 * M_PI * std::sqrt(iStar / kt)));
    INFO("w / w_crit = " << f);
    CHECK(p.world.brokenBondCount() == (f > 1.0 ? 1u : 0u));
  }
}
