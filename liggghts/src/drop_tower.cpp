// The drop tower on LIGGGHTS. Per replicate: the same seed template and pose as rigs::DropTower
// (dropSeedPose), the bed plane as an STL quad of the soil box's footprint (type soil), the seed
// as one atom (create_atoms at the exact centre) or a multisphere body (insert/pack into a
// 2 x 2 x 0.05 mm region around the exact centre of mass, template orientation = the pose, our
// union mass and inertia). Two dumps: one at the camera's frame steps (the same frame clock as
// our engine: the first step at or after each frame time) and one every ~0.1 ms for the truth.
// The camera frames are rendered from the dumped element spheres by the same renderer and
// CameraTracker as our engine's run, and read by readDropTrack.
#include <algorithm>
#include <cmath>
#include <optional>
#include <fstream>

#include <fmt/format.h>

#include "dem/clump_template.hpp"
#include "dem/settings.hpp"
#include "liggghts/case.hpp"
#include "liggghts/rigs.hpp"
#include "render/scene_renderer.hpp"
#include "rigs/drop_instrument.hpp"
#include "rigs/drop_tower.hpp"
#include "rigs/instruments.hpp"
#include "rigs/rig_common.hpp"

namespace dem::liggghts {

namespace fs = std::filesystem;

rigs::ParamSchema DropTowerLiggghts::schema() const { return rigs::DropTower().schema(); }

namespace {

/// A state of the seed from one dump snapshot, as a WorldView (seed = body 0, material 0).
struct SeedState {
  std::vector<Vec3> position, bodyPos, bodyVel, bodyOmega;
  std::vector<double> radius, bodyMass;
  std::vector<BodyIndex> body;
  std::vector<MaterialId> material;
  std::vector<Quat> bodyQuat;
  std::vector<std::uint8_t> fixed;
  RigidFit fit;
  double lowest = 0.0;
  WorldView view(double t) const {
    WorldView v;
    v.time = t;
    v.spheres = {position, radius, body, material};
    v.bodies = {bodyPos, bodyQuat, bodyVel, bodyOmega, bodyMass, fixed};
    return v;
  }
};

std::expected<SeedState, std::string> seedState(const DumpSnapshot& s, const std::vector<Vec3>& bodyCoords, double mass) {
  SeedState st;
  auto seed = seedSnapshot(s, bodyCoords, "roll off the bed quad");
  if (!seed) return std::unexpected(seed.error());
  st.position = std::move(seed->centres);
  st.radius = std::move(seed->radii);
  st.fit = seed->fit;
  st.body.assign(st.position.size(), 0);
  st.material.assign(st.position.size(), 0);
  st.bodyPos = {st.fit.position};
  st.bodyQuat = {st.fit.orientation};
  st.bodyVel = {st.fit.velocity};
  st.bodyOmega = {st.fit.angularVelocity};
  st.bodyMass = {mass};
  st.fixed = {0};
  st.lowest = 1e300;
  for (std::size_t i = 0; i < st.position.size(); ++i) st.lowest = std::min(st.lowest, st.position[i].z() - st.radius[i]);
  return st;
}

}  // namespace

std::expected<rigs::RigResult, std::string> DropTowerLiggghts::run(rigs::RunContext& ctx) {
  const auto& p = ctx.params;
  const std::string preset = p.text("run.preset");
  const std::string bedKind = p.text("run.bed");
  const double h1 = p.real("drop.height_m");
  const double fps = p.real("camera.fps");
  const double phase = p.real("camera.phase_s");
  const double tMax = p.real("drop.max_time_s");
  const int reps = static_cast<int>(p.integer("run.reps"));
  const bool paper = preset == "paper";
  const double boxSize = p.optionalReal("drop.box_size_m").value_or(paper ? 0.1 : 0.05);

  auto cs = prepareOneSeedCase(p, ctx.dataDir, "drop_tower", mOptions.allowApprox);
  if (!cs) return std::unexpected(cs.error());
  const rigs::SeedModel& seed = cs->seed;
  const Material& seedMat = cs->seedMaterial;
  const Material& soilMat = cs->soilMaterial;
  const InteractionParams& seedSoil = cs->pairs[0].params;
  const InteractionParams& soilSoil = cs->pairs[2].params;
  const ModelMapping& mapping = cs->mapping;
  const double dt = cs->dt;
  const double surface = 0.0;

  auto dcam = rigs::makeDropCamera(p, h1, seed.length, surface);
  if (!dcam) return std::unexpected(dcam.error());
  auto renderer = render::SceneRenderer::create();
  if (!renderer) return std::unexpected("drop_tower camera: " + renderer.error());
  const render::RenderStyle style = rigs::dropCameraStyle(2, 0, dcam->keyColor);
  const auto ref = dcam->reference;

  rigs::RigResult result;
  result.rig = "drop_tower";
  result.quantity = "restitution";
  result.unit = "1";
  result.preset = preset;
  result.engine = cEngineName;
  const auto steps = static_cast<std::int64_t>(std::ceil(tMax / dt));
  const auto truthStride = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(1e-4 / dt)));
  nlohmann::json runs = nlohmann::json::array();
  double liggghtsSeconds = 0.0;

  for (int rep = 0; rep < reps; ++rep) {
    const rigs::DropSeedPose sp = rigs::dropSeedPose(p, seed, rep, surface + h1);
    const ClumpTemplate& tpl = *sp.tpl;
    const MassProperties mp = computeMassProperties(tpl, seedMat.density);
    const Mat3 rot = sp.pose.linear();
    const Vec3 com = sp.pose * mp.centreOfMass;
    std::vector<Vec3> bodyCoords;  // element centres relative to the centre of mass, world axes at release
    for (const auto& c : tpl.centres) bodyCoords.push_back(rot * (c - mp.centreOfMass));
    const bool single = tpl.radii.size() == 1;

    const std::string caseRel = fmt::format("liggghts/rep{}", rep);
    const fs::path caseDir = ctx.outDir / caseRel;
    std::error_code ec;
    fs::create_directories(caseDir, ec);
    if (ec) return std::unexpected(fmt::format("cannot create '{}': {}", caseDir.string(), ec.message()));
    // The bed plane z = 0 (infinite in our engine) as a quad: the soil box's footprint plus the
    // drop height on every side (a rebounding seed travels sideways less than its drop height).
    const double half = 0.5 * boxSize + h1;
    if (auto ok = writeStl(caseDir / "bed.stl", "bed", quad(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), half, half)); !ok)
      return std::unexpected(ok.error());
    const double top = surface + h1 + 3.0 * seed.length + 0.01;
    const double skin = std::max(0.1 * seed.minRadius, 2e-4);
    std::string in;
    in += fmt::format("# seedlab drop_tower on LIGGGHTS 3.8: replicate {} ({} {}), written by seedlab\n", rep, seed.kind,
                      single ? "sphere" : "multisphere");
    in += scriptPreamble();
    in += fmt::format("region domain block {} {} {} {} {} {} units box\ncreate_box 2 domain\n", num(-half - 0.01),
                      num(half + 0.01), num(-half - 0.01), num(half + 0.01), num(surface - 0.01), num(top));
    in += fmt::format("neighbor {} bin\nneigh_modify delay 0\n", num(skin));
    in += materialBlock(cs->types, cs->pairs, mapping);
    in += fmt::format("timestep {}\n", num(dt));
    in += gravityFix();
    const std::vector<MeshWall> meshes{{"bed", 2}};
    in += meshSurfaces(meshes) + meshWallFix("walls", "all", meshes, mapping);
    MultisphereTemplate mt;
    mt.centres = bodyCoords;
    mt.radii = tpl.radii;
    mt.mass = mp.mass;
    mt.inertia = rot * mp.inertia * rot.transpose();
    mt.density = seedMat.density;
    std::int64_t step0 = 0;
    // insert/pack places the seed anywhere in a 2 x 2 mm box, 0.05 mm high, about the centre.
    in += oneSeedBlock(single, com, mt, Vec3(1e-3, 1e-3, 2.5e-5), step0);
    in += "thermo_style custom step atoms ke cpu\nthermo_modify lost ignore norm no\n";
    in += fmt::format("thermo {}\n", std::max<std::int64_t>(1, steps / 100));
    // Camera frames: the first step at or after each frame time phase + k / fps.
    in += fmt::format("variable nextframe equal ceil(((floor(((step-{})*dt-{})*{}+1e-6)+1)/{}+{})/dt-1e-6)+{}\n", step0,
                      num(phase), num(fps), num(fps), num(phase), step0);
    const std::string fullPrecision =
        " format \"%d %d %.15g %.15g %.15g %.15g %.15g %.15g %.15g\"";  // the default %g keeps 6 digits
    in += "dump frames all custom 1 frames.dump id type x y z vx vy vz radius\n";
    in += "dump_modify frames sort id every v_nextframe first yes" + fullPrecision + "\n";
    in += fmt::format("dump truth all custom {} truth.dump id type x y z vx vy vz radius\n", truthStride);
    in += "dump_modify truth sort id" + fullPrecision + "\n";
    if (!single) in += "run 1\nunfix insert\n";
    in += fmt::format("run {}\n", steps);
    if (auto ok = writeScript(caseDir, in); !ok) return std::unexpected(ok.error());
    if (ctx.stopRequested()) throw rigs::Interrupted{};
    auto report = runCase(caseDir, cScriptName, mOptions, dt, tMax, *ctx.progress, ctx.stop);
    if (!report) return std::unexpected(report.error());
    liggghtsSeconds += report->wallSeconds;
    auto truthDump = readDump(caseDir / "truth.dump");
    if (!truthDump) return std::unexpected(truthDump.error());
    auto frameDump = readDump(caseDir / "frames.dump");
    if (!frameDump) return std::unexpected(frameDump.error());
    if (truthDump->empty()) return std::unexpected(fmt::format("{}: no seed in the truth dump", caseDir.string()));

    // Truth: impact, leaving contact, apex, rest (every truth sample, as our engine every step).
    rigs::DropReplicate r;
    rigs::RestDetector rest(p.real("drop.rest_speed_m_s"), p.real("drop.rest_hold_s"));
    bool contact = false, impacted = false, leftContact = false;
    double vzPrev = 0.0, apexTruth = -1e300, h1Actual = std::nan("");
    std::optional<SeedState> last;
    for (const auto& snap : *truthDump) {
      if (snap.step < step0) continue;
      const double t = static_cast<double>(snap.step - step0) * dt;
      auto st = seedState(snap, bodyCoords, mp.mass);
      if (!st) return std::unexpected(st.error());
      if (std::isnan(h1Actual)) h1Actual = st->lowest - surface;
      const bool touching = st->lowest < surface;
      const double vz = st->fit.velocity.z();
      if (touching && !contact && !impacted) {
        impacted = true;
        r.vBefore = vzPrev;
        r.impactTime = t;
      }
      if (!touching && contact && impacted && !leftContact) {
        leftContact = true;
        r.vAfter = vz;
        r.eTruth = vz / -r.vBefore;
      }
      contact = touching;
      vzPrev = vz;
      const double zTrue = rigs::dropTrueReference(st->view(t), 0, ref) - surface;
      if (leftContact && zTrue > apexTruth) {
        apexTruth = zTrue;
        r.apexTimeTruth = t;
      }
      r.endTime = t;
      last = std::move(*st);
      if (impacted && rest.update(t, last->fit.velocity.norm())) {
        r.atRest = true;
        break;
      }
    }
    if (!leftContact)
      return std::unexpected(fmt::format("drop_tower: the seed did not rebound within drop.max_time_s = {} s", tMax));
    if (std::abs(h1Actual - h1) > 1e-4)
      return std::unexpected(fmt::format("drop_tower --engine liggghts: the seed was placed with its lowest point {:.4f} m "
                                         "above the bed, not drop.height_m = {} m",
                                         h1Actual, h1));
    r.restTruth = rigs::dropTrueReference(last->view(r.endTime), 0, ref) - surface;
    r.h2Truth = apexTruth - r.restTruth;
    r.eFromH2Truth = std::sqrt(std::max(0.0, r.h2Truth) / h1);

    // The camera: every frame up to the end of the replicate (rest or time limit).
    rigs::CameraTracker tracker(dcam->camera, dcam->key, dcam->tolerance, ref);
    std::optional<media::Image> apexImage;
    double apexImageHeight = -1e300;
    for (const auto& snap : *frameDump) {
      if (snap.step < step0) continue;
      const double t = static_cast<double>(snap.step - step0) * dt;
      if (t + 1e-12 < phase) continue;
      if (t > r.endTime + 1e-12) break;
      auto st = seedState(snap, bodyCoords, mp.mass);
      if (!st) return std::unexpected(st.error());
      const WorldView v = st->view(t);
      auto img = renderer->render(v, dcam->camera, style);
      if (!img) return std::unexpected("drop_tower camera: " + img.error());
      auto tp = tracker.record(*img, t);
      ++r.frames;
      const double zCam = tp ? tp->world.z() - surface : std::nan("");
      if (!tp) ++r.framesMissed;
      r.track.push_back({t, zCam, rigs::dropTrueReference(v, 0, ref) - surface});
      if (rep == 0 && t > r.impactTime && tp && zCam > apexImageHeight) {
        apexImageHeight = zCam;
        apexImage = std::move(*img);
      }
    }
    if (auto ok = rigs::readDropTrack(r, h1, dcam->pixelSize); !ok) return std::unexpected(ok.error());
    result.instrument.values.push_back(r.eInstrument);
    result.truth.values.push_back(r.eFromH2Truth);
    auto rj = rigs::dropReplicateJson(r);
    rj["H1_actual_m"] = h1Actual;
    result.extra["replicates"].push_back(rj);
    runs.push_back({{"case", caseRel}, {"command", report->command}, {"steps", report->lastStep},
                    {"liggghts_wall_seconds", report->wallSeconds}});
    for (const char* f : {cScriptName, "bed.stl", "log.liggghts", "screen.txt"})
      if (fs::exists(caseDir / f)) result.files.push_back(caseRel + "/" + f);
    // The dumps are large and fully read into result.json / trajectory.csv: not kept.
    fs::remove(caseDir / "truth.dump", ec);
    fs::remove(caseDir / "frames.dump", ec);
    if (rep == 0) {
      if (auto ok = rigs::writeDropTrajectory(ctx.outDir / "trajectory.csv", r); !ok) return std::unexpected(ok.error());
      result.files.push_back("trajectory.csv");
      if (apexImage) {
        if (auto ok = rigs::writeDropApexPng(ctx.outDir / "drop_tower_apex.png", std::move(*apexImage), *dcam,
                                             tracker.track(), surface, h1, fps, r);
            !ok)
          return std::unexpected(ok.error());
        result.files.push_back("drop_tower_apex.png");
      }
    }
  }

  auto& x = result.extra;
  rigs::addDropRunExtra(x, p, *dcam,
                        rigs::DropRunInfo{h1, dt, surface, bedKind, &seed, seedMat, soilMat, seedSoil, soilSoil});
  x["preset_values"] = {{"drop.box_size_m", boxSize}};
  x["video_frames"] = 0;
  x["liggghts"] = launchJson(mOptions, mapping);
  x["liggghts"].update({{"truth_dump_interval_s", static_cast<double>(truthStride) * dt},
                        {"truth_note", "truth (apex, impact and rest) is sampled every truth_dump_interval_s, not every step; "
                                       "e_truth_velocity_ratio uses the samples around the contact"},
                        {"wall_seconds", liggghtsSeconds},
                        {"runs", runs}});
  if (mapping.approximate) x["approximate"] = true;
  return result;
}

std::expected<std::unique_ptr<rigs::Rig>, std::string> makeLiggghtsRig(const std::string& rig, const LaunchOptions& o) {
  if (rig == "drop_tower") return std::make_unique<DropTowerLiggghts>(o);
  if (rig == "ramp_45") return std::make_unique<RampLiggghts>(o);
  if (rig == "tilting_box") return std::make_unique<TiltLiggghts>(o);
  if (rig == "piling_box") return std::make_unique<PilingLiggghts>(o);
  if (rig == "direct_shear")
    return std::unexpected(
        "rig 'direct_shear' cannot run on --engine liggghts: its soil sample is held together by EDEM bonds and full "
        "JKR cohesion (rigs.md 4), and LIGGGHTS 3.8 has neither (no bond model; sjkr is not JKR); a cohesionless "
        "shear box, which it could express (fix mesh/surface/stress/servo for the platen), is not written yet");
  if (rig == "sphere_drop")
    return std::unexpected(
        "rig 'sphere_drop' has no LIGGGHTS backend; the same case runs as 'seedlab run drop_tower --seed sphere "
        "--engine liggghts'");
  return std::unexpected(fmt::format(
      "rig '{}' has no LIGGGHTS backend yet (--engine liggghts runs: drop_tower, ramp_45, tilting_box, piling_box)", rig));
}

}  // namespace dem::liggghts
