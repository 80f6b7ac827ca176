// Acceptance tests of issue 4 for the seed templates: bounding lengths and volume against
// Table 1's ellipsoid, mass and inertia against an independent brute-force voxel integration,
// and the fit improving with more spheres.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "particles/ellipsoid_fill.hpp"
#include "particles/seed_catalogue.hpp"
#include "voxel_reference.hpp"

using namespace dem::particles;

namespace {

SeedCatalogue catalogue() {
  auto c = SeedCatalogue::loadDefault(SEEDLAB_SOURCE_DIR);
  REQUIRE(c.has_value());
  return *c;
}

double table6Density(const std::string& kind) {
  std::ifstream in(std::string(SEEDLAB_SOURCE_DIR) + "/data/paper/materials.json");
  const auto j = nlohmann::json::parse(in);
  return j.at("materials").at(kind).at("density").get<double>();
}

}  // namespace

TEST_CASE("seed catalogue reads Table 1", "[model]") {
  const SeedCatalogue cat = catalogue();
  REQUIRE(cat.seeds().size() == 3);
  const auto soy = cat.find("soybean");
  REQUIRE(soy.has_value());
  CHECK(soy->length == Approx(8.38e-3));
  CHECK(soy->width == Approx(5.48e-3));
  CHECK(soy->thickness == Approx(4.48e-3));
  CHECK(soy->aspectSd == Approx(0.1293));
  CHECK(soy->density == Approx(1370));
  CHECK(soy->spheres == 9);
  CHECK(cat.find("kidney_bean")->spheres == 17);
  const auto bad = cat.find("pea");
  REQUIRE_FALSE(bad.has_value());
  CHECK(bad.error().find("pea") != std::string::npos);
}

TEST_CASE("seed templates match Table 1 and a fine voxel integration", "[model]") {
  const SeedCatalogue cat = catalogue();
  for (const SeedSpec& s : cat.seeds()) {
    INFO("seed " << s.name);
    const auto t = cat.seedTemplate(s.name);
    REQUIRE(t.has_value());
    CHECK(static_cast<int>(t->size()) == s.spheres);

    // Independent reference: brute-force voxels, 150 across the length.
    const seedlab_test::VoxelMass ref = seedlab_test::voxelMass(*t, 150);
    // The principal axes are the template axes (off-diagonal inertia ~ 0), so the principal
    // bounding lengths are the extents along x, y, z.
    const double scale = ref.inertia.trace();
    CHECK(std::abs(ref.inertia(0, 1)) < 1e-3 * scale);
    CHECK(std::abs(ref.inertia(0, 2)) < 1e-3 * scale);
    CHECK(std::abs(ref.inertia(1, 2)) < 1e-3 * scale);
    dem::Vec3 lo = dem::Vec3::Constant(1e9), hi = -lo;
    for (std::size_t i = 0; i < t->size(); ++i) {
      lo = lo.cwiseMin(t->centres[i] - dem::Vec3::Constant(t->radii[i]));
      hi = hi.cwiseMax(t->centres[i] + dem::Vec3::Constant(t->radii[i]));
    }
    const dem::Vec3 ext = hi - lo;
    CHECK(ext.x() == Approx(s.length).epsilon(0.03));
    CHECK(ext.y() == Approx(s.width).epsilon(0.03));
    CHECK(ext.z() == Approx(s.thickness).epsilon(0.03));

    const double vEll = std::numbers::pi / 6.0 * s.length * s.width * s.thickness;
    CHECK(ref.volume == Approx(vEll).epsilon(0.03));

    // Mass at Table 6 density and inertia: computeMassProperties vs the voxel reference.
    const double rho = table6Density(s.name);
    const dem::MassProperties mp = dem::computeMassProperties(*t, rho);
    CHECK(mp.mass == Approx(rho * ref.volume).epsilon(0.01));
    for (int k = 0; k < 3; ++k) CHECK(mp.inertia(k, k) == Approx(rho * ref.inertia(k, k)).epsilon(0.01));
    CHECK((mp.centreOfMass - ref.com).norm() < 0.01 * s.thickness);

    // The fit report agrees with the independent numbers.
    const FitReport rep = assessEllipsoidFit(*t, s.length, s.width, s.thickness);
    CHECK(rep.volumeError == Approx(ref.volume / vEll - 1.0).margin(0.003));
    CHECK(rep.boundingLengths.x() == Approx(ext.x()).epsilon(1e-9));
    CHECK(rep.boundingLengths.y() == Approx(ext.y()).epsilon(1e-9));
    CHECK(rep.boundingLengths.z() == Approx(ext.z()).epsilon(1e-9));
    CHECK(rep.maxSurfaceDeviation > 0.0);
    CHECK(rep.maxSurfaceDeviation < 0.15 * s.thickness);
  }
}

TEST_CASE("kidney bean fit improves from 17 to 33 spheres", "[model]") {
  const SeedCatalogue cat = catalogue();
  const SeedSpec k = *cat.find("kidney_bean");
  const auto f17 = fillEllipsoidWithReport(k.length, k.width, k.thickness, 17);
  const auto f33 = fillEllipsoidWithReport(k.length, k.width, k.thickness, 33);
  REQUIRE(f17.has_value());
  REQUIRE(f33.has_value());
  INFO("17: max " << f17->report.maxSurfaceDeviation << " mean " << f17->report.meanSurfaceDeviation
                  << "; 33: max " << f33->report.maxSurfaceDeviation << " mean " << f33->report.meanSurfaceDeviation);
  CHECK(f33->report.maxSurfaceDeviation < f17->report.maxSurfaceDeviation);
  CHECK(f33->report.meanSurfaceDeviation < f17->report.meanSurfaceDeviation);
  CHECK(f33->report.symmetricDifference < f17->report.symmetricDifference);
}

TEST_CASE("ellipsoid filling is deterministic and checks its input", "[model]") {
  const auto a = fillEllipsoid(8e-3, 5e-3, 4e-3, 11);
  const auto b = fillEllipsoid(8e-3, 5e-3, 4e-3, 11);
  REQUIRE(a.has_value());
  REQUIRE(b.has_value());
  REQUIRE(a->size() == 11);
  for (std::size_t i = 0; i < a->size(); ++i) {
    CHECK(a->centres[i] == b->centres[i]);
    CHECK(a->radii[i] == b->radii[i]);
  }
  CHECK_FALSE(fillEllipsoid(4e-3, 5e-3, 4e-3, 9).has_value());  // L < W
  CHECK_FALSE(fillEllipsoid(8e-3, 5e-3, 4e-3, 0).has_value());
  const auto e = fillEllipsoid(8e-3, 5e-3, -1.0, 9);
  REQUIRE_FALSE(e.has_value());
  CHECK(e.error().find("thickness") != std::string::npos);
}

TEST_CASE("ellipsoid filling: any sphere count, union stays in the bounding box", "[model]") {
  for (int n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 12, 17, 20, 25}) {
    INFO("n = " << n);
    const auto t = fillEllipsoid(10e-3, 6e-3, 4e-3, n);
    REQUIRE(t.has_value());
    CHECK(static_cast<int>(t->size()) == n);
    for (std::size_t i = 0; i < t->size(); ++i) {
      CHECK(std::abs(t->centres[i].x()) + t->radii[i] <= 5e-3 * (1 + 1e-12));
      CHECK(std::abs(t->centres[i].y()) + t->radii[i] <= 3e-3 * (1 + 1e-12));
      CHECK(std::abs(t->centres[i].z()) + t->radii[i] <= 2e-3 * (1 + 1e-12));
      CHECK(t->radii[i] > 0.0);
    }
  }
}

TEST_CASE("point to ellipsoid distance matches closed forms", "[model]") {
  const dem::Vec3 semi(3.0, 2.0, 1.0);
  CHECK(distanceOutsideEllipsoid({3.5, 0, 0}, semi) == Approx(0.5).epsilon(1e-12));
  CHECK(distanceOutsideEllipsoid({0, -2.25, 0}, semi) == Approx(0.25).epsilon(1e-12));
  CHECK(distanceOutsideEllipsoid({0, 0, 4}, semi) == Approx(3.0).epsilon(1e-12));
  CHECK(distanceOutsideEllipsoid({0.5, 0.5, 0.1}, semi) == 0.0);
  // A sphere: |p| - R in any direction.
  const dem::Vec3 p(1.0, -2.0, 2.0);
  CHECK(distanceOutsideEllipsoid(p, dem::Vec3::Constant(1.5)) == Approx(3.0 - 1.5).epsilon(1e-12));
}

TEST_CASE("length-to-width spread: variants keep T and L*W, centred on Table 1", "[model]") {
  const SeedCatalogue cat = catalogue();
  const SeedSpec s = *cat.find("soybean");
  AspectSpread spread;
  spread.variants = 5;
  const auto dims = SeedCatalogue::variantDimensions(s, spread);
  REQUIRE(dims.size() == 5);
  double meanRatio = 0.0;
  for (const dem::Vec3& d : dims) {
    CHECK(d.x() * d.y() == Approx(s.length * s.width).epsilon(1e-12));
    CHECK(d.z() == Approx(s.thickness).epsilon(1e-12));
    meanRatio += d.x() / d.y() / 5.0;
  }
  // The middle bin is the median = Table 1's own L/W; the ratios spread by about the SD.
  CHECK(dims[2].x() == Approx(s.length).epsilon(1e-9));
  CHECK(meanRatio == Approx(s.length / s.width).epsilon(0.01));
  CHECK(dims[4].x() / dims[4].y() - dims[0].x() / dims[0].y() > s.aspectSd);
  spread.enabled = false;
  REQUIRE(SeedCatalogue::variantDimensions(s, spread).size() == 1);
  const auto v = cat.seedVariants("soybean", spread);
  REQUIRE(v.has_value());
  REQUIRE(v->size() == 1);
  CHECK(v->front().name == "soybean");
}
