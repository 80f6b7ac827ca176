// DropTower: the drop test of seed-soil restitution (rigs.md section 1, the paper's Fig. 9).
//
// Instrument. A side camera with its own frame clock (camera.fps, first frame at camera.phase_s
// after release) renders ONLY the seed, flat and unlit in a key colour (ColorMode::ByMaterial,
// walls hidden, the bed spheres in another colour), at camera.width x camera.height. A
// CameraTracker segments the key colour and back-projects the reference point (lowest silhouette
// pixel, centroid or top) onto the camera's target plane (y = 0, through the drop line). The
// first impact is the first frame after which the tracked height rises again; H2 is the highest
// tracked height after it minus the reference's rest height (the tracked height once the seed is
// at rest; if the time limit comes first, the lowest tracked height after the impact). So the
// frame rate (the apex falls between frames: H2 biased low by g dt^2 / 2 for an apex dt from the
// nearest frame), the pixel scale, the reference point and the perspective error are all real.
//
// Truth. e_truth = sqrt(H2_truth / H1), with H2_truth from the exact reference point (lowest
// sphere bottom, centre of mass, highest sphere top) in engine state: the same quantity the
// camera estimates, so instrument - truth is the instrument's own error. The centre-of-mass
// velocity ratio over the first contact is reported beside it (extra.replicates[].
// e_truth_velocity_ratio); for a tumbling multi-sphere seed it is not a restitution (the first
// contact can end while the centre of mass still moves down, giving a negative ratio).
#include "rigs/drop_tower.hpp"
#include "rigs/drop_instrument.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <random>

#include <fmt/format.h>

#include "dem/world.hpp"
#include "media/overlay.hpp"
#include "media/png_io.hpp"
#include "render/scene_renderer.hpp"
#include "rig_film.hpp"
#include "rigs/instruments.hpp"
#include "rigs/rig_common.hpp"

namespace dem::rigs {

ParamSchema DropTower::schema() const {
  ParamSchema s = rigBaseSchema();
  s.real("drop.height_m", 0.2, 0.0, 5.0, "m", "drop height H1 of the seed's lowest point above the bed surface", true);
  s.real("drop.max_time_s", 0.0, 0.0, 30.0, "s",
         "time limit of one replicate after release (0 = automatic: the fall and the geometric series of "
         "rebounds at the seed-soil e, plus the rest hold; at least 1 s)");
  s.real("drop.rest_speed_m_s", 0.01, 0.0, 1.0, "m/s", "the seed is at rest once its speed stays below this", true);
  s.real("drop.rest_hold_s", 0.05, 0.0, 5.0, "s", "... for this long (after the first impact)");
  s.optionalReal("drop.box_size_m", 0.0, 1.0, "m", "side of the square soil-box footprint of a frozen bed "
                 "(unset = preset: quick 0.05, paper 0.1)", true);
  s.integer("drop.bed_layers", 0, 0, 10, "layers of a frozen bed (0 = preset: quick 1, paper 2)");
  s.real("camera.fps", 500.0, 1.0, 1e6, "1/s", "frame rate of the high-speed camera", true);
  s.real("camera.phase_s", 0.0, 0.0, 10.0, "s", "time of the camera's first frame after the release (frame-clock phase)");
  s.integer("camera.width", 320, 16, 8192, "camera image width (px; a narrow high-speed window along the drop line)");
  s.integer("camera.height", 960, 16, 8192, "camera image height (px)");
  s.real("camera.view_height_m", 0.0, 0.0, 10.0, "m",
         "height of the field of view at the drop line (0 = H1 + 2 seed lengths + 10 %)");
  s.optionalReal("camera.view_bottom_m", -1.0, 10.0, "m",
                 "height of the bottom edge of the view above the bed surface (unset = -5 % of the view)");
  s.choice("camera.projection", "orthographic", {"orthographic", "perspective"},
           "camera projection (perspective: a pinhole at camera.distance_m, with its parallax error)");
  s.real("camera.distance_m", 1.0, 0.0, 100.0, "m", "camera distance from the drop line (perspective only)", true);
  s.choice("camera.reference", "lowest", {"lowest", "centroid", "top"}, "tracked point of the seed's silhouette");
  s.integer("camera.tolerance", 40, 0, 255, "colour distance of the segmentation");
  s.setDefault("video.slowmo", 10.0);
  s.setDefault("video.width", 640);
  s.setDefault("video.height", 480);
  return s;
}

namespace {

constexpr double cG = 9.81;

/// Uniformly random rotation (normalised 4-D Gaussian).
Quat randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q;
}

media::Point toPoint(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

}  // namespace

std::expected<void, std::string> DropTower::check(const ParamSet& p, const std::filesystem::path& dataDir) const {
  if (!parseReferencePoint(p.text("camera.reference")))
    return std::unexpected("camera.reference: unknown '" + p.text("camera.reference") + "'");
  return checkSeedOnSoil(p, dataDir,
                         "drop_tower: run.bed = live is not supported (a JKR + bond soil bed under a single seed costs "
                         "minutes per replicate and the seed's rebound is read against a still surface); use run.bed = "
                         "plane or frozen");
}

std::expected<RigResult, std::string> DropTower::run(RunContext& ctx) {
  const auto& p = ctx.params;
  if (auto ok = check(p, ctx.dataDir); !ok) return std::unexpected(ok.error());
  const std::string preset = p.text("run.preset");
  const std::string bedKind = p.text("run.bed");
  const double h1 = p.real("drop.height_m");
  const double fps = p.real("camera.fps");
  double tMax = p.real("drop.max_time_s");
  const int reps = static_cast<int>(p.integer("run.reps"));
  const auto ref = parseReferencePoint(p.text("camera.reference"));  // checked above
  const bool paper = preset == "paper";
  const double boxSize = p.optionalReal("drop.box_size_m").value_or(paper ? 0.1 : 0.05);
  const int layers = p.integer("drop.bed_layers") > 0 ? static_cast<int>(p.integer("drop.bed_layers")) : (paper ? 2 : 1);

  auto seed = seedModel(p, ctx.dataDir);
  if (!seed) return std::unexpected(seed.error());
  auto db = loadMaterials(p, {seed->material, "soil"}, {});
  if (!db) return std::unexpected(db.error());
  const Material seedMat = *db->material(seed->material);
  const Material soilMat = *db->material("soil");
  const InteractionParams seedSoil = *db->interaction(seed->material, "soil");
  const InteractionParams soilSoil = *db->interaction("soil", "soil");
  if (tMax == 0.0) {
    // Long enough for the bounces to die out: the fall t_f, then rebounds of e^k times 2 t_f
    // (the geometric series 2 t_f e / (1 - e)), plus the rest hold. From a tall drop a fixed 1 s
    // ends the run during the bounces, and the rest height is then read from a frame of the
    // second impact (H2 off by up to v dt). At least 1 s, the limit of a 0.2 m drop before.
    const double e = std::clamp(seedSoil.restitution, 0.0, 0.95), tFall = std::sqrt(2.0 * h1 / cG);
    tMax = std::clamp(tFall * (1.0 + 2.0 * e / (1.0 - e)) + p.real("drop.rest_hold_s") + 0.2, 1.0, 30.0);
  }

  // The frozen bed: settled once per run.
  std::optional<SoilBed> bed;
  double minRadius = seed->minRadius;
  if (bedKind == "frozen") {
    ctx.progress->note(fmt::format("drop_tower: settling a {}-layer frozen bed over {:.0f} x {:.0f} mm", layers,
                                   boxSize * 1e3, boxSize * 1e3));
    auto b = prepareFrozenBed(Vec3(-0.5 * boxSize, -0.5 * boxSize, 0), Vec3(0.5 * boxSize, 0.5 * boxSize, 0), soilMat,
                              soilSoil, layers, static_cast<std::uint64_t>(p.integer("run.random_seed")),
                              worldSettings(p).threads);
    if (!b) return std::unexpected("drop_tower: frozen bed: " + b.error());
    bed = std::move(*b);
    for (double r : bed->radii) minRadius = std::min(minRadius, r);
  }
  const double surface = bed ? bed->surfaceZ : 0.0;
  auto dt = chooseTimeStep(p, {seedMat, soilMat}, minRadius, 0.4);
  if (!dt) return std::unexpected(dt.error());

  // The instrument camera: side view along +y at the drop line.
  auto dcam = makeDropCamera(p, h1, seed->length, surface);
  if (!dcam) return std::unexpected(dcam.error());
  const render::Camera& cam = dcam->camera;
  const double pixelSize = dcam->pixelSize;
  auto renderer = render::SceneRenderer::create();
  if (!renderer) return std::unexpected("drop_tower camera: " + renderer.error());

  RigResult result;
  result.rig = "drop_tower";
  result.quantity = "restitution";
  result.unit = "1";
  result.preset = preset;
  RigFilm film(ctx, "drop_tower");
  if (paper)
    ctx.progress->note(fmt::format("drop_tower paper preset: {} replicate(s) of up to {:.2f} s simulated at dt = {:.3g} s "
                                   "(about {:.0f} k steps each, {:.0f} camera frames)",
                                   reps, tMax, *dt, tMax / *dt / 1e3, tMax * fps));

  for (int rep = 0; rep < reps; ++rep) {
    WorldSettings ws = worldSettings(p);
    ws.timeStep = *dt;
    World world(ws);
    if (auto ok = world.setTimeStep(*dt); !ok) return std::unexpected("engine.time_step_s: " + ok.error());
    auto ids = registerMaterials(world, *db, {seed->material, "soil"});
    if (bed) addFrozenBed(world, *bed, ids["soil"]);
    else addBedPlane(world, ids["soil"]);
    // The seed: orientation, then lift so that its lowest point is H1 above the bed surface.
    const DropSeedPose sp = dropSeedPose(p, *seed, rep, surface + h1);
    const ClumpTemplate& tpl = *sp.tpl;
    const Pose pose = sp.pose;
    const BodyIndex sb = world.addClump(tpl, ids[seed->material], pose);
    const auto sbi = static_cast<std::size_t>(sb);

    const render::RenderStyle style = dropCameraStyle(world.materialCount(), ids[seed->material], dcam->keyColor);
    CameraTracker tracker(cam, dcam->key, dcam->tolerance, *ref);

    DropReplicate r;
    RestDetector rest(p.real("drop.rest_speed_m_s"), p.real("drop.rest_hold_s"));
    bool contact = false, impacted = false, leftContact = false;
    double vzPrev = 0.0, apexTruth = -1e300;
    double nextFrame = p.real("camera.phase_s");
    std::optional<media::Image> apexImage;
    double apexImageHeight = -1e300;
    if (rep == 0) {
      film.begin(world.view(), Vec3(0, 0, surface + 0.5 * (h1 + seed->length)), 1.3 * (h1 + seed->length));
      // A slightly raised side view, so that the bed is seen.
      const render::Camera flat = film.camera();
      const double span = 1.3 * (h1 + seed->length);
      film.camera() = render::Camera::orbitView(Vec3(0, 0, surface + 0.45 * span), 2.5 * span, 0.0, 8.0,
                                                2.0 * std::atan(0.5 / 2.5) * 180.0 / std::numbers::pi, flat.width,
                                                flat.height);
      film.style().planeExtent = bed ? 0.5 * boxSize : 0.3 * span;
      film.style().colorMode = render::ColorMode::ByMaterial;
      film.style().materialColors.assign(world.materialCount(), media::Color{0.55, 0.45, 0.35, 1.0});
      film.style().materialColors[static_cast<std::size_t>(ids[seed->material])] = {0.85, 0.55, 0.15, 1.0};
      film.style().materialColors[static_cast<std::size_t>(ids["soil"])] = {0.55, 0.45, 0.35, 1.0};
    }
    ctx.progress->start(fmt::format("drop_tower rep {}/{}", rep + 1, reps), tMax);
    while (world.time() < tMax) {
      if (ctx.stopRequested()) throw Interrupted{};
      vzPrev = world.view().bodies.velocity[sbi].z();
      if (auto ok = world.step(); !ok) return std::unexpected("engine: " + ok.error().message);
      const auto v = world.view();
      const bool touching = world.activeContactCount() > 0;
      const double vz = v.bodies.velocity[sbi].z();
      if (touching && !contact && !impacted) {
        impacted = true;
        r.vBefore = vzPrev;
        r.impactTime = world.time();
      }
      if (!touching && contact && impacted && !leftContact) {
        leftContact = true;
        r.vAfter = vz;
        r.eTruth = vz / -r.vBefore;
      }
      contact = touching;
      const double zTrue = dropTrueReference(v, sb, *ref) - surface;
      if (leftContact && zTrue > apexTruth) {
        apexTruth = zTrue;
        r.apexTimeTruth = world.time();
      }
      if (world.time() + 1e-12 >= nextFrame) {
        nextFrame += 1.0 / fps;
        auto img = renderer->render(v, cam, style);
        if (!img) return std::unexpected("drop_tower camera: " + img.error());
        auto tp = tracker.record(*img, world.time());
        ++r.frames;
        double zCam = tp ? tp->world.z() - surface : std::nan("");
        if (!tp) ++r.framesMissed;
        r.track.push_back({world.time(), zCam, zTrue});
        if (rep == 0 && leftContact && tp && zCam > apexImageHeight) {
          apexImageHeight = zCam;
          apexImage = std::move(*img);
        }
      }
      if (rep == 0) film.frame(v, fmt::format("t = {:.3f} s", world.time()));
      if (impacted) {
        const Vec3& vel = v.bodies.velocity[sbi];
        if (rest.update(world.time(), vel.norm())) {
          r.atRest = true;
          break;
        }
      }
      ctx.progress->update(world.time(), world.stepCount());
    }
    ctx.progress->finish();
    r.endTime = world.time();
    if (!leftContact)
      return std::unexpected(fmt::format("drop_tower: the seed did not rebound within drop.max_time_s = {} s", tMax));
    r.restTruth = dropTrueReference(world.view(), sb, *ref) - surface;
    r.h2Truth = apexTruth - r.restTruth;
    r.eFromH2Truth = std::sqrt(std::max(0.0, r.h2Truth) / h1);

    if (auto ok = readDropTrack(r, h1, pixelSize); !ok) return std::unexpected(ok.error());
    result.instrument.values.push_back(r.eInstrument);
    result.truth.values.push_back(r.eFromH2Truth);
    result.extra["replicates"].push_back(dropReplicateJson(r));

    if (rep == 0) {
      if (auto ok = writeDropTrajectory(ctx.outDir / "trajectory.csv", r); !ok) return std::unexpected(ok.error());
      result.files.push_back("trajectory.csv");
      // The apex frame, annotated: the tracked trajectory, the rest line, the H2 and H1 marks.
      if (apexImage) {
        if (auto ok = writeDropApexPng(ctx.outDir / "drop_tower_apex.png", std::move(*apexImage), *dcam, tracker.track(),
                                       surface, h1, fps, r);
            !ok)
          return std::unexpected(ok.error());
        result.files.push_back("drop_tower_apex.png");
      }
      film.finish(world.view(),
                  fmt::format("H2 = {:.2f} mm, e = sqrt(H2/H1) = {:.3f}", r.h2Instrument * 1e3, r.eInstrument),
                  result.files);
    }
  }

  auto& x = result.extra;
  x["video_frames"] = film.framesWritten();
  x["film_seconds"] = film.seconds();  // rendering + encoding, to compare with extra.wall_seconds
  addDropRunExtra(x, p, *dcam,
                  DropRunInfo{h1, *dt, surface, bedKind, &*seed, seedMat, soilMat, seedSoil, soilSoil});
  if (bed) x["frozen_bed"] = {{"box_size_m", boxSize}, {"layers", layers}, {"soil_particles", bed->bodies},
                              {"spheres", bed->radii.size()}, {"settle_time_s", bed->settleTime}};
  x["preset_values"] = {{"drop.box_size_m", boxSize}, {"drop.bed_layers", layers}};
  return result;
}

// ------------------------------------------------------------------------------ the instrument

DropSeedPose dropSeedPose(const ParamSet& p, const SeedModel& seed, int rep, double lowestHeight) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(p.integer("run.random_seed") + rep));
  DropSeedPose out;
  out.tpl = &seed.variants[static_cast<std::size_t>(rng() % seed.variants.size())];
  const ClumpTemplate& tpl = *out.tpl;
  const Quat q = p.text("seed.orientation") == "random" ? randomRotation(rng) : Quat::Identity();
  double lowest = 1e300;
  for (std::size_t i = 0; i < tpl.centres.size(); ++i) lowest = std::min(lowest, (q * tpl.centres[i]).z() - tpl.radii[i]);
  out.pose = Pose::Identity();
  out.pose.linear() = q.toRotationMatrix();
  out.pose.translation() = Vec3(0.0, 0.0, lowestHeight - lowest);
  return out;
}

std::expected<DropCamera, std::string> makeDropCamera(const ParamSet& p, double h1, double seedLength, double surface) {
  DropCamera d;
  const int camW = static_cast<int>(p.integer("camera.width")), camH = static_cast<int>(p.integer("camera.height"));
  double viewH = p.real("camera.view_height_m");
  if (viewH == 0.0) viewH = 1.1 * (h1 + 2.0 * seedLength);
  const double viewBottom = p.optionalReal("camera.view_bottom_m").value_or(-0.05 * viewH);
  const Vec3 camTarget(0.0, 0.0, surface + viewBottom + 0.5 * viewH);
  if (p.text("camera.projection") == "perspective") {
    const double dist = p.real("camera.distance_m");
    const double fov = 2.0 * std::atan(0.5 * viewH / dist) * 180.0 / std::numbers::pi;
    d.camera = render::Camera::sideView(camTarget, dist, fov, camW, camH);
  } else {
    d.camera = render::Camera::frontView(camTarget, camH / viewH, camW, camH);
  }
  if (auto ok = d.camera.validate(); !ok) return std::unexpected("camera: " + ok.error());
  d.viewHeight = viewH;
  d.pixelSize = 1.0 / d.camera.pixelsPerMetreAt((d.camera.position - camTarget).norm());
  d.key = media::toRgba8(d.keyColor);
  const auto ref = parseReferencePoint(p.text("camera.reference"));  // checked above
  d.reference = *ref;
  d.tolerance = static_cast<int>(p.integer("camera.tolerance"));
  return d;
}

render::RenderStyle dropCameraStyle(std::size_t materialCount, MaterialId seedMaterial, const media::Color& key) {
  render::RenderStyle style;
  style.colorMode = render::ColorMode::ByMaterial;
  style.materialColors.assign(materialCount, media::Color{0.55, 0.45, 0.35, 1.0});
  style.materialColors[static_cast<std::size_t>(seedMaterial)] = key;
  style.lighting = false;
  style.showWalls = false;
  style.scaleBar = false;
  style.background = {1.0, 1.0, 1.0, 1.0};
  return style;
}

double dropTrueReference(const WorldView& v, BodyIndex seed, ReferencePoint ref) {
  if (ref == ReferencePoint::Centroid) return v.bodies.position[static_cast<std::size_t>(seed)].z();
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < v.spheres.size(); ++i) {
    if (v.spheres.body[i] != seed) continue;
    lo = std::min(lo, v.spheres.position[i].z() - v.spheres.radius[i]);
    hi = std::max(hi, v.spheres.position[i].z() + v.spheres.radius[i]);
  }
  return ref == ReferencePoint::Lowest ? lo : hi;
}

std::expected<void, std::string> readDropTrack(DropReplicate& r, double h1, double pixelSize) {
  // The camera's reading: first impact = first frame after which the tracked height rises.
  const double rise = 0.5 * pixelSize;
  std::size_t kImpact = r.track.size();
  for (std::size_t k = 0; k + 1 < r.track.size(); ++k) {
    const double a = r.track[k].tracked, b = r.track[k + 1].tracked;
    if (std::isfinite(a) && std::isfinite(b) && b > a + rise) {
      kImpact = k;
      break;
    }
  }
  if (kImpact == r.track.size()) {
    // Out of view is a set-up error; in view without a rise is a reading (a rebound below half a
    // pixel, or between frames), which the gap diagnosis takes as e = 0.
    const bool seenAtEnd = !r.track.empty() && std::isfinite(r.track.back().tracked);
    if (!seenAtEnd)
      return std::unexpected(std::string("drop_tower: the camera does not see the seed at the end of the run (is the seed in "
                                         "view? camera.view_* settings)"));
    return std::unexpected(std::string("drop_tower: the camera saw no rebound: the seed stayed in view, but its tracked "
                                       "height never rose by half a pixel after the impact (a rebound below the camera's "
                                       "resolution or between its frames)"));
  }
  double apexCam = -1e300, lowAfter = 1e300;
  for (std::size_t k = kImpact + 1; k < r.track.size(); ++k) {
    const double h = r.track[k].tracked;
    if (!std::isfinite(h)) continue;
    if (h > apexCam) {
      apexCam = h;
      r.apexTime = r.track[k].t;
    }
    lowAfter = std::min(lowAfter, h);
  }
  lowAfter = std::min(lowAfter, r.track[kImpact].tracked);
  r.restInstrument = r.atRest && std::isfinite(r.track.back().tracked) ? r.track.back().tracked : lowAfter;
  r.h2Instrument = std::max(0.0, apexCam - r.restInstrument);
  r.eInstrument = std::sqrt(r.h2Instrument / h1);
  return {};
}

nlohmann::json dropReplicateJson(const DropReplicate& r) {
  return {{"e_instrument", r.eInstrument},
          {"e_truth_velocity_ratio", r.eTruth},
          {"e_from_H2_truth", r.eFromH2Truth},
          {"H2_instrument_mm", r.h2Instrument * 1e3},
          {"H2_truth_mm", r.h2Truth * 1e3},
          {"rest_height_instrument_mm", r.restInstrument * 1e3},
          {"rest_height_truth_mm", r.restTruth * 1e3},
          {"impact_time_s", r.impactTime},
          {"apex_time_camera_s", r.apexTime},
          {"apex_time_truth_s", r.apexTimeTruth},
          {"vz_before_m_s", r.vBefore},
          {"vz_after_m_s", r.vAfter},
          {"at_rest", r.atRest},
          {"end_time_s", r.endTime},
          {"frames", r.frames},
          {"frames_seed_not_seen", r.framesMissed}};
}

std::expected<void, std::string> writeDropTrajectory(const std::filesystem::path& path, const DropReplicate& r) {
  std::ofstream csv(path);
  csv << "t_s,height_tracked_m,height_true_m\n";
  for (const auto& row : r.track) csv << fmt::format("{:.6f},{:.6e},{:.6e}\n", row.t, row.tracked, row.truth);
  if (!csv) return std::unexpected(fmt::format("drop_tower: cannot write '{}'", path.string()));
  return {};
}

std::expected<void, std::string> writeDropApexPng(const std::filesystem::path& path, media::Image img,
                                                  const DropCamera& dcam, const std::vector<TrackPoint>& track,
                                                  double surface, double h1, double fps, const DropReplicate& r) {
  const render::Camera& cam = dcam.camera;
  {
    media::Overlay ov(img);
    std::vector<media::Point> path2;
    for (const auto& tp : track) path2.push_back(toPoint(tp.pixel));
    ov.polyline(path2, media::LineStyle{{0.1, 0.3, 0.9, 1.0}, 1.5, {}});
    auto level = [&](double z) { return cam.project(Vec3(0.0, 0.0, surface + z)).pixel.y(); };
    const double wPx = static_cast<double>(img.width);
    media::LineStyle restStyle{{0.2, 0.2, 0.2, 1.0}, 1.5, {6.0, 4.0}};
    media::LineStyle h2Style{{0.85, 0.1, 0.1, 1.0}, 1.5, {6.0, 4.0}};
    const double yRest = level(r.restInstrument), yApex = level(r.restInstrument + r.h2Instrument);
    const double yH1 = level(h1);
    ov.line({0.0, yRest}, {wPx, yRest}, restStyle);
    ov.line({0.0, yApex}, {wPx, yApex}, h2Style);
    if (yH1 >= 0.0) ov.line({0.0, yH1}, {wPx, yH1}, restStyle);
    media::TextStyle ts;
    ts.size = 13.0;
    ts.halo = {1.0, 1.0, 1.0, 0.9};
    ov.text({8.0, yApex - 20.0}, fmt::format("H2 = {:.2f} mm", r.h2Instrument * 1e3), ts);
    if (yH1 >= 0.0) ov.text({8.0, yH1 + 4.0}, fmt::format("H1 = {:.0f} mm (release)", h1 * 1e3), ts);
    std::vector<std::string> lines{fmt::format("apex t = {:.4f} s", r.apexTime), fmt::format("{:.0f} frames/s", fps),
                                   fmt::format("e = sqrt(H2/H1) = {:.3f}", r.eInstrument),
                                   fmt::format("truth e = {:.3f}", r.eFromH2Truth)};
    media::TextStyle box = ts;
    box.anchor = media::Anchor::TopRight;
    ov.textBox({wPx - 8.0, 8.0}, lines, box);
  }
  if (auto ok = media::writePng(path, img); !ok) return std::unexpected("drop_tower: png: " + ok.error());
  return {};
}

void addDropRunExtra(nlohmann::json& x, const ParamSet& p, const DropCamera& dcam, const DropRunInfo& info) {
  const double fps = p.real("camera.fps");
  x["time_step_s"] = info.timeStep;
  x["H1_m"] = info.h1;
  x["bed"] = info.bed;
  x["bed_surface_z_m"] = info.surface;
  x["seed"] = {{"kind", info.seed->kind}, {"length_m", info.seed->length},
               {"spheres", info.seed->variants.front().radii.size()}, {"min_radius_m", info.seed->minRadius}};
  x["camera"] = {{"fps", fps}, {"width_px", dcam.camera.width}, {"height_px", dcam.camera.height},
                 {"view_height_m", dcam.viewHeight}, {"pixel_size_m", dcam.pixelSize},
                 {"projection", p.text("camera.projection")}, {"reference", p.text("camera.reference")},
                 {"phase_s", p.real("camera.phase_s")}};
  x["sampling_theory"] = {{"frame_interval_s", 1.0 / fps},
                          {"mean_apex_loss_m", cG / 24.0 / (fps * fps)},
                          {"max_apex_loss_m", cG / 8.0 / (fps * fps)},
                          {"note", "an apex at dt from the nearest frame is read g dt^2/2 low; for a random frame "
                                   "phase the mean loss is g T^2/24 (T = 1/fps), at most g T^2/8"}};
  x["materials"] = {{info.seed->material, materialJson(info.seedMaterial)}, {"soil", materialJson(info.soilMaterial)}};
  x["interactions"] = {{info.seed->material + "-soil", interactionJson(info.seedSoil)},
                       {"soil-soil", interactionJson(info.soilSoil)}};
  Series h2i, h2t;
  for (const auto& rr : x["replicates"]) {
    h2i.values.push_back(rr["H2_instrument_mm"].get<double>());
    h2t.values.push_back(rr["H2_truth_mm"].get<double>());
  }
  x["H2_mm"] = {{"instrument", {{"mean", h2i.mean()}, {"sd", h2i.sd()}}}, {"truth", {{"mean", h2t.mean()}, {"sd", h2t.sd()}}}};
}

}  // namespace dem::rigs
