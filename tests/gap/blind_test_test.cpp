// The blind synthetic check on the analytic simulator: hidden effects drawn from the priors of
// the shipped catalogue, synthetic labs with replicate noise written to files, diagnosed blind.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "gap/blind_test.hpp"
#include "synthetic_simulator.hpp"

using namespace dem::gap;

namespace {

BlindTestOptions blindOptions(const EffectCatalogue& cat, const std::string& dir) {
  BlindTestOptions o;
  o.baseline = test::syntheticBaseline();
  o.quantities = test::syntheticQuantities();
  o.replicates = 5;
  o.measurementCv = 0.01;
  o.diagnosis.baselineSpace = test::syntheticBaselineSpace();
  o.diagnosis.historySamples = 0;
  o.diagnosis.bootstrap = 50;
  o.diagnosis.fitBudget = 150;
  o.diagnosis.seed = 99;
  o.diagnosis.simReplicates = 20;
  o.workDir = std::filesystem::temp_directory_path() / dir;
  (void)cat;
  return o;
}

}  // namespace

TEST_CASE("blind test, fast version: few hidden draws are named and their strength recovered", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  auto factory = [&cat] { return test::makeSyntheticSimulator(cat); };
  auto r = blindTest(factory, cat, 6, 2024, blindOptions(cat, "seedlab-gap-blind-fast"));
  REQUIRE(r.has_value());
  INFO(r->text());
  CHECK(r->draws.size() == 6);
  CHECK(r->top1Accuracy >= 4.0 / 6.0);
  CHECK(r->medianStrengthError <= 0.25);
  CHECK(r->text().find("top-1 accuracy: ") != std::string::npos);
  // The diagnoser read only the lab file: it exists and names no effect.
  std::ifstream in(r->draws.front().labFile);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(all.find(r->draws.front().hidden) == std::string::npos);
  int total = 0;
  for (const auto& row : r->confusion)
    for (int v : row) total += v;
  CHECK(total == 6);
}

TEST_CASE("blind test over 40 hidden draws: top-1 >= 80 %, median strength error <= 25 %", "[gap][.slow]") {
  const auto cat = test::syntheticCatalogue();
  auto factory = [&cat] { return test::makeSyntheticSimulator(cat); };
  auto r = blindTest(factory, cat, 40, 7, blindOptions(cat, "seedlab-gap-blind-40"));
  REQUIRE(r.has_value());
  INFO(r->text());
  CHECK(r->draws.size() == 40);
  CHECK(r->top1Accuracy >= 0.80);
  CHECK(r->medianStrengthError <= 0.25);
  // Confusions are shown, not hidden: every draw is in the matrix, off-diagonal ones included.
  int total = 0, diagonal = 0;
  for (std::size_t i = 0; i < r->confusion.size(); ++i)
    for (std::size_t j = 0; j < r->confusion[i].size(); ++j) {
      total += r->confusion[i][j];
      if (i == j) diagonal += r->confusion[i][j];
    }
  CHECK(total == 40);
  CHECK(diagonal == static_cast<int>(std::lround(r->top1Accuracy * 40)));
  CHECK(r->toJson()["confusion"].size() == r->effectNames.size());
}

TEST_CASE("blind test rejects bad options with a message naming the option", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  auto factory = [&cat] { return test::makeSyntheticSimulator(cat); };
  auto o = blindOptions(cat, "seedlab-gap-blind-bad");
  CHECK(blindTest(factory, cat, 0, 1, o).error().find("draws") != std::string::npos);
  o.effects = {"no_such_effect"};
  CHECK(blindTest(factory, cat, 1, 1, o).error().find("no_such_effect") != std::string::npos);
}
