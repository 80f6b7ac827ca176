// Renderer acceptance tests (issue 5): the silhouette of a known sphere against the camera
// model, occlusion order, and culling that never changes the picture.
#include <catch2/catch.hpp>

#include <BulletCollision/CollisionShapes/btBoxShape.h>

#include <cmath>
#include <numbers>
#include <random>

#include "scene_fixture.hpp"

using namespace dem;
using namespace dem::render;
using dem::render::test::Scene;
using dem::render::test::sharedRenderer;

namespace {

bool isBackground(const media::Rgba8& p) { return p.r == 255 && p.g == 255 && p.b == 255; }

struct Silhouette {
  double cx = 0, cy = 0, area = 0;
  double minX = 1e9, maxX = -1e9, minY = 1e9, maxY = -1e9;
};

Silhouette silhouette(const media::Image& img) {
  Silhouette s;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (!isBackground(img.at(x, y))) {
        s.cx += x + 0.5;
        s.cy += y + 0.5;
        s.area += 1;
        s.minX = std::min(s.minX, x + 0.0);
        s.maxX = std::max(s.maxX, x + 1.0);
        s.minY = std::min(s.minY, y + 0.0);
        s.maxY = std::max(s.maxY, y + 1.0);
      }
  if (s.area > 0) {
    s.cx /= s.area;
    s.cy /= s.area;
  }
  return s;
}

RenderStyle flatStyle() {
  RenderStyle st;
  st.lighting = false;
  st.colorMode = ColorMode::Uniform;
  st.uniformColor = {0.2, 0.3, 0.8, 1.0};
  st.showWalls = false;
  return st;
}

}  // namespace

TEST_CASE("orthographic silhouette matches the camera model", "[render]") {
  Scene scene;
  const Vec3 c(0.012, 0.003, 0.0055);
  const double r = 0.004;
  scene.add(c, r);
  const Camera cam = Camera::frontView(Vec3(0.0, 0.0, 0.0), 10000.0, 400, 300);
  auto img = sharedRenderer().render(scene.view(), cam, flatStyle());
  REQUIRE(img);
  const Silhouette s = silhouette(*img);
  // Camera model: x = W/2 + s*x_world, y = H/2 - s*z_world, radius = s*r.
  const double ex = 200.0 + 10000.0 * c.x(), ey = 150.0 - 10000.0 * c.z(), er = 10000.0 * r;
  CHECK(std::abs(s.cx - ex) < 1.0);
  CHECK(std::abs(s.cy - ey) < 1.0);
  CHECK(std::abs(std::sqrt(s.area / std::numbers::pi) - er) < 1.0);
  CHECK(std::abs(0.5 * (s.maxX - s.minX) - er) < 1.0);
  CHECK(std::abs(0.5 * (s.maxY - s.minY) - er) < 1.0);
  const ProjectedPoint p = cam.project(c);
  CHECK(std::abs(p.pixel.x() - ex) < 1e-9);
  CHECK(std::abs(p.pixel.y() - ey) < 1e-9);
}

TEST_CASE("perspective silhouette matches a ray-cast of the camera model", "[render]") {
  Scene scene;
  const Vec3 c(0.035, 0.01, -0.02);  // off-axis: the silhouette is an ellipse
  const double r = 0.006;
  scene.add(c, r);
  const Camera cam = Camera::sideView(Vec3(0.0, 0.0, 0.0), 0.25, 30.0, 320, 240);
  DepthImage depth;
  auto img = sharedRenderer().render(scene.view(), cam, flatStyle(), &depth);
  REQUIRE(img);
  const Silhouette s = silhouette(*img);
  const ProjectedPoint p = cam.project(c);
  CHECK(std::abs(s.cx - p.pixel.x()) < 1.0);
  CHECK(std::abs(s.cy - p.pixel.y()) < 1.0);
  // A second sphere cut by the left image border must show its visible part (checked by the
  // ray-cast oracle below together with the first).
  const Vec3 c2(-0.0995, 0.02, 0.01);  // centre 5 px left of the image, radius 17 px
  scene.add(c2, 0.01);
  img = sharedRenderer().render(scene.view(), cam, flatStyle(), &depth);
  REQUIRE(img);
  // Independent oracle: cast the camera's ray through every pixel centre against the sphere.
  int mismatched = 0, inside = 0;
  double worstDepth = 0.0;
  for (int y = 0; y < img->height; ++y)
    for (int x = 0; x < img->width; ++x) {
      const Ray ray = cam.unproject(Eigen::Vector2d(x + 0.5, y + 0.5));
      Vec3 oc = ray.origin - c;
      double b = oc.dot(ray.direction);
      double h = b * b - (oc.squaredNorm() - r * r);
      const Vec3 oc2 = ray.origin - c2;
      const double b2 = oc2.dot(ray.direction);
      const double h2 = b2 * b2 - (oc2.squaredNorm() - 0.01 * 0.01);
      if (h < 0.0 && h2 >= 0.0) {
        oc = oc2;
        b = b2;
        h = h2 > 1e-8 ? h2 : 0.0;  // depth checked on the first sphere only
      }
      const bool hit = h >= 0.0 || h2 >= 0.0;
      inside += hit;
      if (hit != !isBackground(img->at(x, y))) ++mismatched;
      if (h > 1e-8) {  // away from the rim, compare depth with the exact hit
        const double t = -b - std::sqrt(h);
        const double z = (ray.origin + t * ray.direction - cam.position).dot(cam.forward());
        worstDepth = std::max(worstDepth, std::abs(depth.at(x, y) - z));
      }
    }
  REQUIRE(inside > 100);
  CHECK(mismatched <= 8);         // only pixels whose centre grazes a rim may differ
  CHECK(worstDepth < 1e-4 * 0.25);  // 24-bit depth over the fitted clip range
}

TEST_CASE("nearer sphere wins in colour and depth", "[render]") {
  const Camera cam = Camera::frontView(Vec3(0.0, 0.0, 0.0), 5000.0, 200, 200);
  // Camera looks along +y from y = -1: the red sphere (y = -0.005) is nearer than the blue one.
  for (int order = 0; order < 2; ++order) {
    Scene scene;
    const Vec3 nearC(-0.002, -0.005, 0.0), farC(0.002, 0.005, 0.0);
    const double r = 0.005;
    if (order == 0) {
      scene.add(nearC, r, Vec3::Zero(), 0);
      scene.add(farC, r, Vec3::Zero(), 1);
    } else {
      scene.add(farC, r, Vec3::Zero(), 1);
      scene.add(nearC, r, Vec3::Zero(), 0);
    }
    RenderStyle st = flatStyle();
    st.colorMode = ColorMode::ByMaterial;
    st.materialColors = {{1, 0, 0, 1}, {0, 0, 1, 1}};
    DepthImage depth;
    auto img = sharedRenderer().render(scene.view(), cam, st, &depth);
    REQUIRE(img);
    // Pixel on the image centre column: inside both silhouettes.
    const int px = 100, py = 100;
    const auto col = img->at(px, py);
    CHECK(col.r == 255);
    CHECK(col.b == 0);
    // Ortho depth of the near sphere's surface along this pixel's ray: y_c - sqrt(r^2 - rho^2).
    const Vec3 onRay = cam.unproject(Eigen::Vector2d(px + 0.5, py + 0.5), 1.0);
    const double rho = std::hypot(onRay.x() - nearC.x(), onRay.z() - nearC.z());
    const double expected = (nearC.y() - cam.position.y()) - std::sqrt(r * r - rho * rho);
    CHECK(std::abs(depth.at(px, py) - expected) < 1e-5);
    // Right of the overlap only the far (blue) sphere is seen.
    const auto right = img->at(100 + 30, 100);
    CHECK(right.b == 255);
    CHECK(right.r == 0);
    CHECK(std::isinf(depth.at(2, 2)));
  }
}

TEST_CASE("occlusion culling never changes the picture", "[render]") {
  Scene scene;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.03, 0.03), rr(0.002, 0.004);
  for (int i = 0; i < 1500; ++i) scene.add(Vec3(u(rng), u(rng), u(rng) * 0.5), rr(rng));
  for (const bool ortho : {false, true}) {
    Camera cam = ortho ? Camera::frontView(Vec3::Zero(), 6000.0, 480, 320)
                       : Camera::orbitView(Vec3::Zero(), 0.15, 30.0, 25.0, 40.0, 480, 320);
    RenderStyle st;
    st.showWalls = false;
    st.cullHidden = false;
    auto all = sharedRenderer().render(scene.view(), cam, st);
    REQUIRE(all);
    REQUIRE(sharedRenderer().lastStats().spheresCulled == 0);
    st.cullHidden = true;
    auto culled = sharedRenderer().render(scene.view(), cam, st);
    REQUIRE(culled);
    CHECK(sharedRenderer().lastStats().spheresCulled > 100);  // a dense cloud hides many
    CHECK(*all == *culled);
  }
}

TEST_CASE("walls are translucent and drawn from their Bullet shape", "[render]") {
  Scene scene;
  btBoxShape box(btVector3(0.01, 0.01, 0.01));
  WallView w;
  w.shape = &box;
  w.pose = Pose::Identity();
  w.pose.translation() = Vec3(0.02, 0.0, 0.0);
  scene.walls.push_back(w);
  scene.add(Vec3(-0.02, 0.0, 0.0), 0.005);
  const Camera cam = Camera::frontView(Vec3::Zero(), 5000.0, 400, 200);
  RenderStyle st;
  st.wallOpacity = 0.5;
  st.wallColor = {0.0, 0.0, 0.0, 1.0};
  st.lighting = false;
  auto img = sharedRenderer().render(scene.view(), cam, st);
  REQUIRE(img);
  // Box covers x in [0.01, 0.03] m -> pixels 250..350; two faces (front and back) at 50 %
  // black over white give 255 * 0.25.
  const auto inside = img->at(300, 100);
  CHECK(std::abs(inside.r - 64) <= 2);
  const auto outside = img->at(380, 100);
  CHECK(outside.r == 255);
  CHECK(sharedRenderer().lastStats().wallTriangles == 12);
}

TEST_CASE("bad input gives a clear error", "[render]") {
  Scene scene;
  scene.add(Vec3::Zero(), 0.01);
  Camera cam = Camera::frontView(Vec3::Zero(), 1000.0, 100, 100);
  cam.width = 0;
  auto r = sharedRenderer().render(scene.view(), cam);
  REQUIRE(!r);
  CHECK(r.error().find("width") != std::string::npos);
  cam.width = 100;
  RenderStyle st;
  st.colorMode = ColorMode::ByScalar;  // no scalars given
  auto r2 = sharedRenderer().render(scene.view(), cam, st);
  REQUIRE(!r2);
  CHECK(r2.error().find("scalar") != std::string::npos);
}

TEST_CASE("scale bar length follows the camera scale", "[render]") {
  Scene scene;
  scene.add(Vec3(0.0, 0.0, 0.0), 0.002);
  const Camera cam = Camera::frontView(Vec3::Zero(), 5000.0, 300, 200);
  RenderStyle st = flatStyle();
  st.scaleBar = true;
  st.scaleBarLength = 0.01;  // 10 mm at 5000 px/m = 50 px
  auto img = sharedRenderer().render(scene.view(), cam, st);
  REQUIRE(img);
  int dark = 0;
  const int row = 200 - 24 - 3;  // the bar is 6 px tall, its bottom 24 px above the image's
  for (int x = 0; x < 300; ++x) dark += img->at(x, row).r < 60;
  CHECK(std::abs(dark - 50) <= 1);
}

TEST_CASE("colour modes: per body, by speed through the colour map", "[render]") {
  Scene scene;
  scene.add(Vec3(-0.01, 0.0, 0.0), 0.003, Vec3(0.0, 0.0, 0.0));
  scene.add(Vec3(0.01, 0.0, 0.0), 0.003, Vec3(2.0, 0.0, 0.0));
  // A clump: a third sphere belonging to body 0.
  scene.position.emplace_back(-0.01, 0.0, 0.008);
  scene.radius.push_back(0.003);
  scene.body.push_back(0);
  scene.material.push_back(0);
  const Camera cam = Camera::frontView(Vec3::Zero(), 5000.0, 200, 200);
  auto px = [&](const media::Image& img, const Vec3& p) {
    const auto q = cam.project(p);
    return img.at(static_cast<int>(q.pixel.x()), static_cast<int>(q.pixel.y()));
  };
  RenderStyle st = flatStyle();
  st.colorMode = ColorMode::PerBody;
  auto a = sharedRenderer().render(scene.view(), cam, st);
  REQUIRE(a);
  CHECK(px(*a, scene.position[0]) == px(*a, scene.position[2]));
  CHECK(!(px(*a, scene.position[0]) == px(*a, scene.position[1])));
  st.colorMode = ColorMode::BySpeed;
  st.colormap = media::Colormap::Viridis;
  st.rangeMin = 0.0;
  st.rangeMax = 2.0;
  auto b = sharedRenderer().render(scene.view(), cam, st);
  REQUIRE(b);
  CHECK(px(*b, scene.position[0]) == media::toRgba8(media::colormap(media::Colormap::Viridis, 0.0)));
  CHECK(px(*b, scene.position[1]) == media::toRgba8(media::colormap(media::Colormap::Viridis, 1.0)));
}
