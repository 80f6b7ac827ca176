// Instruments against constructed inputs with known answers.
#include <catch2/catch.hpp>
#include <cmath>

#include "rigs/instruments.hpp"

using namespace dem;
using namespace dem::rigs;

namespace {
/// An orthographic front camera (looking along +y) with 1 px = 0.1 mm, centred on the origin.
render::Camera frontCamera(int w = 400, int h = 300) {
  return render::Camera::frontView(Vec3(0, 0, 0), 1.0e4, w, h);
}

/// Paints a disc of the key colour where the camera sees a sphere of radius r at centre c.
media::Image paintDisc(const render::Camera& cam, const Vec3& c, double r, media::Rgba8 key) {
  auto img = media::Image::filled(cam.width, cam.height, {255, 255, 255, 255});
  auto p = cam.project(c);
  double rp = r * cam.pixelsPerMetre;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      if (std::hypot(x + 0.5 - p.pixel.x(), y + 0.5 - p.pixel.y()) <= rp) img.set(x, y, key);
  return img;
}
}  // namespace

TEST_CASE("camera tracker reads a disc's lowest point, centroid and top within a pixel", "[rig][instrument]") {
  auto cam = frontCamera();
  const media::Rgba8 key{220, 30, 30, 255};
  const Vec3 c(0.0012, 0.0, 0.0031);
  const double r = 0.003;
  auto img = paintDisc(cam, c, r, key);
  const double px = 1.0 / cam.pixelsPerMetre;
  for (auto [ref, expectZ] : {std::pair{ReferencePoint::Lowest, c.z() - r}, std::pair{ReferencePoint::Centroid, c.z()},
                              std::pair{ReferencePoint::Top, c.z() + r}}) {
    CameraTracker t(cam, key, 10, ref);
    auto p = t.locate(img, 0.0);
    REQUIRE(p);
    CHECK(std::abs(p->world.z() - expectZ) <= px);
    CHECK(std::abs(p->world.x() - c.x()) <= px);
  }
  CameraTracker t(cam, {0, 255, 0, 255}, 10);
  CHECK_FALSE(t.locate(img, 0.0));  // nothing of that colour
}

TEST_CASE("repose fit recovers the angle of a straight flank", "[rig][instrument]") {
  for (double angle : {22.0, 30.0, 38.0}) {
    const double k = std::tan(angle * M_PI / 180.0), top = 0.05;
    std::vector<Eigen::Vector2d> b;
    for (double x = -0.2; x <= 0.2; x += 0.001) b.emplace_back(x, std::max(0.0, top - k * std::abs(x)));
    auto h = fitRepose(b, {});
    CHECK(h.angleDeg == Approx(angle).margin(0.05));
    CHECK(h.r2 > 0.999);
  }
}

TEST_CASE("particle heap profile on a sloped pile of spheres gives its slope within a degree", "[rig][instrument]") {
  // Spheres stacked along a 30 degree line (their tops form the flank).
  const double r = 0.004, k = std::tan(30.0 * M_PI / 180.0);
  std::vector<Vec3> c;
  std::vector<double> rad;
  for (double x = 0.0; x <= 0.2; x += 0.002) {
    double zTop = 0.12 - k * x;
    for (double z = r; z <= zTop - r + 1e-12; z += 2 * r) {
      c.emplace_back(x, 0.0, z);
      rad.push_back(r);
    }
    c.emplace_back(x, 0.0, zTop - r);
    rad.push_back(r);
  }
  auto h = profileFromParticles(c, rad, 0.002, 0.0, {});
  CHECK(h.angleDeg == Approx(30.0).margin(1.0));
}

TEST_CASE("load cell: a constant force reads exactly; a step rises with its time constant", "[rig][instrument]") {
  LoadCell cell(1000.0, 0.01);
  for (int i = 0; i <= 100; ++i) cell.update(i * 1e-4, 5.0);
  CHECK(cell.last() == Approx(5.0));
  LoadCell step(1e5, 0.01);
  double t = 0;
  step.update(0.0, 0.0);
  for (int i = 1; i <= 10000; ++i) step.update(t = i * 1e-6, 1.0);  // 10 ms = one time constant
  CHECK(step.last() == Approx(1.0 - std::exp(-1.0)).epsilon(1e-3));
  CHECK(step.samples().size() > 900);
}

TEST_CASE("rest detector latches after the hold time below the speed limit", "[rig][instrument]") {
  RestDetector d(1e-3, 0.1);
  CHECK_FALSE(d.update(0.0, 0.1));
  CHECK_FALSE(d.update(0.05, 1e-4));
  CHECK_FALSE(d.update(0.10, 2e-3));  // moved again: the clock restarts
  CHECK_FALSE(d.update(0.15, 1e-4));
  CHECK(d.update(0.26, 1e-4));
  CHECK(d.restTime() == Approx(0.26));
  CHECK(Ruler{0.5e-3}.read(0.02926) == Approx(0.0295));
}

TEST_CASE("slip detector fires at the first seed beyond the threshold", "[rig][instrument]") {
  SlipDetector s(1e-3, 0.0);
  s.reset({Vec3::Zero(), Vec3(0.01, 0, 0)});
  CHECK(s.update({Vec3(0.0009, 0, 0), Vec3(0.01, 0, 0)}) == -1);
  CHECK(s.update({Vec3(0.0009, 0, 0), Vec3(0.0111, 0, 0)}) == 1);
  CHECK(s.update({Vec3::Zero(), Vec3(0.01, 0, 0)}) == 1);  // latched
  // The camera looks down the box's normal: 2 mm along its line of sight (z) is not seen, 1.1 mm
  // across the floor (y) is.
  SlipDetector top(1e-3, 0.0);
  top.reset({Vec3::Zero()});
  CHECK(top.update({Vec3(0, 0, 2e-3)}) == -1);
  CHECK(top.update({Vec3(0, 1.1e-3, 2e-3)}) == 0);
  // In whole pixels of 0.5 mm: 1.2 mm reads as 1.0 mm (not beyond 1 mm), 1.3 mm as 1.5 mm.
  SlipDetector px(1e-3, 0.5e-3);
  px.reset({Vec3::Zero()});
  CHECK(px.update({Vec3(1.2e-3, 0, 0)}) == -1);
  CHECK(px.update({Vec3(1.3e-3, 0, 0)}) == 0);
  CHECK(Inclinometer{0.1}.read(26.5649) == Approx(26.6));
}
