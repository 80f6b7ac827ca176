// Ramp45 (rigs.md section 3). Geometry: the floor is z = h (h = 0 for the plane bed, the bed's
// surface height for the frozen bed), the incline is the plane through the foot (0, 0, h) with
// upward normal n = (sin a, 0, cos a): it rises towards -x, and the seed rolls towards +x. The
// seed starts at rest with its lowest point on the incline, ramp.length_m up the slope from the
// foot. Both surfaces have the soil material (the incline is a rigid soil-faced plane for every
// bed; with run.bed = frozen the floor is a frozen layer of settled soil particles over
// [0, ramp.floor_length_m] x [-w/2, w/2] on the plane z = 0). A live bed is refused.
//
// Instrument: RestDetector (speed of the centroid below ramp.rest_speed_m_s for ramp.rest_hold_s)
// + Ruler (ramp.ruler_resolution_m) reading the horizontal distance from the foot (x = 0) to the
// centroid, or to the seed's nearest edge (ramp.reference = nearest_edge). Truth: the exact
// value of the same distance at that moment. The release pose, the tracker (path, fits, rest
// detector), the ruler and the result entries are in rigs/ramp_instrument.hpp (defined at the
// end of this file), shared with the LIGGGHTS backend (liggghts/src/ramp_45.cpp).
// Kinematics truth (extra): the acceleration along the slope fitted (least squares, speed vs
// time) while the seed touches only the incline, and the deceleration fitted on the floor while
// it touches only the floor and rolls without slip (sphere: |v_x - w_y R| < 1 % of |v|; other
// seeds: from 20 ms after leaving the incline), so that the impact at the foot is excluded.
// Closed forms for a sphere with type-A rolling torque mu_r F_n R (no slip, I = 2/5 m R^2):
// incline a = 5/7 g (sin a - mu_r cos a); floor deceleration 5/7 g mu_r.
#include "rigs/ramp_45.hpp"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <random>

#include <fmt/format.h>

#include "dem/world.hpp"
#include "rig_film.hpp"
#include "rigs/instruments.hpp"
#include "rigs/ramp_instrument.hpp"
#include "rigs/rig_common.hpp"

namespace dem::rigs {

namespace {

constexpr double cGravity = 9.81;  // WorldSettings default gravity magnitude (m/s^2)

/// Least-squares slope of y against x; nullopt for fewer than 3 points or no spread in x.
std::optional<double> fitSlope(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() < 3) return std::nullopt;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(x.size());
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my);
  if (!(sxx > 0)) return std::nullopt;
  return sxy / sxx;
}

/// The orientation of the seed: its long axis (template axis of largest extent) along world y
/// (across the slope), turned by `spin` about it; or uniformly random on SO(3).
Quat seedOrientation(const ClumpTemplate& t, bool acrossSlope, bool randomSpin, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (!acrossSlope) {
    // Shoemake's uniform rotation.
    double u1 = u(rng), u2 = u(rng), u3 = u(rng);
    double a = std::sqrt(1 - u1), b = std::sqrt(u1);
    return Quat(b * std::cos(2 * std::numbers::pi * u3), a * std::sin(2 * std::numbers::pi * u2),
                a * std::cos(2 * std::numbers::pi * u2), b * std::sin(2 * std::numbers::pi * u3))
        .normalized();
  }
  Vec3 extent = Vec3::Zero();
  for (std::size_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) extent[k] = std::max(extent[k], std::abs(t.centres[i][k]) + t.radii[i]);
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (extent[k] > extent[axis] + 1e-12) axis = k;
  Vec3 from = Vec3::Unit(axis);
  Quat align = Quat::FromTwoVectors(from, Vec3::UnitY());
  double spin = randomSpin ? 2 * std::numbers::pi * u(rng) : 0.0;
  return (Eigen::AngleAxisd(spin, Vec3::UnitY()) * align).normalized();
}

}  // namespace

ParamSchema Ramp45::schema() const {
  ParamSchema s = rigBaseSchema();
  s.real("ramp.angle_deg", 45.0, 1.0, 89.0, "deg", "incline angle");
  s.real("ramp.length_m", 0.1, 0.0, 2.0, "m", "release point: distance up the slope from the foot", true);
  s.real("ramp.floor_length_m", 0.0, 0.0, 5.0, "m",
         "frozen bed: length of the floor's particle layer from the foot (0 = the preset's: quick 0.12, paper 0.3)");
  s.real("ramp.bed_width_m", 0.0, 0.0, 1.0, "m", "frozen bed: width of the floor's layer (0 = the preset's: quick 0.03, paper 0.08)");
  s.integer("ramp.bed_layers", 1, 1, 5, "frozen bed: layers of settled soil particles");
  s.choice("ramp.reference", "centroid", {"centroid", "nearest_edge"},
           "what the ruler reads: the seed's centroid or its edge nearest to the foot");
  s.choice("ramp.long_axis", "across", {"across", "random"},
           "seed orientation: long axis across the slope (random turn about it) or uniformly random");
  s.real("ramp.rest_speed_m_s", 1e-3, 0.0, 1.0, "m/s", "rest detector: speed threshold", true);
  s.real("ramp.rest_hold_s", 0.2, 0.0, 10.0, "s", "rest detector: time the speed must stay below the threshold");
  s.real("ramp.ruler_resolution_m", 0.5e-3, 1e-6, 0.01, "m", "ruler resolution", true);
  s.real("ramp.max_time_s", 0.0, 0.0, 600.0, "s", "time limit of one replicate (0 = the preset's: quick 10, paper 30)");
  s.real("ramp.path_sample_s", 1e-3, 1e-6, 1.0, "s", "sampling interval of the path CSV and the kinematic fits", true);
  s.setDefault("video.fps", 30.0);
  s.setDefault("video.slowmo", 2.0);
  return s;
}

std::expected<void, std::string> Ramp45::check(const ParamSet& p, const std::filesystem::path& dataDir) const {
  return checkSeedOnSoil(p, dataDir,
                         "ramp_45: run.bed = live is not supported (a live soil bed under a rolling seed needs a settled, "
                         "bonded layer on a 45 degree slope, which the rig does not build); use plane or frozen");
}

std::expected<RigResult, std::string> Ramp45::run(RunContext& ctx) {
  const auto& p = ctx.params;
  if (auto ok = check(p, ctx.dataDir); !ok) return std::unexpected(ok.error());
  const std::string preset = p.text("run.preset");
  const bool paper = preset == "paper";
  const std::string bedKind = p.text("run.bed");
  const RampSettings rs = rampSettings(p);
  const double angle = rs.angle;
  const double length = rs.length;
  const double floorLength = rs.floorLength;
  const double bedWidth = rs.bedWidth;
  const double tMax = rs.maxTime;
  const bool edge = rs.nearestEdge;
  const int reps = static_cast<int>(p.integer("run.reps"));
  const auto baseSeed = static_cast<std::uint64_t>(p.integer("run.random_seed"));

  auto seed = seedModel(p, ctx.dataDir);
  if (!seed) return std::unexpected(seed.error());
  auto db = loadMaterials(p, {seed->material, "soil"}, {});
  if (!db) return std::unexpected(db.error());
  const Material seedMat = *db->material(seed->material);
  const Material soilMat = *db->material("soil");
  const InteractionParams seedSoil = *db->interaction(seed->material, "soil");
  const InteractionParams soilSoil = *db->interaction("soil", "soil");
  WorldSettings ws = worldSettings(p);
  const bool isSphere = seed->kind == "sphere";

  std::optional<SoilBed> bed;
  if (bedKind == "frozen") {
    ctx.progress->note(fmt::format("ramp_45: settling a frozen floor layer {:.0f} x {:.0f} mm ({} layer(s))",
                                   floorLength * 1e3, bedWidth * 1e3, p.integer("ramp.bed_layers")));
    auto b = prepareFrozenBed(Vec3(0, -0.5 * bedWidth, 0), Vec3(floorLength, 0.5 * bedWidth, 0), soilMat, soilSoil,
                              static_cast<int>(p.integer("ramp.bed_layers")), baseSeed, ws.threads);
    if (!b) return std::unexpected("ramp_45 frozen bed: " + b.error());
    bed = std::move(*b);
  }
  const double h = bed ? bed->surfaceZ : 0.0;
  double minR = seed->minRadius;
  if (bed)
    for (double r : bed->radii) minR = std::min(minR, r);
  auto dt = chooseTimeStep(p, {seedMat, soilMat}, minR, 0.4);
  if (!dt) return std::unexpected(dt.error());
  ws.timeStep = *dt;
  if (paper)
    ctx.progress->note(fmt::format("ramp_45 (paper): {} replicate(s) of up to {:.0f} s simulated at dt = {:.3g} s "
                                   "({} steps each at most); expect about a minute per replicate",
                                   reps, tMax, *dt, static_cast<long long>(tMax / *dt)));

  const Vec3 n = rs.normal();  // incline normal (up)
  const Vec3 down = rs.down();  // down the slope

  RigResult result;
  result.quantity = edge ? "rolling_distance_nearest_edge" : "rolling_distance";
  result.unit = "mm";
  result.preset = preset;
  RigFilm film(ctx, "ramp_45");
  nlohmann::json repsJson = nlohmann::json::array();
  std::vector<RampPathSample> firstPath;

  for (int rep = 0; rep < reps; ++rep) {
    World world(ws);
    if (auto ok = world.setTimeStep(*dt); !ok) return std::unexpected("engine.time_step_s: " + ok.error());
    auto ids = registerMaterials(world, *db, {seed->material, "soil"});
    const MaterialId soilId = ids.at("soil"), seedId = ids.at(seed->material);
    // Walls: the floor plane (z = 0) and the incline through the foot (0, 0, h).
    addBedPlane(world, soilId, "floor");  // seen edge-on by the side camera; the slabs below show it
    WallDef incline;
    incline.shape = std::make_shared<btStaticPlaneShape>(btVector3(n.x(), n.y(), n.z()), h * n.z());
    incline.material = soilId;
    incline.name = "incline";
    incline.visible = false;
    const WallIndex inclineWall = world.addWall(std::move(incline));
    if (bed) addFrozenBed(world, *bed, soilId);
    // Thin visible slabs 1 mm under the surfaces, for the side camera (it sees the planes edge-on).
    // The seed never reaches them (its overlap with the planes is micrometres).
    {
      const double half = 0.5 * (length + 0.01);
      WallDef slab;
      slab.shape = std::make_shared<btBoxShape>(btVector3(half, 0.02, 0.001));
      slab.material = soilId;
      slab.name = "incline_face";
      slab.pose.linear().col(0) = down;
      slab.pose.linear().col(1) = Vec3::UnitY();
      slab.pose.linear().col(2) = n;
      slab.pose.translation() = Vec3(0, 0, h) - half * down - 0.002 * n;
      world.addWall(std::move(slab));
      WallDef floorSlab;
      floorSlab.shape = std::make_shared<btBoxShape>(btVector3(0.5, 0.02, 0.001));
      floorSlab.material = soilId;
      floorSlab.name = "floor_face";
      floorSlab.pose.translation() = Vec3(0.5, 0, (bed ? 0.0 : h) - 0.002);
      world.addWall(std::move(floorSlab));
    }

    const RampSeedPose sp = rampSeedPose(p, *seed, rs, rep, h);
    const ClumpTemplate& tpl = *sp.tpl;
    const Pose& pose = sp.pose;
    const BodyIndex body = isSphere ? world.addSphere(pose.translation(), tpl.radii[0], seedId)
                                    : world.addClump(tpl, seedId, pose);
    const auto bi = static_cast<std::size_t>(body);
    const double radius = tpl.radii[0];

    RampTracker tracker(p, rs, isSphere, radius);
    if (rep == 0) {
      const double x0 = -length * std::cos(angle) - 0.02, x1 = std::max(0.1, 0.5 * length);
      const double viewH = (x1 - x0) * static_cast<double>(p.integer("video.height")) /
                           static_cast<double>(p.integer("video.width"));
      film.begin(world.view(), Vec3(0.5 * (x0 + x1), 0.0, h + 0.45 * viewH), viewH);
    }
    ctx.progress->start(fmt::format("ramp_45 rep {}/{}", rep + 1, reps), tMax);
    while (world.time() < tMax) {
      if (ctx.stopRequested()) throw Interrupted{};
      if (auto ok = world.step(); !ok) return std::unexpected("engine: " + ok.error().message);
      auto v = world.view();
      const Vec3 x = v.bodies.position[bi], vel = v.bodies.velocity[bi], w = v.bodies.angularVelocity[bi];
      const Vec3 fIncline = -world.wallLoad(inclineWall).force;  // force of the incline on the seed
      const bool onIncline = fIncline.norm() > 0.0;
      const bool onFloor = (world.bodyForce(body) - fIncline).norm() > 1e-12 * v.bodies.mass[bi];
      const bool atRest = tracker.update(world.time(), x, vel, w, onIncline, onFloor);
      if (rep == 0) film.frame(v, fmt::format("t = {:.3f} s", world.time()));
      ctx.progress->update(world.time(), world.stepCount());
      if (atRest) break;
    }
    ctx.progress->finish();
    if (!tracker.atRest())
      return std::unexpected(fmt::format(
          "ramp_45 replicate {}: the seed did not come to rest within {} s (speed limit {} m/s held {} s); raise "
          "ramp.max_time_s",
          rep + 1, tMax, p.real("ramp.rest_speed_m_s"), p.real("ramp.rest_hold_s")));
    auto v = world.view();
    std::vector<Vec3> centres;
    std::vector<double> radii;
    for (std::size_t s = 0; s < v.spheres.size(); ++s)
      if (v.spheres.body[s] == body) {
        centres.push_back(v.spheres.position[s]);
        radii.push_back(v.spheres.radius[s]);
      }
    const RampReplicate r = tracker.finish(rampTrueDistance(v.bodies.position[bi], centres, radii, edge));
    result.instrument.values.push_back(r.sInstrument * 1e3);
    result.truth.values.push_back(r.sTruth * 1e3);
    repsJson.push_back(rampReplicateJson(r, rep, baseSeed + static_cast<std::uint64_t>(rep)));
    if (rep == 0) {
      firstPath = r.path;
      // Frame the final photograph from the top of the incline to the rest position.
      const double x0 = -length * std::cos(angle) - 0.02;
      const double x1 = std::max(std::max(0.1, 0.5 * length), v.bodies.position[bi].x() + 0.03);
      const double width = static_cast<double>(p.integer("video.width")), height = static_cast<double>(p.integer("video.height"));
      const double viewH = std::max((x1 - x0) * height / width, 1.2 * (h + length * std::sin(angle) + 0.02));
      film.camera() = render::Camera::frontView(Vec3(0.5 * (x0 + x1), 0.0, h + 0.45 * viewH), height / viewH,
                                                static_cast<int>(width) & ~1, static_cast<int>(height) & ~1);
      film.finish(v, fmt::format("S = {:.1f} mm (ruler), {:.2f} mm (truth)", r.sInstrument * 1e3, r.sTruth * 1e3),
                  result.files);
    }
  }

  if (auto ok = writeRampPath(ctx.outDir / "ramp_path.csv", firstPath); !ok) return std::unexpected(ok.error());
  result.files.push_back("ramp_path.csv");

  result.extra["replicates"] = repsJson;
  addRampRunExtra(result.extra, p, rs, RampRunInfo{*dt, h, &*seed, seedMat, soilMat, seedSoil, soilSoil});
  if (bed) result.extra["frozen_bed"] = {{"particles", bed->bodies}, {"spheres", bed->radii.size()},
                                         {"surface_z_m", bed->surfaceZ}, {"settle_time_s", bed->settleTime}};
  result.extra["video_frames"] = film.framesWritten();
  return result;
}

// ------------------------------------------------------------------------------ the instrument

RampSettings rampSettings(const ParamSet& p) {
  const bool paper = p.text("run.preset") == "paper";
  RampSettings s;
  s.angle = p.real("ramp.angle_deg") * std::numbers::pi / 180.0;
  s.length = p.real("ramp.length_m");
  s.floorLength = p.real("ramp.floor_length_m") > 0 ? p.real("ramp.floor_length_m") : (paper ? 0.3 : 0.12);
  s.bedWidth = p.real("ramp.bed_width_m") > 0 ? p.real("ramp.bed_width_m") : (paper ? 0.08 : 0.03);
  s.maxTime = p.real("ramp.max_time_s") > 0 ? p.real("ramp.max_time_s") : (paper ? 30.0 : 10.0);
  s.sampleInterval = p.real("ramp.path_sample_s");
  s.nearestEdge = p.text("ramp.reference") == "nearest_edge";
  s.acrossSlope = p.text("ramp.long_axis") == "across";
  s.randomSpin = p.text("seed.orientation") == "random";
  return s;
}

RampSeedPose rampSeedPose(const ParamSet& p, const SeedModel& seed, const RampSettings& s, int rep, double floorHeight) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(p.integer("run.random_seed")) + static_cast<std::uint64_t>(rep));
  std::uniform_int_distribution<std::size_t> pick(0, seed.variants.size() - 1);
  RampSeedPose out;
  out.tpl = &seed.variants[seed.variants.size() == 1 ? 0 : pick(rng)];
  const ClumpTemplate& tpl = *out.tpl;
  const Quat q = seedOrientation(tpl, s.acrossSlope, s.randomSpin, rng);
  // Lowest point along n touches the incline at the release point P (a 1 um gap).
  const Vec3 n = s.normal();
  const Vec3 release = Vec3(0, 0, floorHeight) - s.length * s.down();
  double lift = 0.0;
  for (std::size_t i = 0; i < tpl.size(); ++i) lift = std::max(lift, tpl.radii[i] - n.dot(q * tpl.centres[i]));
  out.pose = Pose::Identity();
  out.pose.linear() = q.toRotationMatrix();
  out.pose.translation() = release + (lift + 1e-6) * n;
  return out;
}

RampTracker::RampTracker(const ParamSet& p, const RampSettings& s, bool isSphere, double sphereRadius)
    : mS(s),
      mSphere(isSphere),
      mRadius(sphereRadius),
      mRestSpeed(p.real("ramp.rest_speed_m_s")),
      mRest(p.real("ramp.rest_speed_m_s"), p.real("ramp.rest_hold_s")),
      mRuler{p.real("ramp.ruler_resolution_m")} {}

bool RampTracker::update(double t, const Vec3& x, const Vec3& vel, const Vec3& w, bool onIncline, bool onFloor) {
  if (onIncline) mLastIncline = t;
  if (onFloor && !mTouchedFloor) {
    mTouchedFloor = true;
    mR.footSpeed = vel.norm();
  }
  const double speed = vel.norm();
  if (t >= mNextSample) {
    mNextSample += mS.sampleInterval;
    mR.path.push_back({t, x.x(), x.z(), vel.x(), vel.z(), speed, w.y(), onIncline, onFloor});
    // Incline phase: only the incline touches, after the first 10 ms of release.
    if (onIncline && !onFloor && !mTouchedFloor && t > 0.01) {
      mTi.push_back(t);
      mSi.push_back(vel.dot(mS.down()));
    }
    // Floor phase: only the floor touches, rolling without slip (sphere) / 20 ms after the foot.
    const bool steady = mSphere ? std::abs(vel.x() - w.y() * mRadius) < 0.01 * speed && std::abs(vel.z()) < 0.01 * speed
                                : t - mLastIncline > 0.02;
    if (onFloor && !onIncline && mTouchedFloor && steady && speed > 20.0 * mRestSpeed) {
      mTf.push_back(t);
      mSf.push_back(vel.x());
    }
  }
  return mRest.update(t, speed);
}

RampReplicate RampTracker::finish(double trueDistance) {
  RampReplicate r = mR;
  r.sTruth = trueDistance;
  r.sInstrument = mRuler.read(trueDistance);
  r.restTime = mRest.restTime();
  r.inclineAccel = fitSlope(mTi, mSi);
  if (auto sl = fitSlope(mTf, mSf)) r.floorDecel = -*sl;
  r.inclinePoints = static_cast<int>(mTi.size());
  r.floorPoints = static_cast<int>(mTf.size());
  return r;
}

double rampTrueDistance(const Vec3& com, const std::vector<Vec3>& centres, const std::vector<double>& radii,
                        bool nearestEdge) {
  if (!nearestEdge) return com.x();
  double value = 1e300;
  for (std::size_t s = 0; s < centres.size(); ++s) value = std::min(value, centres[s].x() - radii[s]);
  return value;
}

nlohmann::json rampReplicateJson(const RampReplicate& r, int rep, std::uint64_t randomSeed) {
  nlohmann::json j = {{"replicate", rep + 1},
                      {"random_seed", randomSeed},
                      {"S_instrument_mm", r.sInstrument * 1e3},
                      {"S_truth_mm", r.sTruth * 1e3},
                      {"rest_time_s", r.restTime},
                      {"speed_at_foot_m_s", r.footSpeed},
                      {"incline_fit_points", r.inclinePoints},
                      {"floor_fit_points", r.floorPoints}};
  j["incline_acceleration_m_s2"] = r.inclineAccel ? nlohmann::json(*r.inclineAccel) : nlohmann::json(nullptr);
  j["floor_deceleration_m_s2"] = r.floorDecel ? nlohmann::json(*r.floorDecel) : nlohmann::json(nullptr);
  return j;
}

std::expected<void, std::string> writeRampPath(const std::filesystem::path& path, const std::vector<RampPathSample>& s) {
  std::ofstream csv(path);
  csv << "t_s,x_m,z_m,vx_m_s,vz_m_s,speed_m_s,omega_y_rad_s,on_incline,on_floor\n";
  for (const auto& e : s)
    csv << fmt::format("{:.6f},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{},{}\n", e.t, e.x, e.z, e.vx, e.vz, e.speed,
                       e.omegaY, e.incline ? 1 : 0, e.floor ? 1 : 0);
  if (!csv) return std::unexpected(fmt::format("cannot write '{}'", path.string()));
  return {};
}

void addRampRunExtra(nlohmann::json& x, const ParamSet& p, const RampSettings& s, const RampRunInfo& info) {
  const SeedModel& seed = *info.seed;
  const Material& sm = info.seedMaterial;
  const Material& so = info.soilMaterial;
  x["time_step_s"] = info.timeStep;
  x["seed_kind"] = seed.kind;
  x["foot_x_m"] = 0.0;
  x["floor_height_m"] = info.floorHeight;
  x["materials"] = {
      {seed.material, {{"density_kg_m3", sm.density}, {"shear_modulus_Pa", sm.shearModulus}, {"poisson", sm.poisson}}},
      {"soil", {{"density_kg_m3", so.density}, {"shear_modulus_Pa", so.shearModulus}, {"poisson", so.poisson}}}};
  auto interJson = [](const InteractionParams& ip) {
    return nlohmann::json{{"restitution", ip.restitution}, {"static_friction", ip.staticFriction},
                          {"rolling_friction", ip.rollingFriction}, {"jkr_surface_energy_J_m2", ip.surfaceEnergy}};
  };
  x["interactions"] = {{seed.material + "-soil", interJson(info.seedSoil)}, {"soil-soil", interJson(info.soilSoil)}};
  x["rolling_model"] = p.text("engine.rolling_model");
  if (seed.kind == "sphere") {
    // Closed forms for the check sphere (type-A rolling, no slip).
    const double muR = info.seedSoil.rollingFriction;
    const double aIncline = 5.0 / 7.0 * cGravity * (std::sin(s.angle) - muR * std::cos(s.angle));
    const double aFloor = 5.0 / 7.0 * cGravity * muR;
    x["closed_form"] = {{"incline_acceleration_m_s2", aIncline}, {"floor_deceleration_m_s2", aFloor},
                        {"note", "sphere, type-A rolling torque mu_r F_n R, rolling without slip"}};
  }
  x["preset_values"] = {{"ramp.floor_length_m", s.floorLength}, {"ramp.bed_width_m", s.bedWidth},
                        {"ramp.max_time_s", s.maxTime}};
}

}  // namespace dem::rigs
