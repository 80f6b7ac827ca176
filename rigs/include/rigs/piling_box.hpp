#pragma once
/// PilingBox: the paper's seed-soil piling test (rigs.md section 5), the validation rig.
///
/// A soil box (x = length, y = depth, z = height) with a charging box at its left end closed by
/// an insert plate. Stage 1 lays the soil bed (frozen particles or a plane), stage 2 generates
/// the seeds in the charging box (volume drawn from a normal distribution) and lets them settle,
/// stage 3 lifts the plate at piling.lift_speed_m_s after piling.rest_s of rest; the seeds flow
/// out towards +x and the run ends when the heap is still (or at piling.max_time_s).
///
/// Instrument: an orthographic front camera photographs the heap (seeds in a key colour, soil
/// in its own colour, walls hidden, flat shading); profileFromImage takes the heap's upper
/// boundary above the soil surface and fits the repose line on the right flank between
/// fit.low_fraction and fit.high_fraction of the heap height. Truth: the same fit on the seed
/// spheres' positions (profileFromParticles, bin = one pixel).
///
/// Quantity: "angle_of_repose" in degrees.
#include "rigs/rig.hpp"

namespace dem::rigs {

/// The piling box rig (registry name "piling_box").
class PilingBox final : public Rig {
 public:
  /// rigBaseSchema plus piling.*, camera.*, fit.*; geometry keys unset = the preset's value.
  ParamSchema schema() const override;
  /// Runs run.reps replicates (seeds, orientation and sizes drawn from run.random_seed + r)
  /// on one soil bed settled once per run.
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
};

}  // namespace dem::rigs
