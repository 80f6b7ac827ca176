// PilingBox: the seed-soil piling test (rigs.md section 5; paper section 5.2). See the header
// for the apparatus, the instrument and the truth.
//
// Geometry: x along the box (the plate at x = charge length, seeds flow towards +x), y across
// the box (the camera looks along +y), z up. The quick preset is a narrow slice of the box
// with smooth (frictionless) side walls, which stand in for periodic boundaries, and a frozen
// soil bed; the paper preset has the paper's 300 x 200 x 60 mm box with acrylic side walls.
// The charging box size is not given by the paper: it is an assumption (one third of the box
// length, half its height), listed in extra.preset_values like every preset value.
#include "rigs/piling_box.hpp"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "store/atomic_file.hpp"

#include "dem/timestep.hpp"
#include "dem/world.hpp"
#include "render/scene_renderer.hpp"
#include "rig_film.hpp"
#include "rigs/instruments.hpp"
#include "rigs/piling_instrument.hpp"
#include "rigs/resume.hpp"
#include "rigs/rig_common.hpp"

namespace dem::rigs {

ParamSchema PilingBox::schema() const {
  ParamSchema s = rigBaseSchema();
  s.setDefault("run.seed_kind", "soybean");
  s.setDefault("run.bed", "frozen");
  s.optionalReal("piling.box_length_m", 0.02, 2.0, "m", "soil box length along x (unset = preset: quick 0.15, paper 0.3)");
  s.optionalReal("piling.box_depth_m", 0.002, 1.0, "m", "soil box depth along y, the camera's line of sight (quick 0.025, paper 0.06)");
  s.optionalReal("piling.box_height_m", 0.02, 2.0, "m", "soil box height (quick 0.15, paper 0.2)");
  s.optionalReal("piling.charge_length_m", 0.005, 1.0, "m", "charging box length from the left wall to the plate (quick 0.05, paper 0.1)");
  s.optionalReal("piling.charge_height_m", 0.005, 1.0, "m", "settled fill height aimed at in the charging box (quick 0.05, paper 0.1)");
  s.integer("piling.seed_count", 0, 0, 1'000'000, "seeds in the charging box (0 = fill to piling.charge_height_m)");
  s.real("piling.volume_sd", 0.1, 0.0, 0.3, "1", "relative SD of the seeds' normal distribution of volume (the paper gives none)");
  s.integer("piling.bed_layers", 0, 0, 20, "soil layers of a frozen bed (0 = preset: quick 1, paper 3)");
  s.choice("piling.side_walls", "preset", {"preset", "smooth", "acrylic"},
           "side walls (y = 0 and y = depth): smooth = frictionless (periodic-like), acrylic; preset: quick smooth, paper acrylic");
  s.real("piling.rest_s", 0.5, 0.0, 10.0, "s", "rest of the settled seeds before the plate is lifted");
  s.optionalReal("piling.settle_max_s", 0.01, 10.0, "s", "longest stage 2, seeds settling in the charging box (quick 0.5, paper 1.5)");
  s.real("piling.lift_speed_m_s", 0.5, 1e-3, 10.0, "m/s", "insert plate lift speed", true);
  s.optionalReal("piling.max_time_s", 0.1, 60.0, "s", "end of the run at the latest, simulated (quick 3, paper 5 as in the paper)");
  s.real("piling.still_speed_m_s", 0.01, 0.0, 1.0, "m/s", "the heap is still when every seed is slower than this");
  s.real("piling.checkpoint_wall_s", 120.0, 0.0, 86400.0, "s",
         "wall time between checkpoints of the replicate in progress, which an interrupted run goes on from "
         "(0 = at every check of the heap)");
  s.real("camera.pixel_mm", 0.2, 0.01, 5.0, "mm", "front camera pixel size in the object plane", true);
  s.real("fit.low_fraction", 0.2, 0.0, 1.0, "1", "fit the repose line above this fraction of the heap height");
  s.real("fit.high_fraction", 0.8, 0.0, 1.0, "1", "fit the repose line below this fraction of the heap height");
  s.setDefault("video.slowmo", 1.0);
  return s;
}

namespace {

WallDef planeWall(const Vec3& n, double c, MaterialId m, const std::string& name, bool visible) {
  WallDef w;
  w.shape = std::make_shared<btStaticPlaneShape>(btVector3(n.x(), n.y(), n.z()), c);
  w.material = m;
  w.name = name;
  w.visible = visible;
  return w;
}

const media::Color cSeedKey{0.10, 0.65, 0.15, 1.0};
const media::Color cSoilColour{0.55, 0.40, 0.25, 1.0};

}  // namespace

std::expected<RigResult, std::string> PilingBox::run(RunContext& ctx) {
  const auto& p = ctx.params;
  auto sx = pilingSettings(p);
  if (!sx) return std::unexpected(sx.error());
  const PilingSettings& s = *sx;
  const PilingGeometry& g = s.g;
  const bool paper = s.paper;
  const int reps = s.reps;

  // --------------------------------------------------------------------- materials
  auto mx = pilingMaterials(p, ctx.dataDir, s);
  if (!mx) return std::unexpected(mx.error());
  const PilingMaterials& mats = *mx;
  const Material& seedMat = mats.seedMat;

  // --------------------------------------------------------------------- stage 1: soil bed
  WorldSettings ws = worldSettings(p);
  auto bx = pilingBed(p, s, mats, ws.threads, *ctx.progress);
  if (!bx) return std::unexpected(bx.error());
  const PilingBed& pb = *bx;
  const std::optional<SoilBed>& bed = pb.bed;
  const double plateBottom = pb.plateBottom;

  RigResult result;
  result.quantity = "angle_of_repose";
  result.unit = "deg";
  result.preset = s.preset;
  RigFilm film(ctx, "piling_box");
  auto renderer = render::SceneRenderer::create();
  if (!renderer) return std::unexpected("renderer: " + renderer.error());
  PilingOutputs outputs(ctx.outDir, result);

  double timeStep = 0.0, rayleighSeeds = 0.0;
  double stepsPerSecondWall = 0.0;
  std::size_t sphereCount = 0;
  long long videoFrames = 0;  // of the first replicate's film

  // Nothing lost: each finished replicate is kept in the resume folder (its record, photograph
  // and, for the first, its film), and the replicate in progress is checkpointed every
  // piling.checkpoint_wall_s; a run started again after a stop takes the kept replicates and goes
  // on from the last checkpoint, to the same bits (the engine's checkpoint is exact). The film of
  // a replicate resumed midway starts where it resumed.
  const ResumeCache resume(ctx.resumeDir);
  const double checkpointWall = p.real("piling.checkpoint_wall_s");
  auto restoreReplicate = [&](int rep, const nlohmann::json& kept) {
    try {
      if (rep == 0 && RigFilm::director()) return false;  // a teaching demo needs the film's frames
      const auto photo = kept.at("outputs").at("photo").get<std::string>();
      if (!resume.restoreFile(photo, ctx.outDir / photo) || !resume.restoreFiles(kept.at("film_files"), ctx.outDir)) return false;
      const auto filmFiles = kept.at("film_files").get<std::vector<std::string>>();
      const double dtKept = kept.at("time_step_s").get<double>(), rayleighKept = kept.at("rayleigh_step_seeds_s").get<double>();
      const auto spheresKept = kept.at("spheres").get<std::size_t>();
      const double rateKept = kept.at("steps_per_wall_second").get<double>();
      const auto framesKept = kept.at("video_frames").get<long long>();
      if (!outputs.replay(kept.at("outputs"))) return false;
      result.files.insert(result.files.end(), filmFiles.begin(), filmFiles.end());
      timeStep = dtKept, rayleighSeeds = rayleighKept, sphereCount = spheresKept, stepsPerSecondWall = rateKept;
      if (rep == 0) videoFrames = framesKept;
      return true;
    } catch (const nlohmann::json::exception&) {
      return false;
    }
  };

  for (int rep = 0; rep < reps; ++rep) {
    const auto repSeed = static_cast<std::uint64_t>(p.integer("run.random_seed") + rep);
    const std::string repKey = fmt::format("piling_box-rep{}", rep), stateKey = repKey + "-state";
    if (auto kept = resume.load(repKey); kept && restoreReplicate(rep, *kept)) {
      ctx.progress->note(fmt::format("piling_box rep {}/{}: kept from the interrupted run ({})", rep + 1, reps,
                                     resume.path(repKey + ".json").string()));
      continue;
    }
    World world(ws);
    auto ids = registerMaterials(world, mats.db, mats.names);
    const MaterialId seedId = ids.at(mats.seed.material), soilId = ids.at("soil"), acrylicId = ids.at("acrylic");
    const MaterialId sideId = ids.at(mats.sideMaterial);

    // Walls: floor (the soil's plane under a frozen bed or as the plane bed), ends, sides, plate.
    world.addWall(planeWall(Vec3(0, 0, 1), 0.0, soilId, "floor", !bed));
    world.addWall(planeWall(Vec3(1, 0, 0), 0.0, acrylicId, "left_wall", true));
    world.addWall(planeWall(Vec3(-1, 0, 0), -g.length, acrylicId, "right_wall", true));
    world.addWall(planeWall(Vec3(0, 1, 0), 0.0, sideId, "front_wall", false));
    world.addWall(planeWall(Vec3(0, -1, 0), -g.depth, sideId, "back_wall", false));
    const PilingPlate pp = pilingPlate(g, plateBottom);
    WallDef plate;
    plate.shape = std::make_shared<btBoxShape>(btVector3(pp.half.x(), pp.half.y(), pp.half.z()));
    const Vec3 plateCentre = pp.centre;
    plate.pose = Pose::Identity();
    plate.pose.translation() = plateCentre;
    plate.material = acrylicId;
    plate.name = "insert_plate";
    const WallIndex plateWall = world.addWall(std::move(plate));
    if (bed) addFrozenBed(world, *bed, soilId);
    const BodyIndex firstSeed = static_cast<BodyIndex>(world.bodyCount());

    // Stage 2: the seeds, generated loose in the charging box (2.2 x the settled height).
    auto seeds = pilingSeeds(p, s, mats, pb, rep);
    if (!seeds) return std::unexpected(seeds.error());
    for (const auto& sd : seeds->seeds) world.addClump(sd.clump, seedId, sd.pose);
    const double seedMinR = seeds->minRadius;
    const std::size_t seedCount = seeds->seeds.size();
    bool still = false;
    sphereCount = world.sphereCount();
    const double rayleigh = rayleighTimeStep(seedMat, seedMinR);
    const double dt = pilingTimeStep(p, ws, rayleigh, world.rayleighStep());
    if (auto ok = world.setTimeStep(dt); !ok) return std::unexpected("engine.time_step_s: " + ok.error());
    timeStep = dt;
    rayleighSeeds = rayleigh;

    const double tMax = s.maxTimeS;
    if (rep == 0 && paper)
      ctx.progress->note(fmt::format("piling_box (paper): {} seeds, {} spheres, dt = {:.3g} s, up to {:.2g} s simulated "
                                     "= {:.3g} steps; expect hours on 2 cores",
                                     seedCount, sphereCount, dt, tMax, tMax / dt));
    const double stillSpeed = s.stillSpeed;
    auto maxSeedSpeed = [&](const WorldView& v) {
      double m = 0.0;
      for (std::size_t b = static_cast<std::size_t>(firstSeed); b < v.bodies.size(); ++b)
        m = std::max(m, v.bodies.velocity[b].norm());
      return m;
    };
    const double liftSpeed = s.liftSpeed;
    const double rest = s.restS;
    const double settleMax = s.settleMaxS;
    const double chargeTop = pb.chargeTop(g);
    double stillSince = -1.0, liftAt = -1.0;
    const double checkEvery = PilingSettings::cCheckEvery;
    double nextCheck = 0.0;
    std::string stage = "stage 2: seeds settle in the charging box";
    // The plate rests until tl, then rises at the lift speed.
    auto liftPlate = [&](double tl) {
      world.setWallMotion(plateWall, [c0 = plateCentre, tl, liftSpeed](double time) {
        WallState st;
        st.pose = Pose::Identity();
        const double up = time > tl ? liftSpeed * (time - tl) : 0.0;
        st.pose.translation() = c0 + Vec3(0, 0, up);
        if (time > tl) st.velocity = Vec3(0, 0, liftSpeed);
        return st;
      });
    };

    // The replicate's last checkpoint, if an interrupted run left one: the engine's state and
    // the protocol's (stage, lift time, stillness clock, next check).
    std::string checkpointFile;
    if (auto st = resume.load(stateKey)) {
      try {
        const auto file = st->at("checkpoint").get<std::string>();
        const double lift = st->at("lift_at").get<double>(), since = st->at("still_since").get<double>();
        const double next = st->at("next_check").get<double>();
        const auto stageText = st->at("stage").get<std::string>();
        if (auto ok = world.loadCheckpoint(resume.path(file).string()); !ok)
          return std::unexpected(fmt::format("piling_box: the checkpoint of the interrupted run cannot be loaded ({}); remove "
                                             "the folder {} to run the replicate from its start",
                                             ok.error(), resume.path("").string()));
        liftAt = lift, stillSince = since, nextCheck = next, stage = stageText;
        if (liftAt >= 0.0) liftPlate(liftAt);
        checkpointFile = file;
        ctx.progress->note(fmt::format("piling_box rep {}/{}: going on from the checkpoint at t = {:.3f} s ({})", rep + 1, reps,
                                       world.time(), resume.path(file).string()));
      } catch (const nlohmann::json::exception&) {
        // Not a state this build wrote: the replicate starts from its beginning.
      }
    }
    auto saveCheckpoint = [&] {
      // A new file under a new name, synced, then the state that names it, then the old file:
      // a kill at any moment leaves a whole checkpoint and the state that belongs to it.
      const std::string file = fmt::format("{}-step{}.ckpt", repKey, world.stepCount());
      auto ok = world.saveCheckpoint(resume.path(file).string());
      if (ok) ok = store::syncFile(resume.path(file));
      const nlohmann::json st = {{"checkpoint", file}, {"lift_at", liftAt}, {"still_since", stillSince},
                                 {"next_check", nextCheck}, {"stage", stage}};
      if (ok) ok = resume.save(stateKey, st);
      if (!ok) {
        ctx.progress->note("piling_box: checkpoint not written: " + ok.error());
        resume.remove(file);
        return;
      }
      if (!checkpointFile.empty() && checkpointFile != file) resume.remove(checkpointFile);
      checkpointFile = file;
    };

    const double viewHeight = pilingViewHeight(g, plateBottom);
    if (rep == 0) {
      film.begin(world.view(), Vec3(0.5 * g.length, 0.5 * g.depth, 0.5 * viewHeight),
                 std::max(viewHeight, 1.1 * g.length * p.real("video.height") / p.real("video.width")));
      film.style().colorMode = render::ColorMode::ByMaterial;
      film.style().materialColors.assign(world.materialCount(), media::Color{0.6, 0.65, 0.75, 1.0});
      film.style().materialColors[static_cast<std::size_t>(seedId)] = cSeedKey;
      film.style().materialColors[static_cast<std::size_t>(soilId)] = cSoilColour;
    }
    ctx.progress->start(fmt::format("piling_box rep {}/{} ({} seeds)", rep + 1, reps, seedCount), tMax);
    auto wallStart = std::chrono::steady_clock::now();
    auto lastCheckpoint = wallStart;
    const auto stepsStart = world.stepCount();
    while (world.time() < tMax) {
      if (ctx.stopRequested()) throw Interrupted{};
      if (auto ok = world.step(); !ok) return std::unexpected("engine: " + ok.error().message);
      const double t = world.time();
      if (t >= nextCheck) {
        nextCheck += checkEvery;
        auto v = world.view();
        const double vmax = maxSeedSpeed(v);
        if (liftAt < 0.0) {
          // Stage 2 ends when the seeds are still (or at settle_max); then rest, then lift.
          if (vmax < s.settleSpeed() || t >= settleMax) {
            liftAt = t + rest;
            stage = fmt::format("stage 2: settled; {:.1f} s of rest", rest);
            liftPlate(liftAt);
          }
        } else if (t >= liftAt) {
          const double bottom = plateBottom + liftSpeed * (t - liftAt);
          stage = bottom < chargeTop ? fmt::format("stage 3: insert plate lifted at {:.2f} m/s", liftSpeed)
                                     : "stage 3: seeds flow out and form a heap";
          // The heap is still once the plate is clear of the seeds and every seed is slow.
          if (bottom > chargeTop && vmax < stillSpeed) {
            if (stillSince < 0.0) stillSince = t;
            if (t - stillSince > PilingSettings::cStillHold) {
              still = true;
              break;
            }
          } else {
            stillSince = -1.0;
          }
        }
        if (resume.enabled() && std::chrono::duration<double>(std::chrono::steady_clock::now() - lastCheckpoint).count() >= checkpointWall) {
          saveCheckpoint();
          lastCheckpoint = std::chrono::steady_clock::now();
        }
      }
      if (rep == 0) film.frame(world.view(), fmt::format("{}  t = {:.2f} s", stage, t));
      ctx.progress->update(t, world.stepCount());
    }
    ctx.progress->finish();
    const double wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    stepsPerSecondWall = static_cast<double>(world.stepCount() - stepsStart) / std::max(1e-9, wallSeconds);
    const double liftTime = liftAt, endTime = world.time();
    if (liftAt < 0.0 || world.time() < liftAt)
      return std::unexpected(fmt::format("piling.max_time_s = {} s ends the run before the plate is lifted (at {:.3g} s)",
                                         tMax, liftAt));

    // ------------------------------------------------------------------- instrument and truth
    auto v = world.view();
    HeapSpheres hs;
    for (std::size_t k = 0; k < v.spheres.size(); ++k) {
      hs.centres.push_back(v.spheres.position[k]);
      hs.radii.push_back(v.spheres.radius[k]);
      hs.seed.push_back(v.spheres.body[k] >= firstSeed ? 1 : 0);
    }
    auto reading = readPilingHeap(*renderer, s, pb, hs, seedCount, mats.seed.kind, rep, v.walls);
    if (!reading) return std::unexpected(reading.error());
    auto rec = outputs.record(rep, *reading, seedCount, liftTime, endTime, still, repSeed);
    if (!rec) return std::unexpected(rec.error());
    const std::size_t filesBefore = result.files.size();
    if (rep == 0) {
      film.finish(world.view(),
                  fmt::format("angle of repose = {:.1f} deg (photograph), {:.1f} deg (particles)",
                              reading->image.angleDeg, reading->particles.angleDeg),
                  result.files);
      videoFrames = film.framesWritten();
    }
    // Kept: the replicate's record with its photograph and film; its checkpoint is not needed.
    nlohmann::json kept = {{"outputs", *rec}, {"time_step_s", timeStep}, {"rayleigh_step_seeds_s", rayleighSeeds},
                           {"spheres", sphereCount}, {"steps_per_wall_second", stepsPerSecondWall},
                           {"video_frames", rep == 0 ? videoFrames : 0}, {"film_files", nlohmann::json::array()}};
    std::vector<std::string> toKeep = {(*rec)["photo"].get<std::string>()};
    for (std::size_t k = filesBefore; k < result.files.size(); ++k) {
      toKeep.push_back(result.files[k]);
      kept["film_files"].push_back(result.files[k]);
    }
    auto saved = resume.keepFiles(toKeep, ctx.outDir);
    if (saved) saved = resume.save(repKey, kept);
    if (!saved) ctx.progress->note("piling_box: " + saved.error());
    resume.remove(stateKey + ".json");
    if (!checkpointFile.empty()) resume.remove(checkpointFile);
  }

  pilingResultExtras(result, s, mats, pb);
  result.extra["time_step_s"] = timeStep;
  result.extra["rayleigh_step_seeds_s"] = rayleighSeeds;
  result.extra["spheres"] = sphereCount;
  result.extra["steps_per_wall_second"] = stepsPerSecondWall;
  result.extra["video_frames"] = videoFrames;
  return result;
}

}  // namespace dem::rigs
