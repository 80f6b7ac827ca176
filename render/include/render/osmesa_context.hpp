#pragma once
/// An offscreen OpenGL 4.5 core-profile context through OSMesa (llvmpipe on the lab machines).
///
/// Threading: an OpenGL context is current per thread. Use one OsMesaContext from one thread at
/// a time; makeCurrent() must be called before GL calls whenever another context may have been
/// made current on this thread (SceneRenderer does so at the start of every frame).
#include <cstdint>
#include <expected>
#include <memory>
#include <string>
#include <vector>

namespace dem::render {

class OsMesaContext {
 public:
  /// Creates a core-profile 4.5 context with a 24-bit depth buffer and an RGBA colour buffer of
  /// `width` x `height` px (1..16384). Fails with OSMesa's reason when no context can be made.
  static std::expected<OsMesaContext, std::string> create(int width, int height);

  OsMesaContext(OsMesaContext&&) noexcept;
  OsMesaContext& operator=(OsMesaContext&&) noexcept;
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;
  ~OsMesaContext();

  /// Makes the context current on this thread with a colour buffer of `width` x `height` px,
  /// reallocating the buffer when the size changes.
  std::expected<void, std::string> makeCurrent(int width, int height);
  /// Makes the context current at its present size.
  std::expected<void, std::string> makeCurrent();
  /// The colour buffer: RGBA8, rows bottom-up (OpenGL order), valid after glFinish().
  const std::vector<std::uint8_t>& colorBuffer() const;
  int width() const;   ///< colour buffer width (unit: px)
  int height() const;  ///< colour buffer height (unit: px)
  /// GL_RENDERER and GL_VERSION strings, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core
  /// Profile) Mesa 22.3.6".
  std::string description() const;

 private:
  OsMesaContext() = default;
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

}  // namespace dem::render
