// Render benchmark: a random bed of equal-ish spheres (jittered lattice, like a settled soil
// bed seen at an angle) in a translucent box, perspective camera from the front-above, as a rig
// camera would see it. Times the renderer (including read-back) and the encoder separately.
#include "bench/render_bench.hpp"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>

#include "media/png_io.hpp"
#include "media/video_writer.hpp"
#include "render/scene_renderer.hpp"

namespace dem::bench {

namespace {

struct Bed {
  std::vector<Vec3> position;
  std::vector<double> radius;
  std::vector<BodyIndex> body;
  std::vector<MaterialId> material;
  std::vector<Vec3> velocity;
  std::vector<Quat> orientation;
  std::vector<double> mass;
  std::vector<std::uint8_t> fixed;
  double lx = 0, ly = 0, lz = 0;
};

// A bed of 8 layers, three times as long as wide (the piling box's proportions), 2 mm spheres.
Bed makeBed(int count, unsigned seed) {
  Bed b;
  const double r = 0.002, spacing = 2.1 * r;
  const int ny = std::max(2, static_cast<int>(std::sqrt(count / 24.0)));
  const int nx = 3 * ny;
  const int nz = (count + nx * ny - 1) / (nx * ny);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.05 * r, 0.05 * r), size(0.9 * r, 1.05 * r);
  for (int k = 0; k < nz && static_cast<int>(b.position.size()) < count; ++k)
    for (int j = 0; j < ny && static_cast<int>(b.position.size()) < count; ++j)
      for (int i = 0; i < nx && static_cast<int>(b.position.size()) < count; ++i) {
        const double off = (k % 2) * 0.5 * spacing;
        b.position.emplace_back((i + 0.5) * spacing + off + jitter(rng),
                                (j + 0.5) * spacing + off + jitter(rng),
                                (k + 0.5) * spacing * 0.82 + r + jitter(rng));
        b.radius.push_back(size(rng));
        b.body.push_back(static_cast<BodyIndex>(b.body.size()));
        b.material.push_back(0);
        b.velocity.emplace_back(0.0, 0.0, -0.1 * k);
        b.orientation.push_back(Quat::Identity());
        b.mass.push_back(1e-4);
        b.fixed.push_back(0);
      }
  b.lx = (nx + 0.5) * spacing;
  b.ly = (ny + 0.5) * spacing;
  b.lz = nz * spacing * 0.82 + 2 * r;
  return b;
}

}  // namespace

int runRenderBench(const RenderBenchOptions& opt) {
  auto renderer = render::SceneRenderer::create();
  if (!renderer) {
    std::fprintf(stderr, "render bench: %s\n", renderer.error().c_str());
    return 1;
  }
  std::filesystem::path dir = opt.outputDir.empty()
                                  ? std::filesystem::temp_directory_path() / "seedlab_render_bench"
                                  : opt.outputDir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  fmt::print("render bench: {} ({}x{}, {} frames per bed, culling {})\n", renderer->description(),
             opt.width, opt.height, opt.frames, opt.cullHidden ? "on" : "off");
  for (const int count : opt.sphereCounts) {
    Bed bed = makeBed(count, opt.seed);
    btBoxShape box(btVector3(0.5 * bed.lx, 0.5 * bed.ly, 0.5 * bed.lz));
    WallView wall;
    wall.shape = &box;
    wall.pose = Pose::Identity();
    wall.pose.translation() = Vec3(0.5 * bed.lx, 0.5 * bed.ly, 0.5 * bed.lz);
    WorldView view;
    view.spheres.position = bed.position;
    view.spheres.radius = bed.radius;
    view.spheres.body = bed.body;
    view.spheres.material = bed.material;
    view.bodies.position = bed.position;
    view.bodies.orientation = bed.orientation;
    view.bodies.velocity = bed.velocity;
    view.bodies.angularVelocity = bed.velocity;
    view.bodies.mass = bed.mass;
    view.bodies.fixed = bed.fixed;
    view.walls = std::span<const WallView>(&wall, 1);
    const Vec3 centre(0.5 * bed.lx, 0.5 * bed.ly, 0.4 * bed.lz);
    render::Camera cam = render::Camera::orbitView(centre, 1.2 * bed.lx, 15.0, 35.0, 40.0,
                                                   opt.width, opt.height);
    render::RenderStyle style;
    style.cullHidden = opt.cullHidden;
    style.groundGrid = true;
    style.gridSpacing = 0.01;
    style.scaleBar = true;
    auto warm = renderer->render(view, cam, style);
    if (!warm) {
      std::fprintf(stderr, "render bench: %s\n", warm.error().c_str());
      return 1;
    }
    const std::filesystem::path png = dir / fmt::format("bed_{}.png", count);
    (void)media::writePng(png, *warm);

    media::VideoWriter video;
    const std::filesystem::path mp4 = dir / fmt::format("bed_{}.mp4", count);
    if (opt.encode) {
      if (auto o = video.open(mp4, opt.width, opt.height, 25); !o) {
        std::fprintf(stderr, "render bench: %s\n", o.error().c_str());
        return 1;
      }
    }
    double renderMs = 0.0, encodeMs = 0.0, renderCpuMs = 0.0, prepareMs = 0.0;
    std::size_t drawn = 0;
    for (int f = 0; f < opt.frames; ++f) {
      // Orbit a little so frames differ (the encoder then has real work).
      cam = render::Camera::orbitView(centre, 1.2 * bed.lx, 15.0 + 0.5 * f, 35.0, 40.0,
                                      opt.width, opt.height);
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      auto img = renderer->render(view, cam, style);
      const std::clock_t c1 = std::clock();
      const auto t1 = std::chrono::steady_clock::now();
      renderCpuMs += 1000.0 * static_cast<double>(c1 - c0) / CLOCKS_PER_SEC;
      if (!img) {
        std::fprintf(stderr, "render bench: %s\n", img.error().c_str());
        return 1;
      }
      drawn += renderer->lastStats().spheresDrawn;
      prepareMs += renderer->lastStats().prepareMilliseconds;
      renderMs += std::chrono::duration<double, std::milli>(t1 - t0).count();
      if (opt.encode) {
        const auto t2 = std::chrono::steady_clock::now();
        if (auto w = video.write(*img); !w) {
          std::fprintf(stderr, "render bench: %s\n", w.error().c_str());
          return 1;
        }
        encodeMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t2).count();
      }
    }
    if (opt.encode) {
      const auto t2 = std::chrono::steady_clock::now();
      (void)video.close();  // the flush encodes the look-ahead frames: count it too
      encodeMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t2).count();
    }
    const double perFrame = renderMs / opt.frames;
    fmt::print("  {:6d} spheres: render {:7.1f} ms/frame ({:5.1f} frames/s; CPU {:6.1f} ms/frame, all "
               "threads, {:5.1f} ms of it culling/preparation; {:5.1f} % drawn after culling)",
               count, perFrame, 1000.0 / perFrame, renderCpuMs / opt.frames, prepareMs / opt.frames,
               100.0 * static_cast<double>(drawn) / (static_cast<double>(count) * opt.frames));
    if (opt.encode) {
      const double enc = encodeMs / opt.frames;
      fmt::print(", encode {:6.1f} ms/frame; render+encode {:5.1f} frames/s", enc,
                 1000.0 / (perFrame + enc));
    }
    fmt::print("\n");
    if (!opt.keepFiles) {
      std::filesystem::remove(png, ec);
      std::filesystem::remove(mp4, ec);
    }
  }
  fmt::print("  a rig run spends (render+encode ms/frame x frames) of its wall time on video;\n"
             "  e.g. 500 frames/s of simulated time for 1 s at 20k spheres costs the row above x 500.\n");
  if (!opt.keepFiles && opt.outputDir.empty()) std::filesystem::remove_all(dir, ec);
  return 0;
}

}  // namespace dem::bench
