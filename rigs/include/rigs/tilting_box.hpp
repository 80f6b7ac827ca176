#pragma once
/// TiltingBox: the paper's tilting soil box test of seed-soil static friction
/// (../shared/docs/rigs.md section 2).
///
/// Seeds (tilt.seeds, default 5) are laid flat on the bed of a soil box and settled; the box then
/// rotates about its lower horizontal edge (the y axis through x = -length/2 on the bed surface)
/// at tilt.rate_deg_s. Gravity stays physical: the bed and the box walls are walls with a
/// prescribed rigid motion (pose, velocity and angular velocity about the pivot). A box-fixed
/// camera (camera.fps, camera.width over the box length = its pixel size) feeds a SlipDetector:
/// slip = the first frame where a seed has moved more than tilt.threshold_m relative to the box;
/// theta = the inclinometer then, mu = tan(theta). Truth: the exact box angle at which the ratio
/// |sum F_t| / sum F_n over a seed's bed contacts first reaches the pair's friction limit, and
/// whether the seed slid or rolled (contact-point slip against centre displacement).
///
/// Beds: plane only (see the .cpp for why a frozen particle bed is refused).
/// Files: tilt.csv (replicate 0: t, angles, each seed's displacement), tilting_box_slip.png (the
/// box camera at the slip, annotated), tilting_box.mp4/.png (RigFilm, box-fixed camera).
#include "rigs/rig.hpp"

namespace dem::rigs {

/// The tilting box rig (registry name "tilting_box"); quantity "static_friction" (mu, unit 1).
class TiltingBox final : public Rig {
 public:
  /// rigBaseSchema() + tilt.* (rate, start angle, seeds, threshold, box size, check body) + camera.*.
  ParamSchema schema() const override;
  /// Runs run.reps replicates (seed yaw from run.random_seed + replicate).
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
  /// Rig::check() + the bed kinds the rig builds, the seed model and the materials of its pairs.
  std::expected<void, std::string> check(const ParamSet& params, const std::filesystem::path& dataDir) const override;
};

}  // namespace dem::rigs
