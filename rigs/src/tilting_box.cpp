// TiltingBox: the tilting soil box test of seed-soil static friction (rigs.md section 2).
//
// Kinematics. The box frame B has its origin on the pivot (the lower edge, x = -length/2 on the
// bed surface z = 0) and turns about -y by the tilt angle theta(t), so that its +x end rises:
// world = pivot + R(theta) (b - pivot_B), R = AngleAxis(-theta, y), omega = -theta' y. Every
// box part is a wall whose WallState carries that pose, the velocity of its pose origin
// (omega x R r) and omega, so contact relative velocities (and tangential springs) see the
// moving surface exactly; gravity stays (0, 0, -g).
//
// Beds. A plane bed is the wall z_B = 0. A frozen bed is a settled layer of soil particles
// (prepareFrozenBed, tilt.bed_layers) laid on that plane in the box frame; its fixed spheres are
// an engine kinematic group (World::addKinematicGroup) that follows the box's rigid motion
// exactly, carrying the box's velocity into every seed-bed contact. A live bed is refused.
//
// Instrument. The inclinometer (tilt.inclinometer_resolution_deg) reads the box angle; a camera
// fixed to the box samples the seeds' centres in the box frame at camera.fps, quantised to its
// pixel (box length / camera.width); a seed has slipped once it has moved more than
// tilt.threshold_m (SlipDetector). theta = the inclinometer at that frame, mu = tan theta.
//
// Truth (WorldSettings::recordContacts). For each seed, every step of the tilt: the ratio
// |sum F_t| / sum F_n over its contacts with the bed; the truth angle is the exact box angle when
// it first reaches mu_s of the pair (to 1e-4) (gross sliding on a plane); the angle at which the first
// single contact reaches its limit is reported too. Slid or rolled: the contact-point slip
// distance (integral of |v_c - v_wall(x_c)| tangential, weighted by the contacts' normal force)
// against the centre's displacement relative to the box, at the detection: ratio > 0.5 = slid.
//
// The settings, BoxMotion, the side walls, the check body and the seed layout are shared with the
// LIGGGHTS backend (rigs/tilt_instrument.hpp), so both engines tilt the same seeds from the same
// poses and read them with the same SlipDetector and Inclinometer.
#include "rigs/tilting_box.hpp"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <fmt/format.h>

#include "dem/world.hpp"
#include "media/overlay.hpp"
#include "media/png_io.hpp"
#include "render/scene_renderer.hpp"
#include "rig_film.hpp"
#include "rigs/instruments.hpp"
#include "rigs/rig_common.hpp"
#include "rigs/tilt_instrument.hpp"

namespace dem::rigs {

ParamSchema TiltingBox::schema() const {
  ParamSchema s = rigBaseSchema();
  s.optionalReal("tilt.rate_deg_s", 0.0, 90.0, "deg/s", "tilt rate (unset = preset: quick 2, paper 1)", true);
  s.optionalReal("tilt.start_deg", 0.0, 80.0, "deg", "box angle while the seeds settle and when the tilt starts "
                 "(unset = preset: quick 15, paper 0; must be below the slip angle)");
  s.real("tilt.max_deg", 60.0, 0.0, 89.0, "deg", "the tilt stops here if no seed has slipped", true);
  s.integer("tilt.seeds", 5, 1, 100, "seeds laid on the bed");
  s.integer("tilt.bed_layers", 1, 1, 5, "soil particle layers of a frozen bed (run.bed = frozen)");
  s.real("tilt.threshold_m", 1e-3, 0.0, 0.1, "m", "slip threshold: displacement relative to the box", true);
  s.real("tilt.inclinometer_resolution_deg", 0.1, 0.0, 10.0, "deg", "inclinometer resolution");
  s.real("tilt.settle_s", 0.15, 0.0, 10.0, "s", "minimum settling time before the tilt");
  s.optionalReal("tilt.box_length_m", 0.0, 2.0, "m", "box length along the tilt direction (unset = preset: "
                 "quick 0.08, paper 0.2)", true);
  s.optionalReal("tilt.box_width_m", 0.0, 2.0, "m", "box width along the tilt axis (unset = preset: quick 0.08, "
                 "paper 0.15)", true);
  s.choice("tilt.check_body", "none", {"none", "flat_clump"},
           "none: the run.seed_kind seed; flat_clump: a flat square of 4 touching spheres of diameter "
           "seed.diameter_m and the seed kind's material (rolling locked out by its shape)");
  s.real("camera.fps", 50.0, 0.1, 1e5, "1/s", "frame rate of the box camera (slip detector)", true);
  s.integer("camera.width", 640, 16, 16384, "box camera pixels across the box length (pixel size = length / width)");
  s.setDefault("video.slowmo", 0.25);  // a time-lapse: the tilt is slow
  s.setDefault("video.width", 640);
  s.setDefault("video.height", 480);
  return s;
}

namespace {

constexpr double cDeg = std::numbers::pi / 180.0;
/// A force ratio F_t / (mu F_n) at least this is at the friction limit (round-off margin).
constexpr double cLimit = 1.0 - 1e-4;

/// Per-seed bookkeeping of the truth.
struct SeedTruth {
  double gross = std::nan("");         ///< box angle when |sum Ft| / sum Fn first reached the limit (deg)
  double firstContact = std::nan("");  ///< box angle when one contact first reached it (deg)
  double slipDistance = 0.0;           ///< contact-point slip distance (m)
  double maxRatio = 0.0;               ///< largest |sum Ft| / (mu sum Fn) seen
};

}  // namespace

std::expected<void, std::string> TiltingBox::check(const ParamSet& p, const std::filesystem::path& dataDir) const {
  if (auto ts = tiltSettings(p); !ts) return std::unexpected(ts.error());
  return checkSeedOnSoil(p, dataDir,
                         "tilting_box: run.bed = live is not supported (a loose soil bed would need the box's soil depth "
                         "settled and carried for every replicate, beyond the quick budget); use run.bed = frozen (settled "
                         "soil particles moving with the box) or plane");
}

std::expected<RigResult, std::string> TiltingBox::run(RunContext& ctx) {
  const auto& p = ctx.params;
  if (auto ok = check(p, ctx.dataDir); !ok) return std::unexpected(ok.error());
  const std::string preset = p.text("run.preset");
  const bool paper = preset == "paper";
  const std::string bedKind = p.text("run.bed");
  auto ts = tiltSettings(p);
  if (!ts) return std::unexpected(ts.error());
  const double rateDeg = ts->rateDeg, boxL = ts->boxLength, boxW = ts->boxWidth;
  const double startDeg = ts->startDeg, maxDeg = ts->maxDeg;
  const int reps = static_cast<int>(p.integer("run.reps"));
  const double fps = ts->fps, pixel = ts->pixel;

  auto seed = seedModel(p, ctx.dataDir);
  if (!seed) return std::unexpected(seed.error());
  applyTiltCheckBody(p, *ts, *seed);
  auto db = loadMaterials(p, {seed->material, "soil"}, {});
  if (!db) return std::unexpected(db.error());
  const Material seedMat = *db->material(seed->material);
  const Material soilMat = *db->material("soil");
  const InteractionParams seedSoil = *db->interaction(seed->material, "soil");
  const double mu = seedSoil.staticFriction;
  std::optional<SoilBed> bed;
  if (bedKind == "frozen") {
    const auto layers = static_cast<int>(p.integer("tilt.bed_layers"));
    ctx.progress->note(fmt::format("tilting_box: settling a frozen soil bed {:.0f} x {:.0f} mm ({} layer(s))", boxL * 1e3,
                                   boxW * 1e3, layers));
    auto b = prepareFrozenBed(Vec3(0, -0.5 * boxW, 0), Vec3(boxL, 0.5 * boxW, 0), soilMat, *db->interaction("soil", "soil"),
                              layers, static_cast<std::uint64_t>(p.integer("run.random_seed")), worldSettings(p).threads);
    if (!b) return std::unexpected("tilting_box frozen bed: " + b.error());
    bed = std::move(*b);
  }
  const double bedTop = [&] {
    double top = 0.0;
    if (bed)
      for (std::size_t i = 0; i < bed->centres.size(); ++i) top = std::max(top, bed->centres[i].z() + bed->radii[i]);
    return top;
  }();
  double minR = seed->minRadius;
  if (bed)
    for (double r : bed->radii) minR = std::min(minR, r);
  auto dt = chooseTimeStep(p, {seedMat, soilMat}, minR, 0.4);
  if (!dt) return std::unexpected(dt.error());

  // Seed layout in the box frame: a grid centred on the box, spacing 1.6 seed lengths.
  auto grid = tiltGrid(*ts, *seed);
  if (!grid) return std::unexpected(grid.error());
  const double tiltTime = ts->tiltTime();
  if (paper)
    ctx.progress->note(fmt::format("tilting_box paper preset: {} replicate(s), up to {:.0f} s of tilt at {} deg/s, "
                                   "dt = {:.3g} s (about {:.1f} M steps each)",
                                   reps, tiltTime, rateDeg, *dt, tiltTime / *dt / 1e6));

  RigResult result;
  result.rig = "tilting_box";
  result.quantity = "static_friction";
  result.unit = "1";
  result.preset = preset;
  RigFilm film(ctx, "tilting_box");
  Series thetaInst, thetaTruth;

  for (int rep = 0; rep < reps; ++rep) {
    WorldSettings ws = worldSettings(p);
    ws.timeStep = *dt;
    ws.recordContacts = true;
    World world(ws);
    if (auto ok = world.setTimeStep(*dt); !ok) return std::unexpected("engine.time_step_s: " + ok.error());
    auto ids = registerMaterials(world, *db, {seed->material, "soil"});

    BoxMotion box = tiltBoxMotion(*ts);
    // The bed (plane z_B = 0 through the pivot) and four side walls, all moving with the box.
    struct Part {
      Pose local;
      WallIndex index;
    };
    std::vector<Part> parts;
    {
      WallDef bedWall;
      bedWall.shape = std::make_shared<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
      bedWall.material = ids["soil"];
      bedWall.name = "bed";
      bedWall.pose = box.wall(Pose::Identity(), 0.0).pose;
      parts.push_back({Pose::Identity(), world.addWall(std::move(bedWall))});
      for (const auto& [c, half] : tiltBoxSides(*ts)) {
        WallDef w;
        w.shape = std::make_shared<btBoxShape>(btVector3(half.x(), half.y(), half.z()));
        Pose local = Pose::Identity();
        local.translation() = c;
        w.pose = box.wall(local, 0.0).pose;
        w.material = ids["soil"];
        w.name = "box_wall";
        parts.push_back({local, world.addWall(std::move(w))});
      }
    }
    const WallIndex bedIndex = parts.front().index;
    // The frozen bed in the box frame; its bodies come before the seeds.
    std::vector<BodyIndex> bedBodies;
    if (bed)
      for (std::size_t i = 0; i < bed->centres.size(); ++i)
        bedBodies.push_back(world.addSphere(box.boxPose(0.0) * bed->centres[i], bed->radii[i], ids["soil"], Vec3::Zero(), true));

    // Seeds laid flat (template z = thickness axis along the box normal), yaw random or fixed,
    // lowest point 0.1 mm above the bed.
    // (rigs/tilt_instrument.hpp: tiltSeedLayout).
    std::vector<BodyIndex> seeds;
    const Vec3 boxCentre = tiltBoxCentre(*ts);
    for (const TiltSeedPose& sp : tiltSeedLayout(p, *ts, *grid, *seed, rep, bedTop))
      seeds.push_back(world.addClump(*sp.tpl, ids[seed->material], box.boxPose(0.0) * sp.local));

    // Settle at the start angle.
    {
      const double tMin = ts->settleTime;
      ctx.progress->start(fmt::format("tilting_box rep {}/{}: settling", rep + 1, reps), tMin);
      while (true) {
        if (ctx.stopRequested()) throw Interrupted{};
        if (auto ok = world.advance(0.01); !ok) return std::unexpected("engine: " + ok.error().message);
        double vmax = 0.0;
        auto v = world.view();
        for (BodyIndex b : seeds) vmax = std::max(vmax, v.bodies.velocity[static_cast<std::size_t>(b)].norm());
        ctx.progress->update(world.time(), world.stepCount());
        if (world.time() >= tMin && vmax < 1e-3) break;
        if (world.time() > tMin + 2.0)
          return std::unexpected(fmt::format("tilting_box: the seeds did not settle at tilt.start_deg = {} deg within "
                                             "{:.1f} s (a seed still moves at {:.3g} m/s: start below the slip angle)",
                                             startDeg, world.time(), vmax));
      }
      ctx.progress->finish();
    }
    box.tStart = world.time();
    for (const auto& part : parts) {
      const Pose local = part.local;
      world.setWallMotion(part.index, [box, local](double t) { return box.wall(local, t); });
    }
    if (!bedBodies.empty()) world.addKinematicGroup(bedBodies, [box](double t) { return box.wall(Pose::Identity(), t); });
    std::vector<std::uint8_t> isBed(world.bodyCount(), 0);
    for (BodyIndex b : bedBodies) isBed[static_cast<std::size_t>(b)] = 1;

    // The tilt.
    std::vector<Vec3> startB;
    {
      auto v = world.view();
      for (BodyIndex b : seeds) startB.push_back(box.toBox(v.bodies.position[static_cast<std::size_t>(b)], world.time()));
    }
    SlipDetector detector(ts->threshold, pixel);
    detector.reset(startB);
    Inclinometer incl{ts->inclinometerResolution};
    std::vector<SeedTruth> truth(seeds.size());
    std::vector<int> seedOfBody(world.bodyCount(), -1);
    for (std::size_t i = 0; i < seeds.size(); ++i) seedOfBody[static_cast<std::size_t>(seeds[i])] = static_cast<int>(i);
    double nextFrame = world.time();
    int slipped = -1;
    double thetaSlipTrue = std::nan(""), thetaSlipRead = std::nan(""), tSlip = std::nan("");
    std::vector<double> dispAtSlip(seeds.size(), 0.0);
    std::vector<std::vector<double>> csvRows;
    if (rep == 0) {
      film.begin(world.view(), box.boxPose(world.time()) * boxCentre, 0.6 * boxL);
      film.style().showWalls = true;
      film.style().wallOpacity = 0.35;
    }
    // The box-fixed film camera: an oblique view defined in the box frame.
    const render::Camera filmCamB = [&] {
      render::Camera c = render::Camera::orbitView(boxCentre, 1.6 * boxL, 20.0, 35.0, 35.0, film.camera().width,
                                                   film.camera().height);
      return c;
    }();
    auto cameraAt = [&](double t) {
      render::Camera c = filmCamB;
      const Pose bp = box.boxPose(t);
      c.position = bp * filmCamB.position;
      c.target = bp * filmCamB.target;
      c.up = bp.linear() * filmCamB.up;
      return c;
    };
    ctx.progress->start(fmt::format("tilting_box rep {}/{}: tilting at {} deg/s", rep + 1, reps, rateDeg), tiltTime);
    const double tEnd = box.tStart + tiltTime;
    while (world.time() < tEnd) {
      if (ctx.stopRequested()) throw Interrupted{};
      if (auto ok = world.step(); !ok) return std::unexpected("engine: " + ok.error().message);
      const double t = world.time();
      const double angleDeg = box.angle(t) / cDeg;
      const auto v = world.view();
      // Truth from the contact forces.
      std::vector<Vec3> ft(seeds.size(), Vec3::Zero());
      std::vector<double> fn(seeds.size(), 0.0), slipRate(seeds.size(), 0.0);
      std::vector<bool> anyAtLimit(seeds.size(), false);
      const WallState bedState = world.wallState(bedIndex);
      for (const auto& c : world.contacts()) {
        // Seed-bed contacts: with the bed plane (the seed is A), or with a bed particle (the bed
        // body has the lower index, so it is A and the seed B: flip normal and tangential force).
        BodyIndex seedBody = -1;
        Vec3 normal = c.normal, tangential = c.tangentialForce;
        if (c.wall == bedIndex && c.bodyA >= 0) {
          seedBody = c.bodyA;
        } else if (c.wall < 0 && c.bodyA >= 0 && c.bodyB >= 0) {
          if (isBed[static_cast<std::size_t>(c.bodyA)] && !isBed[static_cast<std::size_t>(c.bodyB)]) {
            seedBody = c.bodyB;
            normal = -normal;
            tangential = -tangential;
          } else if (isBed[static_cast<std::size_t>(c.bodyB)] && !isBed[static_cast<std::size_t>(c.bodyA)]) {
            seedBody = c.bodyA;
          }
        }
        if (seedBody < 0) continue;
        const int si = seedOfBody[static_cast<std::size_t>(seedBody)];
        if (si < 0) continue;
        const auto k = static_cast<std::size_t>(si);
        ft[k] += tangential;
        fn[k] += c.normalForce;
        if (c.normalForce > 0 && tangential.norm() >= cLimit * mu * c.normalForce) anyAtLimit[k] = true;
        const auto bi = static_cast<std::size_t>(seedBody);
        const Vec3 vc = v.bodies.velocity[bi] + v.bodies.angularVelocity[bi].cross(c.point - v.bodies.position[bi]);
        const Vec3 vw = bedState.velocity + bedState.angularVelocity.cross(c.point - bedState.pose.translation());
        Vec3 rel = vc - vw;
        rel -= rel.dot(normal) * normal;
        slipRate[k] += std::max(0.0, c.normalForce) * rel.norm();
      }
      for (std::size_t k = 0; k < seeds.size(); ++k) {
        if (fn[k] <= 0.0) continue;
        truth[k].slipDistance += slipRate[k] / fn[k] * *dt;
        const double ratio = ft[k].norm() / (mu * fn[k]);
        truth[k].maxRatio = std::max(truth[k].maxRatio, ratio);
        if (std::isnan(truth[k].gross) && ratio >= cLimit) truth[k].gross = angleDeg;
        if (std::isnan(truth[k].firstContact) && anyAtLimit[k]) truth[k].firstContact = angleDeg;
      }
      // The box camera and the inclinometer.
      if (t + 1e-12 >= nextFrame) {
        nextFrame += 1.0 / fps;
        std::vector<Vec3> nowB;
        for (BodyIndex b : seeds) nowB.push_back(box.toBox(v.bodies.position[static_cast<std::size_t>(b)], t));
        const int s = detector.update(nowB);
        if (rep == 0) {
          std::vector<double> row{t - box.tStart, angleDeg, incl.read(angleDeg)};
          for (std::size_t k = 0; k < seeds.size(); ++k) row.push_back((nowB[k] - startB[k]).norm());
          csvRows.push_back(std::move(row));
        }
        if (s >= 0 && slipped < 0) {
          slipped = s;
          tSlip = t;
          thetaSlipTrue = angleDeg;
          thetaSlipRead = incl.read(angleDeg);
          for (std::size_t k = 0; k < seeds.size(); ++k) dispAtSlip[k] = (nowB[k] - startB[k]).norm();
        }
      }
      if (rep == 0) {
        film.camera() = cameraAt(t);
        film.frame(v, fmt::format("{:.2f} deg", angleDeg));
      }
      ctx.progress->update(t - box.tStart, world.stepCount());
      if (slipped >= 0) break;  // the lab stops the tilt when a seed slips
    }
    ctx.progress->finish();
    if (slipped < 0)
      return std::unexpected(fmt::format("tilting_box: no seed slipped up to tilt.max_deg = {} deg (largest force "
                                         "ratio F_t / (mu F_n) seen: {:.3f})",
                                         maxDeg, truth.front().maxRatio));
    const auto& st = truth[static_cast<std::size_t>(slipped)];
    const double disp = dispAtSlip[static_cast<std::size_t>(slipped)];
    const double slipRatio = disp > 0 ? st.slipDistance / disp : 0.0;
    const std::string mode = slipRatio > 0.5 ? "slid" : "rolled";
    // The truth angle: the earliest gross friction limit among the seeds (NaN if none reached it,
    // i.e. the seed rolled away below the limit).
    double truthAngle = std::nan("");
    for (const auto& tr : truth)
      if (!std::isnan(tr.gross) && (std::isnan(truthAngle) || tr.gross < truthAngle)) truthAngle = tr.gross;
    thetaInst.values.push_back(thetaSlipRead);
    thetaTruth.values.push_back(truthAngle);
    result.instrument.values.push_back(std::tan(thetaSlipRead * cDeg));
    result.truth.values.push_back(std::tan(truthAngle * cDeg));
    nlohmann::json seedsJson = nlohmann::json::array();
    for (std::size_t k = 0; k < seeds.size(); ++k)
      seedsJson.push_back({{"friction_limit_angle_deg", truth[k].gross},
                           {"first_contact_at_limit_deg", truth[k].firstContact},
                           {"max_force_ratio", truth[k].maxRatio},
                           {"displacement_at_detection_mm", dispAtSlip[k] * 1e3},
                           {"contact_slip_mm", truth[k].slipDistance * 1e3}});
    result.extra["replicates"].push_back({{"theta_instrument_deg", thetaSlipRead},
                                          {"theta_box_at_detection_deg", thetaSlipTrue},
                                          {"theta_truth_deg", truthAngle},
                                          {"mu_instrument", std::tan(thetaSlipRead * cDeg)},
                                          {"mu_truth", std::tan(truthAngle * cDeg)},
                                          {"slipped_seed", slipped},
                                          {"mode", mode},
                                          {"slip_to_displacement_ratio", slipRatio},
                                          {"detection_time_after_tilt_start_s", tSlip - box.tStart},
                                          {"seeds", seedsJson}});

    if (rep == 0) {
      if (auto ok = writeTiltCsv(ctx.outDir / "tilt.csv", seeds.size(), csvRows); !ok)
        return std::unexpected("tilting_box: " + ok.error());
      result.files.push_back("tilt.csv");
      // The box camera at the slip, annotated.
      auto renderer = render::SceneRenderer::create();
      if (!renderer) return std::unexpected("tilting_box: renderer: " + renderer.error());
      render::Camera cam = cameraAt(world.time());
      cam.width = 960;
      cam.height = 720;
      render::RenderStyle style;
      style.background = {0.96, 0.96, 0.94, 1.0};
      style.wallOpacity = 0.35;
      style.planeExtent = 0.6 * boxL;
      auto img = renderer->render(world.view(), cam, style);
      if (!img) return std::unexpected("tilting_box: renderer: " + img.error());
      {
        media::Overlay ov(*img);
        const auto b = static_cast<std::size_t>(seeds[static_cast<std::size_t>(slipped)]);
        const Vec3 xs = world.view().bodies.position[b];
        const auto px = cam.project(xs).pixel;
        ov.circle({px.x(), px.y()}, 28.0, {0, 0, 0, 0}, {0.9, 0.1, 0.1, 1.0}, 3.0);
        media::TextStyle textStyle;
        textStyle.size = 20.0;
        std::vector<std::string> lines{
            fmt::format("seed {} slipped ({}) after {:.2f} mm", slipped, mode, disp * 1e3),
            fmt::format("inclinometer: theta = {:.1f} deg, mu = tan(theta) = {:.3f}", thetaSlipRead,
                        std::tan(thetaSlipRead * cDeg)),
            fmt::format("truth: friction limit at {:.2f} deg (mu_s = {:.3f})", truthAngle, mu)};
        ov.textBox({12.0, 12.0}, lines, textStyle);
      }
      if (auto ok = media::writePng(ctx.outDir / "tilting_box_slip.png", *img); !ok)
        return std::unexpected("tilting_box: png: " + ok.error());
      result.files.push_back("tilting_box_slip.png");
      film.finish(world.view(), fmt::format("theta = {:.1f} deg, mu = {:.3f}", thetaSlipRead, std::tan(thetaSlipRead * cDeg)),
                  result.files);
    }
  }

  auto& x = result.extra;
  x["theta_deg"] = {{"instrument", {{"values", thetaInst.values}, {"mean", thetaInst.mean()}, {"sd", thetaInst.sd()}}},
                    {"truth", {{"values", thetaTruth.values}, {"mean", thetaTruth.mean()}, {"sd", thetaTruth.sd()}}}};
  x["video_frames"] = film.framesWritten();
  x["time_step_s"] = *dt;
  x["bed"] = bedKind;
  x["seed"] = {{"kind", seed->kind}, {"check_body", p.text("tilt.check_body")}, {"length_m", seed->length},
               {"spheres", seed->variants.front().radii.size()}};
  x["camera"] = {{"fps", fps}, {"pixel_size_m", pixel}};
  x["materials"] = {{seed->material, materialJson(seedMat)}, {"soil", materialJson(soilMat)}};
  x["interactions"] = {{seed->material + "-soil", interactionJson(seedSoil)}};
  x["preset_values"] = {{"tilt.rate_deg_s", rateDeg}, {"tilt.start_deg", startDeg}, {"tilt.box_length_m", boxL},
                        {"tilt.box_width_m", boxW}};
  x["detection_theory"] = tiltDetectionTheory(*ts, mu);
  return result;
}

}  // namespace dem::rigs
