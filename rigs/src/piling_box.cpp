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
#include <fstream>

#include <fmt/format.h>

#include "dem/timestep.hpp"
#include "dem/world.hpp"
#include "media/overlay.hpp"
#include "media/png_io.hpp"
#include "particles/packing.hpp"
#include "render/scene_renderer.hpp"
#include "rig_film.hpp"
#include "rigs/instruments.hpp"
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
  s.real("camera.pixel_mm", 0.2, 0.01, 5.0, "mm", "front camera pixel size in the object plane", true);
  s.real("fit.low_fraction", 0.2, 0.0, 1.0, "1", "fit the repose line above this fraction of the heap height");
  s.real("fit.high_fraction", 0.8, 0.0, 1.0, "1", "fit the repose line below this fraction of the heap height");
  s.setDefault("video.slowmo", 1.0);
  return s;
}

namespace {

/// The preset-resolved geometry and protocol of a run.
struct PilingSetup {
  double length = 0.15, depth = 0.025, height = 0.15;  // soil box (m)
  double chargeLength = 0.05, chargeHeight = 0.05;     // charging box (m)
  double plateThickness = 0.004;                       // insert plate (m)
  int bedLayers = 1;
  bool smoothSides = true;
};

/// One replicate's outcome.
struct PilingReplicate {
  HeapProfile image, particles;
  double liftTime = 0.0, endTime = 0.0;
  bool still = false;
  std::size_t seeds = 0;
};

const media::Color cSeedKey{0.10, 0.65, 0.15, 1.0};
const media::Color cSoilColour{0.55, 0.40, 0.25, 1.0};
const media::Color cBackground{1.0, 1.0, 1.0, 1.0};

WallDef planeWall(const Vec3& n, double c, MaterialId m, const std::string& name, bool visible) {
  WallDef w;
  w.shape = std::make_shared<btStaticPlaneShape>(btVector3(n.x(), n.y(), n.z()), c);
  w.material = m;
  w.name = name;
  w.visible = visible;
  return w;
}

/// Draws a fitted repose line (height = slope x + intercept over [fitFrom, fitTo], extended a
/// little) onto a photograph taken with `camera`.
void drawFit(media::Overlay& ov, const render::Camera& cam, const HeapProfile& h, double y, const media::LineStyle& st) {
  if (!std::isfinite(h.angleDeg)) return;
  const double ext = 0.15 * (h.fitTo - h.fitFrom);
  const double x0 = h.fitFrom - ext, x1 = h.fitTo + ext;
  auto a = cam.project(Vec3(x0, y, h.slope * x0 + h.intercept)).pixel;
  auto b = cam.project(Vec3(x1, y, h.slope * x1 + h.intercept)).pixel;
  ov.line({a.x(), a.y()}, {b.x(), b.y()}, st);
}

}  // namespace

std::expected<RigResult, std::string> PilingBox::run(RunContext& ctx) {
  const auto& p = ctx.params;
  const std::string preset = p.text("run.preset");
  const bool paper = preset == "paper";
  const std::string bedKind = p.text("run.bed");
  if (bedKind == "live")
    return std::unexpected(std::string(
        "run.bed = live is not supported by piling_box yet (a live JKR + bond soil of the whole box is beyond the "
        "quick budget and not implemented); use run.bed = frozen (settled soil particles, fixed) or plane"));
  const int reps = static_cast<int>(p.integer("run.reps"));

  // --------------------------------------------------------------------- preset values
  PilingSetup g;
  nlohmann::json presetValues = nlohmann::json::object();
  auto pick = [&](const std::string& key, double quick, double paperValue) {
    auto v = p.optionalReal(key);
    double value = v ? *v : (paper ? paperValue : quick);
    if (!v) presetValues[key] = value;
    return value;
  };
  g.length = pick("piling.box_length_m", 0.15, 0.30);
  g.depth = pick("piling.box_depth_m", 0.025, 0.06);
  g.height = pick("piling.box_height_m", 0.15, 0.20);
  g.chargeLength = pick("piling.charge_length_m", 0.05, 0.10);
  g.chargeHeight = pick("piling.charge_height_m", 0.05, 0.10);
  const double settleMaxS = pick("piling.settle_max_s", 0.5, 1.5);
  const double maxTimeS = pick("piling.max_time_s", 3.0, 5.0);
  g.bedLayers = static_cast<int>(p.integer("piling.bed_layers"));
  if (g.bedLayers == 0) {
    g.bedLayers = paper ? 3 : 1;
    presetValues["piling.bed_layers"] = g.bedLayers;
  }
  const std::string sides = p.text("piling.side_walls");
  g.smoothSides = sides == "preset" ? !paper : sides == "smooth";
  if (sides == "preset") presetValues["piling.side_walls"] = g.smoothSides ? "smooth" : "acrylic";
  if (g.chargeLength >= 0.8 * g.length)
    return std::unexpected(fmt::format("piling.charge_length_m = {} m must be below 0.8 x piling.box_length_m = {} m",
                                       g.chargeLength, 0.8 * g.length));
  if (2.2 * g.chargeHeight >= g.height)
    return std::unexpected(fmt::format("piling.charge_height_m = {} m: the loose fill needs 2.2 x that height, below "
                                       "piling.box_height_m = {} m",
                                       g.chargeHeight, g.height));
  const double lowF = p.real("fit.low_fraction"), highF = p.real("fit.high_fraction");
  if (highF <= lowF)
    return std::unexpected(fmt::format("fit.high_fraction = {} must exceed fit.low_fraction = {}", highF, lowF));

  // --------------------------------------------------------------------- materials
  auto seed = seedModel(p, ctx.dataDir);
  if (!seed) return std::unexpected(seed.error());
  auto db = loadMaterials(p, {seed->material, "soil"}, {"acrylic"});
  if (!db) return std::unexpected(db.error());
  const Material seedMat = *db->material(seed->material);
  const Material soilMat = *db->material("soil");
  std::vector<std::string> names = {seed->material, "soil", "acrylic"};
  if (g.smoothSides) {
    // Frictionless side walls: the acrylic's elastic values and restitution, no friction.
    Material smooth = *db->material("acrylic");
    smooth.name = "acrylic_smooth";
    if (auto ok = db->setMaterial(smooth); !ok) return std::unexpected(ok.error());
    for (const auto& m : {seed->material, std::string("soil")}) {
      InteractionParams ip = *db->interaction(m, "acrylic");
      ip.staticFriction = 0.0;
      ip.rollingFriction = 0.0;
      if (auto ok = db->setInteraction(m, "acrylic_smooth", ip); !ok) return std::unexpected(ok.error());
    }
    names.push_back("acrylic_smooth");
  }

  // --------------------------------------------------------------------- stage 1: soil bed
  WorldSettings ws = worldSettings(p);
  std::optional<SoilBed> bed;
  double bedTop = 0.0;  // highest point of the bed: the photograph's floor line (m)
  if (bedKind == "frozen") {
    ctx.progress->note(fmt::format("piling_box: settling a frozen soil bed of {} layer(s) over {:.0f} x {:.0f} mm",
                                   g.bedLayers, g.length * 1e3, g.depth * 1e3));
    auto b = prepareFrozenBed(Vec3(0, 0, 0), Vec3(g.length, g.depth, 0), soilMat, *db->interaction("soil", "soil"),
                              g.bedLayers, static_cast<std::uint64_t>(p.integer("run.random_seed")), ws.threads);
    if (!b) return std::unexpected("soil bed: " + b.error());
    bed = std::move(*b);
    for (std::size_t i = 0; i < bed->centres.size(); ++i)
      bedTop = std::max(bedTop, bed->centres[i].z() + bed->radii[i]);
  }
  const double plateGap = bed ? 0.5e-3 : 0.3e-3;  // plate bottom above the highest soil point (m)
  const double plateBottom = bedTop + plateGap;

  // --------------------------------------------------------------------- seed templates
  std::vector<particles::InsertionTemplate> templates;
  for (const auto& v : seed->variants) templates.push_back(particles::makeInsertionTemplate(v, seedMat.density));
  const double volumeSd = p.real("piling.volume_sd");

  RigResult result;
  result.quantity = "angle_of_repose";
  result.unit = "deg";
  result.preset = preset;
  RigFilm film(ctx, "piling_box");
  auto renderer = render::SceneRenderer::create();
  if (!renderer) return std::unexpected("renderer: " + renderer.error());
  std::ofstream profileCsv(ctx.outDir / "heap_profile.csv");
  profileCsv << "replicate,source,x_m,height_m\n";
  result.files.push_back("heap_profile.csv");
  std::ofstream summaryCsv(ctx.outDir / "piling_replicates.csv");
  summaryCsv << "replicate,seeds,angle_image_deg,angle_particles_deg,r2_image,r2_particles,lift_time_s,end_time_s,still\n";
  result.files.push_back("piling_replicates.csv");

  const double pixel = p.real("camera.pixel_mm") * 1e-3;
  double timeStep = 0.0, rayleighSeeds = 0.0;
  double stepsPerSecondWall = 0.0;
  std::size_t sphereCount = 0;

  for (int rep = 0; rep < reps; ++rep) {
    const auto repSeed = static_cast<std::uint64_t>(p.integer("run.random_seed") + rep);
    World world(ws);
    auto ids = registerMaterials(world, *db, names);
    const MaterialId seedId = ids.at(seed->material), soilId = ids.at("soil"), acrylicId = ids.at("acrylic");
    const MaterialId sideId = g.smoothSides ? ids.at("acrylic_smooth") : acrylicId;

    // Walls: floor (the soil's plane under a frozen bed or as the plane bed), ends, sides, plate.
    world.addWall(planeWall(Vec3(0, 0, 1), 0.0, soilId, "floor", !bed));
    world.addWall(planeWall(Vec3(1, 0, 0), 0.0, acrylicId, "left_wall", true));
    world.addWall(planeWall(Vec3(-1, 0, 0), -g.length, acrylicId, "right_wall", true));
    world.addWall(planeWall(Vec3(0, 1, 0), 0.0, sideId, "front_wall", false));
    world.addWall(planeWall(Vec3(0, -1, 0), -g.depth, sideId, "back_wall", false));
    const double plateH = g.height - plateBottom;
    WallDef plate;
    plate.shape = std::make_shared<btBoxShape>(btVector3(0.5 * g.plateThickness, 0.5 * g.depth + 2e-3, 0.5 * plateH));
    const Vec3 plateCentre(g.chargeLength + 0.5 * g.plateThickness, 0.5 * g.depth, plateBottom + 0.5 * plateH);
    plate.pose = Pose::Identity();
    plate.pose.translation() = plateCentre;
    plate.material = acrylicId;
    plate.name = "insert_plate";
    const WallIndex plateWall = world.addWall(std::move(plate));
    if (bed) addFrozenBed(world, *bed, soilId);
    const BodyIndex firstSeed = static_cast<BodyIndex>(world.bodyCount());

    // Stage 2: the seeds, generated loose in the charging box (2.2 x the settled height).
    particles::InsertionOptions opt;
    opt.seed = repSeed;
    opt.randomOrientation = p.text("seed.orientation") == "random";
    if (volumeSd > 0.0) opt.volumeScale = particles::truncatedAround(1.0, volumeSd, 3.0);
    opt.wallGap = 0.2e-3;
    opt.minGap = 0.2e-3;
    particles::BoxRegion region{Vec3(0.0, 0.0, plateBottom + 1e-3),
                                Vec3(g.chargeLength, g.depth, plateBottom + 1e-3 + 2.2 * g.chargeHeight)};
    const long long wanted = p.integer("piling.seed_count");
    // Settled at about 60 % solid fraction over the charge height = 27 % of the loose region.
    auto target = wanted > 0 ? particles::InsertionTarget::count(static_cast<std::size_t>(wanted))
                             : particles::InsertionTarget::bulkDensity(0.6 / 2.2 * seedMat.density);
    std::vector<particles::ObstacleSphere> obstacles;
    auto ins = particles::insertParticles(templates, region, target, opt, obstacles);
    if (!ins) return std::unexpected("seed insertion: " + ins.error());
    if (wanted > 0 && !ins->reached)
      return std::unexpected(fmt::format("piling.seed_count = {}: only {} seeds fit into the charging box ({})", wanted,
                                         ins->placements.size(), ins->message));
    double seedMinR = 1e300;
    for (const auto& pl : ins->placements) {
      ClumpTemplate scaled = templates[static_cast<std::size_t>(pl.templateIndex)].clump;
      for (auto& c : scaled.centres) c *= pl.scale;
      for (auto& rad : scaled.radii) {
        rad *= pl.scale;
        seedMinR = std::min(seedMinR, rad);
      }
      world.addClump(scaled, seedId, pl.pose);
    }
    PilingReplicate r;
    r.seeds = ins->placements.size();
    sphereCount = world.sphereCount();
    // Automatic step: the fraction of the Rayleigh step of the seeds, the only moving bodies
    // (frozen soil spheres never move), capped just below the engine's stable limit, which
    // counts every sphere.
    double dt = p.real("engine.time_step_s");
    const double rayleigh = rayleighTimeStep(seedMat, seedMinR);
    if (dt == 0.0)
      dt = std::min(p.real("engine.time_step_fraction") * rayleigh, 0.99 * ws.maxStableFraction * world.rayleighStep());
    if (auto ok = world.setTimeStep(dt); !ok) return std::unexpected("engine.time_step_s: " + ok.error());
    timeStep = dt;
    rayleighSeeds = rayleigh;

    const double tMax = maxTimeS;
    if (rep == 0 && paper)
      ctx.progress->note(fmt::format("piling_box (paper): {} seeds, {} spheres, dt = {:.3g} s, up to {:.2g} s simulated "
                                     "= {:.3g} steps; expect hours on 2 cores",
                                     r.seeds, sphereCount, dt, tMax, tMax / dt));
    const double viewHeight = std::min(g.height, 1.3 * (plateBottom + 2.2 * g.chargeHeight));
    if (rep == 0) {
      film.begin(world.view(), Vec3(0.5 * g.length, 0.5 * g.depth, 0.5 * viewHeight),
                 std::max(viewHeight, 1.1 * g.length * p.real("video.height") / p.real("video.width")));
      film.style().colorMode = render::ColorMode::ByMaterial;
      film.style().materialColors.assign(world.materialCount(), media::Color{0.6, 0.65, 0.75, 1.0});
      film.style().materialColors[static_cast<std::size_t>(seedId)] = cSeedKey;
      film.style().materialColors[static_cast<std::size_t>(soilId)] = cSoilColour;
    }

    const double stillSpeed = p.real("piling.still_speed_m_s");
    auto maxSeedSpeed = [&](const WorldView& v) {
      double m = 0.0;
      for (std::size_t b = static_cast<std::size_t>(firstSeed); b < v.bodies.size(); ++b)
        m = std::max(m, v.bodies.velocity[b].norm());
      return m;
    };
    const double liftSpeed = p.real("piling.lift_speed_m_s");
    const double rest = p.real("piling.rest_s");
    const double settleMax = settleMaxS;
    const double chargeTop = plateBottom + 2.2 * g.chargeHeight;
    double stillSince = -1.0, liftAt = -1.0;
    const double checkEvery = 2e-3;
    double nextCheck = 0.0;
    std::string stage = "stage 2: seeds settle in the charging box";
    ctx.progress->start(fmt::format("piling_box rep {}/{} ({} seeds)", rep + 1, reps, r.seeds), tMax);
    auto wallStart = std::chrono::steady_clock::now();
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
          if (vmax < std::max(stillSpeed, 0.02) || t >= settleMax) {
            liftAt = t + rest;
            stage = fmt::format("stage 2: settled; {:.1f} s of rest", rest);
            const Vec3 c0 = plateCentre;
            const double tl = liftAt;
            world.setWallMotion(plateWall, [c0, tl, liftSpeed](double time) {
              WallState s;
              s.pose = Pose::Identity();
              const double up = time > tl ? liftSpeed * (time - tl) : 0.0;
              s.pose.translation() = c0 + Vec3(0, 0, up);
              if (time > tl) s.velocity = Vec3(0, 0, liftSpeed);
              return s;
            });
          }
        } else if (t >= liftAt) {
          const double bottom = plateBottom + liftSpeed * (t - liftAt);
          stage = bottom < chargeTop ? fmt::format("stage 3: insert plate lifted at {:.2f} m/s", liftSpeed)
                                     : "stage 3: seeds flow out and form a heap";
          // The heap is still once the plate is clear of the seeds and every seed is slow.
          if (bottom > chargeTop && vmax < stillSpeed) {
            if (stillSince < 0.0) stillSince = t;
            if (t - stillSince > 0.05) {
              r.still = true;
              break;
            }
          } else {
            stillSince = -1.0;
          }
        }
      }
      if (rep == 0) film.frame(world.view(), fmt::format("{}  t = {:.2f} s", stage, t));
      ctx.progress->update(t, world.stepCount());
    }
    ctx.progress->finish();
    const double wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    stepsPerSecondWall = static_cast<double>(world.stepCount() - stepsStart) / std::max(1e-9, wallSeconds);
    r.liftTime = liftAt;
    r.endTime = world.time();
    if (liftAt < 0.0 || world.time() < liftAt)
      return std::unexpected(fmt::format("piling.max_time_s = {} s ends the run before the plate is lifted (at {:.3g} s)",
                                         tMax, liftAt));

    // ------------------------------------------------------------------- instrument: photograph
    auto v = world.view();
    render::Camera cam = render::Camera::frontView(
        Vec3(0.5 * g.length, 0.5 * g.depth, 0.5 * viewHeight), 1.0 / pixel,
        2 * static_cast<int>(std::ceil(0.5 * 1.04 * g.length / pixel)), 2 * static_cast<int>(std::ceil(0.5 * viewHeight / pixel)));
    render::RenderStyle photoStyle;
    photoStyle.colorMode = render::ColorMode::ByMaterial;
    photoStyle.materialColors.assign(world.materialCount(), cBackground);
    photoStyle.materialColors[static_cast<std::size_t>(seedId)] = cSeedKey;
    photoStyle.materialColors[static_cast<std::size_t>(soilId)] = cSoilColour;
    photoStyle.background = cBackground;
    photoStyle.lighting = false;
    photoStyle.showWalls = false;
    photoStyle.cullHidden = false;
    auto photo = renderer->render(v, cam, photoStyle);
    if (!photo) return std::unexpected("renderer: " + photo.error());
    HeapFitSettings fit{.lowFraction = lowF, .highFraction = highF, .rightFlank = true};
    // Floor line a pixel above the highest soil point, so that soil never counts as heap.
    const double floorLine = bedTop + pixel;
    r.image = profileFromImage(*photo, cam, media::toRgba8(cBackground), 60, floorLine, fit);

    // ------------------------------------------------------------------- truth: seed spheres
    std::vector<Vec3> centres;
    std::vector<double> radii;
    for (std::size_t s = 0; s < v.spheres.size(); ++s)
      if (v.spheres.body[s] >= firstSeed) {
        centres.push_back(v.spheres.position[s]);
        radii.push_back(v.spheres.radius[s]);
      }
    r.particles = profileFromParticles(centres, radii, pixel, floorLine, fit);
    if (!std::isfinite(r.image.angleDeg) || !std::isfinite(r.particles.angleDeg))
      return std::unexpected(fmt::format("replicate {}: no heap flank to fit ({} boundary points in the photograph, {} "
                                         "fitted); more seeds (piling.seed_count) or a longer run may help",
                                         rep, r.image.boundary.size(), r.image.points));

    result.instrument.values.push_back(r.image.angleDeg);
    result.truth.values.push_back(r.particles.angleDeg);
    for (const auto& pt : r.image.boundary) profileCsv << fmt::format("{},image,{:.6e},{:.6e}\n", rep, pt.x(), pt.y());
    for (const auto& pt : r.particles.boundary)
      profileCsv << fmt::format("{},particles,{:.6e},{:.6e}\n", rep, pt.x(), pt.y());
    summaryCsv << fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{}\n", rep, r.seeds, r.image.angleDeg,
                              r.particles.angleDeg, r.image.r2, r.particles.r2, r.liftTime, r.endTime, r.still);

    // The photograph with the fitted lines (instrument solid, truth dashed).
    media::Image annotated = *photo;
    {
      media::Overlay ov(annotated);
      media::LineStyle solid{.color = {0.85, 0.1, 0.1, 1.0}, .width = 3.0, .dash = {}};
      media::LineStyle dashed{.color = {0.1, 0.2, 0.8, 1.0}, .width = 2.0, .dash = {8.0, 6.0}};
      drawFit(ov, cam, r.image, 0.0, solid);
      drawFit(ov, cam, r.particles, 0.0, dashed);
      auto f0 = cam.project(Vec3(0.0, 0.0, floorLine)).pixel, f1 = cam.project(Vec3(g.length, 0.0, floorLine)).pixel;
      ov.line({f0.x(), f0.y()}, {f1.x(), f1.y()}, {.color = {0.3, 0.3, 0.3, 1.0}, .width = 1.0, .dash = {3.0, 3.0}});
      std::vector<std::string> lines = {
          fmt::format("piling box, {} x {} seeds, replicate {}", r.seeds, seed->kind, rep),
          fmt::format("photograph: angle of repose = {:.2f} deg (red)", r.image.angleDeg),
          fmt::format("particles (truth): {:.2f} deg (blue, dashed)", r.particles.angleDeg),
          fmt::format("fit between {:.0f} % and {:.0f} % of the heap height", 100 * lowF, 100 * highF)};
      ov.textBox({10.0, 10.0}, lines, {.size = 16.0});
      ov.commit();
    }
    const std::string photoName = fmt::format("heap_photo_r{}.png", rep);
    if (auto ok = media::writePng(ctx.outDir / photoName, annotated); !ok) return std::unexpected("png: " + ok.error());
    result.files.push_back(photoName);
    result.extra["replicates"].push_back({{"seeds", r.seeds},
                                          {"angle_image_deg", r.image.angleDeg},
                                          {"angle_particles_deg", r.particles.angleDeg},
                                          {"r2_image", r.image.r2},
                                          {"r2_particles", r.particles.r2},
                                          {"fit_points_image", r.image.points},
                                          {"fit_points_particles", r.particles.points},
                                          {"fit_from_m", r.image.fitFrom},
                                          {"fit_to_m", r.image.fitTo},
                                          {"lift_time_s", r.liftTime},
                                          {"end_time_s", r.endTime},
                                          {"still", r.still},
                                          {"random_seed", repSeed}});
    if (rep == 0)
      film.finish(world.view(),
                  fmt::format("angle of repose = {:.1f} deg (photograph), {:.1f} deg (particles)", r.image.angleDeg,
                              r.particles.angleDeg),
                  result.files);
  }

  result.extra["preset_values"] = presetValues;
  result.extra["time_step_s"] = timeStep;
  result.extra["rayleigh_step_seeds_s"] = rayleighSeeds;
  result.extra["spheres"] = sphereCount;
  result.extra["steps_per_wall_second"] = stepsPerSecondWall;
  result.extra["video_frames"] = film.framesWritten();
  result.extra["geometry_m"] = {{"box_length", g.length},         {"box_depth", g.depth},
                                {"box_height", g.height},         {"charge_length", g.chargeLength},
                                {"charge_height", g.chargeHeight}, {"plate_thickness", g.plateThickness},
                                {"plate_bottom", plateBottom},     {"side_walls", g.smoothSides ? "smooth" : "acrylic"}};
  result.extra["bed"] = {{"kind", bedKind},
                         {"layers", bed ? g.bedLayers : 0},
                         {"top_m", bedTop},
                         {"surface_m", bed ? bed->surfaceZ : 0.0},
                         {"spheres", bed ? bed->centres.size() : 0},
                         {"settle_time_s", bed ? bed->settleTime : 0.0}};
  nlohmann::json mats = nlohmann::json::object(), inter = nlohmann::json::object();
  for (const auto& n : names) {
    auto m = *db->material(n);
    mats[n] = {{"density_kg_m3", m.density}, {"shear_modulus_Pa", m.shearModulus}, {"poisson", m.poisson}};
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = i; j < names.size(); ++j) {
      auto ip = db->interaction(names[i], names[j]);
      if (!ip) continue;
      inter[names[i] + "-" + names[j]] = {{"restitution", ip->restitution},
                                          {"static_friction", ip->staticFriction},
                                          {"rolling_friction", ip->rollingFriction},
                                          {"jkr_surface_energy_J_m2", ip->surfaceEnergy}};
    }
  result.extra["materials"] = mats;
  result.extra["interactions"] = inter;
  result.extra["camera_pixel_mm"] = pixel * 1e3;
  result.extra["fit"] = {{"low_fraction", lowF}, {"high_fraction", highF}, {"flank", "right (+x)"}};
  return result;
}

}  // namespace dem::rigs
