#pragma once
/// Ramp45: the 45 degree ramp of the paper (rigs.md section 3), the seed-soil rolling friction
/// test. A seed released at rest at the top of a soil-faced incline (45 deg, 100 mm) rolls down
/// onto a soil-faced floor and comes to rest; a ruler reads the distance S along the floor from
/// the foot of the incline to the seed's centroid (or its nearest edge) once a rest detector
/// has seen the seed still. Truth: the exact distance at rest, plus the acceleration measured
/// on the incline and the deceleration on the floor (fitted to the engine's speed history).
#include "rigs/rig.hpp"

namespace dem::rigs {

/// The 45 degree ramp rig (registry name "ramp_45"). Quantity: "rolling_distance" in mm.
class Ramp45 final : public Rig {
 public:
  /// rigBaseSchema() plus ramp.* (geometry, rest detector, ruler, reference point, bed).
  ParamSchema schema() const override;
  /// Runs run.reps replicates (random seed run.random_seed + replicate) and returns S per
  /// replicate (instrument: ruler reading; truth: exact distance), writing ramp_path.csv and,
  /// when video.enabled, ramp_45.mp4 and ramp_45.png into ctx.outDir.
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
  /// Rig::check() + the bed kinds the rig builds, the seed model and the materials of its pairs.
  std::expected<void, std::string> check(const ParamSet& params, const std::filesystem::path& dataDir) const override;
};

}  // namespace dem::rigs
