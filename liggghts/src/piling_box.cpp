// The piling box on LIGGGHTS. Per run: the same settings, materials and frozen soil bed as
// rigs::PilingBox (rigs/piling_instrument.hpp: pilingSettings, pilingMaterials, pilingBed); per
// replicate the same seeds (pilingSeeds: templates, sizes, orientations and positions from
// run.random_seed + replicate), walls and plate. The frozen bed's spheres are LIGGGHTS atoms of
// type soil read from a data file and kept out of every integrator (fix multisphere moves only
// its bodies, fix nve/sphere only the group of lone-sphere seeds), with 1e6 x the soil's density
// so that the effective mass m* of a seed-bed contact is the seed's (our engine's frozen bodies
// have infinite mass); bed-bed pairs are excluded from the neighbour lists. Lone-sphere seeds
// are atoms of the same data file; clump seeds are one multisphere template each (element
// centres relative to our centre of mass in world axes at the generated pose, our union mass
// and inertia, its own body type) inserted once into a 20 nm cube about the exact centre of mass.
// The box's floor, ends, sides and the insert plate are STL meshes; the plate is lifted by fix
// move/mesh linear/variable at piling.lift_speed_m_s after the rest. The stage logic is ours,
// checked in the script every 2 ms (label/jump loop); the final dump goes through the same
// photograph, fit and truth as our engine's run.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "dem/clump_template.hpp"
#include "dem/settings.hpp"
#include "dem/timestep.hpp"
#include "liggghts/case.hpp"
#include "liggghts/rigs.hpp"
#include "render/scene_renderer.hpp"
#include "rigs/piling_box.hpp"
#include "rigs/piling_instrument.hpp"
#include "rigs/rig_common.hpp"

namespace dem::liggghts {

namespace fs = std::filesystem;

rigs::ParamSchema PilingLiggghts::schema() const { return rigs::PilingBox().schema(); }

namespace {

/// The frozen bed's density factor: m* = m_seed m_bed / (m_seed + m_bed) = m_seed (1 - O(1e-6)).
constexpr double cBedDensityFactor = 1e6;

/// The value after the last "SEEDLAB: <key> " line of the screen output, or NaN.
double screenValue(const std::string& screen, const std::string& key) {
  std::istringstream f(screen);
  const std::string tag = "SEEDLAB: " + key + " ";
  double out = std::nan("");
  for (std::string line; std::getline(f, line);)
    if (line.rfind(tag, 0) == 0) {
      try {
        out = std::stod(line.substr(tag.size()));
      } catch (...) {
      }
    }
  return out;
}

}  // namespace

std::expected<rigs::RigResult, std::string> PilingLiggghts::run(rigs::RunContext& ctx) {
  const auto& p = ctx.params;
  auto sx = rigs::pilingSettings(p);
  if (!sx) return std::unexpected("piling_box --engine liggghts: " + sx.error());
  const rigs::PilingSettings& s = *sx;
  const rigs::PilingGeometry& g = s.g;
  auto mx = rigs::pilingMaterials(p, ctx.dataDir, s);
  if (!mx) return std::unexpected(mx.error());
  const rigs::PilingMaterials& mats = *mx;
  const Material& seedMat = mats.seedMat;
  const Material& soilMat = mats.soilMat;
  const Material acrylic = *mats.db.material("acrylic");
  const WorldSettings ws = rigs::worldSettings(p);

  // Atom types: 1 = seed, 2 = soil (bed atoms and the floor), 3 = acrylic (ends, plate), 4 = the
  // side walls' material when it differs. Only the seeds move: bed-bed, bed-wall and wall-wall
  // pairs never act on a seed (written with inContact = false).
  std::vector<AtomType> types = {{mats.seed.material, seedMat}, {"soil", soilMat}, {"acrylic", acrylic}};
  if (g.smoothSides) types.push_back({mats.sideMaterial, *mats.db.material(mats.sideMaterial)});
  const int sideType = g.smoothSides ? 4 : 3;
  std::vector<TypePair> pairs;
  for (std::size_t a = 0; a < types.size(); ++a)
    for (std::size_t b = a; b < types.size(); ++b) {
      auto ip = mats.db.interaction(types[a].name, types[b].name);
      if (!ip) continue;
      pairs.push_back({static_cast<int>(a) + 1, static_cast<int>(b) + 1, *ip, a == 0});
    }
  auto mapping = mapContactModel(p, types, pairs, mOptions.allowApprox, mats.seed.minRadius);
  if (!mapping) return std::unexpected("piling_box --engine liggghts: " + mapping.error());

  // Stage 1: the same frozen bed as our engine's (settled on our engine, once per run).
  auto bx = rigs::pilingBed(p, s, mats, ws.threads, *ctx.progress);
  if (!bx) return std::unexpected(bx.error());
  const rigs::PilingBed& pb = *bx;
  const std::size_t nBed = pb.bed ? pb.bed->centres.size() : 0;
  double bedRayleigh = 0.0;
  for (std::size_t i = 0; i < nBed; ++i) {
    const double t = rayleighTimeStep(soilMat, pb.bed->radii[i]);
    if (bedRayleigh == 0.0 || t < bedRayleigh) bedRayleigh = t;
  }
  const rigs::PilingPlate plate = rigs::pilingPlate(g, pb.plateBottom);
  const double chargeTop = pb.chargeTop(g);
  // The plate is lifted until its bottom reaches the box's top (nothing touches it after that;
  // our engine keeps lifting it), so that the mesh stays inside LIGGGHTS's domain.
  const double liftTravel = g.height - pb.plateBottom;
  const Vec3 lo(-0.01, -0.01, -0.01), hi(g.length + 0.01, g.depth + 0.01, 2.0 * g.height + 0.01);

  rigs::RigResult result;
  result.rig = "piling_box";
  result.quantity = "angle_of_repose";
  result.unit = "deg";
  result.preset = s.preset;
  result.engine = cEngineName;
  auto renderer = render::SceneRenderer::create();
  if (!renderer) return std::unexpected("renderer: " + renderer.error());
  rigs::PilingOutputs outputs(ctx.outDir, result);
  nlohmann::json runs = nlohmann::json::array();
  double liggghtsSeconds = 0.0, timeStep = 0.0, rayleighSeeds = 0.0, stepsPerSecond = 0.0;
  std::size_t sphereCount = 0;
  bool singleAll = true;

  for (int rep = 0; rep < s.reps; ++rep) {
    const auto repSeed = static_cast<std::uint64_t>(p.integer("run.random_seed") + rep);
    auto seeds = rigs::pilingSeeds(p, s, mats, pb, rep);
    if (!seeds) return std::unexpected(seeds.error());
    const std::size_t nSeeds = seeds->seeds.size();
    bool single = true;
    for (const auto& sd : seeds->seeds) single = single && sd.clump.radii.size() == 1;
    singleAll = singleAll && single;
    sphereCount = nBed + seeds->spheres;
    // Our engine's step (the bed's spheres count towards the stable limit).
    const double rayleigh = rayleighTimeStep(seedMat, seeds->minRadius);
    const double dt = rigs::pilingTimeStep(p, ws, rayleigh, bedRayleigh > 0.0 ? std::min(rayleigh, bedRayleigh) : rayleigh);
    timeStep = dt;
    rayleighSeeds = rayleigh;

    const std::string caseRel = fmt::format("liggghts/rep{}", rep);
    const fs::path caseDir = ctx.outDir / caseRel;
    std::error_code ec;
    fs::create_directories(caseDir, ec);
    if (ec) return std::unexpected(fmt::format("cannot create '{}': {}", caseDir.string(), ec.message()));
    // Walls: our planes, as quads over the box (2 mm beyond its edges), facing the seeds.
    {
      const double m = 2e-3;
      const Vec3 x = Vec3::UnitX(), y = Vec3::UnitY(), z = Vec3::UnitZ();
      const double hx = 0.5 * g.length + m, hy = 0.5 * g.depth + m, hz = g.height + m;
      const Vec3 mid(0.5 * g.length, 0.5 * g.depth, 0.0);
      if (auto ok = writeStl(caseDir / "floor.stl", "floor", quad(mid, x, y, hx, hy)); !ok) return std::unexpected(ok.error());
      auto ends = quad(Vec3(0, 0.5 * g.depth, 0.5 * g.height), y, z, hy, hz);
      auto right = quad(Vec3(g.length, 0.5 * g.depth, 0.5 * g.height), z, y, hz, hy);
      ends.insert(ends.end(), right.begin(), right.end());
      if (auto ok = writeStl(caseDir / "ends.stl", "ends", ends); !ok) return std::unexpected(ok.error());
      auto sides = quad(Vec3(0.5 * g.length, 0, 0.5 * g.height), z, x, hz, hx);
      auto back = quad(Vec3(0.5 * g.length, g.depth, 0.5 * g.height), x, z, hx, hz);
      sides.insert(sides.end(), back.begin(), back.end());
      if (auto ok = writeStl(caseDir / "sides.stl", "sides", sides); !ok) return std::unexpected(ok.error());
      if (auto ok = writeStl(caseDir / "plate.stl", "plate", box(plate.centre, plate.half)); !ok)
        return std::unexpected(ok.error());
    }
    // The data file: the bed's spheres (type 2, ids 1..nBed), then lone-sphere seeds (type 1).
    const long nData = static_cast<long>(nBed + (single ? nSeeds : 0));
    {
      std::ofstream f(caseDir / "atoms.data");
      f << fmt::format("seedlab piling_box: frozen bed{}\n\n{} atoms\n{} atom types\n\n", single ? " and seeds" : "",
                       nData, types.size());
      f << fmt::format("{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n\nAtoms\n\n", num(lo.x()), num(hi.x()), num(lo.y()),
                       num(hi.y()), num(lo.z()), num(hi.z()));
      long id = 1;
      for (std::size_t i = 0; i < nBed; ++i, ++id) {
        const Vec3& c = pb.bed->centres[i];
        f << fmt::format("{} 2 {} {} {} {} {}\n", id, num(2.0 * pb.bed->radii[i]), num(cBedDensityFactor * soilMat.density),
                         num(c.x()), num(c.y()), num(c.z()));
      }
      if (single)
        for (const auto& sd : seeds->seeds) {
          // Our engine puts a lone sphere's centre at the pose's origin.
          const Vec3 c = sd.pose.translation();
          f << fmt::format("{} 1 {} {} {} {} {}\n", id++, num(2.0 * sd.clump.radii[0]), num(seedMat.density), num(c.x()),
                           num(c.y()), num(c.z()));
        }
      if (!f) return std::unexpected(fmt::format("cannot write '{}'", (caseDir / "atoms.data").string()));
    }
    const long nAtoms = static_cast<long>(nBed + seeds->spheres);

    const double skin = std::max(0.1 * seeds->minRadius, 2e-4);
    std::string in;
    in += fmt::format("# seedlab piling_box on LIGGGHTS 3.8: replicate {} ({} {} seed(s), {} bed spheres), written by "
                      "seedlab\n",
                      rep, nSeeds, mats.seed.kind, nBed);
    in += scriptPreamble();
    in += "read_data atoms.data\n";
    in += fmt::format("neighbor {} bin\nneigh_modify delay 0{}\n", num(skin), nBed ? " exclude type 2 2" : "");
    in += "hard_particles yes\n";  // acrylic's Young's modulus is above LIGGGHTS's 1e9 Pa check for SI units
    in += materialBlock(types, pairs, *mapping);
    in += fmt::format("timestep {}\n", num(dt));
    in += gravityFix();
    const std::vector<MeshWall> meshes{{"floor", 2}, {"ends", 3}, {"sides", sideType}, {"plate", 3}};
    in += meshSurfaces(meshes);
    std::int64_t step0 = 0;
    if (single) {
      // Only the seeds touch the walls that matter (the bed's atoms rest on the floor, unmoved).
      in += "group seeds type 1\nfix integrate seeds nve/sphere\n";
      in += meshWallFix("wall", "seeds", meshes, *mapping);
    } else {
      in += meshWallFix("wall", "all", meshes, *mapping);
      // One template per seed (its own size, orientation and body type), inserted at its centre of mass.
      const double h = 1e-8;
      for (std::size_t k = 0; k < nSeeds; ++k) {
        const rigs::PilingSeed& sd = seeds->seeds[k];
        const MassProperties mp = computeMassProperties(sd.clump, seedMat.density);
        const Mat3 rot = sd.pose.linear();
        const Vec3 c = sd.pose * mp.centreOfMass;
        MultisphereTemplate ms;
        for (const auto& e : sd.clump.centres) ms.centres.push_back(rot * (e - mp.centreOfMass));
        ms.radii = sd.clump.radii;
        ms.mass = mp.mass;
        ms.inertia = rot * mp.inertia * rot.transpose();
        ms.density = seedMat.density;
        in += oneClumpInsertion(k, ms, c, h);
      }
      in += "fix ms all multisphere\n";
      step0 = 1;
    }
    const auto chunk = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(rigs::PilingSettings::cCheckEvery / dt)));
    const auto restSteps = static_cast<std::int64_t>(std::llround(s.restS / dt));
    const auto maxStep = step0 + static_cast<std::int64_t>(std::ceil(s.maxTimeS / dt));
    const auto settleMaxStep = step0 + static_cast<std::int64_t>(std::ceil(s.settleMaxS / dt));
    const auto liftSteps = static_cast<std::int64_t>(std::ceil(liftTravel / (s.liftSpeed * dt)));
    in += fmt::format("thermo {}\n", std::max<std::int64_t>(1, chunk * 25));
    if (!single) {
      in += "run 1\n";
      for (std::size_t k = 0; k < nSeeds; ++k) in += fmt::format("unfix ins{}\n", k);
    }
    // The fastest seed: the fastest seed element sphere (ours: the fastest seed's centre of mass).
    in += "variable vs atom \"(type==1)*sqrt(vx*vx+vy*vy+vz*vz)\"\ncompute vmax all reduce max v_vs\n";
    // c_vmax in the thermo output keeps it current at every run's last step, where the checks read it.
    in += "thermo_style custom step atoms ke c_vmax cpu\nthermo_modify lost ignore norm no\n";
    in += "variable vmax equal c_vmax\nvariable natoms equal atoms\nvariable stepnow equal step\n";
    in += fmt::format("variable settled equal \"(v_vmax<{})||(step>={})\"\n", num(s.settleSpeed()), settleMaxStep);
    in += fmt::format("variable more equal \"step<{}\"\n", maxStep);
    // Stage 2, as ours: checked at the first step, then every 2 ms.
    in += "run 1 post no\n";
    in += "label settle\n";
    in += fmt::format("if \"${{natoms}} < {}\" then \"jump SELF lost\"\n", nAtoms);
    in += "if \"${settled}\" then \"jump SELF rest\"\n";
    in += "if \"${more}\" then \"jump SELF settlerun\"\njump SELF done\n";
    in += fmt::format("label settlerun\nrun {} pre no post no\njump SELF settle\n", chunk);
    in += "label rest\n";
    in += "print \"SEEDLAB: settled_step ${stepnow}\"\n";
    if (restSteps > 0) in += fmt::format("run {} pre no post no\n", restSteps);
    // Stage 3: the plate rises at the lift speed (until its bottom reaches the box's top).
    in += "variable liftstep equal ${stepnow}\nprint \"SEEDLAB: lift_step ${liftstep}\"\n";
    in += fmt::format("variable vlift equal \"(step-v_liftstep<{})*{}\"\nvariable vzero equal 0\n", liftSteps,
                      num(s.liftSpeed));
    in += "fix lift all move/mesh mesh plate linear/variable v_vzero v_vzero v_vlift\n";
    in += "run 0 post no\n";
    in += fmt::format("variable clear equal \"(step-v_liftstep)*{}*{}>{}\"\n", num(dt), num(s.liftSpeed),
                      num(chargeTop - pb.plateBottom));
    in += fmt::format("variable stillnow equal \"v_clear&&(v_vmax<{})\"\n", num(s.stillSpeed));
    in += "variable s0 equal -1\nvariable isstill equal 0\n";
    in += fmt::format("variable held equal \"(v_stepnow-v_s0)*{}>{}\"\n", num(dt), num(rigs::PilingSettings::cStillHold));
    in += "label heap\n";
    in += fmt::format("run {} pre no post no\n", chunk);
    in += fmt::format("if \"${{natoms}} < {}\" then \"jump SELF lost\"\n", nAtoms);
    in += "if \"${stillnow}\" then \"jump SELF slow\"\n";
    in += "variable s0 equal -1\njump SELF heapnext\n";
    in += "label slow\n";
    in += "if \"${s0} < 0\" then \"variable s0 equal ${stepnow}\"\n";
    in += "if \"${held} > 0\" then \"variable isstill equal 1\" \"jump SELF done\"\n";
    in += "label heapnext\n";
    in += "if \"${more}\" then \"jump SELF heap\"\njump SELF done\n";
    in += "label lost\nprint \"SEEDLAB: seed spheres left the domain\"\n";
    in += "label done\n";
    std::string fmtLine = " format \"%d %d";  // the default %g keeps 6 digits
    for (int k = 0; k < 7; ++k) fmtLine += " %.15g";
    fmtLine += "\"";
    in += fmt::format("dump final all custom 1 final.dump id type x y z vx vy vz radius\ndump_modify final sort id{}\n",
                      fmtLine);
    in += "run 0 post no\nundump final\n";
    in += "print \"SEEDLAB: end_step ${stepnow}\"\nprint \"SEEDLAB: still ${isstill}\"\n";
    if (auto ok = writeScript(caseDir, in); !ok) return std::unexpected(ok.error());
    if (ctx.stopRequested()) throw rigs::Interrupted{};
    fs::remove(caseDir / "final.dump", ec);
    ctx.progress->note(fmt::format("piling_box --engine liggghts rep {}/{}: {} seeds, {} spheres ({} bed), dt = {:.3g} s",
                                   rep + 1, s.reps, nSeeds, sphereCount, nBed, dt));
    auto report = runCase(caseDir, cScriptName, mOptions, dt, s.maxTimeS, *ctx.progress, ctx.stop);
    if (!report) return std::unexpected(report.error());
    liggghtsSeconds += report->wallSeconds;
    std::string screen;
    {
      std::ifstream f(caseDir / "screen.txt");
      std::stringstream ss;
      ss << f.rdbuf();
      screen = ss.str();
    }
    if (screen.find("SEEDLAB: seed spheres left the domain") != std::string::npos)
      return std::unexpected("piling_box --engine liggghts: seed spheres left the domain; " + report->tail);
    const double liftStep = screenValue(screen, "lift_step"), endStep = screenValue(screen, "end_step");
    const bool still = screenValue(screen, "still") == 1.0;
    if (!std::isfinite(liftStep))
      return std::unexpected(fmt::format("piling.max_time_s = {} s ends the run before the plate is lifted", s.maxTimeS));
    const double liftTime = (liftStep - static_cast<double>(step0)) * dt;
    const double endTime = (endStep - static_cast<double>(step0)) * dt;
    stepsPerSecond = endStep / std::max(1e-9, report->wallSeconds);

    auto dump = readDump(caseDir / "final.dump");
    if (!dump) return std::unexpected(dump.error());
    if (dump->empty()) return std::unexpected(fmt::format("{}: no snapshot in final.dump", caseDir.string()));
    const DumpSnapshot& last = dump->back();
    // The photograph's spheres: the bed (as given, in order), then the seeds' spheres in id order.
    rigs::HeapSpheres hs;
    double bedMoved = 0.0;
    std::map<long, const DumpAtom*> byId;
    for (const auto& a : last.atoms) byId[a.id] = &a;
    for (std::size_t i = 0; i < nBed; ++i) {
      auto it = byId.find(static_cast<long>(i) + 1);
      if (it == byId.end() || it->second->type != 2)
        return std::unexpected(fmt::format("{}: bed atom {} is missing from final.dump", caseDir.string(), i + 1));
      bedMoved = std::max(bedMoved, (it->second->x - pb.bed->centres[i]).norm());
      hs.centres.push_back(pb.bed->centres[i]);
      hs.radii.push_back(pb.bed->radii[i]);
      hs.seed.push_back(0);
    }
    std::size_t seedSpheres = 0;
    for (const auto& a : last.atoms)
      if (a.type == 1) {
        hs.centres.push_back(a.x);
        hs.radii.push_back(a.radius);
        hs.seed.push_back(1);
        ++seedSpheres;
      }
    if (seedSpheres != seeds->spheres)
      return std::unexpected(fmt::format("{}: {} seed spheres in final.dump, expected {}", caseDir.string(), seedSpheres,
                                         seeds->spheres));
    auto reading = rigs::readPilingHeap(*renderer, s, pb, hs, nSeeds, mats.seed.kind, rep);
    if (!reading) return std::unexpected(reading.error());
    if (auto ok = outputs.record(rep, *reading, nSeeds, liftTime, endTime, still, repSeed,
                                 {{"bed_max_displacement_m", bedMoved}, {"liggghts_wall_seconds", report->wallSeconds}});
        !ok)
      return std::unexpected(ok.error());
    runs.push_back({{"case", caseRel}, {"command", report->command}, {"steps", report->lastStep},
                    {"liggghts_wall_seconds", report->wallSeconds}});
    for (const char* f : {cScriptName, "floor.stl", "ends.stl", "sides.stl", "plate.stl", "log.liggghts", "screen.txt"})
      if (fs::exists(caseDir / f)) result.files.push_back(caseRel + "/" + f);
    fs::remove(caseDir / "final.dump", ec);  // read into the photograph, heap_profile.csv and result.json
    fs::remove(caseDir / "atoms.data", ec);  // the bed is in result.json's bed entry; the seeds are regenerated
  }

  rigs::pilingResultExtras(result, s, mats, pb);
  auto& x = result.extra;
  x["time_step_s"] = timeStep;
  x["rayleigh_step_seeds_s"] = rayleighSeeds;
  x["spheres"] = sphereCount;
  x["steps_per_wall_second"] = stepsPerSecond;
  x["video_frames"] = 0;
  x["liggghts"] = launchJson(mOptions, *mapping);
  x["liggghts"].update({{"seeds", singleAll ? "atoms (read_data), fix nve/sphere"
                                            : "one particletemplate/multisphere per seed, fix multisphere"},
                        {"frozen_bed", fmt::format("atoms of type soil (read_data), not integrated, density x {:g} so that "
                                                   "m* of a seed-bed contact is the seed's; bed-bed pairs excluded",
                                                   cBedDensityFactor)},
                        {"still_check", "the fastest seed element sphere (ours: the fastest seed centre of mass)"},
                        {"plate_motion", fmt::format("fix move/mesh linear/variable 0 0 {} m/s from the lift step until the "
                                                     "plate's bottom reaches the box's top",
                                                     num(s.liftSpeed))},
                        {"wall_seconds", liggghtsSeconds},
                        {"runs", runs}});
  if (mapping->approximate) x["approximate"] = true;
  return result;
}

}  // namespace dem::liggghts
