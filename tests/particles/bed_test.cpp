// Bed save/load: exact round trip, corruption and truncation detected.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "particles/bed.hpp"
#include "particles/soil_shapes.hpp"

using namespace dem::particles;

namespace {

Bed sampleBed() {
  std::vector<InsertionTemplate> templates;
  for (SoilShape s : cSoilShapes) templates.push_back(makeInsertionTemplate(*soilTemplate(s, 2.7e-3), 1950.0));
  InsertionOptions o;
  o.seed = 9;
  const auto r = insertParticles(templates, BoxRegion{dem::Vec3::Zero(), dem::Vec3(0.02, 0.02, 0.01)},
                                 InsertionTarget::count(60), o);
  REQUIRE(r.has_value());
  Bed bed = bedFromInsertion(*r, "soil", o.seed);
  bed.description = "test bed";
  return bed;
}

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("seedlab_particles_" + name + ".bed")).string();
}

}  // namespace

TEST_CASE("bed: save and load round-trip bit for bit", "[model]") {
  const Bed bed = sampleBed();
  REQUIRE(bed.validate().has_value());
  REQUIRE(bed.bodyCount() == 60);
  const std::string path = tempPath("roundtrip");
  REQUIRE(saveBed(bed, path).has_value());
  const auto back = loadBed(path);
  std::filesystem::remove(path);
  REQUIRE(back.has_value());
  CHECK(back->material == "soil");
  CHECK(back->description == "test bed");
  CHECK(back->seed == 9);
  CHECK(back->lo == bed.lo);
  CHECK(back->hi == bed.hi);
  REQUIRE(back->sphereCount() == bed.sphereCount());
  REQUIRE(back->bodyCount() == bed.bodyCount());
  for (std::size_t i = 0; i < bed.sphereCount(); ++i) {
    CHECK(back->centres[i] == bed.centres[i]);
    CHECK(back->radii[i] == bed.radii[i]);
    CHECK(back->bodyOf[i] == bed.bodyOf[i]);
  }
  for (std::size_t i = 0; i < bed.bodyCount(); ++i) {
    CHECK(back->bodyPosition[i] == bed.bodyPosition[i]);
    CHECK(back->bodyOrientation[i].coeffs() == bed.bodyOrientation[i].coeffs());
    CHECK(back->bodyTemplate[i] == bed.bodyTemplate[i]);
    CHECK(back->bodyScale[i] == bed.bodyScale[i]);
  }
  CHECK(bed.topHeight() <= 0.01 + 1e-12);
}

TEST_CASE("bed: corrupted, truncated or foreign files are refused", "[model]") {
  const Bed bed = sampleBed();
  const std::string path = tempPath("corrupt");
  REQUIRE(saveBed(bed, path).has_value());
  std::vector<char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto write = [&](const std::vector<char>& b) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  };
  auto flipped = bytes;
  flipped[200] = static_cast<char>(flipped[200] ^ 0x10);
  write(flipped);
  auto r = loadBed(path);
  REQUIRE_FALSE(r.has_value());
  CHECK(r.error().find("checksum") != std::string::npos);
  CHECK(r.error().find(path) != std::string::npos);

  write(std::vector<char>(bytes.begin(), bytes.begin() + 100));
  CHECK_FALSE(loadBed(path).has_value());

  auto foreign = bytes;
  foreign[0] = 'X';
  write(foreign);
  r = loadBed(path);
  REQUIRE_FALSE(r.has_value());
  CHECK(r.error().find("magic") != std::string::npos);
  std::filesystem::remove(path);
  CHECK_FALSE(loadBed(path).has_value());

  Bed broken = bed;
  broken.bodyOf[0] = 1000;
  CHECK_FALSE(saveBed(broken, path).has_value());
}
