// Parallel bonds in the engine (physics.md 3): break in tension at sigma_c and in shear (twist)
// at tau_c, bracketed at 0.99 and 1.01 of the critical speed (verify cases bond_tension and
// bond_shear bracket at 0.99 and 1.02 and check the peak stress). A bonded block that breaks
// in part gives the same bits on 1 and 2 threads (the batched, threaded bond update) and after a
// restart.
#include <catch2/catch.hpp>

#include <filesystem>
#include <random>
#include <vector>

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

namespace {

/// A block of 10 x 10 x 10 bonded spheres (bonds to the six nearest neighbours, 2700 bonds: enough
/// for the threaded bond update) dropped at 1.5 m/s onto a floor, each sphere with a random
/// velocity of up to 0.8 m/s a component on top and a random spin: part of the bonds break.
World bondedBlock(int threads) {
  WorldSettings s;
  s.timeStep = 1e-6;
  s.threads = threads;
  World w(s);
  const MaterialId id = w.addMaterial(verify::bondMaterial());
  InteractionParams ip = verify::interaction(0.5, 0.5);
  ip.bond = bondParams();
  w.setInteraction(id, id, ip);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id));
  const double r = 1e-3, a = 2.0 * r * 1.02;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i) {
        const BodyIndex b = w.addSphere(Vec3(i * a, j * a, r * 1.01 + k * a), r, id);
        const Vec3 v = Vec3(u(rng), u(rng), u(rng)) * 0.8, omega = Vec3(u(rng), u(rng), u(rng)) * 300.0;
        w.setBodyVelocity(b, Vec3(0.0, 0.0, -1.5) + v, omega);
      }
  return w;
}

}  // namespace

TEST_CASE("A bonded block gives the same bits on 1 and 2 threads through the batched bond update, and after a restart", "[engine]") {
  std::vector<double> ref;
  std::size_t broken = 0;
  for (int threads : {1, 2}) {
    World w = bondedBlock(threads);
    REQUIRE(w.advance(4e-4));
    INFO("threads = " << threads);
    REQUIRE(w.bondCount() > 2048);
    const auto bits = verify::stateWords(w);
    if (ref.empty()) {
      ref = bits;
      broken = w.brokenBondCount();
      // Part of the bonds broke, part held.
      CHECK(broken > 10);
      CHECK(broken < w.bondCount() / 2);
    }
    CHECK(verify::differingWords(bits, ref) == 0.0);
    CHECK(w.brokenBondCount() == broken);
  }
  // A checkpoint half-way through the impact restarts to the same bits: the bonds' state columns
  // travel in the checkpoint.
  const std::string path = (std::filesystem::temp_directory_path() / "seedlab_bonded_block.ckpt").string();
  World a = bondedBlock(2);
  REQUIRE(a.advance(2e-4));
  REQUIRE(a.saveCheckpoint(path));
  World b = bondedBlock(1);
  REQUIRE(b.loadCheckpoint(path));
  REQUIRE(b.advance(2e-4));
  CHECK(verify::differingWords(verify::stateWords(b), ref) == 0.0);
  CHECK(b.brokenBondCount() == broken);
  std::filesystem::remove(path);
}
