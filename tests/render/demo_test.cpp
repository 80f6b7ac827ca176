// Demo frames for the README and for eyeballing (hidden tag: run with `render_tests [.demo]`).
// Writes PNGs to $SEEDLAB_DEMO_DIR (default: the system temp folder).
#include <catch2/catch.hpp>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletCollision/CollisionShapes/btTriangleMesh.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "media/compare.hpp"
#include "media/overlay.hpp"
#include "media/plot.hpp"
#include "media/png_io.hpp"
#include "scene_fixture.hpp"

using namespace dem;
using namespace dem::render;
using dem::render::test::Scene;
using dem::render::test::sharedRenderer;

namespace {
std::filesystem::path demoDir() {
  const char* d = std::getenv("SEEDLAB_DEMO_DIR");
  std::filesystem::path p = d ? d : std::filesystem::temp_directory_path();
  std::filesystem::create_directories(p);
  return p;
}
}  // namespace

TEST_CASE("demo: drop tower side view with trajectory and banner", "[.demo]") {
  Scene scene;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> j(-0.0003, 0.0003);
  // Frozen soil bed: one hexagonal layer of 1.5 mm particles, fixed.
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 14; ++k) {
      const int b = scene.add(Vec3(-0.06 + i * 0.003 + (k % 2) * 0.0015 + j(rng), -0.02 + k * 0.0028, 0.0015 + j(rng)), 0.0015);
      scene.bodyFixed[static_cast<std::size_t>(b)] = 1;
    }
  // A soybean-like clump: three overlapping spheres, one body.
  const int seedBody = static_cast<int>(scene.bodyMass.size());
  for (int s = -1; s <= 1; ++s) {
    scene.position.emplace_back(0.003 * s, 0.0, 0.040 + 0.0005 * s);
    scene.radius.push_back(0.0035);
    scene.body.push_back(seedBody);
    scene.material.push_back(1);
  }
  scene.bodyPosition.emplace_back(0.0, 0.0, 0.04);
  scene.bodyVelocity.emplace_back(0.0, 0.0, -1.2);
  scene.bodyOmega.emplace_back(0.0, 0.0, 0.0);
  scene.bodyOrientation.push_back(Quat::Identity());
  scene.bodyMass.push_back(2e-4);
  scene.bodyFixed.push_back(0);
  btBoxShape box(btVector3(0.065, 0.025, 0.01));
  WallView w;
  w.shape = &box;
  w.pose.translation() = Vec3(0.0, 0.0, -0.007);
  scene.walls.push_back(w);
  Camera cam = Camera::sideView(Vec3(0.0, 0.0, 0.025), 0.25, 20.0, 960, 720);
  RenderStyle st;
  st.scaleBar = true;
  auto img = sharedRenderer().render(scene.view(), cam, st);
  REQUIRE(img);
  std::vector<media::Point> traj;
  for (int k = 0; k <= 40; ++k) {  // a bounce: fall, rebound to 35 % of the height
    const double t = k / 40.0;
    const double z = t < 0.4 ? 0.075 - 0.070 * (t / 0.4) * (t / 0.4) : 0.005 + 0.025 * (1.0 - std::pow((t - 0.7) / 0.3, 2.0));
    const auto p = cam.project(Vec3(-0.02 + 0.04 * t, 0.0, z));
    traj.push_back({p.pixel.x(), p.pixel.y()});
  }
  {
    media::Overlay ov(*img);
    ov.banner("Drop tower: seed-soil restitution", "soybean on frozen bed, side camera 500 frames/s");
    ov.polyline(traj, {{0.85, 0.1, 0.1, 1.0}, 2.5, {6.0, 4.0}});
    for (const auto& p : traj) ov.marker(p, media::MarkerShape::Circle, 5, {0.85, 0.1, 0.1, 1});
    const std::vector<std::string> lines{"t = 0.124 s", "H1 = 200 mm", "H2 = 37.4 mm", "e = 0.432"};
    media::TextStyle ts;
    ts.anchor = media::Anchor::TopRight;
    ov.textBox({940.0, 110.0}, lines, ts);
  }
  REQUIRE(media::writePng(demoDir() / "demo_drop_tower.png", *img));
}

TEST_CASE("demo: piling heap front view coloured by speed with repose line", "[.demo]") {
  Scene scene;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double tanA = std::tan(28.0 * 3.14159265 / 180.0);
  int placed = 0;
  while (placed < 6000) {
    const double x = 0.3 * u(rng) - 0.15, y = 0.06 * u(rng) - 0.03;
    const double hMax = std::max(0.0, 0.06 - std::abs(x) * tanA);
    if (hMax <= 0.0) continue;
    const double z = hMax * std::sqrt(u(rng)) + 0.003;
    scene.add(Vec3(x, y, z), 0.0025 + 0.0008 * u(rng), Vec3(0.0, 0.0, -0.3 * u(rng) * z / 0.06));
    ++placed;
  }
  btStaticPlaneShape floor(btVector3(0, 0, 1), 0.0);
  WallView w;
  w.shape = &floor;
  scene.walls.push_back(w);
  const Camera cam = Camera::frontView(Vec3(0.0, 0.0, 0.035), 3800.0, 1280, 400);
  RenderStyle st;
  st.colorMode = ColorMode::BySpeed;
  st.colormap = media::Colormap::Turbo;
  st.scaleBar = true;
  st.planeExtent = 0.2;
  auto img = sharedRenderer().render(scene.view(), cam, st);
  REQUIRE(img);
  {
    media::Overlay ov(*img);
    const auto a = cam.project(Vec3(-0.12, 0.0, 0.06 - 0.12 * tanA + 0.003));
    const auto b = cam.project(Vec3(-0.02, 0.0, 0.06 - 0.02 * tanA + 0.003));
    ov.infiniteLine({a.pixel.x(), a.pixel.y()}, {b.pixel.x(), b.pixel.y()}, {{0, 0, 0, 1}, 2.5, {10, 6}});
    media::TextStyle ts;
    ts.size = 22;
    ts.halo = {1, 1, 1, 0.9};
    ov.text({40, 30}, "angle of repose 28.0 deg (fit)", ts);
  }
  REQUIRE(media::writePng(demoDir() / "demo_piling_front.png", *img));
}

TEST_CASE("demo: walls from Bullet shapes (cylinder rings, mesh ramp, plane) with grid", "[.demo]") {
  Scene scene;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 800; ++i) {
    const double rr = 0.028 * std::sqrt(std::abs(u(rng))), th = 3.14159 * u(rng);
    scene.add(Vec3(rr * std::cos(th), rr * std::sin(th), 0.002 + 0.018 * std::abs(u(rng))), 0.0016);
  }
  btCylinderShapeZ ring(btVector3(0.031, 0.031, 0.01));
  btTriangleMesh mesh;
  mesh.addTriangle(btVector3(0.05, -0.02, 0.0), btVector3(0.12, -0.02, 0.0), btVector3(0.05, -0.02, 0.07));
  mesh.addTriangle(btVector3(0.05, 0.02, 0.0), btVector3(0.12, 0.02, 0.0), btVector3(0.05, 0.02, 0.07));
  mesh.addTriangle(btVector3(0.05, -0.02, 0.07), btVector3(0.12, -0.02, 0.0), btVector3(0.12, 0.02, 0.0));
  mesh.addTriangle(btVector3(0.05, -0.02, 0.07), btVector3(0.12, 0.02, 0.0), btVector3(0.05, 0.02, 0.07));
  btBvhTriangleMeshShape ramp(&mesh, true);
  WallView lower, upper, rampWall;
  lower.shape = &ring;
  lower.pose.translation() = Vec3(0, 0, 0.01);
  upper.shape = &ring;
  upper.pose.translation() = Vec3(0.003, 0, 0.0205);
  rampWall.shape = &ramp;
  scene.walls = {lower, upper, rampWall};
  const Camera cam = Camera::orbitView(Vec3(0.03, 0.0, 0.015), 0.22, 25.0, 28.0, 40.0, 1280, 720);
  RenderStyle st;
  st.groundGrid = true;
  st.gridSpacing = 0.01;
  st.gridHeight = 0.0;
  st.scaleBar = true;
  st.wallOpacity = 0.3;
  std::vector<double> height(scene.radius.size());
  for (std::size_t i = 0; i < height.size(); ++i) height[i] = scene.position[i].z();
  st.colorMode = ColorMode::ByScalar;
  st.scalar = height;
  auto img = sharedRenderer().render(scene.view(), cam, st);
  REQUIRE(img);
  REQUIRE(media::writePng(demoDir() / "demo_walls.png", *img));
}

TEST_CASE("demo: plots (sweep with lab band, predicted vs actual, gap bars)", "[.demo]") {
  media::Plot sweep;
  sweep.title = "Restitution against seed-soil restitution coefficient";
  sweep.xLabel = "seed-soil e_input (-)";
  sweep.yLabel = "measured e (-)";
  auto& s = sweep.add("simulation (mean, SD)", {0.2, 0.3, 0.4, 0.5, 0.6}, {0.26, 0.33, 0.41, 0.47, 0.55});
  s.yError = {0.02, 0.03, 0.025, 0.03, 0.02};
  media::Band lab{0.40, 0.46, "lab mean +/- SD", {0.2, 0.6, 0.2, 0.25}};
  lab.yCentre = 0.43;
  sweep.bands.push_back(lab);
  REQUIRE(sweep.savePng(demoDir() / "demo_plot_sweep.png"));
  REQUIRE(sweep.saveSvg(demoDir() / "demo_plot_sweep.svg"));

  media::Plot pa;
  pa.title = "Predicted against actual angle of repose";
  pa.xLabel = "actual (deg)";
  pa.yLabel = "predicted (deg)";
  pa.width = 600;
  pa.height = 600;
  pa.add("response surface", {24.1, 26.3, 27.9, 29.5, 31.2}, {24.6, 25.9, 28.4, 29.1, 31.9}, media::SeriesKind::Scatter);
  pa.lines.push_back({media::RefLine::Kind::Identity, 0.0, "y = x"});
  REQUIRE(pa.savePng(demoDir() / "demo_plot_predicted.png"));

  media::Plot gap;
  gap.title = "Gap to the lab per rig";
  gap.yLabel = "relative gap (%)";
  gap.categories = {"drop", "tilt", "ramp", "shear", "piling"};
  gap.add("before", {0, 1, 2, 3, 4}, {18, -9, 25, 6, 12}, media::SeriesKind::Bars);
  gap.add("after", {0, 1, 2, 3, 4}, {3, -2, 5, 1, 2}, media::SeriesKind::Bars);
  gap.lines.push_back({media::RefLine::Kind::Horizontal, 0.0, "", {0, 0, 0, 1}, false});
  REQUIRE(gap.savePng(demoDir() / "demo_plot_gap.png"));
}
