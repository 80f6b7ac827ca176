// DirectShearBox (rigs.md section 4).
//
// Geometry (z up, sample axis = z, shear along +x): the lower ring is an open triangle-mesh tube
// z in [0, H/2] over a base plane z = 0 (the ring's bottom, moving with it); the upper ring is a
// fixed open tube z in [H/2, top] (taller than the sample so that the loose fill fits before
// consolidation); the top platen is a downward-facing plane under servo control along z. The
// tubes are polygons of cRingSegments flats whose inscribed radius is the sample radius.
// Containers of btCylinderShapeZ with inside = true cannot be used: their end caps would cut the
// sample at the shear plane.
//
// Protocol per normal load and replicate:
//   1. insert soil particles (the six soil shapes, sizes 2.4-3.0 mm, normal distribution of
//      volume) to the sample's mass = shear.solid_fraction x soil density x ring volume
//      (pi R^2 H), loosely in a cylinder of the ring's radius; settle under gravity;
//   2. bonds (shear.bonds, the soil-soil bond of the interaction set) form at
//      shear.bond_stage; the platen is put on the sample and servo-controlled to the normal force
//      sigma A (World::setWallServo, gain = 1 / (k tau) with k = E A / H; an integral term on the
//      servo target removes the proportional servo's steady lag);
//   3. consolidate until the platen stress is within 2 % of the target and the platen still;
//      then (shear.normal_load = dead_weight, the default) the ZJ's lever and weights take over:
//      the platen becomes a free rigid body of shear.platen_mass_kg moving along z under the
//      constant force sigma A and the particle force (engine ServoMode::DeadWeight), and the
//      sample rests under it for shear.dead_weight_rest_s. A displacement servo lags a soft
//      dilating sample (error = dilation speed / gain: 15-30 % on the 2.73 MPa Table 6 soil at
//      0.1 m/s); a dead weight applies sigma A exactly, whatever the platen's speed, and the
//      platen's load cell departs from it only by the platen's inertia (m z'').
//      shear.normal_load = servo keeps the servo through the shear stage;
//   4. the lower ring and its base move at shear.speed_m_s (reached smoothly over
//      shear.start_ramp_m) up to shear.displacement_m.
// Normal stress check: the platen's load cell box-averaged over each load cell interval;
// extra.servo_max_error = max |sigma / target - 1| after shear.normal_stress_settle_m.
// Instrument: a LoadCell on the horizontal force holding the upper box, i.e. the upper ring plus
// the loading cap that sits in it (sampled every shear.load_cell_interval_m of displacement,
// first-order filter), divided by the nominal area pi R^2 (as the ZJ's proving-ring reading is);
// the peak = the maximum shear strength.
// Truth: the same exact force (upper ring + platen, x), box-averaged over the same sampling
// intervals, over the same area; its peak.
// Quick preset: a 30 mm x 12 mm sample (about 500 particles, D/d = 11) at 0.02 m/s; paper: the
// ZJ sample 61.8 mm x 20 mm (about 3500 particles) at 0.01 m/s. The lab's ZJ speed is
// 0.8 mm/min; the speed effect is checked by the test (halving the speed).
#include "rigs/direct_shear_box.hpp"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>

#include <boost/math/distributions/students_t.hpp>
#include <fmt/format.h>

#include "dem/world.hpp"
#include "media/plot.hpp"
#include "particles/packing.hpp"
#include "particles/soil_shapes.hpp"
#include "rig_film.hpp"
#include "rigs/instruments.hpp"
#include "rigs/resume.hpp"
#include "rigs/rig_common.hpp"

namespace dem::rigs {

namespace {

constexpr int cRingSegments = 48;  ///< flat faces of each ring (makeTubeMesh)

struct CurvePoint {
  double displacement, tauInstrument, tauTruth, sigma, platenZ;  // m, Pa, Pa, Pa, m
};

struct ShearRun {
  double load = 0.0;  // target normal stress (Pa)
  int replicate = 0;
  std::vector<CurvePoint> curve;
  double peakInstrument = 0.0, peakTruth = 0.0, peakDisplacement = 0.0;
  double sigmaMean = 0.0, sigmaRmsDeviation = 0.0, sigmaMaxDeviation = 0.0;  // over the shear phase (Pa)
  double sigmaMaxSettledDeviation = 0.0;  // max |sampled sigma - load| after shear.normal_stress_settle_m (Pa)
  std::size_t particles = 0;
  double sampleMass = 0.0, settleTime = 0.0, consolidationTime = 0.0, sampleHeight = 0.0;
  double wallSeconds = 0.0;
  long long steps = 0;
  std::size_t escaped = 0;  // particles outside the rings at the end
};

/// A finished ShearRun as the record the resume folder keeps (rigs/resume.hpp). JSON numbers
/// keep every bit of a double, so a resumed run reports what an uninterrupted one would.
nlohmann::json shearRunJson(const ShearRun& r) {
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& c : r.curve) curve.push_back({c.displacement, c.tauInstrument, c.tauTruth, c.sigma, c.platenZ});
  return {{"load", r.load}, {"replicate", r.replicate}, {"curve", curve}, {"peak_instrument", r.peakInstrument},
          {"peak_truth", r.peakTruth}, {"peak_displacement", r.peakDisplacement}, {"sigma_mean", r.sigmaMean},
          {"sigma_rms_deviation", r.sigmaRmsDeviation}, {"sigma_max_deviation", r.sigmaMaxDeviation},
          {"sigma_max_settled_deviation", r.sigmaMaxSettledDeviation}, {"particles", r.particles},
          {"sample_mass", r.sampleMass}, {"settle_time", r.settleTime}, {"consolidation_time", r.consolidationTime},
          {"sample_height", r.sampleHeight}, {"wall_seconds", r.wallSeconds}, {"steps", r.steps}, {"escaped", r.escaped}};
}

/// The ShearRun of a kept record, or nothing if the record is not one (written by hand, cut).
std::optional<ShearRun> shearRunFromJson(const nlohmann::json& j) {
  try {
    ShearRun r;
    r.load = j.at("load").get<double>();
    r.replicate = j.at("replicate").get<int>();
    for (const auto& c : j.at("curve")) r.curve.push_back({c.at(0), c.at(1), c.at(2), c.at(3), c.at(4)});
    r.peakInstrument = j.at("peak_instrument").get<double>();
    r.peakTruth = j.at("peak_truth").get<double>();
    r.peakDisplacement = j.at("peak_displacement").get<double>();
    r.sigmaMean = j.at("sigma_mean").get<double>();
    r.sigmaRmsDeviation = j.at("sigma_rms_deviation").get<double>();
    r.sigmaMaxDeviation = j.at("sigma_max_deviation").get<double>();
    r.sigmaMaxSettledDeviation = j.at("sigma_max_settled_deviation").get<double>();
    r.particles = j.at("particles").get<std::size_t>();
    r.sampleMass = j.at("sample_mass").get<double>();
    r.settleTime = j.at("settle_time").get<double>();
    r.consolidationTime = j.at("consolidation_time").get<double>();
    r.sampleHeight = j.at("sample_height").get<double>();
    r.wallSeconds = j.at("wall_seconds").get<double>();
    r.steps = j.at("steps").get<long long>();
    r.escaped = j.at("escaped").get<std::size_t>();
    return r;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

struct ShearSetup {
  double radius, height, speed, displacement, solidFraction, tauServo, servoMaxSpeed;
  double sampleInterval, cellTau, settleMax, consolidateMax;
  double platenMass, sigmaSettle, startRamp, deadWeightRest;  // kg, m, m, s
  bool bonds, bondsAfterSettle, deadWeight;
  std::uint64_t seed;
};

}  // namespace

std::expected<MohrCoulombFit, std::string> fitMohrCoulomb(const std::vector<double>& s, const std::vector<double>& tau) {
  if (s.size() != tau.size()) return std::unexpected("fitMohrCoulomb: normal stress and strength lists differ in length");
  if (s.size() < 2) return std::unexpected("fitMohrCoulomb: at least 2 points are needed");
  const double n = static_cast<double>(s.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < s.size(); ++i) mx += s[i], my += tau[i];
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    sxx += (s[i] - mx) * (s[i] - mx);
    sxy += (s[i] - mx) * (tau[i] - my);
    syy += (tau[i] - my) * (tau[i] - my);
  }
  if (!(sxx > 0)) return std::unexpected("fitMohrCoulomb: all points have the same normal stress");
  MohrCoulombFit f;
  f.points = static_cast<int>(s.size());
  f.slope = sxy / sxx;
  f.cohesion = my - f.slope * mx;
  f.frictionAngleDeg = std::atan(f.slope) * 180.0 / std::numbers::pi;
  double sse = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double e = tau[i] - (f.cohesion + f.slope * s[i]);
    sse += e * e;
  }
  f.r2 = syy > 0 ? 1.0 - sse / syy : 1.0;
  if (s.size() >= 3) {
    const double dof = n - 2.0;
    const double s2 = sse / dof;
    const double seSlope = std::sqrt(s2 / sxx);
    const double seIntercept = std::sqrt(s2 * (1.0 / n + mx * mx / sxx));
    const double t = boost::math::quantile(boost::math::complement(boost::math::students_t(dof), 0.025));
    f.slopeHalfWidth = t * seSlope;
    f.cohesionHalfWidth = t * seIntercept;
  }
  return f;
}

ParamSchema DirectShearBox::schema() const {
  ParamSchema s = rigBaseSchema();
  s.real("shear.diameter_m", 0.0, 0.0, 0.5, "m", "sample (ring) diameter (0 = the preset's: quick 0.03, paper 0.0618)");
  s.real("shear.height_m", 0.0, 0.0, 0.2, "m", "sample height (0 = the preset's: quick 0.012, paper 0.02)");
  s.realList("shear.normal_loads_kPa", {50.0, 100.0, 150.0, 200.0}, 0.1, 1e5, "kPa", "normal loads");
  s.real("shear.report_load_kPa", 100.0, 0.1, 1e5, "kPa",
         "normal load whose maximum shear strength is the run's quantity (must be one of shear.normal_loads_kPa)");
  s.real("shear.speed_m_s", 0.0, 0.0, 10.0, "m/s",
         "lower ring speed (0 = the preset's: quick 0.02, paper 0.01; the lab's ZJ: 1.33e-5 = 0.8 mm/min)");
  s.real("shear.displacement_m", 0.006, 0.0, 0.1, "m", "shear displacement at the end of the test", true);
  s.real("shear.solid_fraction", 0.58, 0.05, 0.74, "1",
         "sample mass = this x soil density x ring volume (pi R^2 H)", true);
  s.boolean("shear.bonds", true, "form the soil-soil bonds of the interaction set");
  s.choice("shear.bond_stage", "after_consolidation", {"after_settle", "after_consolidation"},
           "when the bonds form: after gravity settling, or after consolidation under the normal load");
  s.choice("shear.normal_load", "dead_weight", {"dead_weight", "servo"},
           "how the normal load is held while shearing: dead_weight = a free platen of shear.platen_mass_kg under a "
           "constant force sigma A (the ZJ's lever and weights); servo = the displacement servo of consolidation "
           "(gain 1 / (k tau) and an integral term)");
  s.real("shear.platen_mass_kg", 0.0, 0.0, 100.0, "kg",
         "inertia of the dead-weight platen (0 = a steel disk of the sample's diameter, 10 mm thick)");
  s.real("shear.dead_weight_rest_s", 0.03, 0.0, 10.0, "s",
         "dead_weight: rest under the dead weight after the servo consolidation, before shearing");
  s.real("shear.start_ramp_m", 0.1e-3, 0.0, 0.1, "m",
         "the lower ring reaches shear.speed_m_s smoothly over this displacement (0 = a sudden start)");
  s.real("shear.normal_stress_settle_m", 0.3e-3, 0.0, 0.1, "m",
         "shear displacement after which the normal stress is checked against its load (servo_max_error)", true);
  s.real("shear.servo_time_constant_s", 0.002, 0.0, 1.0, "s",
         "consolidation servo response time: gain = 1 / (k tau), k = E_soil A / H", true);
  s.real("shear.servo_max_speed_m_s", 0.1, 0.0, 10.0, "m/s", "platen speed limit", true);
  s.real("shear.load_cell_interval_m", 0.05e-3, 0.0, 0.01, "m", "load cell sampling interval in shear displacement", true);
  s.real("shear.load_cell_time_constant_s", 0.0, 0.0, 10.0, "s",
         "load cell filter time constant (0 = one sampling interval)");
  s.real("shear.settle_max_s", 0.4, 0.0, 10.0, "s", "longest gravity settling", true);
  s.real("shear.consolidation_max_s", 0.4, 0.0, 10.0, "s", "longest consolidation under the platen", true);
  s.setDefault("video.fps", 30.0);
  s.setDefault("video.slowmo", 1.0);
  return s;
}

namespace {

std::expected<ShearRun, std::string> shearOnce(RunContext& ctx, const ShearSetup& su, const particles::MaterialDb& db,
                                               const WorldSettings& ws, double dt, double loadPa, int rep,
                                               RigFilm* film) {
  const auto wallStart = std::chrono::steady_clock::now();
  const Material soil = *db.material("soil");
  InteractionParams soilSoil = *db.interaction("soil", "soil");
  std::optional<BondParams> bond = soilSoil.bond;
  soilSoil.bond.reset();  // bonds are switched on at the bond stage
  const InteractionParams soilSteel = *db.interaction("soil", "steel");
  const double r = su.radius, h = su.height, area = std::numbers::pi * r * r;

  World world(ws);
  if (auto ok = world.setTimeStep(dt); !ok) return std::unexpected("engine.time_step_s: " + ok.error());
  const MaterialId soilId = world.addMaterial(soil);
  const MaterialId steelId = world.addMaterial(*db.material("steel"));
  world.setInteraction(soilId, soilId, soilSoil);
  world.setInteraction(soilId, steelId, soilSteel);
  world.setInteraction(steelId, steelId, soilSteel);

  // Particles: to the sample's mass, loosely (solid fraction 0.2) in a cylinder of the ring's radius.
  std::vector<particles::InsertionTemplate> templates;
  particles::ShapeMix mix;
  for (auto shape : particles::cSoilShapes) {
    auto t = particles::soilTemplate(shape, 2.7e-3);
    if (!t) return std::unexpected(t.error());
    templates.push_back(particles::makeInsertionTemplate(*t, soil.density, mix.probability(shape)));
  }
  particles::InsertionOptions opt;
  opt.seed = su.seed;
  const double qlo = std::pow(2.4 / 2.7, 3.0), qhi = std::pow(3.0 / 2.7, 3.0);
  opt.volumeScale = particles::TruncatedNormal{0.5 * (qlo + qhi), (qhi - qlo) / 6.0, qlo, qhi};
  opt.wallGap = 1e-5;
  opt.maxAttemptsPerParticle = 5000;
  const double targetMass = su.solidFraction * soil.density * area * h;
  const double fillHeight = h * su.solidFraction / 0.2;
  const double top = 1.1 * fillHeight + 3e-3;
  particles::CylinderRegion region{Vec3::Zero(), r, fillHeight};
  auto ins = particles::insertParticles(templates, region, particles::InsertionTarget::mass(targetMass), opt);
  if (!ins) return std::unexpected(ins.error());
  if (!ins->reached)
    return std::unexpected(fmt::format("direct_shear: could not insert the sample's mass {:.2f} g: {}", targetMass * 1e3,
                                       ins->message));
  for (const auto& pl : ins->placements) {
    const auto& t = templates[static_cast<std::size_t>(pl.templateIndex)];
    ClumpTemplate scaled = t.clump;
    for (auto& c : scaled.centres) c *= pl.scale;
    for (auto& rr : scaled.radii) rr *= pl.scale;
    world.addClump(scaled, soilId, pl.pose);
  }

  // Walls: base (moves with the lower ring), lower ring, upper ring, platen.
  WallDef base;
  base.shape = std::make_shared<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
  base.material = steelId;
  base.name = "base";
  base.visible = false;
  const WallIndex baseWall = world.addWall(std::move(base));
  auto lowerMesh = makeTubeMesh(r, 0.0, 0.5 * h, cRingSegments);
  auto upperMesh = makeTubeMesh(r, 0.5 * h, top, cRingSegments);
  WallDef lower;
  lower.shape = lowerMesh.shape;
  lower.material = steelId;
  lower.name = "lower_ring";
  const WallIndex lowerWall = world.addWall(std::move(lower));
  WallDef upper;
  upper.shape = upperMesh.shape;
  upper.material = steelId;
  upper.name = "upper_ring";
  const WallIndex upperWall = world.addWall(std::move(upper));
  WallDef platen;
  platen.shape = std::make_shared<btStaticPlaneShape>(btVector3(0, 0, -1), 0.0);
  platen.material = steelId;
  platen.name = "platen";
  platen.visible = false;
  platen.pose.translation() = Vec3(0, 0, top);
  const WallIndex platenWall = world.addWall(std::move(platen));

  ShearRun run;
  run.load = loadPa;
  run.replicate = rep;
  run.particles = world.bodyCount();
  run.sampleMass = ins->mass;
  if (film) film->begin(world.view(), Vec3(0, 0, 0.5 * top), 2.2 * top);
  auto step = [&](const std::string& stage) -> std::expected<void, std::string> {
    if (ctx.stopRequested()) throw Interrupted{};
    if (auto ok = world.step(); !ok) return std::unexpected("engine (" + stage + "): " + ok.error().message);
    if (film) film->frame(world.view(), stage);
    return {};
  };
  auto formBonds = [&] {
    if (!su.bonds || !bond) return;
    InteractionParams withBond = soilSoil;
    withBond.bond = *bond;
    withBond.bond->formationTime = world.time();
    world.setInteraction(soilId, soilId, withBond);
  };

  // 1. Settle under gravity.
  ctx.progress->start(fmt::format("direct_shear {:.0f} kPa rep {}: settling", loadPa * 1e-3, rep + 1), su.settleMax);
  while (world.time() < su.settleMax) {
    if (auto ok = step("settling"); !ok) return std::unexpected(ok.error());
    if (world.stepCount() % 200 == 0) {
      ctx.progress->update(world.time(), world.stepCount());
      const double ke = world.energy().kinetic() / static_cast<double>(run.particles);
      if (world.time() > 0.05 && ke < 1e-10) break;
    }
  }
  run.settleTime = world.time();
  if (su.bondsAfterSettle) formBonds();

  // 2. Platen onto the sample, then servo (with an integral term on the target).
  double zTop = 0.0;
  {
    auto v = world.view();
    for (std::size_t s = 0; s < v.spheres.size(); ++s) zTop = std::max(zTop, v.spheres.position[s].z() + v.spheres.radius[s]);
  }
  world.setWallMotion(platenWall, [zTop](double) {
    WallState st;
    st.pose.translation() = Vec3(0, 0, zTop);
    return st;
  });
  const double target = loadPa * area;
  const double stiffness = soil.youngsModulus() * area / h;
  ServoSettings servo;
  servo.axis = Vec3::UnitZ();
  servo.targetForce = target;
  servo.gain = 1.0 / (stiffness * su.tauServo);
  servo.maxSpeed = su.servoMaxSpeed;
  world.setWallServo(platenWall, servo);
  double integral = 0.0;
  const double tauI = 10.0 * su.tauServo;
  auto servoUpdate = [&] {
    const double f = world.wallLoad(platenWall).force.z();
    integral += (f - target) * dt / tauI;
    integral = std::clamp(integral, -target, target);
    servo.targetForce = target - integral;
    world.setWallServo(platenWall, servo);
    return f;
  };
  const double tC0 = world.time();
  double withinSince = -1.0;
  ctx.progress->start(fmt::format("direct_shear {:.0f} kPa rep {}: consolidating", loadPa * 1e-3, rep + 1),
                      su.consolidateMax);
  while (world.time() - tC0 < su.consolidateMax) {
    if (auto ok = step("consolidating"); !ok) return std::unexpected(ok.error());
    const double f = servoUpdate();
    const bool within = std::abs(f - target) < 0.02 * target && std::abs(world.wallState(platenWall).velocity.z()) < 1e-3;
    if (within && withinSince < 0) withinSince = world.time();
    if (!within) withinSince = -1.0;
    if (withinSince >= 0 && world.time() - withinSince > 0.01 && world.time() - tC0 > 0.02) break;
    if (world.stepCount() % 200 == 0) ctx.progress->update(world.time() - tC0, world.stepCount());
  }
  if (su.deadWeight) {
    // The lever and weights take over: a constant force on a platen free along z (it keeps the
    // velocity the servo left it with); the sample comes to rest under it before shearing.
    ServoSettings dw;
    dw.mode = ServoMode::DeadWeight;
    dw.axis = Vec3::UnitZ();
    dw.targetForce = target;
    dw.mass = su.platenMass;
    world.setWallServo(platenWall, dw);
    const double tD0 = world.time();
    while (world.time() - tD0 < su.deadWeightRest)
      if (auto ok = step("consolidating"); !ok) return std::unexpected(ok.error());
  }
  run.consolidationTime = world.time() - tC0;
  run.sampleHeight = world.wallState(platenWall).pose.translation().z();
  if (!su.bondsAfterSettle) formBonds();

  // 3. Shear: the lower ring and its base move along +x.
  const double t0 = world.time();
  const double v = su.speed;
  // Smooth start: the speed rises as v (1 - cos(pi s / T)) / 2 over T = 2 x_ramp / v (the ring
  // covers x_ramp meanwhile), then stays at v. A sudden start at 1e3 x the lab's speed would
  // strike the sample and set the dead-weight platen ringing.
  const double tRamp = 2.0 * su.startRamp / v;
  auto lowerMotion = [t0, v, tRamp](double t) {
    WallState st;
    const double s = std::max(0.0, t - t0);
    double x = v * s, u = t >= t0 ? v : 0.0;
    if (s < tRamp) {
      const double a = std::numbers::pi / tRamp;
      x = 0.5 * v * (s - std::sin(a * s) / a);
      u = 0.5 * v * (1.0 - std::cos(a * s));
    } else if (tRamp > 0.0) {
      x = 0.5 * v * tRamp + v * (s - tRamp);
    }
    st.pose.translation() = Vec3(x, 0, 0);
    st.velocity = Vec3(u, 0, 0);
    return st;
  };
  world.setWallMotion(lowerWall, lowerMotion);
  world.setWallMotion(baseWall, lowerMotion);
  auto normalForce = [&] { return su.deadWeight ? world.wallLoad(platenWall).force.z() : servoUpdate(); };
  const double duration = su.displacement / v + 0.5 * tRamp;
  const double sampleRate = v / su.sampleInterval;
  LoadCell cell(sampleRate, su.cellTau > 0 ? su.cellTau : 1.0 / sampleRate);
  double truthSum = 0.0, sigmaSum = 0.0, zSum = 0.0;
  long long truthN = 0, sigmaN = 0;
  double sigmaTotal = 0.0, sigmaTotalSq = 0.0;
  long long sigmaTotalN = 0;
  ctx.progress->start(fmt::format("direct_shear {:.0f} kPa rep {}: shearing", loadPa * 1e-3, rep + 1), duration);
  while (world.time() - t0 < duration) {
    if (auto ok = step(fmt::format("shearing {:.2f} mm", world.wallState(lowerWall).pose.translation().x() * 1e3)); !ok)
      return std::unexpected(ok.error());
    const double f = normalForce();
    const double ts = world.time() - t0;
    // The proving ring holds the upper box, and the loading cap sits inside it: the cap's
    // horizontal (friction) force reaches the proving ring through the box.
    const double fUpper = world.wallLoad(upperWall).force.x();
    const double fHold = fUpper + world.wallLoad(platenWall).force.x();
    truthSum += fHold;
    ++truthN;
    sigmaSum += f;
    zSum += world.wallState(platenWall).pose.translation().z();
    ++sigmaN;
    sigmaTotal += f;
    sigmaTotalSq += f * f;
    ++sigmaTotalN;
    if (cell.update(ts, fHold)) {
      CurvePoint cp;
      cp.displacement = world.wallState(lowerWall).pose.translation().x();
      cp.tauInstrument = cell.last() / area;
      cp.tauTruth = truthSum / static_cast<double>(truthN) / area;
      cp.sigma = sigmaSum / static_cast<double>(sigmaN) / area;
      cp.platenZ = zSum / static_cast<double>(sigmaN);
      truthSum = sigmaSum = zSum = 0.0;
      truthN = sigmaN = 0;
      run.curve.push_back(cp);
      if (cp.tauInstrument > run.peakInstrument) run.peakInstrument = cp.tauInstrument, run.peakDisplacement = cp.displacement;
      run.peakTruth = std::max(run.peakTruth, cp.tauTruth);
      run.sigmaMaxDeviation = std::max(run.sigmaMaxDeviation, std::abs(cp.sigma - loadPa));
      if (cp.displacement > su.sigmaSettle)
        run.sigmaMaxSettledDeviation = std::max(run.sigmaMaxSettledDeviation, std::abs(cp.sigma - loadPa));
    }
    if (world.stepCount() % 200 == 0) ctx.progress->update(ts, world.stepCount());
  }
  ctx.progress->finish();
  const double n = static_cast<double>(std::max<long long>(1, sigmaTotalN));
  run.sigmaMean = sigmaTotal / n / area;
  const double var = std::max(0.0, sigmaTotalSq / n - (sigmaTotal / n) * (sigmaTotal / n));
  run.sigmaRmsDeviation = std::sqrt(var + (sigmaTotal / n - target) * (sigmaTotal / n - target)) / area;
  {
    auto vw = world.view();
    const double xLow = world.wallState(lowerWall).pose.translation().x();
    for (std::size_t b = 0; b < vw.bodies.size(); ++b) {
      const Vec3& x = vw.bodies.position[b];
      const bool inUpper = std::hypot(x.x(), x.y()) < r + 1e-3 && x.z() > 0.5 * h - 2e-3;
      const bool inLower = std::hypot(x.x() - xLow, x.y()) < r + 1e-3 && x.z() < 0.5 * h + 2e-3;
      if (!inUpper && !inLower) ++run.escaped;
    }
  }
  run.steps = world.stepCount();
  run.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  if (film) {
    std::vector<std::string> files;
    film->finish(world.view(), fmt::format("{:.0f} kPa: peak {:.1f} kPa", loadPa * 1e-3, run.peakInstrument * 1e-3), files);
  }
  return run;
}

}  // namespace

std::expected<RigResult, std::string> DirectShearBox::run(RunContext& ctx) {
  const auto& p = ctx.params;
  const std::string preset = p.text("run.preset");
  const bool paper = preset == "paper";
  if (p.text("run.bed") != "plane" && p.text("run.bed") != "live")
    return std::unexpected("direct_shear: the sample is always live soil; run.bed = " + p.text("run.bed") +
                           " does not apply (use plane or live, both mean the live sample)");
  ShearSetup su{};
  su.radius = 0.5 * (p.real("shear.diameter_m") > 0 ? p.real("shear.diameter_m") : (paper ? 0.0618 : 0.03));
  su.height = p.real("shear.height_m") > 0 ? p.real("shear.height_m") : (paper ? 0.02 : 0.012);
  su.speed = p.real("shear.speed_m_s") > 0 ? p.real("shear.speed_m_s") : (paper ? 0.01 : 0.02);
  su.displacement = p.real("shear.displacement_m");
  su.solidFraction = p.real("shear.solid_fraction");
  su.tauServo = p.real("shear.servo_time_constant_s");
  su.servoMaxSpeed = p.real("shear.servo_max_speed_m_s");
  su.sampleInterval = p.real("shear.load_cell_interval_m");
  su.cellTau = p.real("shear.load_cell_time_constant_s");
  su.settleMax = p.real("shear.settle_max_s");
  su.consolidateMax = p.real("shear.consolidation_max_s");
  su.bonds = p.boolean("shear.bonds");
  su.bondsAfterSettle = p.text("shear.bond_stage") == "after_settle";
  su.deadWeight = p.text("shear.normal_load") == "dead_weight";
  su.sigmaSettle = p.real("shear.normal_stress_settle_m");
  su.startRamp = p.real("shear.start_ramp_m");
  su.deadWeightRest = p.real("shear.dead_weight_rest_s");
  if (su.startRamp >= su.displacement)
    return std::unexpected(fmt::format("shear.start_ramp_m = {} m: must be below shear.displacement_m = {} m",
                                       su.startRamp, su.displacement));
  if (su.sigmaSettle >= su.displacement)
    return std::unexpected(fmt::format("shear.normal_stress_settle_m = {} m: must be below shear.displacement_m = {} m",
                                       su.sigmaSettle, su.displacement));
  if (2 * su.radius < 4 * 3.0e-3)
    return std::unexpected(fmt::format("shear.diameter_m = {} m is below 4 particle sizes (12 mm)", 2 * su.radius));
  const auto loads = p.realList("shear.normal_loads_kPa");
  if (loads.empty()) return std::unexpected("shear.normal_loads_kPa: give at least one load");
  const double reportLoad = p.real("shear.report_load_kPa");
  if (std::none_of(loads.begin(), loads.end(), [&](double l) { return std::abs(l - reportLoad) < 1e-9; }))
    return std::unexpected(fmt::format("shear.report_load_kPa = {} is not one of shear.normal_loads_kPa", reportLoad));
  const int reps = static_cast<int>(p.integer("run.reps"));
  const auto baseSeed = static_cast<std::uint64_t>(p.integer("run.random_seed"));

  auto db = loadMaterials(p, {"soil"}, {"steel"});
  if (!db) return std::unexpected(db.error());
  const Material soil = *db->material("soil");
  {
    const double steelDensity = db->material("steel")->density;
    su.platenMass = p.real("shear.platen_mass_kg") > 0 ? p.real("shear.platen_mass_kg")
                                                       : steelDensity * std::numbers::pi * su.radius * su.radius * 0.01;
  }
  // Smallest element sphere of the soil templates at the smallest size.
  double minR = 1e300;
  for (auto shape : particles::cSoilShapes) {
    auto t = particles::soilTemplate(shape, 2.4e-3);
    if (!t) return std::unexpected(t.error());
    for (double rr : t->radii) minR = std::min(minR, rr);
  }
  // The Rayleigh step of the particles (the steel walls do not vibrate: their stiffness enters only
  // through E* of the soil-steel contacts, which stays within 2 x the soil-soil one).
  auto dt = chooseTimeStep(p, {soil}, minR, 0.4);
  if (!dt) return std::unexpected(dt.error());
  WorldSettings ws = worldSettings(p);
  ws.timeStep = *dt;
  {
    const double simPerRun = 0.15 + 0.1 + su.displacement / su.speed;
    const double particlesEst = su.solidFraction * std::numbers::pi * su.radius * su.radius * su.height / 1.0e-8;
    ctx.progress->note(fmt::format(
        "direct_shear ({}): {} load(s) x {} replicate(s), sample {:.1f} x {:.1f} mm (~{:.0f} particles), about {:.2f} s "
        "simulated each at dt = {:.3g} s ({:.0f} steps); estimate {:.0f} s per load on this machine",
        preset, loads.size(), reps, 2e3 * su.radius, 1e3 * su.height, particlesEst, simPerRun, *dt, simPerRun / *dt,
        simPerRun / *dt * particlesEst * 1.5e-6 * reps));
  }

  RigResult result;
  result.quantity = "max_shear_strength";
  result.unit = "kPa";
  result.preset = preset;
  RigFilm film(ctx, "direct_shear");
  std::vector<ShearRun> runs;
  // Each finished (load, replicate) is kept in the resume folder; a run started again after an
  // interruption takes the kept ones instead of running them again. The filmed one is taken only
  // with its film, and never while a teaching demo directs the film (it needs the frames).
  const ResumeCache resume(ctx.resumeDir);
  const std::vector<std::string> filmFiles = {"direct_shear.png", "direct_shear.mp4"};
  for (std::size_t li = 0; li < loads.size(); ++li)
    for (int rep = 0; rep < reps; ++rep) {
      const bool filmed = li == 0 && rep == 0;
      const std::string key = fmt::format("direct_shear-load{}-rep{}", li, rep);
      std::optional<ShearRun> kept;
      const auto record = resume.load(key);
      if (record) kept = shearRunFromJson(*record);
      // The filmed one with the film files its record lists.
      if (kept && filmed && (RigFilm::director() || !resume.restoreFiles(record->value("film_files", nlohmann::json()), ctx.outDir)))
        kept.reset();
      if (kept) {
        ctx.progress->note(fmt::format("direct_shear: {:.0f} kPa, replicate {}: kept from the interrupted run ({})", loads[li], rep + 1,
                                       (ctx.resumeDir / (key + ".json")).string()));
        runs.push_back(std::move(*kept));
        continue;
      }
      su.seed = baseSeed + static_cast<std::uint64_t>(rep);
      auto r = shearOnce(ctx, su, *db, ws, *dt, loads[li] * 1e3, rep, filmed ? &film : nullptr);
      if (!r) return std::unexpected(r.error());
      // A sub-run that cannot be kept costs only the chance to resume from it.
      nlohmann::json rec = shearRunJson(*r);
      std::expected<void, std::string> saved = {};
      if (filmed) {
        std::vector<std::string> written;
        for (const auto& f : filmFiles)
          if (std::filesystem::exists(ctx.outDir / f)) written.push_back(f);
        rec["film_files"] = written;
        saved = resume.keepFiles(written, ctx.outDir);
      }
      if (saved) saved = resume.save(key, rec);
      if (!saved) ctx.progress->note("direct_shear: " + saved.error());
      runs.push_back(std::move(*r));
    }
  if (std::filesystem::exists(ctx.outDir / "direct_shear.png")) result.files.push_back("direct_shear.png");
  if (std::filesystem::exists(ctx.outDir / "direct_shear.mp4")) result.files.push_back("direct_shear.mp4");

  // Peaks, the fit, the quantity.
  std::vector<double> sigmaK, tauK, tauTruthK;
  nlohmann::json perLoad = nlohmann::json::array(), perRun = nlohmann::json::array();
  for (const auto& r : runs) {
    sigmaK.push_back(r.load * 1e-3);
    tauK.push_back(r.peakInstrument * 1e-3);
    tauTruthK.push_back(r.peakTruth * 1e-3);
    if (std::abs(r.load * 1e-3 - reportLoad) < 1e-9) {
      result.instrument.values.push_back(r.peakInstrument * 1e-3);
      result.truth.values.push_back(r.peakTruth * 1e-3);
    }
    perRun.push_back({{"normal_load_kPa", r.load * 1e-3},
                      {"replicate", r.replicate + 1},
                      {"peak_kPa", r.peakInstrument * 1e-3},
                      {"peak_truth_kPa", r.peakTruth * 1e-3},
                      {"peak_displacement_mm", r.peakDisplacement * 1e3},
                      {"normal_stress_mean_kPa", r.sigmaMean * 1e-3},
                      {"normal_stress_error_pct", 100.0 * (r.sigmaMean - r.load) / r.load},
                      {"normal_stress_rms_deviation_pct", 100.0 * r.sigmaRmsDeviation / r.load},
                      {"normal_stress_max_sampled_deviation_pct", 100.0 * r.sigmaMaxDeviation / r.load},
                      {"servo_max_error", r.sigmaMaxSettledDeviation / r.load},
                      {"particles", r.particles},
                      {"sample_mass_g", r.sampleMass * 1e3},
                      {"sample_height_after_consolidation_mm", r.sampleHeight * 1e3},
                      {"settle_time_s", r.settleTime},
                      {"consolidation_time_s", r.consolidationTime},
                      {"escaped_particles", r.escaped},
                      {"steps", r.steps},
                      {"wall_seconds", r.wallSeconds}});
  }
  for (double l : loads) {
    Series pk, pt;
    double secs = 0.0, servoErr = 0.0;
    for (const auto& r : runs)
      if (std::abs(r.load * 1e-3 - l) < 1e-9) {
        pk.values.push_back(r.peakInstrument * 1e-3);
        pt.values.push_back(r.peakTruth * 1e-3);
        secs += r.wallSeconds;
        servoErr = std::max(servoErr, r.sigmaMaxSettledDeviation / r.load);
      }
    perLoad.push_back({{"normal_load_kPa", l},
                       {"peak_mean_kPa", pk.mean()},
                       {"peak_sd_kPa", pk.sd()},
                       {"peak_truth_mean_kPa", pt.mean()},
                       {"servo_max_error", servoErr},
                       {"wall_seconds", secs}});
  }
  auto fitJson = [](const std::expected<MohrCoulombFit, std::string>& f) -> nlohmann::json {
    if (!f) return {{"error", f.error()}};
    nlohmann::json j = {{"cohesion_kPa", f->cohesion}, {"friction_angle_deg", f->frictionAngleDeg},
                        {"tan_phi", f->slope}, {"r2", f->r2}, {"points", f->points}};
    if (f->cohesionHalfWidth) {
      j["cohesion_95ci_kPa"] = {f->cohesion - *f->cohesionHalfWidth, f->cohesion + *f->cohesionHalfWidth};
      j["friction_angle_95ci_deg"] = {std::atan(f->slope - *f->slopeHalfWidth) * 180.0 / std::numbers::pi,
                                      std::atan(f->slope + *f->slopeHalfWidth) * 180.0 / std::numbers::pi};
    }
    return j;
  };
  auto fit = loads.size() >= 2 ? fitMohrCoulomb(sigmaK, tauK)
                               : std::expected<MohrCoulombFit, std::string>(std::unexpected("one normal load only"));
  auto fitT = loads.size() >= 2 ? fitMohrCoulomb(sigmaK, tauTruthK)
                                : std::expected<MohrCoulombFit, std::string>(std::unexpected("one normal load only"));
  result.extra["mohr_coulomb"] = fitJson(fit);
  result.extra["mohr_coulomb_truth"] = fitJson(fitT);
  result.extra["per_load"] = perLoad;
  result.extra["runs"] = perRun;
  result.extra["report_load_kPa"] = reportLoad;
  result.readingNotes.push_back(fmt::format("the maximum shear strength is read at the normal load {:.4g} kPa", reportLoad));
  if (fit)
    result.readingNotes.push_back(fmt::format("tau = c + sigma tan(phi): c = {:.3g} kPa, phi = {:.3g} deg ({} loads)",
                                              fit->cohesion, fit->frictionAngleDeg, fit->points));
  result.extra["time_step_s"] = *dt;
  result.extra["sample"] = {{"diameter_mm", 2e3 * su.radius}, {"height_mm", 1e3 * su.height},
                            {"area_mm2", std::numbers::pi * su.radius * su.radius * 1e6},
                            {"particle_sizes_mm", {2.4, 3.0}}, {"solid_fraction", su.solidFraction}};
  result.extra["shear_speed_m_s"] = su.speed;
  result.extra["shear_displacement_mm"] = su.displacement * 1e3;
  const InteractionParams ss = *db->interaction("soil", "soil"), sw = *db->interaction("soil", "steel");
  auto interJson = [](const InteractionParams& ip) {
    nlohmann::json j = {{"restitution", ip.restitution}, {"static_friction", ip.staticFriction},
                        {"rolling_friction", ip.rollingFriction}, {"jkr_surface_energy_J_m2", ip.surfaceEnergy}};
    if (ip.bond)
      j["bond"] = {{"normal_stiffness_per_area_N_m3", ip.bond->normalStiffnessPerArea},
                   {"shear_stiffness_per_area_N_m3", ip.bond->shearStiffnessPerArea},
                   {"critical_normal_stress_Pa", ip.bond->criticalNormalStress},
                   {"critical_shear_stress_Pa", ip.bond->criticalShearStress},
                   {"radius_scale", ip.bond->radiusScale}};
    return j;
  };
  const Material steel = *db->material("steel");
  result.extra["materials"] = {
      {"soil", {{"density_kg_m3", soil.density}, {"shear_modulus_Pa", soil.shearModulus}, {"poisson", soil.poisson}}},
      {"steel", {{"density_kg_m3", steel.density}, {"shear_modulus_Pa", steel.shearModulus}, {"poisson", steel.poisson}}}};
  result.extra["interactions"] = {{"soil-soil", interJson(ss)}, {"soil-steel", interJson(sw)}};
  result.extra["bonds"] = {{"enabled", su.bonds && ss.bond.has_value()}, {"stage", p.text("shear.bond_stage")}};
  result.extra["servo"] = {
      {"time_constant_s", su.tauServo},
      {"max_speed_m_s", su.servoMaxSpeed},
      {"consolidation_law", "engine proportional servo + integral term on its target (tau_i = 10 tau)"},
      {"shear_law", su.deadWeight ? "dead weight: free platen, m z'' = F_particles - sigma A (engine ServoMode::DeadWeight)"
                                  : "engine proportional servo + integral term on its target (tau_i = 10 tau)"},
      {"platen_mass_kg", su.deadWeight ? nlohmann::json(su.platenMass) : nlohmann::json(nullptr)},
      {"settle_displacement_mm", su.sigmaSettle * 1e3}};
  {
    // max |sigma / target - 1| over the shear stage after the settling displacement, per load
    // (sigma: the platen's load cell box-averaged over each sampling interval).
    nlohmann::json e = nlohmann::json::object();
    for (const auto& pl : perLoad) e[fmt::format("{:g}", pl["normal_load_kPa"].get<double>())] = pl["servo_max_error"];
    result.extra["servo_max_error"] = e;
  }
  result.extra["preset_values"] = {{"shear.diameter_m", 2 * su.radius}, {"shear.height_m", su.height},
                                   {"shear.speed_m_s", su.speed}};
  result.extra["video_frames"] = film.framesWritten();

  // Files: curves, peaks, plots.
  {
    std::ofstream csv(ctx.outDir / "shear_curves.csv");
    csv << "normal_load_kPa,replicate,displacement_mm,shear_stress_kPa,shear_stress_truth_kPa,normal_stress_kPa,platen_z_mm\n";
    for (const auto& r : runs)
      for (const auto& c : r.curve)
        csv << fmt::format("{:.6g},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}\n", r.load * 1e-3, r.replicate + 1,
                           c.displacement * 1e3, c.tauInstrument * 1e-3, c.tauTruth * 1e-3, c.sigma * 1e-3,
                           c.platenZ * 1e3);
    result.files.push_back("shear_curves.csv");
    std::ofstream pk(ctx.outDir / "shear_peaks.csv");
    pk << "normal_load_kPa,replicate,peak_kPa,peak_truth_kPa,normal_stress_mean_kPa\n";
    for (const auto& r : runs)
      pk << fmt::format("{:.6g},{},{:.6f},{:.6f},{:.6f}\n", r.load * 1e-3, r.replicate + 1, r.peakInstrument * 1e-3,
                        r.peakTruth * 1e-3, r.sigmaMean * 1e-3);
    result.files.push_back("shear_peaks.csv");
  }
  {
    media::Plot plot;
    plot.title = "Direct shear: shear stress against displacement";
    plot.xLabel = "Shear displacement (mm)";
    plot.yLabel = "Shear stress (kPa)";
    for (const auto& r : runs) {
      if (r.replicate != 0) continue;
      std::vector<double> x, y;
      for (const auto& c : r.curve) x.push_back(c.displacement * 1e3), y.push_back(c.tauInstrument * 1e-3);
      plot.add(fmt::format("{:.0f} kPa", r.load * 1e-3), x, y, media::SeriesKind::Line);
    }
    if (auto ok = plot.savePng(ctx.outDir / "shear_curves.png"); ok) result.files.push_back("shear_curves.png");
    else ctx.progress->note("direct_shear: plot: " + ok.error());
  }
  if (fit) {
    media::Plot plot;
    plot.title = fmt::format("Mohr-Coulomb: c = {:.2f} kPa, phi = {:.1f} deg", fit->cohesion, fit->frictionAngleDeg);
    plot.xLabel = "Normal stress (kPa)";
    plot.yLabel = "Maximum shear strength (kPa)";
    plot.add("peaks (load cell)", sigmaK, tauK, media::SeriesKind::Scatter);
    const double smax = *std::max_element(sigmaK.begin(), sigmaK.end());
    plot.add("fit", {0.0, smax}, {fit->cohesion, fit->cohesion + fit->slope * smax}, media::SeriesKind::Line);
    plot.xMin = 0.0;
    plot.yMin = 0.0;
    if (auto ok = plot.savePng(ctx.outDir / "mohr_coulomb.png"); ok) result.files.push_back("mohr_coulomb.png");
    else ctx.progress->note("direct_shear: plot: " + ok.error());
  }
  return result;
}

}  // namespace dem::rigs
