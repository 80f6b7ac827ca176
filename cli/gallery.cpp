// `seedlab gallery`: the particle templates (three seeds, six soil shapes) rendered with the
// project's renderer into one labelled montage, with each template's fit figures.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/paths.hpp"
#include "dem/world_view.hpp"
#include "media/compare.hpp"
#include "media/png_io.hpp"
#include "particles/ellipsoid_fill.hpp"
#include "particles/seed_catalogue.hpp"
#include "particles/soil_shapes.hpp"
#include "render/scene_renderer.hpp"

namespace dem::cli {

namespace {

std::expected<media::Image, std::string> renderTemplate(render::SceneRenderer& r, const ClumpTemplate& t, int w, int h) {
  std::vector<Vec3> pos = t.centres, vel(t.size(), Vec3::Zero());
  Vec3 c = Vec3::Zero();
  for (const auto& p : pos) c += p;
  c /= static_cast<double>(pos.size());
  double extent = 0.0;
  for (std::size_t i = 0; i < pos.size(); ++i) extent = std::max(extent, (pos[i] - c).norm() + t.radii[i]);
  std::vector<BodyIndex> body(t.size(), 0);
  std::vector<MaterialId> mat(t.size(), 0);
  std::vector<Vec3> bodyPos = {c}, bodyVel = {Vec3::Zero()};
  std::vector<Quat> q = {Quat::Identity()};
  std::vector<double> mass = {1.0};
  std::vector<std::uint8_t> fixed = {0};
  WorldView v;
  v.spheres = {pos, t.radii, body, mat};
  v.bodies = {bodyPos, q, bodyVel, bodyVel, mass, fixed};
  auto cam = render::Camera::orbitView(c, 6.0 * extent, 35.0, 30.0, 30.0, w, h);
  render::RenderStyle style;
  style.colorMode = render::ColorMode::Uniform;
  style.uniformColor = {0.80, 0.55, 0.25, 1.0};
  style.background = {1.0, 1.0, 1.0, 1.0};
  return r.render(v, cam, style);
}

int gallery(const std::string& out) {
  auto renderer = render::SceneRenderer::create();
  if (!renderer) {
    std::fprintf(stderr, "seedlab: error: renderer: %s\n", renderer.error().c_str());
    return cExitFailed;
  }
  auto cat = particles::SeedCatalogue::load((dataDir() / "paper" / "seeds.csv").string());
  if (!cat) {
    std::fprintf(stderr, "seedlab: error: %s\n", cat.error().c_str());
    return cExitUsage;
  }
  std::vector<media::Image> tiles;
  std::vector<std::string> labels;
  for (const auto& s : cat->seeds()) {
    auto fill = particles::fillEllipsoidWithReport(s.length, s.width, s.thickness, s.spheres);
    if (!fill) {
      std::fprintf(stderr, "seedlab: error: %s\n", fill.error().c_str());
      return cExitFailed;
    }
    auto img = renderTemplate(*renderer, fill->clump, 480, 360);
    if (!img) return cExitFailed;
    tiles.push_back(std::move(*img));
    labels.push_back(fmt::format("{}: {} spheres, {:.2f} x {:.2f} x {:.2f} mm", s.name,
                                 s.spheres, fill->report.boundingLengths.x() * 1e3, fill->report.boundingLengths.y() * 1e3,
                                 fill->report.boundingLengths.z() * 1e3));
    std::printf("%s\n", labels.back().c_str());
  }
  for (auto shape : particles::cSoilShapes) {
    auto t = particles::soilTemplate(shape, 2.7e-3);
    if (!t) return cExitFailed;
    auto img = renderTemplate(*renderer, *t, 480, 360);
    if (!img) return cExitFailed;
    tiles.push_back(std::move(*img));
    labels.push_back(fmt::format("soil {}: {} sphere{}, 2.7 mm", particles::soilShapeName(shape),
                                 particles::soilShapeSpheres(shape), particles::soilShapeSpheres(shape) > 1 ? "s" : ""));
    std::printf("%s\n", labels.back().c_str());
  }
  auto m = media::montage(tiles, 3, labels);
  if (!m) {
    std::fprintf(stderr, "seedlab: error: %s\n", m.error().c_str());
    return cExitFailed;
  }
  if (auto ok = media::writePng(out, *m); !ok) {
    std::fprintf(stderr, "seedlab: error: %s\n", ok.error().c_str());
    return cExitFailed;
  }
  std::printf("wrote %s\n", out.c_str());
  return cExitOk;
}

}  // namespace

void registerGalleryCommand(CLI::App& app) {
  auto out = std::make_shared<std::string>("templates.png");
  auto* g = app.add_subcommand("gallery", "Render the particle templates (3 seeds, 6 soil shapes) into one PNG");
  g->add_option("--out", *out, "PNG file to write");
  g->callback([out] { setExitCode(gallery(*out)); });
}

}  // namespace dem::cli
