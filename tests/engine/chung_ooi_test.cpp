// Time step of the Chung & Ooi (2011) set-ups (physics.md section 6): the Rayleigh step and the
// refusal of an unstable step. Chung & Ooi tests 1-8 themselves are verification cases (below).
#include <catch2/catch.hpp>

#include "dem/timestep.hpp"
#include "test_helpers.hpp"

using namespace dem;
using namespace dem::test;

TEST_CASE("Rayleigh time step of glass R = 10 mm is 12.93 us (physics.md 6)", "[engine]") {
  const Material glass = materialE("glass", 4.8e10, 0.20, 2800);
  CHECK(rayleighTimeStep(glass, 0.010) == Approx(12.93e-6).epsilon(0.002));
}

TEST_CASE("A time step above the stable fraction is refused with the stable value", "[engine]") {
  const Material glass = materialE("glass", 4.8e10, 0.20, 2800);
  auto bad = checkTimeStep(1e-4, glass, 0.01, 0.4);
  REQUIRE_FALSE(bad);
  CHECK(bad.error().find("use <=") != std::string::npos);
  CHECK(checkTimeStep(1e-6, glass, 0.01, 0.4));
  World w;
  const MaterialId id = w.addMaterial(glass);
  w.addSphere(Vec3::Zero(), 0.01, id);
  CHECK_FALSE(w.setTimeStep(1e-4));
  auto r = World(WorldSettings{.timeStep = 1e-4}).step();  // empty world: nothing to check
  CHECK(r);
}

// The impact tests of Chung & Ooi (2011) run as verification cases (engine/src/verification.cpp),
// checked by verification_test.cpp with the same expectations and tolerances:
// Chung-Ooi test 1 (sphere-sphere Hertz impact): covered by verify case chung_ooi_1.
// Chung-Ooi test 2 (sphere-wall Hertz impact): covered by verify case chung_ooi_2.
// Chung-Ooi test 3 (e_out = e_in on a wall, e = 0.1-1): covered by verify case chung_ooi_3.
// Sphere-sphere restitution for e = 0.1-0.9: covered by verify case restitution_sphere.
// Sphere-wall restitution on a soft wall of the same material: covered by verify case restitution_wall.
// Chung-Ooi test 4 (oblique impact, e_t, spin, v_n, published 45 deg): covered by verify case chung_ooi_4.
// Chung-Ooi test 5 (Psi2 = Psi1 - 7, R omega'/(mu v_n) = 5): covered by verify case chung_ooi_5.
// Chung-Ooi test 6 (spinning impact, beta = chi - 1): covered by verify case chung_ooi_6.
// Chung-Ooi test 7 (opposite spins, no slip): covered by verify case chung_ooi_7.
// Chung-Ooi test 8 (spinning sphere on a fixed sphere): covered by verify case chung_ooi_8.
