#pragma once
/// The tilting box's geometry, seed layout and instrument settings, apart from the engine that
/// moves the seeds: the tilt.* / camera.* settings with the preset's values filled in, the box's
/// rigid motion (BoxMotion), its side walls, the flat-clump check body, and the seed layout (grid
/// positions, template variant and yaw drawn from run.random_seed + replicate, lowest point
/// 0.1 mm above the bed). TiltingBox feeds the SlipDetector and the Inclinometer our engine's
/// state every camera frame; the LIGGGHTS backend (liggghts/) feeds them the states read back
/// from LIGGGHTS's dumps, so both engines tilt the same seeds from the same poses and are read
/// by the same instrument (rigs.md section 2).
#include <array>
#include <cmath>
#include <expected>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/clump_template.hpp"
#include "dem/types.hpp"
#include "dem/wall.hpp"
#include "rigs/params.hpp"
#include "rigs/rig_common.hpp"

namespace dem::rigs {

/// The tilt.* and camera.* settings with the preset's values filled in.
struct TiltSettings {
  bool paper = false;           ///< run.preset = paper
  double rateDeg = 0.0;         ///< tilt rate (unit: deg/s)
  double boxLength = 0.0;       ///< along the tilt direction, box x (unit: m)
  double boxWidth = 0.0;        ///< along the tilt axis, box y (unit: m)
  double startDeg = 0.0;        ///< angle while the seeds settle and when the tilt starts (unit: deg)
  double maxDeg = 0.0;          ///< the tilt stops here if no seed has slipped (unit: deg)
  int seeds = 1;                ///< seeds laid on the bed
  double threshold = 0.0;       ///< slip threshold (unit: m)
  double inclinometerResolution = 0.0;  ///< (unit: deg)
  double settleTime = 0.0;      ///< minimum settling time (unit: s)
  double fps = 0.0;             ///< box camera frame rate (unit: 1/s)
  double pixel = 0.0;           ///< box camera pixel = box length / camera.width (unit: m)
  bool flatClump = false;       ///< tilt.check_body = flat_clump
  /// Seconds from the start angle to the maximum angle.
  double tiltTime() const { return (maxDeg - startDeg) / rateDeg; }
};
/// Errors when tilt.start_deg is not below tilt.max_deg.
std::expected<TiltSettings, std::string> tiltSettings(const ParamSet& p);

/// The box's rigid motion: angle theta(t) (rad) about -y through the pivot. Box frame B: origin
/// at the pivot (the lower edge x = -length/2 on the bed z = 0 at theta = 0), world = pivot +
/// R(theta) b with R = AngleAxis(-theta, y), so that the box's +x end rises.
struct BoxMotion {
  Vec3 pivot = Vec3::Zero();  ///< world position of the pivot (unit: m)
  double theta0 = 0.0;        ///< start angle (unit: rad)
  double rate = 0.0;          ///< (unit: rad/s)
  double tStart = 1e300;      ///< time the tilt starts (unit: s)
  double angle(double t) const { return t <= tStart ? theta0 : theta0 + rate * (t - tStart); }
  double angularRate(double t) const { return t <= tStart ? 0.0 : rate; }
  Mat3 rotation(double t) const { return Eigen::AngleAxisd(-angle(t), Vec3::UnitY()).toRotationMatrix(); }
  /// Box frame (origin at the pivot) -> world.
  Pose boxPose(double t) const {
    Pose p = Pose::Identity();
    p.linear() = rotation(t);
    p.translation() = pivot;
    return p;
  }
  /// State of a wall whose pose in the box frame is `local`.
  WallState wall(const Pose& local, double t) const {
    WallState s;
    s.pose = boxPose(t) * local;
    s.angularVelocity = -angularRate(t) * Vec3::UnitY();
    s.velocity = s.angularVelocity.cross(s.pose.translation() - pivot);
    return s;
  }
  Vec3 toBox(const Vec3& x, double t) const { return rotation(t).transpose() * (x - pivot); }
};
/// The box of settings `s` (pivot (-length/2, 0, 0), start angle and rate); tStart unset.
BoxMotion tiltBoxMotion(const TiltSettings& s);

/// Height and thickness of the four side walls (unit: m).
inline constexpr double cTiltWallHeight = 0.02, cTiltWallThickness = 0.003;
/// The four side walls in the box frame: (centre, half extents) of boxes standing on the bed
/// around the box's floor [0, length] x [-width/2, width/2] (the -x end wall, the +x end wall,
/// the -y and the +y side walls).
std::array<std::pair<Vec3, Vec3>, 4> tiltBoxSides(const TiltSettings& s);
/// The box's centre on the bed, in the box frame (length/2, 0, 0).
inline Vec3 tiltBoxCentre(const TiltSettings& s) { return Vec3(0.5 * s.boxLength, 0.0, 0.0); }

/// tilt.check_body = flat_clump: replaces the seed's variants by the flat square of 4 touching
/// spheres of radius seed.diameter_m / 2 (centres (+-r, +-r, 0)); minRadius r, length 4 r.
void applyTiltCheckBody(const ParamSet& p, const TiltSettings& s, SeedModel& seed);

/// The seed grid on the bed: centred on the box, spacing 1.6 seed lengths, `cols` across the
/// box width. Errors when the seeds do not fit on the box.
struct TiltGrid {
  double spacing = 0.0;  ///< (unit: m)
  int cols = 1, rows = 1;
};
std::expected<TiltGrid, std::string> tiltGrid(const TiltSettings& s, const SeedModel& seed);

/// One seed's template (one of seed.variants) and the pose of its template frame in the box
/// frame: laid flat (template z along the box normal), turned by `yaw` about it (uniformly random
/// when seed.orientation = random, else 0), its lowest point 0.1 mm above `bedTop`. Our engine
/// adds the clump with world pose boxPose(0) * local: its centre of mass lies at
/// boxPose(0) * local * centreOfMass (a lone sphere's centre at the pose's origin).
struct TiltSeedPose {
  const ClumpTemplate* tpl = nullptr;
  double yaw = 0.0;  ///< (unit: rad)
  Pose local = Pose::Identity();
};
/// Every seed of replicate `rep` (drawn from run.random_seed + rep, seed by seed: variant, then yaw).
std::vector<TiltSeedPose> tiltSeedLayout(const ParamSet& p, const TiltSettings& s, const TiltGrid& g,
                                         const SeedModel& seed, int rep, double bedTop);

/// The reading's expected lag behind the onset of sliding on a plane (extra.detection_theory):
/// a block sliding from theta_s = atan(mu) covers the threshold s after
/// t = (6 s / (g (cos + mu sin) theta'))^(1/3); the lag is theta' t (unit: deg).
nlohmann::json tiltDetectionTheory(const TiltSettings& s, double mu);

/// tilt.csv of replicate 0: t since the tilt start, the true and the inclinometer's angle, and
/// each seed's displacement in the box frame, one row per camera frame.
std::expected<void, std::string> writeTiltCsv(const std::filesystem::path& path, std::size_t seeds,
                                              const std::vector<std::vector<double>>& rows);

}  // namespace dem::rigs
