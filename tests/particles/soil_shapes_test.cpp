// Soil shapes: sphere counts, size definitions against an independent voxel volume, principal
// frame, and the shape mix frequencies.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "particles/scaling.hpp"
#include "particles/soil_shapes.hpp"
#include "voxel_reference.hpp"

using namespace dem::particles;

TEST_CASE("six soil shapes with the paper's sphere counts", "[model]") {
  const int expected[] = {1, 2, 3, 3, 4, 4};
  for (std::size_t k = 0; k < cSoilShapeCount; ++k) {
    const SoilShape s = cSoilShapes[k];
    INFO(soilShapeName(s));
    const auto t = soilTemplate(s, 2.7e-3);
    REQUIRE(t.has_value());
    CHECK(static_cast<int>(t->size()) == expected[k]);
    CHECK(soilShapeSpheres(s) == expected[k]);
    CHECK(soilShapeFromName(soilShapeName(s)) == s);
    // Size = bounding length: the largest extent along the (principal) template axes.
    CHECK(axisExtents(*t).maxCoeff() == Approx(2.7e-3).epsilon(1e-9));
    // Principal frame: voxel COM at the origin and diagonal voxel inertia.
    const auto ref = seedlab_test::voxelMass(*t, 80);
    CHECK(ref.com.norm() < 0.01 * 2.7e-3);
    const double tr = ref.inertia.trace();
    CHECK(std::abs(ref.inertia(0, 1)) < 2e-3 * tr);
    CHECK(std::abs(ref.inertia(0, 2)) < 2e-3 * tr);
    CHECK(std::abs(ref.inertia(1, 2)) < 2e-3 * tr);
    // Equivalent-volume diameter definition: (6V/pi)^(1/3) of the voxel volume = size.
    const auto te = soilTemplate(s, 2.5e-3, SizeMeasure::EquivalentDiameter);
    REQUIRE(te.has_value());
    const auto refE = seedlab_test::voxelMass(*te, 80);
    CHECK(std::cbrt(6.0 * refE.volume / std::numbers::pi) == Approx(2.5e-3).epsilon(0.005));
  }
  CHECK_FALSE(soilTemplate(SoilShape::Pie4, 0.0).has_value());
  CHECK_FALSE(soilShapeFromName("cube").has_value());
}

TEST_CASE("shape mix draws shapes with their weights", "[model]") {
  ShapeMix mix;
  mix.weights = {1.0, 2.0, 3.0, 0.0, 1.0, 1.0};
  REQUIRE(mix.validate().has_value());
  Rng rng(5);
  const int n = 40000;
  int counts[cSoilShapeCount] = {};
  for (int i = 0; i < n; ++i) ++counts[static_cast<std::size_t>(mix.draw(rng))];
  for (std::size_t k = 0; k < cSoilShapeCount; ++k) {
    const double p = mix.weights[k] / 8.0;
    CHECK(static_cast<double>(counts[k]) / n == Approx(p).margin(5.0 * std::sqrt(p * (1 - p) / n) + 1e-9));
  }
  CHECK(counts[3] == 0);
  ShapeMix bad;
  bad.weights[2] = -1.0;
  const auto e = bad.validate();
  REQUIRE_FALSE(e.has_value());
  CHECK(e.error().find("cylinder3") != std::string::npos);
  ShapeMix zero;
  zero.weights.fill(0.0);
  CHECK_FALSE(zero.validate().has_value());
  CHECK(ShapeMix{}.probability(SoilShape::Cone3) == Approx(1.0 / 6.0));
}
