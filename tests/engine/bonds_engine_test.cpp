// Parallel bonds in the engine (physics.md 3): break in tension at sigma_c and in shear (twist)
// at tau_c, bracketed at 0.99 and 1.01 of the critical speed (verify cases bond_tension and
// bond_shear bracket at 0.99 and 1.02 and check the peak stress).
#include <catch2/catch.hpp>

#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;
using verify::bondedPair;
using verify::bondParams;
using verify::cBondR;

// An intact bond is elastic with the analytic axial stiffness k = S_n A: covered by verify case bond_elastic.

TEST_CASE("A two-sphere bond breaks in tension at the critical normal stress", "[engine]") {
  // Pulled apart at +-v, the bond force peaks at 2 v sqrt(k m*) (energy balance); it breaks when
  // that peak exceeds sigma_c A, i.e. for 2v above sigma_c A / sqrt(k m*).
  const double area = M_PI * cBondR * cBondR;
  const double k = bondParams().normalStiffnessPerArea * area;
  const double mStar = 0.5 * sphereMass(verify::bondMaterial().density, cBondR);
  const double vCrit = bondParams().criticalNormalStress * area / std::sqrt(k * mStar) / 2.0;
  for (double f : {0.99, 1.01}) {
    World w = bondedPair(f * vCrit, 0.0);
    REQUIRE(w.advance(2.0 * M_PI * std::sqrt(mStar / k)));
    INFO("v / v_crit = " << f);
    REQUIRE(w.bondCount() == 1);
    CHECK(w.brokenBondCount() == (f > 1.0 ? 1u : 0u));
  }
}

TEST_CASE("A two-sphere bond breaks in shear (twist) at the critical shear stress", "[engine]") {
  // Counter-rotating about the bond axis at +-w: twisting moment peaks at 2 w sqrt(S_t J I*),
  // tau = M R_B / J; the bond breaks when that exceeds tau_c.
  const double J = M_PI * std::pow(cBondR, 4) / 2.0;
  const double I = 0.4 * sphereMass(verify::bondMaterial().density, cBondR) * cBondR * cBondR;
  const double kt = bondParams().shearStiffnessPerArea * J;
  const double iStar = 0.5 * I;
  const double wCrit = bondParams().criticalShearStress * J / cBondR / std::sqrt(kt * iStar) / 2.0;
  for (double f : {0.99, 1.01}) {
    World w = bondedPair(0.0, f * wCrit);
    REQUIRE(w.advance(2.0 * M_PI * std::sqrt(iStar / kt)));
    INFO("w / w_crit = " << f);
    CHECK(w.brokenBondCount() == (f > 1.0 ? 1u : 0u));
  }
}
