#pragma once
/// The 45 degree ramp's release and instrument, apart from the engine that moves the seed: the
/// geometry settings, the seed's release pose, the tracker that samples the path, fits the
/// kinematics and runs the rest detector, the ruler's reading, and the files and result entries
/// it writes. Ramp45 feeds the tracker our engine's state every step; the LIGGGHTS backend
/// (liggghts/) feeds it the states read back from LIGGGHTS's dumps, so both engines start from
/// the same pose and are read by the same instrument (rigs.md section 3).
#include <cmath>
#include <cstdint>
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/clump_template.hpp"
#include "dem/material.hpp"
#include "dem/types.hpp"
#include "rigs/instruments.hpp"
#include "rigs/params.hpp"
#include "rigs/rig_common.hpp"

namespace dem::rigs {

/// The ramp.* settings with the preset's values filled in.
struct RampSettings {
  double angle = 0.0;          ///< incline angle (unit: rad)
  double length = 0.0;         ///< release point: distance up the slope from the foot (unit: m)
  double floorLength = 0.0;    ///< frozen bed: length of the floor's layer (unit: m)
  double bedWidth = 0.0;       ///< frozen bed: width of the floor's layer (unit: m)
  double maxTime = 0.0;        ///< time limit of one replicate (unit: s)
  double sampleInterval = 0.0; ///< path CSV / kinematic fit sampling (unit: s)
  bool nearestEdge = false;    ///< the ruler reads the seed's edge nearest to the foot
  bool acrossSlope = true;     ///< long axis across the slope (else uniformly random)
  bool randomSpin = true;      ///< random turn about the long axis (seed.orientation = random)
  /// Upward normal of the incline (sin a, 0, cos a): it rises towards -x.
  Vec3 normal() const { return {std::sin(angle), 0.0, std::cos(angle)}; }
  /// Down the slope (cos a, 0, -sin a).
  Vec3 down() const { return {std::cos(angle), 0.0, -std::sin(angle)}; }
};
RampSettings rampSettings(const ParamSet& p);

/// The seed of replicate `rep`: its template (one of seed.variants, drawn from
/// run.random_seed + rep) and the pose of the template frame, at rest with its lowest point
/// along the incline normal 1 um above the incline at the release point (the incline passes
/// through the foot (0, 0, floorHeight)). Every engine starts replicate `rep` from this pose.
struct RampSeedPose {
  const ClumpTemplate* tpl = nullptr;
  Pose pose = Pose::Identity();
};
RampSeedPose rampSeedPose(const ParamSet& p, const SeedModel& seed, const RampSettings& s, int rep, double floorHeight);

/// One sample of the seed's path (every ramp.path_sample_s).
struct RampPathSample {
  double t, x, z, vx, vz, speed, omegaY;
  bool incline, floor;
};

/// One replicate's readings.
struct RampReplicate {
  double sInstrument = std::nan(""), sTruth = std::nan("");  ///< (unit: m)
  double restTime = std::nan("");
  std::optional<double> inclineAccel, floorDecel;
  int inclinePoints = 0, floorPoints = 0;
  double footSpeed = std::nan("");  ///< speed when the seed first touches the floor (unit: m/s)
  std::vector<RampPathSample> path;
};

/// Follows one replicate: fed the seed's state (centre of mass position, velocity, angular
/// velocity, which surfaces it touches) at increasing times, it samples the path every
/// ramp.path_sample_s, collects the kinematic fit points (incline: only the incline touches,
/// after 10 ms; floor: only the floor touches, rolling without slip for a sphere, else 20 ms
/// after leaving the incline, and faster than 20 x the rest speed) and runs the rest detector
/// on the speed.
class RampTracker {
 public:
  /// `sphereRadius` is used by the no-slip test of a sphere (isSphere).
  RampTracker(const ParamSet& p, const RampSettings& s, bool isSphere, double sphereRadius);
  /// One state at time t (unit: s); returns true once the rest detector has latched.
  bool update(double t, const Vec3& x, const Vec3& v, const Vec3& w, bool onIncline, bool onFloor);
  bool atRest() const { return mRest.atRest(); }
  /// The replicate's readings: the ruler reads `trueDistance` (unit: m), plus the rest time
  /// and the kinematic fits.
  RampReplicate finish(double trueDistance);

 private:
  RampSettings mS;
  bool mSphere;
  double mRadius, mRestSpeed;
  RestDetector mRest;
  Ruler mRuler;
  RampReplicate mR;
  double mNextSample = 0.0, mLastIncline = 0.0;
  bool mTouchedFloor = false;
  std::vector<double> mTi, mSi, mTf, mSf;
};

/// What the ruler measures at rest: the horizontal distance from the foot (x = 0) to the
/// centre of mass `com`, or (nearestEdge) to the seed's edge nearest to the foot, i.e. the
/// smallest x - r of its element spheres (unit: m).
double rampTrueDistance(const Vec3& com, const std::vector<Vec3>& centres, const std::vector<double>& radii,
                        bool nearestEdge);

/// extra.replicates[] entry of one replicate.
nlohmann::json rampReplicateJson(const RampReplicate& r, int rep, std::uint64_t randomSeed);

/// ramp_path.csv (t, x, z, vx, vz, speed, omega_y, on_incline, on_floor).
std::expected<void, std::string> writeRampPath(const std::filesystem::path& path, const std::vector<RampPathSample>& s);

/// What addRampRunExtra records about a run besides the replicates.
struct RampRunInfo {
  double timeStep = 0.0, floorHeight = 0.0;
  const SeedModel* seed = nullptr;
  Material seedMaterial, soilMaterial;
  InteractionParams seedSoil, soilSoil;
};

/// result.extra's run-wide entries (time_step_s, seed_kind, foot_x_m, floor_height_m,
/// materials, interactions, rolling_model, closed_form for a sphere, preset_values).
void addRampRunExtra(nlohmann::json& x, const ParamSet& p, const RampSettings& s, const RampRunInfo& info);

}  // namespace dem::rigs
