// Scene renderer on OSMesa/llvmpipe.
//
// Spheres are ray-cast impostors: the fragment shader intersects each pixel's ray with the
// sphere, discards misses and writes the hit's depth, so silhouettes and depths are exact.
// Two ways to put fragments on the screen, both reading one storage buffer of sphere records:
//  - point sprites (most spheres): one vertex per sphere; the vertex shader sizes a square
//    sprite to the silhouette's bounding box and places it at the depth of the sphere's nearest
//    point; llvmpipe's native point rasteriser is much cheaper than two triangles per sphere;
//  - quads (spheres larger than the biggest point size): 6 vertices per sphere, a square in
//    the sphere's tangent plane facing the eye, sized to the silhouette cone (half size
//    (d-r) r / sqrt(d^2 - r^2) at distance d - r), which covers the exact silhouette.
// In both the rasterised depth lies in front of the sphere along every ray, so the written
// depth is never smaller (layout(depth_greater)).
//
// llvmpipe is fragment-bound, so before drawing the spheres are sorted front to back and a
// conservative CPU occlusion test skips spheres that are certainly hidden: the screen is cut
// into 4 px tiles; a tile is "covered at depth D" once a drawn sphere's inscribed disk contains
// the whole tile and that sphere's visible surface is nowhere deeper than D there; a sphere
// whose every touched tile is covered at a depth smaller than its nearest point is invisible.
// The inscribed disk uses the fact that the gnomonic (pinhole) projection never shrinks angles:
// the disk of radius F asin(r/d) around the projected centre lies inside the silhouette.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include "render/scene_renderer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "media/overlay.hpp"
#include "render/osmesa_context.hpp"
#include "wall_mesh.hpp"

namespace dem::render {

namespace {

constexpr std::size_t cBodyColorCache = 1u << 22;  // bodies whose palette colour is memoised
constexpr int cTile = 1;  // occlusion tile size (unit: px)

const char* cSphereVs = R"(#version 450 core
// Vertex pulling: 6 vertices (two triangles) per sphere, read from a storage buffer. llvmpipe
// handles one large non-instanced draw far faster than 4-vertex instances.
struct SphereRecord { vec4 sphere; uint color; uint pad0, pad1, pad2; };
layout(std430, binding = 0) readonly buffer Spheres { SphereRecord spheres[]; };
uniform mat3 uRot;       // world -> view rotation
uniform mat4 uProj;
uniform int uOrtho;
out vec3 vViewPos;
flat out vec3 vCentre;
flat out float vRadius;
flat out vec4 vColor;
void main() {
  const vec2 corners[6] = vec2[](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0),
                                 vec2(-1.0, 1.0), vec2(1.0, -1.0), vec2(1.0, 1.0));
  SphereRecord rec = spheres[gl_VertexID / 6];
  vec4 aSphere = rec.sphere;
  vec4 aColor = unpackUnorm4x8(rec.color);
  vec2 k = corners[gl_VertexID % 6] * 1.02;   // 2 % margin: the fragment shader cuts the exact edge
  vec3 c = uRot * aSphere.xyz;
  float r = aSphere.w;
  vec3 p;
  if (uOrtho == 1) {
    p = c + vec3(k * r, r);
  } else {
    float d = length(c);
    if (d <= r * 1.0001) {             // eye inside the sphere: skip it
      gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
      return;
    }
    vec3 w = c / d;
    vec3 helper = abs(w.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 a = normalize(cross(w, helper));
    vec3 b = cross(a, w);
    float dist = d - r;
    float s = dist * r / sqrt(d * d - r * r);
    p = w * dist + (a * k.x + b * k.y) * s;
  }
  vViewPos = p;
  vCentre = c;
  vRadius = r;
  vColor = aColor;
  gl_Position = uProj * vec4(p, 1.0);
}
)";

const char* cSphereFs = R"(#version 450 core
in vec3 vViewPos;
flat in vec3 vCentre;
flat in float vRadius;
flat in vec4 vColor;
uniform mat4 uProj;
uniform int uOrtho;
uniform int uLit;
layout(depth_greater) out float gl_FragDepth;
out vec4 fragColor;
void main() {
  vec3 ro = uOrtho == 1 ? vec3(vViewPos.xy, 0.0) : vec3(0.0);
  vec3 rd = uOrtho == 1 ? vec3(0.0, 0.0, -1.0) : normalize(vViewPos);
  vec3 oc = ro - vCentre;
  float b = dot(oc, rd);
  vec3 q = oc - b * rd;                 // closest approach, numerically stable form
  float h = vRadius * vRadius - dot(q, q);
  if (h < 0.0) discard;
  float t = -b - sqrt(h);
  vec3 p = ro + t * rd;
  vec4 clip = uProj * vec4(p, 1.0);
  gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
  if (uLit == 0) {
    fragColor = vec4(vColor.rgb, 1.0);
    return;
  }
  vec3 n = (p - vCentre) / vRadius;
  vec3 l = normalize(vec3(-0.35, 0.55, 0.75));
  vec3 v = -rd;
  float diff = max(dot(n, l), 0.0);
  float spec = pow(max(dot(n, normalize(l + v)), 0.0), 48.0);
  vec3 col = vColor.rgb * (0.28 + 0.72 * diff) + vec3(0.22 * spec);
  fragColor = vec4(col, 1.0);
}
)";

// Point-sprite path for spheres up to the largest point size: one vertex per sphere (llvmpipe
// has a native point rasteriser, cheaper than two triangles). The vertex shader places a square
// sprite over the silhouette's bounding box at the depth of the sphere's nearest point; the
// fragment shader rebuilds the pixel's ray from gl_FragCoord.
const char* cPointVs = R"(#version 450 core
struct SphereRecord { vec4 sphere; uint color; uint pad0, pad1, pad2; };
layout(std430, binding = 0) readonly buffer Spheres { SphereRecord spheres[]; };
uniform mat3 uRot;
uniform mat4 uProj;
uniform int uOrtho;
uniform vec2 uViewport;   // (unit: px)
uniform float uFocal;     // focal length (px) or pixels per metre (orthographic)
flat out vec3 vCentre;
flat out float vRadius;
flat out vec4 vColor;
void main() {
  SphereRecord rec = spheres[gl_VertexID];
  vec3 c = uRot * rec.sphere.xyz;
  float r = rec.sphere.w;
  vec2 lo, hi;
  if (uOrtho == 1) {
    lo = 0.5 * uViewport + (c.xy - vec2(r)) * uFocal;
    hi = 0.5 * uViewport + (c.xy + vec2(r)) * uFocal;
  } else {
    float d = length(c);
    vec3 w = c / d;
    vec3 helper = abs(w.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 a = normalize(cross(w, helper));
    vec3 b = cross(a, w);
    float dist = d - r;
    float s = 1.02 * dist * r / sqrt(d * d - r * r);
    lo = vec2(1e30);
    hi = vec2(-1e30);
    for (int k = 0; k < 4; ++k) {
      vec3 q = w * dist + (a * ((k & 1) == 1 ? 1.0 : -1.0) + b * ((k & 2) == 2 ? 1.0 : -1.0)) * s;
      vec2 win = 0.5 * uViewport + uFocal * q.xy / (-q.z);
      lo = min(lo, win);
      hi = max(hi, win);
    }
  }
  vec2 centre = 0.5 * (lo + hi);
  gl_PointSize = max(hi.x - lo.x, hi.y - lo.y) + 2.0;
  vec4 nearClip = uProj * vec4(0.0, 0.0, c.z + r, 1.0);
  gl_Position = vec4(2.0 * centre / uViewport - 1.0, nearClip.z / nearClip.w, 1.0);
  vCentre = c;
  vRadius = r;
  vColor = unpackUnorm4x8(rec.color);
}
)";

const char* cPointFs = R"(#version 450 core
flat in vec3 vCentre;
flat in float vRadius;
flat in vec4 vColor;
uniform mat4 uProj;
uniform int uOrtho;
uniform int uLit;
uniform vec2 uViewport;
uniform float uFocal;
layout(depth_greater) out float gl_FragDepth;
out vec4 fragColor;
void main() {
  vec2 off = (gl_FragCoord.xy - 0.5 * uViewport) / uFocal;
  vec3 ro = uOrtho == 1 ? vec3(off, 0.0) : vec3(0.0);
  vec3 rd = uOrtho == 1 ? vec3(0.0, 0.0, -1.0) : normalize(vec3(off, -1.0));
  vec3 oc = ro - vCentre;
  float b = dot(oc, rd);
  vec3 q = oc - b * rd;
  float h = vRadius * vRadius - dot(q, q);
  if (h < 0.0) discard;
  float t = -b - sqrt(h);
  vec3 p = ro + t * rd;
  vec4 clip = uProj * vec4(p, 1.0);
  gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
  if (uLit == 0) {
    fragColor = vec4(vColor.rgb, 1.0);
    return;
  }
  vec3 n = (p - vCentre) / vRadius;
  vec3 l = normalize(vec3(-0.35, 0.55, 0.75));
  float diff = max(dot(n, l), 0.0);
  float spec = pow(max(dot(n, normalize(l - rd)), 0.0), 48.0);
  fragColor = vec4(vColor.rgb * (0.28 + 0.72 * diff) + vec3(0.22 * spec), 1.0);
}
)";

const char* cFlatVs = R"(#version 450 core
layout(location = 0) in vec3 aPos;      // relative to the eye (world axes)
layout(location = 1) in vec3 aNormal;
uniform mat3 uRot;
uniform mat4 uProj;
out vec3 vNormal;
void main() {
  vec3 p = uRot * aPos;
  vNormal = uRot * aNormal;
  gl_Position = uProj * vec4(p, 1.0);
}
)";

const char* cFlatFs = R"(#version 450 core
in vec3 vNormal;
uniform vec4 uColor;
uniform int uLit;
out vec4 fragColor;
void main() {
  if (uLit == 0) { fragColor = uColor; return; }
  vec3 l = normalize(vec3(-0.35, 0.55, 0.75));
  float diff = abs(dot(normalize(vNormal), l));   // two-sided: walls are seen from inside too
  fragColor = vec4(uColor.rgb * (0.45 + 0.55 * diff), uColor.a);
}
)";

std::expected<GLuint, std::string> compile(GLenum type, const char* src, const char* name) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof(log), nullptr, log);
    glDeleteShader(s);
    return std::unexpected(fmt::format("SceneRenderer: shader {} does not compile: {}", name, log));
  }
  return s;
}

std::expected<GLuint, std::string> link(const char* vs, const char* fs, const char* name) {
  auto v = compile(GL_VERTEX_SHADER, vs, name);
  if (!v) return std::unexpected(v.error());
  auto f = compile(GL_FRAGMENT_SHADER, fs, name);
  if (!f) return std::unexpected(f.error());
  GLuint p = glCreateProgram();
  glAttachShader(p, *v);
  glAttachShader(p, *f);
  glLinkProgram(p);
  glDeleteShader(*v);
  glDeleteShader(*f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(p, sizeof(log), nullptr, log);
    return std::unexpected(fmt::format("SceneRenderer: program {} does not link: {}", name, log));
  }
  return p;
}

struct SphereVertex {  // std430 layout of SphereRecord
  float x, y, z, r;
  std::uint8_t c[4];
  std::uint32_t pad[3];
};
static_assert(sizeof(SphereVertex) == 32);

struct FlatVertex {
  float p[3];
  float n[3];
};

media::Rgba8 toBytes(const media::Color& c) { return media::toRgba8(c); }

// A "nice" length (1, 2 or 5 x 10^k) close to `target`.
double niceLength(double target) {
  const double e = std::pow(10.0, std::floor(std::log10(target)));
  const double m = target / e;
  return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * e;
}

std::string lengthLabel(double metres) {
  if (metres >= 1.0) return fmt::format("{:g} m", metres);
  if (metres >= 0.01) return fmt::format("{:g} cm", metres * 100.0);
  if (metres >= 0.001) return fmt::format("{:g} mm", metres * 1000.0);
  return fmt::format("{:g} um", metres * 1e6);
}

}  // namespace

struct SceneRenderer::Impl {
  OsMesaContext context;
  GLuint sphereProgram = 0, pointProgram = 0, flatProgram = 0;
  float maxPointSize = 0.0f;  // largest sprite llvmpipe draws (unit: px)
  GLuint sphereVao = 0, sphereVbo = 0, flatVao = 0, flatVbo = 0;
  RenderStats stats;
  // per-frame scratch, kept to avoid reallocation
  std::vector<SphereVertex> sphereData;  // large spheres: quads
  std::vector<SphereVertex> pointData;   // the rest: point sprites
  std::vector<FlatVertex> flatData;
  std::vector<Vec3> tris;
  std::vector<float> tileDepth;
  struct Candidate {
    float zNear, zCover;
    float cx, cy, inner;           // projected centre and inscribed disk radius (unit: px)
    float x0, y0, x1, y1;          // silhouette bounding box (unit: px)
    std::uint32_t index;
  };
  std::vector<Candidate> candidates;
  std::vector<float> depthScratch;
  std::vector<media::Color> bodyColorCache;  // categoricalColor(body), filled on demand

  explicit Impl(OsMesaContext&& c) : context(std::move(c)) {}
  ~Impl() {
    if (!context.makeCurrent()) return;
    glDeleteBuffers(1, &sphereVbo);
    glDeleteBuffers(1, &flatVbo);
    glDeleteVertexArrays(1, &sphereVao);
    glDeleteVertexArrays(1, &flatVao);
    glDeleteProgram(sphereProgram);
    glDeleteProgram(pointProgram);
    glDeleteProgram(flatProgram);
  }
};

std::expected<SceneRenderer, std::string> SceneRenderer::create() {
  auto ctx = OsMesaContext::create(16, 16);
  if (!ctx) return std::unexpected(ctx.error());
  SceneRenderer r;
  r.mImpl = std::make_unique<Impl>(std::move(*ctx));
  Impl& s = *r.mImpl;
  auto sp = link(cSphereVs, cSphereFs, "sphere impostor");
  if (!sp) return std::unexpected(sp.error());
  s.sphereProgram = *sp;
  auto pp = link(cPointVs, cPointFs, "sphere point sprite");
  if (!pp) return std::unexpected(pp.error());
  s.pointProgram = *pp;
  GLfloat range[2] = {0.0f, 0.0f};
  glGetFloatv(GL_POINT_SIZE_RANGE, range);
  s.maxPointSize = range[1];
  auto fp = link(cFlatVs, cFlatFs, "flat");
  if (!fp) return std::unexpected(fp.error());
  s.flatProgram = *fp;

  glGenVertexArrays(1, &s.sphereVao);  // the core profile needs a VAO even without attributes
  glGenBuffers(1, &s.sphereVbo);

  glGenVertexArrays(1, &s.flatVao);
  glGenBuffers(1, &s.flatVbo);
  glBindVertexArray(s.flatVao);
  glBindBuffer(GL_ARRAY_BUFFER, s.flatVbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(FlatVertex), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(FlatVertex),
                        reinterpret_cast<const void*>(offsetof(FlatVertex, n)));
  glBindVertexArray(0);
  if (GLenum e = glGetError(); e != GL_NO_ERROR) {
    return std::unexpected(fmt::format("SceneRenderer: GL error 0x{:x} during setup", e));
  }
  return r;
}

SceneRenderer::SceneRenderer(SceneRenderer&&) noexcept = default;
SceneRenderer& SceneRenderer::operator=(SceneRenderer&&) noexcept = default;
SceneRenderer::~SceneRenderer() = default;

const RenderStats& SceneRenderer::lastStats() const { return mImpl->stats; }

std::string SceneRenderer::description() {
  if (!mImpl || !mImpl->context.makeCurrent()) return "?";
  return mImpl->context.description();
}

std::expected<media::Image, std::string> SceneRenderer::render(const WorldView& view,
                                                               const Camera& cam,
                                                               const RenderStyle& style,
                                                               DepthImage* depthOut) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!mImpl) return std::unexpected(std::string("SceneRenderer: used after being moved from"));
  if (auto v = cam.validate(); !v) return std::unexpected(v.error());
  const SphereView& sv = view.spheres;
  const std::size_t n = sv.size();
  if (sv.position.size() != n || (!sv.body.empty() && sv.body.size() != n) ||
      (!sv.material.empty() && sv.material.size() != n)) {
    return std::unexpected(fmt::format(
        "SceneRenderer: sphere arrays disagree (radius {}, position {}, body {}, material {})", n,
        sv.position.size(), sv.body.size(), sv.material.size()));
  }
  if (style.colorMode == ColorMode::ByScalar && style.scalar.size() != n) {
    return std::unexpected(fmt::format(
        "SceneRenderer: ColorMode::ByScalar needs one scalar per sphere ({}), got {}", n,
        style.scalar.size()));
  }
  if (style.colorMode == ColorMode::BySpeed && sv.body.size() != n) {
    return std::unexpected(std::string("SceneRenderer: ColorMode::BySpeed needs sphere body indices"));
  }
  if (style.colorMode == ColorMode::ByMaterial && sv.material.size() != n) {
    return std::unexpected(std::string("SceneRenderer: ColorMode::ByMaterial needs sphere materials"));
  }
  Impl& s = *mImpl;
  const int W = cam.width, H = cam.height;
  if (auto r = s.context.makeCurrent(W, H); !r) return std::unexpected(r.error());

  const bool ortho = cam.projection == Projection::Orthographic;
  const Vec3 eye = cam.position, fwd = cam.forward(), rgt = cam.right(), upv = cam.trueUp();
  const double F = ortho ? cam.pixelsPerMetre : cam.focalPixels();

  // ---- per-sphere colour values (speed / scalar ranges) ----
  auto bodySpeed = [&](std::size_t i) {
    const auto b = static_cast<std::size_t>(sv.body[i]);
    return b < view.bodies.velocity.size() ? view.bodies.velocity[b].norm() : 0.0;
  };
  double lo = style.rangeMin, hi = style.rangeMax;
  if ((style.colorMode == ColorMode::BySpeed || style.colorMode == ColorMode::ByScalar) &&
      !(hi > lo)) {
    lo = std::numeric_limits<double>::infinity();
    hi = -lo;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = style.colorMode == ColorMode::BySpeed ? bodySpeed(i) : style.scalar[i];
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    if (!(hi > lo)) hi = lo + 1.0;
    if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  }
  auto sphereColor = [&](std::size_t i) -> media::Color {
    switch (style.colorMode) {
      case ColorMode::PerBody: {
        if (sv.body.empty()) return media::categoricalColor(i);
        const auto b = static_cast<std::size_t>(sv.body[i]);
        if (b < view.bodies.fixed.size() && view.bodies.fixed[b]) return style.fixedBodyColor;
        if (b < cBodyColorCache) {  // the palette is costly (HSV): memoise per body
          if (s.bodyColorCache.size() <= b) s.bodyColorCache.resize(b + 1, media::Color{-1, 0, 0, 0});
          if (s.bodyColorCache[b].r < 0) s.bodyColorCache[b] = media::categoricalColor(b);
          return s.bodyColorCache[b];
        }
        return media::categoricalColor(b);
      }
      case ColorMode::ByMaterial: {
        const auto m = static_cast<std::size_t>(std::max(sv.material[i], 0));
        return m < style.materialColors.size() ? style.materialColors[m] : media::categoricalColor(m);
      }
      case ColorMode::BySpeed: return media::colormap(style.colormap, (bodySpeed(i) - lo) / (hi - lo));
      case ColorMode::ByScalar:
        return media::colormap(style.colormap, (style.scalar[i] - lo) / (hi - lo));
      case ColorMode::Uniform: return style.uniformColor;
    }
    return style.uniformColor;
  };

  // ---- project spheres: depth range, silhouette boxes ----
  s.candidates.clear();
  double zMin = std::numeric_limits<double>::infinity(), zMax = -zMin;
  Vec3 bbMin = Vec3::Constant(std::numeric_limits<double>::infinity()), bbMax = -bbMin;
  const double halfW = 0.5 * W, halfH = 0.5 * H;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 rel = sv.position[i] - eye;
    const double r = sv.radius[i];
    if (!(r > 0.0) || !rel.allFinite()) continue;
    bbMin = bbMin.cwiseMin(sv.position[i] - Vec3::Constant(r));
    bbMax = bbMax.cwiseMax(sv.position[i] + Vec3::Constant(r));
    const double x = rel.dot(rgt), y = rel.dot(upv), z = rel.dot(fwd);
    Impl::Candidate c{};
    c.index = static_cast<std::uint32_t>(i);
    double cx, cy, outer, inner, zCover;
    if (ortho) {
      cx = halfW + F * x;
      cy = halfH - F * y;
      outer = inner = F * r;
      zCover = z;
    } else {
      const double d = rel.norm();
      if (z <= 0.0 || d <= r) continue;  // behind the eye or the eye inside
      cx = halfW + F * x / z;
      cy = halfH - F * y / z;
      // alpha = asin(r/d) is the cone's half angle; F r / d <= F alpha keeps the disk inside.
      // zCover = z + r sin(theta + alpha), theta the centre's off-axis angle, without trig calls.
      inner = F * r / d;
      const double sinA = r / d, cosA = std::sqrt(std::max(0.0, 1.0 - sinA * sinA));
      const double cosT = z / d, sinT = std::sqrt(std::max(0.0, 1.0 - cosT * cosT));
      const double cosSum = cosT * cosA - sinT * sinA;  // theta + alpha beyond 90 deg: use 1
      zCover = z + r * (cosSum <= 0.0 ? 1.0 : sinT * cosA + cosT * sinA);
      // Silhouette box: the projection of a square in the tangent plane that circumscribes the
      // cone's cross-section (the same construction as the vertex shader's quad).
      const Vec3 w = rel / d;
      const Vec3 helper = std::abs(w.dot(upv)) < 0.9 ? upv : rgt;
      const Vec3 a = w.cross(helper).normalized(), b = a.cross(w);
      const double dist = d - r, half = 1.02 * dist * r / std::sqrt(d * d - r * r);
      double bx0 = std::numeric_limits<double>::infinity(), bx1 = -bx0, by0 = bx0, by1 = -bx0;
      bool behind = false;
      for (int k = 0; k < 4; ++k) {
        const Vec3 q = w * dist + (a * (k & 1 ? 1.0 : -1.0) + b * (k & 2 ? 1.0 : -1.0)) * half;
        const double qz = q.dot(fwd);
        if (qz <= 1e-9) {
          behind = true;
          break;
        }
        const double px = halfW + F * q.dot(rgt) / qz, py = halfH - F * q.dot(upv) / qz;
        bx0 = std::min(bx0, px);
        bx1 = std::max(bx1, px);
        by0 = std::min(by0, py);
        by1 = std::max(by1, py);
      }
      if (behind) {
        bx0 = by0 = -1.0;
        bx1 = W + 1.0;
        by1 = H + 1.0;
      }
      c.x0 = static_cast<float>(bx0 - 1.0);
      c.x1 = static_cast<float>(bx1 + 1.0);
      c.y0 = static_cast<float>(by0 - 1.0);
      c.y1 = static_cast<float>(by1 + 1.0);
      outer = -1.0;  // box set above
    }
    c.zNear = static_cast<float>(z - r);
    c.zCover = static_cast<float>(zCover);
    c.cx = static_cast<float>(cx);
    c.cy = static_cast<float>(cy);
    c.inner = static_cast<float>(inner * 0.99 - 0.01);
    if (outer >= 0.0) {
      c.x0 = static_cast<float>(cx - outer - 1.0);
      c.x1 = static_cast<float>(cx + outer + 1.0);
      c.y0 = static_cast<float>(cy - outer - 1.0);
      c.y1 = static_cast<float>(cy + outer + 1.0);
    }
    if (c.x1 < 0 || c.y1 < 0 || c.x0 > W || c.y0 > H) continue;  // outside the image
    zMin = std::min(zMin, z - r);
    zMax = std::max(zMax, z + r);
    s.candidates.push_back(c);
  }

  // ---- walls and grid geometry (world space) ----
  const bool haveSpheres = bbMin.allFinite();
  const Vec3 sceneCentre = haveSpheres ? Vec3(0.5 * (bbMin + bbMax)) : cam.target;
  const double sceneSize = haveSpheres ? (bbMax - bbMin).norm() : 1.0;
  const double planeHalf = style.planeExtent > 0.0 ? style.planeExtent : 0.75 * std::max(sceneSize, 1e-3) * 1.5;
  s.tris.clear();
  std::size_t wallTriCount = 0;
  struct WallRange {
    std::size_t first, count;
  };
  std::vector<WallRange> wallRanges;
  if (style.showWalls && style.wallOpacity > 0.0) {
    for (const WallView& w : view.walls) {
      if (!w.visible || !w.shape) continue;
      const std::size_t first = s.tris.size();
      detail::appendShapeTriangles(*w.shape, w.pose, planeHalf, sceneCentre, s.tris);
      wallRanges.push_back({first, s.tris.size() - first});
    }
    wallTriCount = s.tris.size() / 3;
  }
  const std::size_t wallVertexEnd = s.tris.size();
  for (const Vec3& p : s.tris) {
    const double z = (p - eye).dot(fwd);
    if (!ortho && z <= 0.0) continue;
    zMin = std::min(zMin, z);
    zMax = std::max(zMax, z);
  }
  // Grid: lines on z = gridHeight over the scene's footprint.
  std::size_t gridVertexCount = 0;
  if (style.groundGrid && style.gridSpacing > 0.0) {
    double gz = style.gridHeight;
    if (std::isnan(gz)) gz = haveSpheres ? bbMin.z() : cam.target.z();
    for (std::size_t k = 0; k < wallVertexEnd; ++k) gz = std::min(gz, s.tris[k].z());
    const double half = haveSpheres ? std::max(0.5 * std::max(bbMax.x() - bbMin.x(), bbMax.y() - bbMin.y()) * 1.5, style.gridSpacing * 5)
                                    : 50.0 * style.gridSpacing;
    const double step = style.gridSpacing;
    const double x0 = std::floor((sceneCentre.x() - half) / step) * step;
    const double y0 = std::floor((sceneCentre.y() - half) / step) * step;
    const int lines = std::min(2001, static_cast<int>(std::ceil(2.0 * half / step)) + 1);
    for (int i = 0; i < lines; ++i) {
      const double x = x0 + i * step, y = y0 + i * step;
      s.tris.push_back({x, y0, gz});
      s.tris.push_back({x, y0 + (lines - 1) * step, gz});
      s.tris.push_back({x0, y, gz});
      s.tris.push_back({x0 + (lines - 1) * step, y, gz});
    }
    gridVertexCount = s.tris.size() - wallVertexEnd;
    for (std::size_t k = wallVertexEnd; k < s.tris.size(); ++k) {
      const double z = (s.tris[k] - eye).dot(fwd);
      if (!ortho && z <= 0.0) continue;
      zMin = std::min(zMin, z);
      zMax = std::max(zMax, z);
    }
  }

  // ---- clip planes fitted to the scene (keeps the 24-bit depth buffer precise) ----
  double nearP, farP;
  if (!(zMax >= zMin)) {
    nearP = ortho ? -1.0 : 0.01;
    farP = ortho ? 1.0 : 10.0;
  } else if (ortho) {
    const double pad = 0.01 * (zMax - zMin) + 1e-6;
    nearP = zMin - pad;
    farP = zMax + pad;
  } else {
    farP = zMax * 1.01 + 1e-6;
    nearP = std::max(zMin * 0.99, farP * 1e-4);
  }

  // ---- occlusion culling, front to back ----
  std::sort(s.candidates.begin(), s.candidates.end(), [](const auto& a, const auto& b) {
    return a.zNear < b.zNear || (a.zNear == b.zNear && a.index < b.index);
  });
  const int tilesX = (W + cTile - 1) / cTile, tilesY = (H + cTile - 1) / cTile;
  s.tileDepth.assign(static_cast<std::size_t>(tilesX) * static_cast<std::size_t>(tilesY),
                     std::numeric_limits<float>::infinity());
  s.sphereData.clear();
  s.pointData.clear();
  std::size_t culled = n - s.candidates.size();
  for (const auto& c : s.candidates) {
    const int tx0 = std::clamp(static_cast<int>(std::floor(c.x0)) / cTile, 0, tilesX - 1);
    const int tx1 = std::clamp(static_cast<int>(std::floor(c.x1)) / cTile, 0, tilesX - 1);
    const int ty0 = std::clamp(static_cast<int>(std::floor(c.y0)) / cTile, 0, tilesY - 1);
    const int ty1 = std::clamp(static_cast<int>(std::floor(c.y1)) / cTile, 0, tilesY - 1);
    if (style.cullHidden) {
      bool hidden = true;
      for (int ty = ty0; ty <= ty1 && hidden; ++ty) {
        const float* row = s.tileDepth.data() + static_cast<std::size_t>(ty) * static_cast<std::size_t>(tilesX);
        for (int tx = tx0; tx <= tx1; ++tx) {
          if (!(row[tx] < c.zNear)) {
            hidden = false;
            break;
          }
        }
      }
      if (hidden) {
        ++culled;
        continue;
      }
      // Mark the tiles inside the inscribed disk.
      if (c.inner > cTile) {
        const float r2 = c.inner * c.inner;
        for (int ty = ty0; ty <= ty1; ++ty) {
          const float py0 = static_cast<float>(ty * cTile) - c.cy, py1 = py0 + cTile;
          const float dy = std::max(py0 * py0, py1 * py1);
          if (dy > r2) continue;
          // Tiles [x, x + cTile) of this row that lie wholly within the disk's chord.
          const float hw = std::sqrt(r2 - dy);
          const int a = std::max(tx0, static_cast<int>(std::ceil((c.cx - hw) / cTile)));
          const int e = std::min(tx1, static_cast<int>(std::floor((c.cx + hw) / cTile)) - 1);
          float* row = s.tileDepth.data() + static_cast<std::size_t>(ty) * static_cast<std::size_t>(tilesX);
          for (int tx = a; tx <= e; ++tx) row[tx] = std::min(row[tx], c.zCover);
        }
      }
    }
    const std::size_t i = c.index;
    const Vec3 rel = sv.position[i] - eye;
    const media::Rgba8 col = toBytes(sphereColor(i));
    const SphereVertex rec{static_cast<float>(rel.x()), static_cast<float>(rel.y()),
                           static_cast<float>(rel.z()), static_cast<float>(sv.radius[i]),
                           {col.r, col.g, col.b, 255}, {0, 0, 0}};
    const float extent = std::max(c.x1 - c.x0, c.y1 - c.y0);
    // Points are clipped by their centre, so spheres crossing the image border take the quad
    // path, as do those too large for a sprite.
    const bool inside = c.x0 >= 0.0f && c.y0 >= 0.0f && c.x1 <= static_cast<float>(W) &&
                        c.y1 <= static_cast<float>(H);
    (inside && extent + 8.0f < s.maxPointSize ? s.pointData : s.sphereData).push_back(rec);
  }

  const auto tPrepared = std::chrono::steady_clock::now();
  // ---- GL ----
  Eigen::Matrix3f rot;
  rot.row(0) = rgt.cast<float>().transpose();
  rot.row(1) = upv.cast<float>().transpose();
  rot.row(2) = (-fwd).cast<float>().transpose();
  const Eigen::Matrix4f proj = cam.projectionMatrix(nearP, farP).cast<float>();

  glViewport(0, 0, W, H);
  glClearColor(static_cast<float>(style.background.r), static_cast<float>(style.background.g),
               static_cast<float>(style.background.b), static_cast<float>(style.background.a));
  glClearDepth(1.0);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  // Both sphere paths read the same record layout from one storage buffer: points first.
  const std::size_t nPoints = s.pointData.size();
  if (nPoints + s.sphereData.size() > 0) {
    s.pointData.insert(s.pointData.end(), s.sphereData.begin(), s.sphereData.end());
    glBindVertexArray(s.sphereVao);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, s.sphereVbo);
    glBufferData(GL_SHADER_STORAGE_BUFFER,
                 static_cast<GLsizeiptr>(s.pointData.size() * sizeof(SphereVertex)),
                 s.pointData.data(), GL_STREAM_DRAW);
    const float focal = static_cast<float>(F);
    if (nPoints > 0) {
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, s.sphereVbo);
      glEnable(GL_PROGRAM_POINT_SIZE);
      glUseProgram(s.pointProgram);
      glUniformMatrix3fv(glGetUniformLocation(s.pointProgram, "uRot"), 1, GL_FALSE, rot.data());
      glUniformMatrix4fv(glGetUniformLocation(s.pointProgram, "uProj"), 1, GL_FALSE, proj.data());
      glUniform1i(glGetUniformLocation(s.pointProgram, "uOrtho"), ortho ? 1 : 0);
      glUniform1i(glGetUniformLocation(s.pointProgram, "uLit"), style.lighting ? 1 : 0);
      glUniform2f(glGetUniformLocation(s.pointProgram, "uViewport"), static_cast<float>(W), static_cast<float>(H));
      glUniform1f(glGetUniformLocation(s.pointProgram, "uFocal"), focal);
      glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(nPoints));
    }
    if (!s.sphereData.empty()) {
      glBindBufferRange(GL_SHADER_STORAGE_BUFFER, 0, s.sphereVbo,
                        static_cast<GLintptr>(nPoints * sizeof(SphereVertex)),
                        static_cast<GLsizeiptr>(s.sphereData.size() * sizeof(SphereVertex)));
      glUseProgram(s.sphereProgram);
      glUniformMatrix3fv(glGetUniformLocation(s.sphereProgram, "uRot"), 1, GL_FALSE, rot.data());
      glUniformMatrix4fv(glGetUniformLocation(s.sphereProgram, "uProj"), 1, GL_FALSE, proj.data());
      glUniform1i(glGetUniformLocation(s.sphereProgram, "uOrtho"), ortho ? 1 : 0);
      glUniform1i(glGetUniformLocation(s.sphereProgram, "uLit"), style.lighting ? 1 : 0);
      glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(6 * s.sphereData.size()));
    }
  }

  // Depth of the spheres only (walls never write depth, grid comes next).
  if (depthOut) {
    s.depthScratch.resize(static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_FLOAT, s.depthScratch.data());
    depthOut->width = W;
    depthOut->height = H;
    depthOut->depth.resize(s.depthScratch.size());
    for (int y = 0; y < H; ++y) {
      const float* src = s.depthScratch.data() + static_cast<std::size_t>(H - 1 - y) * static_cast<std::size_t>(W);
      float* dst = depthOut->depth.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(W);
      for (int x = 0; x < W; ++x) {
        const double d = src[x];
        double z;
        if (d >= 1.0) {
          z = std::numeric_limits<double>::infinity();
        } else if (ortho) {
          z = nearP + d * (farP - nearP);
        } else {
          const double ndc = 2.0 * d - 1.0;
          z = 2.0 * nearP * farP / (farP + nearP - ndc * (farP - nearP));
        }
        dst[x] = static_cast<float>(z);
      }
    }
  }

  const std::size_t flatCount = s.tris.size();
  if (flatCount > 0) {
    s.flatData.resize(flatCount);
    for (std::size_t k = 0; k < wallVertexEnd; k += 3) {
      const Vec3 nrm = (s.tris[k + 1] - s.tris[k]).cross(s.tris[k + 2] - s.tris[k]).normalized();
      for (std::size_t j = 0; j < 3; ++j) {
        const Vec3 rel = s.tris[k + j] - eye;
        s.flatData[k + j] = {{static_cast<float>(rel.x()), static_cast<float>(rel.y()), static_cast<float>(rel.z())},
                             {static_cast<float>(nrm.x()), static_cast<float>(nrm.y()), static_cast<float>(nrm.z())}};
      }
    }
    for (std::size_t k = wallVertexEnd; k < flatCount; ++k) {
      const Vec3 rel = s.tris[k] - eye;
      s.flatData[k] = {{static_cast<float>(rel.x()), static_cast<float>(rel.y()), static_cast<float>(rel.z())},
                       {0.0f, 0.0f, 1.0f}};
    }
    glUseProgram(s.flatProgram);
    glUniformMatrix3fv(glGetUniformLocation(s.flatProgram, "uRot"), 1, GL_FALSE, rot.data());
    glUniformMatrix4fv(glGetUniformLocation(s.flatProgram, "uProj"), 1, GL_FALSE, proj.data());
    const GLint uColor = glGetUniformLocation(s.flatProgram, "uColor");
    const GLint uLit = glGetUniformLocation(s.flatProgram, "uLit");
    glBindVertexArray(s.flatVao);
    glBindBuffer(GL_ARRAY_BUFFER, s.flatVbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(flatCount * sizeof(FlatVertex)),
                 s.flatData.data(), GL_STREAM_DRAW);
    if (gridVertexCount > 0) {
      const auto& g = style.gridColor;
      glUniform4f(uColor, static_cast<float>(g.r), static_cast<float>(g.g), static_cast<float>(g.b), 1.0f);
      glUniform1i(uLit, 0);
      glDrawArrays(GL_LINES, static_cast<GLint>(wallVertexEnd), static_cast<GLsizei>(gridVertexCount));
    }
    if (wallVertexEnd > 0) {
      const auto& c = style.wallColor;
      glUniform4f(uColor, static_cast<float>(c.r), static_cast<float>(c.g), static_cast<float>(c.b),
                  static_cast<float>(std::clamp(style.wallOpacity, 0.0, 1.0)));
      glUniform1i(uLit, style.lighting ? 1 : 0);
      glEnable(GL_BLEND);
      glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
      for (const auto& wr : wallRanges) {
        glDrawArrays(GL_TRIANGLES, static_cast<GLint>(wr.first), static_cast<GLsizei>(wr.count));
      }
      glDepthMask(GL_TRUE);
      glDisable(GL_BLEND);
    }
  }
  glBindVertexArray(0);
  glFinish();
  if (GLenum e = glGetError(); e != GL_NO_ERROR) {
    return std::unexpected(fmt::format("SceneRenderer: GL error 0x{:x} while rendering", e));
  }

  // ---- read back (OSMesa's buffer is bottom-up) ----
  media::Image img;
  img.width = W;
  img.height = H;
  img.rgba.resize(4 * static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
  const auto& buf = s.context.colorBuffer();
  const std::size_t stride = 4 * static_cast<std::size_t>(W);
  for (int y = 0; y < H; ++y) {
    std::memcpy(img.rgba.data() + static_cast<std::size_t>(y) * stride,
                buf.data() + static_cast<std::size_t>(H - 1 - y) * stride, stride);
  }

  if (style.scaleBar) {
    const double depthAtTarget = (cam.target - eye).dot(fwd);
    const double ppm = cam.pixelsPerMetreAt(depthAtTarget);
    const double len = style.scaleBarLength > 0.0 ? style.scaleBarLength : niceLength(0.2 * W / ppm);
    // Draw on a copy of the bottom-left corner only: converting the whole frame to cairo's
    // format and back would cost more than the bar.
    const int cw = std::min(W, static_cast<int>(len * ppm) + 140), ch = std::min(H, 90);
    media::Image corner = media::Image::filled(cw, ch);
    const std::size_t rowBytes = 4 * static_cast<std::size_t>(cw);
    for (int y = 0; y < ch; ++y) {
      std::memcpy(corner.rgba.data() + static_cast<std::size_t>(y) * rowBytes,
                  img.rgba.data() + static_cast<std::size_t>(H - ch + y) * stride, rowBytes);
    }
    {
      media::Overlay ov(corner);
      ov.scaleBar({24.0, ch - 24.0}, len * ppm, lengthLabel(len));
    }
    for (int y = 0; y < ch; ++y) {
      std::memcpy(img.rgba.data() + static_cast<std::size_t>(H - ch + y) * stride,
                  corner.rgba.data() + static_cast<std::size_t>(y) * rowBytes, rowBytes);
    }
  }

  s.stats.spheresDrawn = s.pointData.size();
  s.stats.spheresCulled = culled;
  s.stats.wallTriangles = wallTriCount;
  s.stats.prepareMilliseconds = std::chrono::duration<double, std::milli>(tPrepared - t0).count();
  s.stats.milliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return img;
}

}  // namespace dem::render
