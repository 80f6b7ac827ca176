#pragma once
/// Offscreen scene renderer: spheres as ray-cast impostors (exact silhouette and depth), walls
/// from their Bullet shapes as translucent surfaces, ground grid and scale bar.
///
/// Threading: the renderer owns an OSMesa context. Use one SceneRenderer from one thread (it
/// re-makes its context current at the start of every render(), so other GL contexts on the
/// same thread are fine, but two threads must never call into one renderer at once). Create one
/// renderer per rendering thread and reuse it for every frame: creation compiles shaders.
#include <expected>
#include <memory>
#include <string>

#include "dem/world_view.hpp"
#include "media/image.hpp"
#include "render/camera.hpp"
#include "render/render_style.hpp"

namespace dem::render {

/// Counters of the last frame.
struct RenderStats {
  std::size_t spheresDrawn = 0;   ///< impostors sent to the GPU
  std::size_t spheresCulled = 0;  ///< skipped: outside the view or proven hidden
  std::size_t wallTriangles = 0;  ///< wall triangles drawn
  double milliseconds = 0.0;      ///< wall time of render() (unit: ms)
  double prepareMilliseconds = 0.0;  ///< of which CPU preparation: colours, culling (unit: ms)
};

class SceneRenderer {
 public:
  /// Creates the OSMesa context and compiles the shaders. Fails with a message when OSMesa
  /// cannot give a 4.5 core context or a shader does not compile.
  static std::expected<SceneRenderer, std::string> create();

  SceneRenderer(SceneRenderer&&) noexcept;
  SceneRenderer& operator=(SceneRenderer&&) noexcept;
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;
  ~SceneRenderer();

  /// Renders one frame of `view` seen by `camera` (image size = camera.width x camera.height).
  /// When `depthOut` is given, it receives the sphere depth per pixel. Fails when the camera is
  /// invalid or the view's arrays disagree in size (the message says which).
  std::expected<media::Image, std::string> render(const WorldView& view, const Camera& camera,
                                                  const RenderStyle& style = {},
                                                  DepthImage* depthOut = nullptr);
  /// Counters of the last render().
  const RenderStats& lastStats() const;
  /// The GL renderer and version, e.g. "llvmpipe (...) / 4.5 (Core Profile) Mesa 22.3.6".
  std::string description();

 private:
  SceneRenderer() = default;
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

/// The name the rest of the project uses.
using Renderer = SceneRenderer;

}  // namespace dem::render
