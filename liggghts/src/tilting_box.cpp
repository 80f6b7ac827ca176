// The tilting box on LIGGGHTS. Per replicate: the same settings, box, seed templates and poses
// as rigs::TiltingBox (rigs/tilt_instrument.hpp: tiltSettings, BoxMotion, tiltBoxSides,
// tiltSeedLayout), the bed (the box's floor, a quad) and the four side walls (boxes) as STL
// meshes written in the box's start pose (theta0), type soil. Each seed is one atom
// (create_atoms at the exact centre) or one multisphere body (its own template with the element
// centres relative to our centre of mass in world axes at the start pose, our union mass and
// inertia, insert/pack into a 20 nm cube about the exact centre of mass). LIGGGHTS settles them
// as our engine does (0.01 s chunks until t >= tilt.settle_s and every seed's centre of mass is
// slower than 1e-3 m/s, at most tilt.settle_s + 2 s), then both meshes turn about the pivot
// axis (0, -1, 0) (fix move/mesh rotate, period 360 / rate) and the seed atoms are dumped at the
// camera's frame steps. The run is cut into chunks of at least one frame and stops one chunk
// after a seed's centre of mass has moved more than the threshold plus two pixels relative to
// the box, or at tilt.max_deg. The dumped frames go through the same box camera (box frame,
// pixel quantisation), SlipDetector and Inclinometer as our engine's run.
//
// Centres of mass inside the script: the centre of mass of a rigid body is a fixed affine
// combination of its element centres (sum w_i = 1, sum w_i r_i = 0 with r_i the element offsets;
// exact, as the centre of mass of a union of spheres lies in the affine hull of their centres),
// so x_cm = sum w_i x[id_i] and v_cm = sum w_i v[id_i] for the atom ids of the seed's elements
// (assigned in insertion order; checked against the placement dump).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "dem/clump_template.hpp"
#include "dem/settings.hpp"
#include "liggghts/case.hpp"
#include "liggghts/rigs.hpp"
#include "rigs/instruments.hpp"
#include "rigs/rig_common.hpp"
#include "rigs/tilt_instrument.hpp"
#include "rigs/tilting_box.hpp"

namespace dem::liggghts {

namespace fs = std::filesystem;

rigs::ParamSchema TiltLiggghts::schema() const { return rigs::TiltingBox().schema(); }

namespace {

constexpr double cDeg = std::numbers::pi / 180.0;

/// One seed of the case: its element spheres relative to the centre of mass (world axes at the
/// start pose), its exact centre of mass, the affine weights of its centre of mass and its atom ids.
struct CaseSeed {
  const ClumpTemplate* tpl = nullptr;
  Vec3 com = Vec3::Zero();
  std::vector<Vec3> bodyCoords;
  std::vector<double> weights;
  long firstId = 1;  ///< ids firstId .. firstId + n - 1
  MultisphereTemplate ms;
};

/// Affine weights w (sum w = 1, sum w_i r_i = 0) of minimum norm; empty if none reproduces the
/// centre of mass to 1e-12 m.
std::vector<double> affineWeights(const std::vector<Vec3>& r) {
  const auto n = static_cast<Eigen::Index>(r.size());
  Eigen::MatrixXd a(4, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a(0, i) = 1.0;
    a.block<3, 1>(1, i) = r[static_cast<std::size_t>(i)];
  }
  Eigen::Vector4d b(1.0, 0.0, 0.0, 0.0);
  const Eigen::VectorXd w = a.completeOrthogonalDecomposition().solve(b);
  Vec3 c = Vec3::Zero();
  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) c += w(i) * r[static_cast<std::size_t>(i)], sum += w(i);
  if (c.norm() > 1e-12 || std::abs(sum - 1.0) > 1e-12) return {};
  return {w.data(), w.data() + n};
}

/// "w1*q[id1]+w2*q[id2]+..." for the atom quantity q (x, y, z, vx, vy, vz).
std::string combination(const CaseSeed& s, const char* q) {
  std::string out;
  for (std::size_t i = 0; i < s.weights.size(); ++i)
    out += fmt::format("{}({})*{}[{}]", i ? "+" : "", num(s.weights[i]), q, s.firstId + static_cast<long>(i));
  return out;
}

/// "(v_<name>0 OP x) JOIN (v_<name>1 OP x) ..." over the seeds (LIGGGHTS's max() is a reduction,
/// not max(a, b)).
std::string overSeeds(const std::string& name, std::size_t n, const std::string& op, const std::string& join) {
  std::string out;
  for (std::size_t k = 0; k < n; ++k) out += fmt::format("{}(v_{}{}{})", k ? join : "", name, k, op);
  return out;
}

/// The seeds' centres of mass (and fits) in one snapshot; atoms of seed k are ids firstId...
struct SeedFits {
  std::vector<RigidFit> fits;
};
std::expected<SeedFits, std::string> fitSeeds(const DumpSnapshot& snap, const std::vector<CaseSeed>& seeds) {
  SeedFits out;
  std::map<long, const DumpAtom*> byId;
  for (const auto& a : snap.atoms) byId[a.id] = &a;
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    const CaseSeed& s = seeds[k];
    std::vector<Vec3> x, v;
    for (std::size_t i = 0; i < s.bodyCoords.size(); ++i) {
      auto it = byId.find(s.firstId + static_cast<long>(i));
      if (it == byId.end() || it->second->type != 1)
        return std::unexpected(fmt::format("LIGGGHTS dump at step {}: atom {} of seed {} is missing (spheres that leave "
                                           "the domain are lost)",
                                           snap.step, s.firstId + static_cast<long>(i), k));
      x.push_back(it->second->x);
      v.push_back(it->second->v);
    }
    RigidFit fit = fitRigid(s.bodyCoords, x, v);
    if (fit.residual > 1e-6)
      return std::unexpected(fmt::format("LIGGGHTS dump at step {}: the spheres of seed {} (atoms {}-{}) do not fit its "
                                         "template (RMS misfit {:.3g} m): atom ids are not in insertion order",
                                         snap.step, k, s.firstId, s.firstId + static_cast<long>(s.bodyCoords.size()) - 1,
                                         fit.residual));
    out.fits.push_back(fit);
  }
  return out;
}

}  // namespace

std::expected<rigs::RigResult, std::string> TiltLiggghts::run(rigs::RunContext& ctx) {
  const auto& p = ctx.params;
  const std::string preset = p.text("run.preset");
  auto tsx = rigs::tiltSettings(p);
  if (!tsx) return std::unexpected(tsx.error());
  const rigs::TiltSettings& ts = *tsx;
  const int reps = static_cast<int>(p.integer("run.reps"));
  const auto baseSeed = static_cast<std::uint64_t>(p.integer("run.random_seed"));

  auto cs = prepareOneSeedCase(p, ctx.dataDir, "tilting_box", mOptions.allowApprox);
  if (!cs) return std::unexpected(cs.error());
  rigs::SeedModel& seed = cs->seed;
  rigs::applyTiltCheckBody(p, ts, seed);
  const Material& seedMat = cs->seedMaterial;
  const Material& soilMat = cs->soilMaterial;
  const InteractionParams& seedSoil = cs->pairs[0].params;
  const ModelMapping& mapping = cs->mapping;
  // The time step of our engine's run (the check body's radius, as TiltingBox chooses it).
  auto dtx = rigs::chooseTimeStep(p, {seedMat, soilMat}, seed.minRadius, 0.4);
  if (!dtx) return std::unexpected(dtx.error());
  const double dt = *dtx;
  auto grid = rigs::tiltGrid(ts, seed);
  if (!grid) return std::unexpected(grid.error());
  const double mu = seedSoil.staticFriction;

  // The domain: every place the box (floor, walls and 3 cm above them) reaches between the start
  // and the maximum angle, plus 5 mm.
  const rigs::BoxMotion box0 = rigs::tiltBoxMotion(ts);
  const double wallT = rigs::cTiltWallThickness, wallH = rigs::cTiltWallHeight;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (int a = 0; a <= 32; ++a) {
    const double th = (ts.startDeg + (ts.maxDeg - ts.startDeg) * a / 32.0) * cDeg;
    const Mat3 r = Eigen::AngleAxisd(-th, Vec3::UnitY()).toRotationMatrix();
    for (double bx : {-wallT - 0.005, ts.boxLength + wallT + 0.005})
      for (double by : {-0.5 * ts.boxWidth - wallT - 0.005, 0.5 * ts.boxWidth + wallT + 0.005})
        for (double bz : {-0.005, wallH + 0.03}) {
          const Vec3 w = box0.pivot + r * Vec3(bx, by, bz);
          lo = lo.cwiseMin(w);
          hi = hi.cwiseMax(w);
        }
  }
  lo -= Vec3::Constant(0.005);
  hi += Vec3::Constant(0.005);

  rigs::RigResult result;
  result.rig = "tilting_box";
  result.quantity = "static_friction";
  result.unit = "1";
  result.preset = preset;
  result.engine = cEngineName;
  rigs::Series thetaInst, thetaTruth;
  nlohmann::json runs = nlohmann::json::array();
  double liggghtsSeconds = 0.0;
  const auto settleChunk = static_cast<std::int64_t>(std::llround(0.01 / dt));
  const auto frameSteps = static_cast<std::int64_t>(std::ceil(1.0 / (ts.fps * dt)));
  const auto tiltChunk = std::max<std::int64_t>(frameSteps, static_cast<std::int64_t>(std::llround(0.02 / dt)));
  const auto tiltSteps = static_cast<std::int64_t>(std::ceil(ts.tiltTime() / dt));
  const auto settleMaxSteps = static_cast<std::int64_t>(std::ceil((ts.settleTime + 2.0) / dt));
  const double stopDistance = ts.threshold + 2.0 * ts.pixel;

  for (int rep = 0; rep < reps; ++rep) {
    rigs::BoxMotion box = box0;
    const Pose start = box.boxPose(0.0);
    const Mat3 r0 = start.linear();
    std::vector<CaseSeed> seeds;
    long nextId = 1;
    bool single = true;
    for (const rigs::TiltSeedPose& sp : rigs::tiltSeedLayout(p, ts, *grid, seed, rep, 0.0)) {
      CaseSeed s;
      s.tpl = sp.tpl;
      const MassProperties mp = computeMassProperties(*sp.tpl, seedMat.density);
      const Pose world = start * sp.local;
      const Mat3 rot = world.linear();
      const bool one = sp.tpl->radii.size() == 1;
      single = single && one;
      // Our engine puts a sphere's centre at the pose's origin and a clump's centre of mass at pose * com.
      s.com = one ? Vec3(world.translation()) : Vec3(world * mp.centreOfMass);
      for (const auto& c : sp.tpl->centres) s.bodyCoords.push_back(one ? Vec3::Zero() : Vec3(rot * (c - mp.centreOfMass)));
      s.weights = one ? std::vector<double>{1.0} : affineWeights(s.bodyCoords);
      if (s.weights.empty())
        return std::unexpected("tilting_box --engine liggghts: the seed's centre of mass is not an affine combination "
                               "of its element centres");
      s.firstId = nextId;
      nextId += static_cast<long>(sp.tpl->radii.size());
      s.ms.centres = s.bodyCoords;
      s.ms.radii = sp.tpl->radii;
      s.ms.mass = mp.mass;
      s.ms.inertia = rot * mp.inertia * rot.transpose();
      s.ms.density = seedMat.density;
      seeds.push_back(std::move(s));
    }
    const std::size_t nSeeds = seeds.size();

    const std::string caseRel = fmt::format("liggghts/rep{}", rep);
    const fs::path caseDir = ctx.outDir / caseRel;
    std::error_code ec;
    fs::create_directories(caseDir, ec);
    if (ec) return std::unexpected(fmt::format("cannot create '{}': {}", caseDir.string(), ec.message()));
    // The bed: the box's floor under the walls too; the walls: four boxes; both in the start pose.
    {
      const Vec3 c = start * rigs::tiltBoxCentre(ts);
      if (auto ok = writeStl(caseDir / "bed.stl", "bed",
                             quad(c, r0 * Vec3::UnitX(), r0 * Vec3::UnitY(), 0.5 * ts.boxLength + wallT,
                                  0.5 * ts.boxWidth + wallT));
          !ok)
        return std::unexpected(ok.error());
      std::vector<Triangle> walls;
      for (const auto& [centre, half] : rigs::tiltBoxSides(ts)) {
        auto b = liggghts::box(start * centre, half, r0);
        walls.insert(walls.end(), b.begin(), b.end());
      }
      if (auto ok = writeStl(caseDir / "walls.stl", "walls", walls); !ok) return std::unexpected(ok.error());
    }
    const double skin = std::max(0.1 * seed.minRadius, 2e-4);
    std::string in;
    in += fmt::format("# seedlab tilting_box on LIGGGHTS 3.8: replicate {} ({} {} seed(s){}), written by seedlab\n", rep,
                      nSeeds, seed.kind, ts.flatClump ? ", flat_clump check body" : "");
    in += scriptPreamble();
    in += fmt::format("region domain block {} {} {} {} {} {} units box\ncreate_box 2 domain\n", num(lo.x()), num(hi.x()),
                      num(lo.y()), num(hi.y()), num(lo.z()), num(hi.z()));
    in += fmt::format("neighbor {} bin\nneigh_modify delay 0\n", num(skin));
    in += materialBlock(cs->types, cs->pairs, mapping);
    in += fmt::format("timestep {}\n", num(dt));
    in += gravityFix();
    const std::vector<MeshWall> meshes{{"bed", 2}, {"walls", 2}};
    in += meshSurfaces(meshes) + meshWallFix("wall", "all", meshes, mapping);
    // The seeds, in layout order (atom ids in that order).
    std::int64_t step0 = 0;
    if (single) {
      for (std::size_t k = 0; k < nSeeds; ++k) {
        const Vec3& c = seeds[k].com;
        in += fmt::format("create_atoms 1 single {} {} {} units box\n", num(c.x()), num(c.y()), num(c.z()));
        in += fmt::format("set atom {} diameter {} density {}\n", seeds[k].firstId, num(2.0 * seeds[k].tpl->radii[0]),
                          num(seedMat.density));
      }
      in += "fix integrate all nve/sphere\n";
    } else {
      const double h = 1e-8;  // a 20 nm cube about the exact centre of mass
      for (std::size_t k = 0; k < nSeeds; ++k) {
        const Vec3& c = seeds[k].com;
        in += oneClumpInsertion(k, seeds[k].ms, c, h);
      }
      in += "fix ms all multisphere\n";
      step0 = 1;
    }
    in += "thermo_style custom step atoms ke cpu\nthermo_modify lost ignore norm no\n";
    in += fmt::format("thermo {}\n", std::max<std::int64_t>(1, settleChunk * 10));
    if (!single) {
      in += "run 1\n";
      for (std::size_t k = 0; k < nSeeds; ++k) in += fmt::format("unfix ins{}\n", k);
    }
    std::string fmtLine = " format \"%d %d";  // the default %g keeps 6 digits
    for (int k = 0; k < 7; ++k) fmtLine += " %.15g";
    fmtLine += "\"";
    const std::string columns = "id type x y z vx vy vz radius";
    in += fmt::format("dump placed all custom 1 placed.dump {}\ndump_modify placed sort id{}\n", columns, fmtLine);
    // Every seed's centre of mass (x, y, z) and speed.
    for (std::size_t k = 0; k < nSeeds; ++k) {
      for (const char* q : {"x", "y", "z"})
        in += fmt::format("variable c{}{} equal \"{}\"\n", q, k, combination(seeds[k], q));
      in += fmt::format("variable speed{} equal \"sqrt(({})^2+({})^2+({})^2)\"\n", k, combination(seeds[k], "vx"),
                        combination(seeds[k], "vy"), combination(seeds[k], "vz"));
    }
    in += "variable natoms equal atoms\nvariable stepnow equal step\n";
    in += fmt::format("variable settledok equal \"(step>={})&&{}\"\n",
                      step0 + static_cast<std::int64_t>(std::ceil(ts.settleTime / dt - 1e-9)),
                      overSeeds("speed", nSeeds, "<0.001", "&&"));
    in += fmt::format("variable settlemore equal \"step<{}\"\n", step0 + settleMaxSteps);
    in += "run 0 post no\nundump placed\n";
    // Settling, as our engine: 0.01 s chunks until t >= tilt.settle_s and every seed slower than 1e-3 m/s.
    in += "label settle\n";
    in += fmt::format("run {} pre no post no\n", settleChunk);
    in += fmt::format("if \"${{natoms}} < {}\" then \"jump SELF lost\"\n", nextId - 1);
    in += "if \"${settledok}\" then \"jump SELF settled\"\n";
    in += "if \"${settlemore}\" then \"jump SELF settle\"\n";
    in += "print \"SEEDLAB: the seeds did not settle (seed 0 at ${speed0} m/s)\"\njump SELF done\n";
    in += "label settled\n";
    // The tilt: both meshes about the pivot axis, right-handed about -y, from this step on.
    const double period = 360.0 / ts.rateDeg;
    for (const char* m : {"bed", "walls"})
      in += fmt::format("fix move{} all move/mesh mesh {} rotate origin {} {} {} axis 0 -1 0 period {}\n", m, m,
                        num(box.pivot.x()), num(box.pivot.y()), num(box.pivot.z()), num(period));
    in += "variable tstart equal ${stepnow}\n";
    in += fmt::format("variable tend equal ${{stepnow}}+{}\n", tiltSteps);
    // The box camera's frame clock: frame k at the first step at or after k / fps since the tilt start.
    in += fmt::format("variable nextframe equal ceil((floor((step-v_tstart)*{}*{}+1e-6)+1)/{}/{}-1e-6)+v_tstart\n",
                      num(dt), num(ts.fps), num(ts.fps), num(dt));
    in += fmt::format("dump frames all custom 1 frames.dump {}\ndump_modify frames sort id every v_nextframe first yes{}\n",
                      columns, fmtLine);
    // The stop check: a seed's centre of mass moved more than the threshold + 2 pixels in the box frame.
    in += fmt::format("variable th equal \"{}+{}*(step-v_tstart)*{}\"\n", num(box.theta0), num(box.rate), num(dt));
    for (std::size_t k = 0; k < nSeeds; ++k) {
      const std::string dx = fmt::format("(v_cx{}-({}))", k, num(box.pivot.x()));
      const std::string dz = fmt::format("(v_cz{}-({}))", k, num(box.pivot.z()));
      in += fmt::format("variable bx{} equal \"cos(v_th)*{}+sin(v_th)*{}\"\n", k, dx, dz);
      in += fmt::format("variable bz{} equal \"-sin(v_th)*{}+cos(v_th)*{}\"\n", k, dx, dz);
      in += fmt::format("variable bx0{} equal ${{bx{}}}\nvariable by0{} equal ${{cy{}}}\nvariable bz0{} equal ${{bz{}}}\n", k,
                        k, k, k, k, k);
      in += fmt::format("variable disp{} equal \"sqrt((v_bx{}-v_bx0{})^2+(v_cy{}-v_by0{})^2+(v_bz{}-v_bz0{})^2)\"\n", k, k,
                        k, k, k, k, k);
    }
    in += fmt::format("variable slipnow equal \"{}\"\nvariable tiltmore equal \"step<v_tend\"\n",
                      overSeeds("disp", nSeeds, ">" + num(stopDistance), "||"));
    in += "run 0 post no\n";
    in += "label tilt\n";
    in += fmt::format("run {} pre no post no\n", tiltChunk);
    in += fmt::format("if \"${{natoms}} < {}\" then \"jump SELF lost\"\n", nextId - 1);
    in += "if \"${slipnow}\" then \"jump SELF slipped\"\n";
    in += "if \"${tiltmore}\" then \"jump SELF tilt\"\njump SELF done\n";
    in += fmt::format("label slipped\nrun {} pre no post no\njump SELF done\n", tiltChunk);
    in += "label lost\nprint \"SEEDLAB: seed spheres left the domain\"\n";
    in += "label done\n";
    if (auto ok = writeScript(caseDir, in); !ok) return std::unexpected(ok.error());
    if (ctx.stopRequested()) throw rigs::Interrupted{};
    fs::remove(caseDir / "frames.dump", ec);
    auto report = runCase(caseDir, cScriptName, mOptions, dt, ts.settleTime + ts.tiltTime(), *ctx.progress, ctx.stop);
    if (!report) return std::unexpected(report.error());
    liggghtsSeconds += report->wallSeconds;
    if (report->tail.find("SEEDLAB: the seeds did not settle") != std::string::npos)
      return std::unexpected(fmt::format("tilting_box --engine liggghts: the seeds did not settle at tilt.start_deg = {} "
                                         "deg within {:.1f} s (start below the slip angle); {}",
                                         ts.startDeg, ts.settleTime + 2.0, report->tail));
    if (report->tail.find("SEEDLAB: seed spheres left the domain") != std::string::npos)
      return std::unexpected("tilting_box --engine liggghts: seed spheres left the domain; " + report->tail);

    // The placement: every element where our engine puts it.
    double placeOffset = 0.0;
    {
      auto placed = readDump(caseDir / "placed.dump");
      if (!placed) return std::unexpected(placed.error());
      if (placed->empty()) return std::unexpected(fmt::format("{}: no seed in the placement dump", caseDir.string()));
      auto f = fitSeeds(placed->front(), seeds);
      if (!f) return std::unexpected(f.error());
      for (std::size_t k = 0; k < nSeeds; ++k) placeOffset = std::max(placeOffset, (f->fits[k].position - seeds[k].com).norm());
      if (!(placeOffset < 1e-6))
        return std::unexpected(fmt::format("tilting_box --engine liggghts: a seed was placed {:.3g} m from its pose "
                                           "(more than 1 um)",
                                           placeOffset));
    }
    auto dump = readDump(caseDir / "frames.dump");
    if (!dump) return std::unexpected(dump.error());
    if (dump->empty()) return std::unexpected(fmt::format("{}: no frame in the camera dump", caseDir.string()));

    // The box camera on the dumped frames; the first frame is the tilt's start.
    const std::int64_t stepStart = dump->front().step;
    box.tStart = static_cast<double>(stepStart - step0) * dt;
    const double settleTime = box.tStart;
    rigs::SlipDetector detector(ts.threshold, ts.pixel);
    rigs::Inclinometer incl{ts.inclinometerResolution};
    std::vector<Vec3> startB;
    std::vector<Mat3> startRotB;
    std::vector<double> startHeight;
    int slipped = -1;
    double thetaSlipTrue = std::nan(""), thetaSlipRead = std::nan(""), tSlip = std::nan("");
    std::vector<double> dispAtSlip(nSeeds, 0.0), turnAtSlip(nSeeds, 0.0);
    std::vector<std::vector<double>> csvRows;
    std::int64_t lastStep = -1;
    for (const auto& snap : *dump) {
      if (snap.step <= lastStep) continue;  // a snapshot repeated at a run boundary
      lastStep = snap.step;
      const double t = static_cast<double>(snap.step - step0) * dt;
      if (t - box.tStart > ts.tiltTime() + dt) break;  // past tilt.max_deg (the last chunk's overrun)
      auto f = fitSeeds(snap, seeds);
      if (!f) return std::unexpected(f.error());
      const double angleDeg = box.angle(t) / cDeg;
      const Mat3 rt = box.rotation(t).transpose();
      std::vector<Vec3> nowB;
      std::vector<Mat3> rotB;
      for (const auto& fit : f->fits) {
        nowB.push_back(box.toBox(fit.position, t));
        rotB.push_back(rt * fit.orientation.toRotationMatrix());
      }
      if (snap.step == stepStart) {
        startB = nowB;
        startRotB = rotB;
        for (const Vec3& b : nowB) startHeight.push_back(b.z());
        detector.reset(startB);
      }
      const int s = detector.update(nowB);
      if (rep == 0) {
        std::vector<double> row{t - box.tStart, angleDeg, incl.read(angleDeg)};
        for (std::size_t k = 0; k < nSeeds; ++k) row.push_back((nowB[k] - startB[k]).norm());
        csvRows.push_back(std::move(row));
      }
      if (s >= 0) {
        slipped = s;
        tSlip = t;
        thetaSlipTrue = angleDeg;
        thetaSlipRead = incl.read(angleDeg);
        for (std::size_t k = 0; k < nSeeds; ++k) {
          dispAtSlip[k] = (nowB[k] - startB[k]).norm();
          turnAtSlip[k] = Eigen::AngleAxisd(rotB[k] * startRotB[k].transpose()).angle();
        }
        break;
      }
    }
    if (slipped < 0)
      return std::unexpected(fmt::format("tilting_box --engine liggghts: no seed slipped up to tilt.max_deg = {} deg "
                                         "(LIGGGHTS ran to step {})",
                                         ts.maxDeg, lastStep));
    // Slid or rolled, from the kinematics (no contact forces are read back): a seed rolling
    // without slip on the bed turns by its displacement over its centre's height.
    const auto si = static_cast<std::size_t>(slipped);
    const double disp = dispAtSlip[si];
    const double rollFraction = single || disp <= 0.0 ? std::nan("") : turnAtSlip[si] * startHeight[si] / disp;
    const std::string mode = single ? "unknown" : (rollFraction > 0.5 ? "rolled" : "slid");
    thetaInst.values.push_back(thetaSlipRead);
    thetaTruth.values.push_back(std::nan(""));
    result.instrument.values.push_back(std::tan(thetaSlipRead * cDeg));
    result.truth.values.push_back(std::nan(""));
    nlohmann::json seedsJson = nlohmann::json::array();
    for (std::size_t k = 0; k < nSeeds; ++k)
      seedsJson.push_back({{"displacement_at_detection_mm", dispAtSlip[k] * 1e3},
                           {"turn_at_detection_deg", turnAtSlip[k] / cDeg},
                           {"template", seeds[k].tpl->name}});
    result.extra["replicates"].push_back({{"theta_instrument_deg", thetaSlipRead},
                                          {"theta_box_at_detection_deg", thetaSlipTrue},
                                          {"theta_truth_deg", std::nan("")},
                                          {"mu_instrument", std::tan(thetaSlipRead * cDeg)},
                                          {"mu_truth", std::nan("")},
                                          {"slipped_seed", slipped},
                                          {"mode", mode},
                                          {"roll_to_displacement_ratio", rollFraction},
                                          {"detection_time_after_tilt_start_s", tSlip - box.tStart},
                                          {"settle_time_s", settleTime},
                                          {"placement_offset_m", placeOffset},
                                          {"random_seed", baseSeed + static_cast<std::uint64_t>(rep)},
                                          {"seeds", seedsJson}});
    runs.push_back({{"case", caseRel}, {"command", report->command}, {"steps", report->lastStep},
                    {"liggghts_wall_seconds", report->wallSeconds}});
    for (const char* f : {cScriptName, "bed.stl", "walls.stl", "log.liggghts", "screen.txt"})
      if (fs::exists(caseDir / f)) result.files.push_back(caseRel + "/" + f);
    fs::remove(caseDir / "frames.dump", ec);  // fully read into result.json / tilt.csv
    fs::remove(caseDir / "placed.dump", ec);
    if (rep == 0) {
      if (auto ok = rigs::writeTiltCsv(ctx.outDir / "tilt.csv", nSeeds, csvRows); !ok)
        return std::unexpected("tilting_box: " + ok.error());
      result.files.push_back("tilt.csv");
    }
  }

  result.readingNotes.push_back("truth: not available on LIGGGHTS (our engine's truth is the friction-limit angle from "
                                "the contact forces, which are not read back); the truth values are NaN, the box angle "
                                "at the detection is extra.replicates[].theta_box_at_detection_deg");
  auto& x = result.extra;
  x["theta_deg"] = {{"instrument", {{"values", thetaInst.values}, {"mean", thetaInst.mean()}, {"sd", thetaInst.sd()}}},
                    {"truth", {{"values", thetaTruth.values}, {"mean", thetaTruth.mean()}, {"sd", thetaTruth.sd()}}}};
  x["video_frames"] = 0;
  x["time_step_s"] = dt;
  x["bed"] = "plane";
  x["seed"] = {{"kind", seed.kind}, {"check_body", p.text("tilt.check_body")}, {"length_m", seed.length},
               {"spheres", seed.variants.front().radii.size()}};
  x["camera"] = {{"fps", ts.fps}, {"pixel_size_m", ts.pixel}};
  x["materials"] = {{seed.material, rigs::materialJson(seedMat)}, {"soil", rigs::materialJson(soilMat)}};
  x["interactions"] = {{seed.material + "-soil", rigs::interactionJson(seedSoil)}};
  x["preset_values"] = {{"tilt.rate_deg_s", ts.rateDeg}, {"tilt.start_deg", ts.startDeg},
                        {"tilt.box_length_m", ts.boxLength}, {"tilt.box_width_m", ts.boxWidth}};
  x["detection_theory"] = rigs::tiltDetectionTheory(ts, mu);
  x["truth_note"] = "no contact forces are read back from LIGGGHTS: truth = NaN; mode (slid / rolled) is kinematic: "
                    "rolled if the seed's turn relative to the box times its centre's height exceeds half its "
                    "displacement (our engine: the contact-point slip distance)";
  x["liggghts"] = launchJson(mOptions, mapping);
  x["liggghts"].update({{"settle_chunk_s", static_cast<double>(settleChunk) * dt},
                        {"stop_check_interval_s", static_cast<double>(tiltChunk) * dt},
                        {"stop_distance_m", stopDistance},
                        {"mesh_motion", fmt::format("fix move/mesh rotate origin (pivot) axis 0 -1 0 period {} s", num(360.0 / ts.rateDeg))},
                        {"wall_seconds", liggghtsSeconds},
                        {"runs", runs}});
  if (mapping.approximate) x["approximate"] = true;
  return result;
}

}  // namespace dem::liggghts
