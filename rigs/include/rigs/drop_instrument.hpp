#pragma once
/// The drop tower's instrument, apart from the engine that moves the seed: the side camera, its
/// key-colour render style, the reading of a tracked trajectory (first impact, apex, rest
/// height, e = sqrt(H2 / H1)) and the files it writes. DropTower feeds it our engine's states;
/// the LIGGGHTS backend (liggghts/) feeds it the states read back from LIGGGHTS's dumps, so
/// both engines are read by the same camera (rigs.md section 1).
#include <cmath>
#include <cstddef>
#include <expected>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/world_view.hpp"
#include "media/image.hpp"
#include "render/camera.hpp"
#include "render/render_style.hpp"
#include "rigs/instruments.hpp"
#include "rigs/params.hpp"
#include "rigs/rig_common.hpp"

namespace dem::rigs {

/// The seed of replicate `rep`: its template (one of seed.variants, drawn) and the pose of the
/// template frame: orientation uniformly random (seed.orientation = random, from
/// run.random_seed + rep) or the template axes, lifted so that its lowest point is at
/// lowestHeight (unit: m). Every engine starts replicate `rep` from this same pose.
struct DropSeedPose {
  const ClumpTemplate* tpl = nullptr;
  Pose pose = Pose::Identity();
};
DropSeedPose dropSeedPose(const ParamSet& p, const SeedModel& seed, int rep, double lowestHeight);

/// The instrument camera of one run: a side view along +y at the drop line.
struct DropCamera {
  render::Camera camera;
  double viewHeight = 0.0;  ///< field of view at the drop line (unit: m)
  double pixelSize = 0.0;   ///< at the drop line (unit: m)
  media::Color keyColor{1.0, 0.0, 0.0, 1.0};
  media::Rgba8 key{};
  ReferencePoint reference = ReferencePoint::Lowest;
  int tolerance = 40;
};

/// The camera from camera.* (projection, size, view) for a drop height h1 (m), a seed of
/// nominal length seedLength (m) and a bed surface at height surface (m).
std::expected<DropCamera, std::string> makeDropCamera(const ParamSet& p, double h1, double seedLength, double surface);

/// Flat, unlit, walls hidden, the seed in the key colour and everything else in another.
render::RenderStyle dropCameraStyle(std::size_t materialCount, MaterialId seedMaterial, const media::Color& key);

/// The exact reference point height of body `seed` (lowest sphere bottom, centre of mass,
/// highest sphere top) in a state (unit: m).
double dropTrueReference(const WorldView& v, BodyIndex seed, ReferencePoint ref);

/// One replicate's readings (camera and truth).
struct DropReplicate {
  double eInstrument = std::nan(""), eTruth = std::nan(""), eFromH2Truth = std::nan("");
  double h2Instrument = std::nan(""), h2Truth = std::nan("");
  double restInstrument = std::nan(""), restTruth = std::nan("");
  double apexTime = std::nan(""), apexTimeTruth = std::nan(""), impactTime = std::nan("");
  double vBefore = std::nan(""), vAfter = std::nan("");
  bool atRest = false;
  double endTime = 0.0;
  std::size_t frames = 0, framesMissed = 0;
  struct Row {
    double t, tracked, truth;  ///< frame time (s), camera height and true height above the surface (m)
  };
  std::vector<Row> track;
};

/// The camera's reading of r.track: the first impact is the first frame after which the tracked
/// height rises by more than half a pixel; H2 = highest tracked height after it minus the rest
/// height (the last tracked height when at rest, else the lowest after the impact). Fills
/// r.h2Instrument, r.restInstrument, r.apexTime, r.eInstrument.
std::expected<void, std::string> readDropTrack(DropReplicate& r, double h1, double pixelSize);

/// extra.replicates[] entry of one replicate.
nlohmann::json dropReplicateJson(const DropReplicate& r);

/// trajectory.csv (t, tracked height, true height).
std::expected<void, std::string> writeDropTrajectory(const std::filesystem::path& path, const DropReplicate& r);

/// The apex frame annotated with the tracked path, the rest, H2 and H1 lines and the readings.
std::expected<void, std::string> writeDropApexPng(const std::filesystem::path& path, media::Image img,
                                                  const DropCamera& cam, const std::vector<TrackPoint>& track,
                                                  double surface, double h1, double fps, const DropReplicate& r);

/// What addDropRunExtra records about a run besides the replicates.
struct DropRunInfo {
  double h1 = 0.0, timeStep = 0.0, surface = 0.0;
  std::string bed;
  const SeedModel* seed = nullptr;
  Material seedMaterial, soilMaterial;
  InteractionParams seedSoil, soilSoil;
};

/// result.extra's run-wide entries (time_step_s, H1_m, bed, bed_surface_z_m, seed, camera,
/// sampling_theory, materials, interactions, and H2_mm from x["replicates"]).
void addDropRunExtra(nlohmann::json& x, const ParamSet& p, const DropCamera& cam, const DropRunInfo& info);

}  // namespace dem::rigs
