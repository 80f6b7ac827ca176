// OSMesa setup as found in docs/toolchain.md: OSMesaCreateContextAttribs with a core profile
// (a legacy OSMesaCreateContext gives a compatibility 3.x context), GL_GLEXT_PROTOTYPES so
// libOSMesa's exported gl* entry points are declared, and OSMesaMakeCurrent on every use since
// the current context is per thread.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include "render/osmesa_context.hpp"

namespace dem::render {

struct OsMesaContext::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<std::uint8_t> buffer;
  int width = 0, height = 0;
  ~Impl() {
    if (ctx) OSMesaDestroyContext(ctx);
  }
};

std::expected<OsMesaContext, std::string> OsMesaContext::create(int width, int height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384) {
    return std::unexpected("OsMesaContext: size " + std::to_string(width) + "x" +
                           std::to_string(height) + " out of range 1..16384 px");
  }
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         4,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         5,
                         0};
  OsMesaContext c;
  c.mImpl = std::make_unique<Impl>();
  c.mImpl->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!c.mImpl->ctx) {
    return std::unexpected(std::string(
        "OsMesaContext: OSMesaCreateContextAttribs failed to create an OpenGL 4.5 core context"));
  }
  if (auto r = c.makeCurrent(width, height); !r) return std::unexpected(r.error());
  return c;
}

OsMesaContext::OsMesaContext(OsMesaContext&&) noexcept = default;
OsMesaContext& OsMesaContext::operator=(OsMesaContext&&) noexcept = default;
OsMesaContext::~OsMesaContext() = default;

std::expected<void, std::string> OsMesaContext::makeCurrent(int width, int height) {
  Impl& s = *mImpl;
  if (width != s.width || height != s.height) {
    if (width < 1 || height < 1 || width > 16384 || height > 16384) {
      return std::unexpected("OsMesaContext: size " + std::to_string(width) + "x" +
                             std::to_string(height) + " out of range 1..16384 px");
    }
    s.buffer.assign(4 * static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
    s.width = width;
    s.height = height;
  }
  if (!OSMesaMakeCurrent(s.ctx, s.buffer.data(), GL_UNSIGNED_BYTE, s.width, s.height)) {
    return std::unexpected(std::string("OsMesaContext: OSMesaMakeCurrent failed"));
  }
  return {};
}

std::expected<void, std::string> OsMesaContext::makeCurrent() {
  return makeCurrent(mImpl->width, mImpl->height);
}

const std::vector<std::uint8_t>& OsMesaContext::colorBuffer() const { return mImpl->buffer; }
int OsMesaContext::width() const { return mImpl->width; }
int OsMesaContext::height() const { return mImpl->height; }

std::string OsMesaContext::description() const {
  const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "?") + " / " + (v ? v : "?");
}

}  // namespace dem::render

