// SphereDrop. The instrument samples the sphere's lowest point at the camera's frame times and
// quantises it to the camera's pixel scale, as a camera reading of an ideal silhouette would;
// it therefore misses the true apex by up to half a frame interval (biased low), which is the
// sampling error the drop tower's camera instrument studies in full.
#include "rigs/sphere_drop.hpp"

#include <btBulletCollisionCommon.h>

#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "dem/timestep.hpp"
#include "dem/world.hpp"
#include "rig_film.hpp"

namespace dem::rigs {

ParamSchema SphereDrop::schema() const {
  ParamSchema s = commonSchema();
  s.real("drop.height_m", 0.2, 0.0, 10.0, "m", "drop height H1 of the sphere's lowest point above the plane", true);
  s.real("drop.diameter_m", 0.006, 1e-4, 0.1, "m", "sphere diameter", true);
  s.real("drop.restitution", 0.5, 0.0, 1.0, "1", "sphere-plane restitution coefficient e", true);
  s.real("drop.friction", 0.5, 0.0, 10.0, "1", "sphere-plane static friction");
  s.real("drop.max_time_s", 2.0, 0.0, 60.0, "s", "time limit of one replicate", true);
  s.real("sphere.density_kg_m3", 1370.0, 1.0, 1e5, "kg/m^3", "sphere density", true);
  s.real("sphere.shear_modulus_Pa", 1.768e7, 0.0, 1e12, "Pa", "sphere shear modulus", true);
  s.real("sphere.poisson", 0.4, 0.0, 0.5, "1", "sphere Poisson ratio");
  s.real("plane.shear_modulus_Pa", 2.73e6, 0.0, 1e12, "Pa", "plane (soil) shear modulus", true);
  s.real("plane.poisson", 0.2, 0.0, 0.5, "1", "plane (soil) Poisson ratio");
  s.real("camera.fps", 500.0, 1.0, 1e6, "1/s", "camera frame rate of the instrument");
  s.real("camera.pixel_mm", 0.2, 1e-4, 10.0, "mm", "camera pixel size in the object plane", true);
  s.setDefault("video.fps", 30.0);
  s.setDefault("video.slowmo", 10.0);
  return s;
}

namespace {

struct DropReplicate {
  double eInstrument = std::nan("");
  double eTruth = std::nan("");
  double h2Instrument = std::nan("");
  double h2Truth = std::nan("");
  std::vector<std::array<double, 3>> track;  // t, camera height, true height (m)
};

}  // namespace

std::expected<RigResult, std::string> SphereDrop::run(RunContext& ctx) {
  const auto& p = ctx.params;
  const double h1 = p.real("drop.height_m");
  const double radius = 0.5 * p.real("drop.diameter_m");
  const double fps = p.real("camera.fps");
  const double pixel = p.real("camera.pixel_mm") * 1e-3;
  const int reps = static_cast<int>(p.integer("run.reps"));

  WorldSettings ws;
  ws.threads = 1;
  World probe(ws);
  Material sphereMat{.name = "sphere", .density = p.real("sphere.density_kg_m3"),
                     .shearModulus = p.real("sphere.shear_modulus_Pa"), .poisson = p.real("sphere.poisson")};
  Material planeMat{.name = "plane", .density = 1950.0, .shearModulus = p.real("plane.shear_modulus_Pa"),
                    .poisson = p.real("plane.poisson")};
  double rayleigh = rayleighTimeStep(sphereMat, radius);
  double dt = p.real("engine.time_step_s");
  if (dt == 0.0) dt = p.real("engine.time_step_fraction") * rayleigh;

  RigResult result;
  result.quantity = "restitution";
  result.unit = "1";
  result.preset = p.text("run.preset");
  RigFilm film(ctx, "sphere_drop");

  for (int rep = 0; rep < reps; ++rep) {
    ws.timeStep = dt;
    World world(ws);
    if (auto ok = world.setTimeStep(dt); !ok) return std::unexpected("engine.time_step_s: " + ok.error());
    MaterialId ms = world.addMaterial(sphereMat);
    MaterialId mp = world.addMaterial(planeMat);
    InteractionParams ip;
    ip.restitution = p.real("drop.restitution");
    ip.staticFriction = p.real("drop.friction");
    ip.rollingFriction = 0.0;
    world.setInteraction(ms, mp, ip);
    world.setInteraction(ms, ms, ip);
    WallDef floor;
    floor.shape = std::make_shared<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
    floor.material = mp;
    floor.name = "plane";
    world.addWall(std::move(floor));
    BodyIndex b = world.addSphere(Vec3(0, 0, h1 + radius), radius, ms);

    DropReplicate r;
    bool inContact = false, impacted = false, rebounded = false;
    double vBefore = 0.0, apexTruth = 0.0, apexCamera = -1.0;
    double nextFrame = 0.0;
    const double tMax = p.real("drop.max_time_s");
    if (rep == 0) film.begin(world.view(), Vec3(0, 0, 0.5 * h1), 1.25 * h1);
    ctx.progress->start(fmt::format("sphere_drop rep {}/{}", rep + 1, reps), tMax);
    while (world.time() < tMax) {
      if (ctx.stopRequested()) throw Interrupted{};
      double vz = world.view().bodies.velocity[static_cast<std::size_t>(b)].z();
      if (auto ok = world.step(); !ok) return std::unexpected("engine: " + ok.error().message);
      auto v = world.view();
      double z = v.bodies.position[static_cast<std::size_t>(b)].z() - radius;  // lowest point
      bool touching = z < 0.0;
      if (touching && !inContact && !impacted) vBefore = vz;
      if (!touching && inContact && !impacted) {
        impacted = true;
        r.eTruth = v.bodies.velocity[static_cast<std::size_t>(b)].z() / -vBefore;
      }
      inContact = touching;
      if (impacted) apexTruth = std::max(apexTruth, z);
      if (world.time() >= nextFrame) {
        double zCam = std::round(z / pixel) * pixel;  // the camera quantises to whole pixels
        r.track.push_back({world.time(), zCam, z});
        if (impacted) apexCamera = std::max(apexCamera, zCam);
        nextFrame += 1.0 / fps;
      }
      if (rep == 0) film.frame(world.view(), fmt::format("t = {:.3f} s", world.time()));
      // Done once the sphere is falling again after the rebound apex.
      if (impacted && v.bodies.velocity[static_cast<std::size_t>(b)].z() < 0.0) rebounded = true;
      if (rebounded && z < 0.5 * apexTruth) break;
      ctx.progress->update(world.time(), world.stepCount());
    }
    ctx.progress->finish();
    if (!impacted) return std::unexpected(fmt::format("the sphere did not bounce within drop.max_time_s = {} s", tMax));
    r.h2Truth = apexTruth;
    r.h2Instrument = std::max(apexCamera, 0.0);
    r.eInstrument = std::sqrt(r.h2Instrument / h1);
    result.instrument.values.push_back(r.eInstrument);
    result.truth.values.push_back(r.eTruth);
    result.extra["replicates"].push_back({{"H2_instrument_mm", r.h2Instrument * 1e3},
                                          {"H2_truth_mm", r.h2Truth * 1e3},
                                          {"e_from_H2_truth", std::sqrt(r.h2Truth / h1)},
                                          {"e_velocity_ratio", r.eTruth}});
    if (rep == 0) {
      std::ofstream csv(ctx.outDir / "trajectory.csv");
      csv << "t_s,height_camera_m,height_true_m\n";
      for (const auto& row : r.track) csv << fmt::format("{:.6f},{:.6e},{:.6e}\n", row[0], row[1], row[2]);
      result.files.push_back("trajectory.csv");
      film.finish(world.view(),
                  fmt::format("H2 = {:.2f} mm, e = sqrt(H2/H1) = {:.3f}", r.h2Instrument * 1e3, r.eInstrument),
                  result.files);
    }
  }
  result.extra["video_frames"] = film.framesWritten();
  result.extra["film_seconds"] = film.seconds();  // rendering + encoding, to compare with extra.wall_seconds
  result.extra["time_step_s"] = dt;
  result.extra["rayleigh_step_s"] = rayleigh;
  result.extra["H1_m"] = h1;
  return result;
}

}  // namespace dem::rigs
