// Insertion: no overlap, containment, target mass, reproducibility, region-full report.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "particles/packing.hpp"
#include "particles/particle_sets.hpp"
#include "particles/scaling.hpp"
#include "particles/seed_catalogue.hpp"
#include "particles/soil_shapes.hpp"

using namespace dem::particles;

namespace {

std::vector<InsertionTemplate> soilTemplates(double density = 1950.0) {
  std::vector<InsertionTemplate> out;
  for (SoilShape s : cSoilShapes) {
    auto t = soilTemplate(s, 2.7e-3);
    REQUIRE(t.has_value());
    out.push_back(makeInsertionTemplate(*t, density));
  }
  return out;
}

/// Largest overlap relative to the smaller radius over all sphere pairs of different bodies
/// (brute force, independent of the library's cell grid).
double worstOverlap(const InsertionResult& r) {
  double worst = 0.0;
  const std::size_t n = r.sphereRadii.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (r.sphereBody[i] == r.sphereBody[j]) continue;
      const double d = (r.sphereCentres[i] - r.sphereCentres[j]).norm();
      const double ov = r.sphereRadii[i] + r.sphereRadii[j] - d;
      worst = std::max(worst, ov / std::min(r.sphereRadii[i], r.sphereRadii[j]));
    }
  return worst;
}

}  // namespace

TEST_CASE("insertion: no overlap, inside the region, all three regions", "[model]") {
  const auto templates = soilTemplates();
  InsertionOptions o;
  o.seed = 11;
  o.volumeScale = TruncatedNormal{1.0, 0.1, 0.7, 1.3};
  dem::Pose tilted = dem::Pose::Identity();
  tilted.linear() = dem::Quat(Eigen::AngleAxisd(0.4, dem::Vec3(1, 2, 3).normalized())).toRotationMatrix();
  tilted.translation() = dem::Vec3(0.1, -0.2, 0.05);
  const std::vector<Region> regions{BoxRegion{dem::Vec3(0, 0, 0), dem::Vec3(0.03, 0.02, 0.02)},
                                    CylinderRegion{dem::Vec3(0.01, 0.0, -0.01), 0.0125, 0.025},
                                    OrientedBoxRegion{tilted, dem::Vec3(0.015, 0.01, 0.01)}};
  for (std::size_t k = 0; k < regions.size(); ++k) {
    INFO("region " << k);
    const auto r = insertParticles(templates, regions[k], InsertionTarget::count(300), o);
    REQUIRE(r.has_value());
    CHECK(r->reached);
    CHECK(r->placements.size() == 300);
    CHECK(worstOverlap(*r) <= 0.01);
    CHECK(worstOverlap(*r) <= 0.0);  // the algorithm itself allows no overlap at all
    int outside = 0, badScale = 0, badRotation = 0;
    for (std::size_t i = 0; i < r->sphereRadii.size(); ++i)
      outside += !sphereInside(regions[k], r->sphereCentres[i], r->sphereRadii[i] * (1 - 1e-9));
    for (const Placement& p : r->placements) {
      badScale += p.scale < std::cbrt(0.7) - 1e-12 || p.scale > std::cbrt(1.3) + 1e-12;
      badRotation += (p.pose.linear().transpose() * p.pose.linear() - dem::Mat3::Identity()).norm() > 1e-12;
    }
    CHECK(outside == 0);
    CHECK(badScale == 0);
    CHECK(badRotation == 0);
  }
}

TEST_CASE("insertion: generated mass matches the target within 1 %", "[model]") {
  const auto templates = soilTemplates();
  InsertionOptions o;
  o.seed = 3;
  o.volumeScale = TruncatedNormal{1.0, 0.15, 0.6, 1.4};
  const BoxRegion box{dem::Vec3(0, 0, 0), dem::Vec3(0.04, 0.04, 0.04)};
  for (double target : {5e-3, 2e-2}) {
    const auto r = insertParticles(templates, box, InsertionTarget::mass(target), o);
    REQUIRE(r.has_value());
    CHECK(r->reached);
    double sum = 0.0;
    for (const Placement& p : r->placements)
      sum += templates[static_cast<std::size_t>(p.templateIndex)].mass.mass * std::pow(p.scale, 3);
    CHECK(sum == Approx(r->mass).epsilon(1e-12));
    CHECK(std::abs(sum - target) <= 0.01 * target);
  }
  // Bulk density target = mass target of density * region volume.
  const auto rb = insertParticles(templates, box, InsertionTarget::bulkDensity(300.0), o);
  REQUIRE(rb.has_value());
  CHECK(rb->mass == Approx(300.0 * 0.04 * 0.04 * 0.04).epsilon(0.01));
}

TEST_CASE("insertion: the same seed gives the same bed, another seed another", "[model]") {
  const auto templates = soilTemplates();
  InsertionOptions o;
  o.seed = 77;
  o.volumeScale = TruncatedNormal{1.0, 0.1, 0.7, 1.3};
  const CylinderRegion cyl{dem::Vec3::Zero(), 0.01, 0.02};
  const auto a = insertParticles(templates, cyl, InsertionTarget::count(150), o);
  const auto b = insertParticles(templates, cyl, InsertionTarget::count(150), o);
  o.seed = 78;
  const auto c = insertParticles(templates, cyl, InsertionTarget::count(150), o);
  REQUIRE(a.has_value());
  REQUIRE(b.has_value());
  REQUIRE(c.has_value());
  REQUIRE(a->sphereCentres.size() == b->sphereCentres.size());
  int differ = 0;  // bit for bit
  for (std::size_t i = 0; i < a->sphereCentres.size(); ++i)
    differ += a->sphereCentres[i] != b->sphereCentres[i] || a->sphereRadii[i] != b->sphereRadii[i];
  CHECK(differ == 0);
  CHECK(a->sphereCentres.front() != c->sphereCentres.front());
}

TEST_CASE("insertion: seeds with random orientation, obstacles respected", "[model]") {
  auto cat = SeedCatalogue::loadDefault(SEEDLAB_SOURCE_DIR);
  REQUIRE(cat.has_value());
  auto variants = cat->seedVariants("kidney_bean");
  REQUIRE(variants.has_value());
  std::vector<InsertionTemplate> templates;
  for (const auto& t : *variants) templates.push_back(makeInsertionTemplate(t, 1340.0));
  // An obstacle layer: a row of large fixed spheres on the floor.
  std::vector<ObstacleSphere> obstacles;
  for (int i = 0; i < 10; ++i) obstacles.push_back({dem::Vec3(0.005 + 0.01 * i, 0.025, 0.0), 0.008});
  InsertionOptions o;
  o.seed = 5;
  const BoxRegion box{dem::Vec3(0, 0, 0), dem::Vec3(0.1, 0.05, 0.05)};
  const auto r = insertParticles(templates, box, InsertionTarget::count(40), o, obstacles);
  REQUIRE(r.has_value());
  REQUIRE(r->reached);
  CHECK(worstOverlap(*r) <= 0.0);
  int hits = 0;
  for (std::size_t i = 0; i < r->sphereRadii.size(); ++i)
    for (const auto& ob : obstacles) hits += (r->sphereCentres[i] - ob.centre).norm() < r->sphereRadii[i] + ob.radius;
  CHECK(hits == 0);
  // Orientations differ (the long axis is not always x).
  double minAlign = 1.0;
  for (const Placement& p : r->placements) minAlign = std::min(minAlign, std::abs(p.pose.linear()(0, 0)));
  CHECK(minAlign < 0.5);
}

TEST_CASE("insertion: a target that does not fit is reported", "[model]") {
  const auto templates = soilTemplates();
  InsertionOptions o;
  o.maxAttemptsPerParticle = 200;
  const BoxRegion tiny{dem::Vec3(0, 0, 0), dem::Vec3(0.008, 0.008, 0.008)};
  const auto r = insertParticles(templates, tiny, InsertionTarget::count(1000), o);
  REQUIRE(r.has_value());
  CHECK_FALSE(r->reached);
  CHECK(r->placements.size() < 1000);
  CHECK(r->message.find("region full") != std::string::npos);
  CHECK(worstOverlap(*r) <= 0.0);
  // Bad arguments are errors.
  CHECK_FALSE(insertParticles({}, tiny, InsertionTarget::count(1), o).has_value());
  CHECK_FALSE(insertParticles(templates, BoxRegion{dem::Vec3(0, 0, 0), dem::Vec3(0, 1, 1)},
                              InsertionTarget::count(1), o)
                  .has_value());
}

TEST_CASE("region volumes and containment", "[model]") {
  CHECK(regionVolume(BoxRegion{dem::Vec3(0, 0, 0), dem::Vec3(1, 2, 3)}) == Approx(6.0));
  CHECK(regionVolume(CylinderRegion{dem::Vec3::Zero(), 2.0, 3.0}) == Approx(12.0 * std::numbers::pi));
  CHECK(regionVolume(OrientedBoxRegion{dem::Pose::Identity(), dem::Vec3(1, 1, 0.5)}) == Approx(4.0));
  const CylinderRegion c{dem::Vec3(0, 0, 1), 1.0, 2.0};
  CHECK(sphereInside(c, dem::Vec3(0.5, 0, 1.5), 0.4));
  CHECK_FALSE(sphereInside(c, dem::Vec3(0.7, 0, 1.5), 0.4));
  CHECK_FALSE(sphereInside(c, dem::Vec3(0, 0, 1.3), 0.4));
}

TEST_CASE("soil particle set: sizes in 2.4-3.0 mm, volumes normally distributed per shape", "[model]") {
  const VolumeSizeDistribution size;  // defaults: 2.4-3.0 mm by bounding length
  const auto set = soilParticleSet(ShapeMix{}, size, 1950.0);
  REQUIRE(set.has_value());
  REQUIRE(set->templates.size() == 6);
  REQUIRE(set->volumeScale.has_value());
  InsertionOptions o;
  o.seed = 4;
  o.volumeScale = set->volumeScale;
  const auto r = insertParticles(set->templates, BoxRegion{dem::Vec3::Zero(), dem::Vec3(0.06, 0.06, 0.03)},
                                 InsertionTarget::count(1500), o);
  REQUIRE(r.has_value());
  REQUIRE(r->reached);
  const auto q = size.cubeDistribution();
  REQUIRE(q.has_value());
  // size^3 of every particle in range; its mean and SD as requested (5 standard errors).
  // Each particle's size measured from its placed clump (largest axis extent times its scale).
  double s1 = 0.0, s2 = 0.0;
  int outOfRange = 0;
  for (const Placement& p : r->placements) {
    const double sizeOf = axisExtents(set->templates[static_cast<std::size_t>(p.templateIndex)].clump).maxCoeff() * p.scale;
    outOfRange += sizeOf < 2.4e-3 * (1 - 1e-9) || sizeOf > 3.0e-3 * (1 + 1e-9);
    const double cube = sizeOf * sizeOf * sizeOf;
    s1 += cube;
    s2 += cube * cube;
  }
  CHECK(outOfRange == 0);
  const double n = static_cast<double>(r->placements.size());
  const double mean = s1 / n, sd = std::sqrt(s2 / n - mean * mean);
  CHECK(std::abs(mean - q->truncatedMean()) < 5.0 * q->truncatedSd() / std::sqrt(n));
  CHECK(std::abs(sd - q->truncatedSd()) < 5.0 * q->truncatedSd() / std::sqrt(2.0 * n));
}
