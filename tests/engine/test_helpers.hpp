#pragma once
// Shared set-ups for the engine tests: the scenario builders of the verification cases
// (dem/verification_scenarios.hpp), so that a test checking more of a verified scenario builds
// the same world.
#include "dem/verification_scenarios.hpp"
#include "dem/world.hpp"

namespace dem::test {

using verify::eStarOf;
using verify::HertzImpact;
using verify::hertzImpact;
using verify::hertzOverlap;
using verify::interaction;
using verify::materialE;
using verify::planeWall;
using verify::rigidMaterial;
using verify::seedMaterial;
using verify::sphereMass;

}  // namespace dem::test
