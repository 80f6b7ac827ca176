// The cell-grid broad phase against the brute-force O(N^2) search it replaces: every pair of
// spheres closer than R_i + R_j + skin + reach, of different bodies and not both fixed, exactly
// once. The mixes are the engine's hard cases: sizes 1:6 in one box, a frozen bed much larger
// than the moving region (its spheres beyond that region must not be binned), far-flung
// particles, and nothing moving at all.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "src/broad_phase.hpp"

namespace {

using dem::Vec3;

struct Scene {
  dem::SphereStore s;
  dem::BodyStore b;
  void add(const Vec3& p, double r, bool fixed, bool newBody = true) {
    if (newBody) b.fixed.push_back(fixed ? 1 : 0);
    s.position.push_back(p);
    s.radius.push_back(r);
    s.body.push_back(static_cast<dem::BodyIndex>(b.fixed.size() - 1));
  }
};

std::set<std::pair<int, int>> bruteForce(const Scene& sc, double skin, double reach) {
  std::set<std::pair<int, int>> out;
  const std::size_t n = sc.s.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (sc.s.body[i] == sc.s.body[j]) continue;
      if (sc.b.fixed[static_cast<std::size_t>(sc.s.body[i])] && sc.b.fixed[static_cast<std::size_t>(sc.s.body[j])]) continue;
      const double cut = sc.s.radius[i] + sc.s.radius[j] + skin + reach;
      if ((sc.s.position[i] - sc.s.position[j]).squaredNorm() < cut * cut)
        out.emplace(static_cast<int>(i), static_cast<int>(j));
    }
  return out;
}

std::vector<std::pair<int, int>> gridPairs(const Scene& sc, double skin, double reach, int threads) {
  dem::PairList pl;
  dem::updateBroadPhase(sc.s, sc.b, skin, reach, threads, pl);
  std::vector<std::pair<int, int>> out;
  for (std::size_t k = 0; k < pl.size(); ++k) out.emplace_back(pl.first[k], pl.second[k]);
  return out;
}

void checkAgainstBruteForce(const Scene& sc, double skin, double reach) {
  const auto expected = bruteForce(sc, skin, reach);
  for (int threads : {1, 2}) {
    const auto got = gridPairs(sc, skin, reach, threads);
    // Sorted by (i, j), each pair once, and the same set as the brute force.
    REQUIRE(std::is_sorted(got.begin(), got.end()));
    REQUIRE(std::adjacent_find(got.begin(), got.end()) == got.end());
    REQUIRE(std::set<std::pair<int, int>>(got.begin(), got.end()) == expected);
  }
}

}  // namespace

TEST_CASE("The broad phase finds exactly the brute-force pairs: mixed sizes, clumps, fixed spheres", "[engine][broadphase]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene sc;
  for (int k = 0; k < 600; ++k) {
    const Vec3 p(0.06 * u(rng), 0.04 * u(rng), 0.03 * u(rng));
    const double r = k % 7 == 0 ? 6e-3 : 1.0e-3 + 0.5e-3 * u(rng);  // 2.4 mm soil beside 12 mm seed spheres
    const bool clumpElement = k % 5 == 1;                             // joins the previous body
    sc.add(p, r, u(rng) < 0.4, !clumpElement);
  }
  sc.add(Vec3(2.0, -1.0, 0.5), 1e-3, false);  // far-flung moving sphere
  const auto expected = bruteForce(sc, 0.3e-3, 0.0);
  REQUIRE(expected.size() > 500);  // a dense case, not a trivially empty one
  checkAgainstBruteForce(sc, 0.3e-3, 0.0);
  checkAgainstBruteForce(sc, 0.3e-3, 0.5e-3);  // JKR reach beyond touch
}

TEST_CASE("A large frozen bed under a small moving region gives the brute-force pairs", "[engine][broadphase]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scene sc;
  // A 0.5 x 0.02 m frozen lattice bed, two layers, touching spheres of 1.2 mm.
  const double r = 1.2e-3;
  for (int layer = 0; layer < 2; ++layer)
    for (int iy = 0; iy < 8; ++iy)
      for (int ix = 0; ix < 200; ++ix) sc.add(Vec3((ix + 0.5 * layer) * 2 * r, (iy + 0.5 * layer) * 2 * r, (1 + 1.6 * layer) * r), r, true);
  // Moving seeds over the first 40 mm only, some resting in the bed's hollows.
  for (int k = 0; k < 80; ++k) sc.add(Vec3(0.04 * u(rng), 0.02 * u(rng), 4.5e-3 + 0.01 * u(rng)), 2.5e-3 + 1e-3 * u(rng), false);
  // A probe at the moving region's +x edge, touching a bed sphere whose centre lies outside it.
  sc.add(Vec3(25 * 2 * r, 0.0, r), 2e-3, false);
  const auto expected = bruteForce(sc, 0.2e-3, 0.0);
  REQUIRE(expected.count({26, static_cast<int>(sc.s.size() - 1)}) == 1);
  // Seed-bed pairs exist, and no bed-bed pair is reported.
  REQUIRE(std::any_of(expected.begin(), expected.end(), [&](auto pr) { return sc.b.fixed[static_cast<std::size_t>(sc.s.body[pr.first])]; }));
  checkAgainstBruteForce(sc, 0.2e-3, 0.0);

  SECTION("with nothing moving there are no pairs") {
    Scene bed;
    for (std::size_t k = 0; k < 3200; ++k) bed.add(sc.s.position[k], sc.s.radius[k], true);
    REQUIRE(gridPairs(bed, 0.2e-3, 0.0, 1).empty());
  }
}
