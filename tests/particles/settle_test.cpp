// Settle-and-freeze with the engine: particles inserted without overlap fall into a container,
// come to rest (kinetic energy ~ 0), and the frozen bed holds a particle dropped on it.
#include <catch2/catch.hpp>

#include <btBulletCollisionCommon.h>

#include <filesystem>

#include "particles/settle.hpp"
#include "particles/soil_shapes.hpp"

using namespace dem::particles;

namespace {

dem::Material soil() {
  dem::Material m;
  m.name = "soil";
  m.density = 1950.0;
  m.shearModulus = 2.73e6;
  m.poisson = 0.2;
  return m;
}

/// A world with the soil material and a closed box container [-hx, hx] x [-hy, hy] x [0, 2 hz].
dem::World containerWorld(double hx, double hy, double hz, dem::MaterialId& id) {
  dem::WorldSettings s;
  s.timeStep = 1e-5;
  dem::World w(s);
  id = w.addMaterial(soil());
  dem::InteractionParams ip;
  ip.restitution = 0.3;
  ip.staticFriction = 0.5;
  ip.rollingFriction = 0.03;
  w.setInteraction(id, id, ip);
  dem::WallDef d;
  d.shape = std::make_shared<btBoxShape>(btVector3(hx, hy, hz));
  d.pose.translation() = dem::Vec3(0, 0, hz);
  d.inside = true;
  d.material = id;
  d.name = "container";
  w.addWall(d);
  return w;
}

}  // namespace

// Hidden ([.slow]): ~1 s in Release but many minutes under ASan+UBSan in Debug; run with
// `particles_tests "[.slow]"` or `particles_tests "settle*"`.
TEST_CASE("settle: inserted soil comes to rest and freezes; the saved bed carries a particle", "[model][engine][.slow]") {
  std::vector<InsertionTemplate> templates;
  for (SoilShape s : cSoilShapes) templates.push_back(makeInsertionTemplate(*soilTemplate(s, 2.7e-3), 1950.0));
  const double hx = 5e-3, hy = 5e-3, hz = 10e-3;
  InsertionOptions o;
  o.seed = 21;
  const auto ins = insertParticles(templates, BoxRegion{dem::Vec3(-hx, -hy, 0.0), dem::Vec3(hx, hy, 2 * hz)},
                                   InsertionTarget::count(24), o);
  REQUIRE(ins.has_value());
  REQUIRE(ins->reached);

  dem::MaterialId id = 0;
  dem::World w = containerWorld(hx, hy, hz, id);
  const auto bodies = addPlacements(w, templates, ins->placements, id);
  REQUIRE(bodies.has_value());
  REQUIRE(w.setTimeStep(0.2 * w.rayleighStep()).has_value());
  double z0 = 0.0;
  for (const auto& p : ins->placements) z0 += p.pose.translation().z() / static_cast<double>(ins->placements.size());

  SettleOptions so;
  so.maxTime = 1.0;
  so.checkInterval = 0.01;
  const auto res = settle(w, *bodies, so);
  REQUIRE(res.has_value());
  INFO("settled in " << res->simulatedTime << " s, " << res->steps << " steps, KE/m " << res->kineticEnergyPerMass);
  CHECK(res->atRest);
  CHECK(res->kineticEnergyPerMass < so.kineticEnergyPerMass);

  const Bed bed = captureBed(w, *bodies, "soil", o.seed, ins->placements);
  REQUIRE(bed.validate().has_value());
  REQUIRE(bed.bodyCount() == 24);
  double z1 = 0.0;
  for (const auto& p : bed.bodyPosition) z1 += p.z() / 24.0;
  CHECK(z1 < z0);  // gravity did work: the bed is lower than the insertion
  // Resting on the floor and inside the walls, with small (Hertz under self-weight) overlaps.
  CHECK(bed.lo.z() > -0.05 * 1e-3);
  CHECK(bed.lo.x() > -hx - 0.05e-3);
  CHECK(bed.hi.x() < hx + 0.05e-3);
  double worst = 0.0;
  for (std::size_t i = 0; i < bed.sphereCount(); ++i)
    for (std::size_t j = i + 1; j < bed.sphereCount(); ++j)
      if (bed.bodyOf[i] != bed.bodyOf[j])
        worst = std::max(worst, (bed.radii[i] + bed.radii[j] - (bed.centres[i] - bed.centres[j]).norm()) /
                                    std::min(bed.radii[i], bed.radii[j]));
  CHECK(worst < 0.05);
  // Frozen bodies do not move any more.
  REQUIRE(w.advance(0.01).has_value());
  const dem::WorldView v = w.view();
  CHECK(v.bodies.position[static_cast<std::size_t>((*bodies)[0])] == bed.bodyPosition[0]);

  // Save, load, and use as a frozen bed: a sphere dropped on it comes to rest on top.
  const std::string path = (std::filesystem::temp_directory_path() / "seedlab_particles_settle.bed").string();
  REQUIRE(saveBed(bed, path).has_value());
  const auto loaded = loadBed(path);
  std::filesystem::remove(path);
  REQUIRE(loaded.has_value());
  dem::MaterialId id2 = 0;
  dem::World w2 = containerWorld(hx, hy, hz, id2);
  const auto frozen = addBedToWorld(w2, *loaded, id2, BedMode::FrozenSpheres);
  REQUIRE(frozen.has_value());
  CHECK(frozen->size() == loaded->sphereCount());
  const double r = 1.0e-3;
  const dem::BodyIndex probe = w2.addSphere(dem::Vec3(0, 0, loaded->topHeight() + 3 * r), r, id2);
  REQUIRE(w2.setTimeStep(0.2 * w2.rayleighStep()).has_value());
  const std::vector<dem::BodyIndex> probeBody{probe};
  SettleOptions po = so;
  po.freeze = false;
  const auto pr = settle(w2, probeBody, po);
  REQUIRE(pr.has_value());
  CHECK(pr->atRest);
  const double zp = w2.view().bodies.position[static_cast<std::size_t>(probe)].z();
  CHECK(zp > r);  // held up by the bed (not on the floor)
  CHECK(zp < loaded->topHeight() + 3 * r);

  // Clumps mode rebuilds the same bodies at the same poses.
  dem::MaterialId id3 = 0;
  dem::World w3 = containerWorld(hx, hy, hz, id3);
  const auto clumps = addBedToWorld(w3, *loaded, id3, BedMode::Clumps, templates);
  REQUIRE(clumps.has_value());
  const Bed again = captureBed(w3, *clumps, "soil", o.seed, ins->placements);
  REQUIRE(again.sphereCount() == loaded->sphereCount());
  double maxShift = 0.0;
  for (std::size_t i = 0; i < again.sphereCount(); ++i)
    maxShift = std::max(maxShift, (again.centres[i] - loaded->centres[i]).norm());
  CHECK(maxShift < 1e-12);
}
