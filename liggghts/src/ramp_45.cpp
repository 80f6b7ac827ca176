// The 45 degree ramp on LIGGGHTS. Per replicate: the same seed template and release pose as
// rigs::Ramp45 (rampSeedPose), the incline and the floor as STL quads (type soil) meeting at the
// foot (0, 0, 0), the seed as one atom (create_atoms at the exact centre) or a multisphere body
// (insert/pack into a 20 nm cube around the exact centre of mass, template orientation = the
// pose, our union mass and inertia). One dump every ~0.1 ms (and at most every
// ramp.path_sample_s): its states are fed to the same RampTracker (path, kinematic fits, rest
// detector) and ruler as our engine's. LIGGGHTS has no rest detector of its own, so the run is
// cut into 5 ms chunks and stops once every element sphere has been slower than
// ramp.rest_speed_m_s at every chunk end for ramp.rest_hold_s plus two chunks; the rest moment
// itself is found by our detector on the dumped states.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>

#include <fmt/format.h>

#include "dem/clump_template.hpp"
#include "dem/settings.hpp"
#include "liggghts/case.hpp"
#include "liggghts/rigs.hpp"
#include "rigs/ramp_45.hpp"
#include "rigs/ramp_instrument.hpp"
#include "rigs/rig_common.hpp"

namespace dem::liggghts {

namespace fs = std::filesystem;

rigs::ParamSchema RampLiggghts::schema() const { return rigs::Ramp45().schema(); }

namespace {

/// The seed's state in one dump snapshot.
struct RampState {
  std::vector<Vec3> centres;
  std::vector<double> radii;
  RigidFit fit;
  bool onIncline = false, onFloor = false;
};

std::expected<RampState, std::string> rampState(const DumpSnapshot& s, const std::vector<Vec3>& bodyCoords,
                                                const Vec3& inclineNormal) {
  RampState st;
  auto seed = seedSnapshot(s, bodyCoords, "roll off the end or the sides of the floor quad");
  if (!seed) return std::unexpected(seed.error());
  st.centres = std::move(seed->centres);
  st.radii = std::move(seed->radii);
  st.fit = seed->fit;
  // Contact as our engine's planes see it: an element sphere overlaps the incline plane through
  // the foot, or the floor plane z = 0 (the quads cover every place the seed can touch them).
  for (std::size_t i = 0; i < st.centres.size(); ++i) {
    if (inclineNormal.dot(st.centres[i]) < st.radii[i]) st.onIncline = true;
    if (st.centres[i].z() < st.radii[i]) st.onFloor = true;
  }
  return st;
}

}  // namespace

std::expected<rigs::RigResult, std::string> RampLiggghts::run(rigs::RunContext& ctx) {
  const auto& p = ctx.params;
  const std::string preset = p.text("run.preset");
  const rigs::RampSettings rs = rigs::rampSettings(p);
  const int reps = static_cast<int>(p.integer("run.reps"));
  const auto baseSeed = static_cast<std::uint64_t>(p.integer("run.random_seed"));
  const double restSpeed = p.real("ramp.rest_speed_m_s"), restHold = p.real("ramp.rest_hold_s");

  auto cs = prepareOneSeedCase(p, ctx.dataDir, "ramp_45", mOptions.allowApprox);
  if (!cs) return std::unexpected(cs.error());
  const rigs::SeedModel& seed = cs->seed;
  const Material& seedMat = cs->seedMaterial;
  const Material& soilMat = cs->soilMaterial;
  const InteractionParams& seedSoil = cs->pairs[0].params;
  const InteractionParams& soilSoil = cs->pairs[2].params;
  const ModelMapping& mapping = cs->mapping;
  const double dt = cs->dt;
  const bool isSphere = seed.kind == "sphere";

  // Geometry (our planes are infinite; the quads cover every place the seed can reach). The
  // incline quad runs from the foot up the slope past the release point by a seed length plus
  // 2 cm. The floor quad runs from the foot to twice the no-loss distance of a rolling sphere
  // (the potential energy at release over the type-A rolling loss mu_r m g per metre; the seed
  // also loses energy on the incline and at the foot), at most as far as the seed can roll at
  // its no-loss foot speed within ramp.max_time_s; a seed past its end is lost and reported.
  const Vec3 n = rs.normal(), down = rs.down();
  const double g = WorldSettings{}.gravity.norm();
  const double inclineLength = rs.length + seed.length + 0.02;
  const double dropHeight = rs.length * std::sin(rs.angle);
  const double muR = seedSoil.rollingFriction;
  double floorLength = std::sqrt(2.0 * g * dropHeight) * rs.maxTime;
  if (muR > 0.0 && mapping.pairStyle.find("rolling_friction") != std::string::npos)
    floorLength = std::min(floorLength, 2.0 * dropHeight / muR);
  floorLength = std::clamp(floorLength, 0.05, 20.0) + 2.0 * seed.length;
  const double halfWidth = 0.1;
  const double xLo = -inclineLength * std::cos(rs.angle) - 0.01, xHi = floorLength + 0.01;
  const double zHi = inclineLength * std::sin(rs.angle) + 2.0 * seed.length + 0.01;

  rigs::RigResult result;
  result.rig = "ramp_45";
  result.quantity = rs.nearestEdge ? "rolling_distance_nearest_edge" : "rolling_distance";
  result.unit = "mm";
  result.preset = preset;
  result.engine = cEngineName;
  const auto steps = static_cast<std::int64_t>(std::ceil(rs.maxTime / dt));
  const auto stride = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::floor(std::min(1e-4, rs.sampleInterval) / dt)));
  const auto chunk = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::round(5e-3 / dt)));
  const auto quietChunks = static_cast<std::int64_t>(std::ceil(restHold / (static_cast<double>(chunk) * dt))) + 2;
  nlohmann::json repsJson = nlohmann::json::array(), runs = nlohmann::json::array();
  std::vector<rigs::RampPathSample> firstPath;
  double liggghtsSeconds = 0.0;

  for (int rep = 0; rep < reps; ++rep) {
    const rigs::RampSeedPose sp = rigs::rampSeedPose(p, seed, rs, rep, 0.0);
    const ClumpTemplate& tpl = *sp.tpl;
    const MassProperties mp = computeMassProperties(tpl, seedMat.density);
    const Mat3 rot = sp.pose.linear();
    const bool single = tpl.radii.size() == 1;
    // Our engine puts a sphere's centre at the pose's origin and a clump's centre of mass at pose * com.
    const Vec3 com = single ? Vec3(sp.pose.translation()) : Vec3(sp.pose * mp.centreOfMass);
    std::vector<Vec3> bodyCoords;  // element centres relative to the centre of mass, world axes at release
    for (const auto& c : tpl.centres) bodyCoords.push_back(single ? Vec3::Zero() : Vec3(rot * (c - mp.centreOfMass)));

    const std::string caseRel = fmt::format("liggghts/rep{}", rep);
    const fs::path caseDir = ctx.outDir / caseRel;
    std::error_code ec;
    fs::create_directories(caseDir, ec);
    if (ec) return std::unexpected(fmt::format("cannot create '{}': {}", caseDir.string(), ec.message()));
    // The incline: from the foot up the slope (facing n = down x y); the floor: from the foot along +x.
    if (auto ok = writeStl(caseDir / "incline.stl", "incline",
                           quad(-0.5 * inclineLength * down, down, Vec3::UnitY(), 0.5 * inclineLength, halfWidth));
        !ok)
      return std::unexpected(ok.error());
    if (auto ok = writeStl(caseDir / "floor.stl", "floor",
                           quad(Vec3(0.5 * floorLength, 0, 0), Vec3::UnitX(), Vec3::UnitY(), 0.5 * floorLength, halfWidth));
        !ok)
      return std::unexpected(ok.error());
    const double skin = std::max(0.1 * seed.minRadius, 2e-4);
    std::string in;
    in += fmt::format("# seedlab ramp_45 on LIGGGHTS 3.8: replicate {} ({} {}), written by seedlab\n", rep, seed.kind,
                      single ? "sphere" : "multisphere");
    in += scriptPreamble();
    in += fmt::format("region domain block {} {} {} {} {} {} units box\ncreate_box 2 domain\n", num(xLo), num(xHi),
                      num(-halfWidth - 0.01), num(halfWidth + 0.01), num(-0.01), num(zHi));
    // Bins of 2 cm: a lone seed needs no finer ones, and fine bins under the long floor quad made
    // the mesh neighbour list the cost of the run (6x slower for the sphere; same states).
    in += fmt::format("neighbor {} bin\nneigh_modify delay 0 binsize 0.02\n", num(skin));
    in += materialBlock(cs->types, cs->pairs, mapping);
    in += fmt::format("timestep {}\n", num(dt));
    in += gravityFix();
    const std::vector<MeshWall> meshes{{"incline", 2}, {"floor", 2}};
    in += meshSurfaces(meshes) + meshWallFix("walls", "all", meshes, mapping);
    MultisphereTemplate mt;
    mt.centres = bodyCoords;
    mt.radii = tpl.radii;
    mt.mass = mp.mass;
    mt.inertia = rot * mp.inertia * rot.transpose();
    mt.density = seedMat.density;
    std::int64_t step0 = 0;
    // A 20 nm cube about the exact centre of mass, so that the seed starts 1 um off the incline
    // as in our engine.
    in += oneSeedBlock(single, com, mt, Vec3::Constant(1e-8), step0);
    in += "thermo_style custom step atoms ke cpu\nthermo_modify lost ignore norm no\n";
    in += fmt::format("thermo {}\n", std::max<std::int64_t>(1, steps / 100));
    if (!single) in += "run 1\nunfix insert\n";
    // Defined after the insertion, so that its first snapshot is the release state.
    in += fmt::format("dump truth all custom {} truth.dump id type x y z vx vy vz radius omegax omegay omegaz\n", stride);
    in += "dump_modify truth sort id first yes format \"%d %d";  // the default %g keeps 6 digits
    for (int k = 0; k < 10; ++k) in += " %.15g";
    in += "\"\n";
    // The stop check: every element sphere slower than the rest speed at the end of a chunk.
    std::string slow;
    for (std::size_t i = 1; i <= tpl.radii.size(); ++i)
      slow += fmt::format("{}(sqrt(vx[{}]^2+vy[{}]^2+vz[{}]^2)<{})", i > 1 ? "&&" : "", i, i, i, num(restSpeed));
    in += fmt::format("variable slow equal \"{}\"\n", slow);
    in += "variable natoms equal atoms\nvariable stepnow equal step\nvariable quiet equal 0\n";
    in += "run 0 post no\n";
    in += "label chunk\n";
    in += fmt::format("run {} pre no post no\n", chunk);
    in += fmt::format("if \"${{natoms}} < {}\" then \"jump SELF done\"\n", tpl.radii.size());
    in += "if \"${slow}\" then \"variable quiet equal ${quiet}+1\" else \"variable quiet equal 0\"\n";
    in += fmt::format("if \"${{quiet}} >= {}\" then \"jump SELF done\"\n", quietChunks);
    in += fmt::format("if \"${{stepnow}} < {}\" then \"jump SELF chunk\"\n", steps + step0);
    in += "label done\n";
    if (auto ok = writeScript(caseDir, in); !ok) return std::unexpected(ok.error());
    if (ctx.stopRequested()) throw rigs::Interrupted{};
    auto report = runCase(caseDir, cScriptName, mOptions, dt, rs.maxTime, *ctx.progress, ctx.stop);
    if (!report) return std::unexpected(report.error());
    liggghtsSeconds += report->wallSeconds;
    auto dump = readDump(caseDir / "truth.dump");
    if (!dump) return std::unexpected(dump.error());
    if (dump->empty()) return std::unexpected(fmt::format("{}: no seed in the truth dump", caseDir.string()));

    rigs::RampTracker tracker(p, rs, isSphere, tpl.radii[0]);
    std::optional<RampState> last;
    double releaseOffset = std::nan(""), endTime = 0.0;
    std::int64_t lastStep = -1;
    for (const auto& snap : *dump) {
      if (snap.step < step0 || snap.step <= lastStep) continue;  // a snapshot repeated at a run boundary
      lastStep = snap.step;
      auto st = rampState(snap, bodyCoords, n);
      if (!st) return std::unexpected(st.error());
      if (snap.step == step0) {
        releaseOffset = (st->fit.position - com).norm();
        continue;  // our engine's first state is after its first step
      }
      endTime = static_cast<double>(snap.step - step0) * dt;
      last = std::move(*st);
      if (tracker.update(endTime, last->fit.position, last->fit.velocity, last->fit.angularVelocity, last->onIncline,
                         last->onFloor))
        break;
    }
    if (!(releaseOffset < 1e-6))
      return std::unexpected(fmt::format("ramp_45 --engine liggghts: the seed was placed {:.3g} m from the release pose "
                                         "(more than 1 um; our engine starts it 1 um off the incline)",
                                         releaseOffset));
    if (!tracker.atRest())
      return std::unexpected(fmt::format(
          "ramp_45 --engine liggghts replicate {}: the seed did not come to rest within {} s (speed limit {} m/s held {} "
          "s; LIGGGHTS ran to t = {:.3f} s); raise ramp.max_time_s",
          rep + 1, rs.maxTime, restSpeed, restHold, endTime));
    const rigs::RampReplicate r =
        tracker.finish(rigs::rampTrueDistance(last->fit.position, last->centres, last->radii, rs.nearestEdge));
    result.instrument.values.push_back(r.sInstrument * 1e3);
    result.truth.values.push_back(r.sTruth * 1e3);
    auto rj = rigs::rampReplicateJson(r, rep, baseSeed + static_cast<std::uint64_t>(rep));
    rj["release_offset_m"] = releaseOffset;
    repsJson.push_back(rj);
    runs.push_back({{"case", caseRel}, {"command", report->command}, {"steps", report->lastStep},
                    {"liggghts_wall_seconds", report->wallSeconds}});
    for (const char* f : {cScriptName, "incline.stl", "floor.stl", "log.liggghts", "screen.txt"})
      if (fs::exists(caseDir / f)) result.files.push_back(caseRel + "/" + f);
    fs::remove(caseDir / "truth.dump", ec);  // large, and fully read into result.json / ramp_path.csv
    if (rep == 0) firstPath = r.path;
  }

  if (auto ok = rigs::writeRampPath(ctx.outDir / "ramp_path.csv", firstPath); !ok) return std::unexpected(ok.error());
  result.files.push_back("ramp_path.csv");
  auto& x = result.extra;
  x["replicates"] = repsJson;
  rigs::addRampRunExtra(x, p, rs, rigs::RampRunInfo{dt, 0.0, &seed, seedMat, soilMat, seedSoil, soilSoil});
  x["video_frames"] = 0;
  x["liggghts"] = launchJson(mOptions, mapping);
  x["liggghts"].update({{"floor_quad_length_m", floorLength},
                        {"quad_half_width_m", halfWidth},
                        {"dump_interval_s", static_cast<double>(stride) * dt},
                        {"stop_check_interval_s", static_cast<double>(chunk) * dt},
                        {"truth_note", "the rest detector and the path are fed every dump_interval_s, not every step"},
                        {"wall_seconds", liggghtsSeconds},
                        {"runs", runs}});
  if (mapping.approximate) x["approximate"] = true;
  return result;
}

}  // namespace dem::liggghts
