// Renders the particle gallery of particles/README.md with the project's own renderer:
//   particle_gallery <output dir> [shared dir]
// writes seed_templates.png (soybean, red bean, kidney bean as filled from Table 1) and
// soil_shapes.png (the six soil shapes at 2.7 mm), plus fit_report.txt with the fit numbers.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "media/png_io.hpp"
#include "particles/ellipsoid_fill.hpp"
#include "particles/seed_catalogue.hpp"
#include "particles/soil_shapes.hpp"
#include "render/scene_renderer.hpp"

using namespace dem;
using namespace dem::particles;

namespace {

/// A static scene of templates placed along x (body frame = world axes, tilted for depth).
struct Scene {
  std::vector<Vec3> pos, bodyPos, zero;
  std::vector<double> rad, mass;
  std::vector<BodyIndex> body;
  std::vector<MaterialId> mat;
  std::vector<Quat> orient;
  std::vector<std::uint8_t> fixed;

  void add(const ClumpTemplate& t, const Vec3& at, const Quat& q) {
    const auto b = static_cast<BodyIndex>(bodyPos.size());
    for (std::size_t i = 0; i < t.size(); ++i) {
      pos.push_back(at + q * t.centres[i]);
      rad.push_back(t.radii[i]);
      body.push_back(b);
      mat.push_back(0);
    }
    bodyPos.push_back(at);
    orient.push_back(q);
    zero.push_back(Vec3::Zero());
    mass.push_back(1.0);
    fixed.push_back(0);
  }
  WorldView view() const {
    WorldView v;
    v.spheres.position = pos;
    v.spheres.radius = rad;
    v.spheres.body = body;
    v.spheres.material = mat;
    v.bodies.position = bodyPos;
    v.bodies.orientation = orient;
    v.bodies.velocity = zero;
    v.bodies.angularVelocity = zero;
    v.bodies.mass = mass;
    v.bodies.fixed = fixed;
    return v;
  }
};

int renderScene(render::SceneRenderer& r, const Scene& s, const Vec3& centre, double width,
                const std::string& path) {
  render::Camera cam;
  cam.projection = render::Projection::Orthographic;
  cam.width = 1400;
  cam.height = 560;
  cam.target = centre;
  cam.position = centre + Vec3(0.35, -1.0, 0.8).normalized() * 0.5;
  cam.up = Vec3::UnitZ();
  cam.pixelsPerMetre = cam.width / width;
  render::RenderStyle style;
  style.scaleBar = true;
  auto img = r.render(s.view(), cam, style);
  if (!img) {
    std::fprintf(stderr, "%s\n", img.error().c_str());
    return 1;
  }
  if (auto ok = media::writePng(path, *img); !ok) {
    std::fprintf(stderr, "%s\n", ok.error().c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: particle_gallery <output dir> [shared dir]\n");
    return 2;
  }
  const std::string out = argv[1];
  const std::string shared = argc > 2 ? argv[2] : "/work/shared";
  auto cat = SeedCatalogue::loadDefault(shared);
  if (!cat) {
    std::fprintf(stderr, "%s\n", cat.error().c_str());
    return 1;
  }
  auto renderer = render::SceneRenderer::create();
  if (!renderer) {
    std::fprintf(stderr, "%s\n", renderer.error().c_str());
    return 1;
  }
  std::ofstream report(out + "/fit_report.txt");
  report << "kind          N   L/W/T [mm] (table)      principal lengths [mm]   vol.err   sym.diff  max dev [mm]  mean dev [mm]\n";
  Scene seeds;
  double x = 0.0;
  const Quat tilt(Eigen::AngleAxisd(0.35, Vec3::UnitX()));
  for (const SeedSpec& s : cat->seeds()) {
    for (int n : {s.spheres, s.spheres == 17 ? 33 : 0}) {
      if (n == 0) continue;
      auto f = fillEllipsoidWithReport(s.length, s.width, s.thickness, n);
      if (!f) {
        std::fprintf(stderr, "%s\n", f.error().c_str());
        return 1;
      }
      const FitReport& r = f->report;
      report << fmt::format("{:<12} {:>3}   {:.2f}/{:.2f}/{:.2f}        {:.3f}/{:.3f}/{:.3f}      {:+.4f}   {:.4f}    {:.3f}         {:.4f}\n",
                            s.name, n, s.length * 1e3, s.width * 1e3, s.thickness * 1e3, r.boundingLengths[0] * 1e3,
                            r.boundingLengths[1] * 1e3, r.boundingLengths[2] * 1e3, r.volumeError,
                            r.symmetricDifference, r.maxSurfaceDeviation * 1e3, r.meanSurfaceDeviation * 1e3);
      if (n == s.spheres) {
        x += 0.5 * s.length + 0.004;
        seeds.add(f->clump, Vec3(x, 0, 0), tilt);
        x += 0.5 * s.length + 0.004;
      }
    }
  }
  int rc = renderScene(*renderer, seeds, Vec3(0.5 * x, 0, 0), x + 0.004, out + "/seed_templates.png");
  Scene soil;
  x = 0.0;
  for (SoilShape shape : cSoilShapes) {
    auto t = soilTemplate(shape, 2.7e-3);
    if (!t) return 1;
    x += 2.3e-3;
    soil.add(*t, Vec3(x, 0, 0), tilt);
    x += 2.3e-3;
  }
  rc |= renderScene(*renderer, soil, Vec3(0.5 * x, 0, 0), x + 1.5e-3, out + "/soil_shapes.png");
  return rc;
}
