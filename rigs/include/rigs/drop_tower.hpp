#pragma once
/// DropTower: the paper's drop test of seed-soil restitution (../shared/docs/rigs.md section 1).
///
/// A seed is released at rest with its lowest point H1 (drop.height_m) above the bed surface
/// (plane or frozen bed), falls under gravity, rebounds and comes to rest. A side camera
/// (camera.* : frame rate, resolution, projection, frame-clock phase) renders the seed alone in a
/// key colour; a CameraTracker segments it and follows its reference point (camera.reference);
/// H2 = highest reference height after the first impact minus the reference's rest height, and
/// e = sqrt(H2 / H1). Truth: the centre-of-mass normal velocity ratio at the first impact, and
/// H2 from engine state.
///
/// Files: trajectory.csv (replicate 0: t, tracked height, true height), drop_tower_apex.png (the
/// apex frame with the tracked trajectory and the H1/H2 marks), drop_tower.mp4/.png (RigFilm).
#include "rigs/rig.hpp"

namespace dem::rigs {

/// The drop tower rig (registry name "drop_tower"); quantity "restitution" (unit 1).
class DropTower final : public Rig {
 public:
  /// rigBaseSchema() + drop.* (height, time limit, box footprint, bed layers) + camera.*.
  ParamSchema schema() const override;
  /// Runs run.reps replicates (seed orientation from run.random_seed + replicate).
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
  /// Rig::check() + the bed kinds the rig builds, the seed model and the materials of its pairs.
  std::expected<void, std::string> check(const ParamSet& params, const std::filesystem::path& dataDir) const override;
};

}  // namespace dem::rigs
