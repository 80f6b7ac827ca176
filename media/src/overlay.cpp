// Overlay: cairo on an image surface that mirrors the Image. cairo stores premultiplied ARGB
// in native-endian 32-bit words; Image is straight RGBA bytes, hence the two conversions.
#include "media/overlay.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "cairo_util.hpp"

namespace dem::media {

void rgbaToCairo(const Image& img, unsigned char* data, int stride) {
  for (int y = 0; y < img.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    const std::uint8_t* src = img.rgba.data() + 4 * static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width);
    for (int x = 0; x < img.width; ++x, src += 4) {
      const std::uint32_t a = src[3];
      if (a == 255) {  // opaque fast path (rendered frames)
        row[x] = 0xff000000u | (std::uint32_t{src[0]} << 16) | (std::uint32_t{src[1]} << 8) | src[2];
        continue;
      }
      const std::uint32_t r = (src[0] * a + 127) / 255, g = (src[1] * a + 127) / 255,
                          b = (src[2] * a + 127) / 255;
      row[x] = (a << 24) | (r << 16) | (g << 8) | b;
    }
  }
}

void cairoToRgba(const unsigned char* data, int stride, Image& img) {
  for (int y = 0; y < img.height; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    std::uint8_t* dst = img.rgba.data() + 4 * static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width);
    for (int x = 0; x < img.width; ++x, dst += 4) {
      const std::uint32_t p = row[x];
      const std::uint32_t a = p >> 24;
      if (a == 255) {
        dst[0] = static_cast<std::uint8_t>(p >> 16);
        dst[1] = static_cast<std::uint8_t>(p >> 8);
        dst[2] = static_cast<std::uint8_t>(p);
        dst[3] = 255;
        continue;
      }
      if (a == 0) {
        dst[0] = dst[1] = dst[2] = dst[3] = 0;
        continue;
      }
      dst[0] = static_cast<std::uint8_t>(std::min<std::uint32_t>(255, (((p >> 16) & 255) * 255 + a / 2) / a));
      dst[1] = static_cast<std::uint8_t>(std::min<std::uint32_t>(255, (((p >> 8) & 255) * 255 + a / 2) / a));
      dst[2] = static_cast<std::uint8_t>(std::min<std::uint32_t>(255, ((p & 255) * 255 + a / 2) / a));
      dst[3] = static_cast<std::uint8_t>(a);
    }
  }
}

namespace detail {

void setColor(cairo_t* cr, const Color& c) { cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a); }

void setLine(cairo_t* cr, const LineStyle& s) {
  setColor(cr, s.color);
  cairo_set_line_width(cr, s.width);
  cairo_set_dash(cr, s.dash.empty() ? nullptr : s.dash.data(), static_cast<int>(s.dash.size()), 0.0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
}

void selectFont(cairo_t* cr, const TextStyle& s) {
  cairo_select_font_face(cr, s.family.c_str(), CAIRO_FONT_SLANT_NORMAL,
                         s.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, s.size);
}

TextExtent measure(cairo_t* cr, std::string_view text, const TextStyle& s) {
  selectFont(cr, s);
  const std::string str(text);
  cairo_text_extents_t te;
  cairo_text_extents(cr, str.c_str(), &te);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  return {te.x_advance, fe.ascent + fe.descent};
}

void drawText(cairo_t* cr, Point at, std::string_view text, const TextStyle& s) {
  selectFont(cr, s);
  const std::string str(text);
  cairo_text_extents_t te;
  cairo_text_extents(cr, str.c_str(), &te);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const double w = te.x_advance, h = fe.ascent + fe.descent;
  double dx = 0.0, dy = 0.0;  // offset of the box's top-left from the anchor
  switch (s.anchor) {
    case Anchor::TopLeft: break;
    case Anchor::TopCentre: dx = -w / 2; break;
    case Anchor::TopRight: dx = -w; break;
    case Anchor::CentreLeft: dy = -h / 2; break;
    case Anchor::Centre: dx = -w / 2; dy = -h / 2; break;
    case Anchor::CentreRight: dx = -w; dy = -h / 2; break;
    case Anchor::BottomLeft: dy = -h; break;
    case Anchor::BottomCentre: dx = -w / 2; dy = -h; break;
    case Anchor::BottomRight: dx = -w; dy = -h; break;
  }
  cairo_save(cr);
  cairo_translate(cr, at.x, at.y);
  cairo_rotate(cr, -s.angle);
  cairo_move_to(cr, dx, dy + fe.ascent);
  cairo_text_path(cr, str.c_str());
  if (s.halo.a > 0.0) {
    setColor(cr, s.halo);
    cairo_set_line_width(cr, std::max(2.0, s.size * 0.18));
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_stroke_preserve(cr);
  }
  setColor(cr, s.color);
  cairo_fill(cr);
  cairo_restore(cr);
}

void drawMarker(cairo_t* cr, Point at, MarkerShape shape, double size, Color fill, Color edge,
                double edgeWidth) {
  const double h = size / 2;
  cairo_new_path(cr);
  bool fillable = true;
  switch (shape) {
    case MarkerShape::Circle: cairo_arc(cr, at.x, at.y, h, 0, 2 * std::numbers::pi); break;
    case MarkerShape::Square: cairo_rectangle(cr, at.x - h, at.y - h, size, size); break;
    case MarkerShape::Diamond:
      cairo_move_to(cr, at.x, at.y - h * 1.2);
      cairo_line_to(cr, at.x + h, at.y);
      cairo_line_to(cr, at.x, at.y + h * 1.2);
      cairo_line_to(cr, at.x - h, at.y);
      cairo_close_path(cr);
      break;
    case MarkerShape::TriangleUp:
      cairo_move_to(cr, at.x, at.y - h * 1.15);
      cairo_line_to(cr, at.x + h, at.y + h * 0.85);
      cairo_line_to(cr, at.x - h, at.y + h * 0.85);
      cairo_close_path(cr);
      break;
    case MarkerShape::TriangleDown:
      cairo_move_to(cr, at.x, at.y + h * 1.15);
      cairo_line_to(cr, at.x + h, at.y - h * 0.85);
      cairo_line_to(cr, at.x - h, at.y - h * 0.85);
      cairo_close_path(cr);
      break;
    case MarkerShape::Cross:
      cairo_move_to(cr, at.x - h, at.y - h);
      cairo_line_to(cr, at.x + h, at.y + h);
      cairo_move_to(cr, at.x + h, at.y - h);
      cairo_line_to(cr, at.x - h, at.y + h);
      fillable = false;
      break;
    case MarkerShape::Plus:
      cairo_move_to(cr, at.x - h, at.y);
      cairo_line_to(cr, at.x + h, at.y);
      cairo_move_to(cr, at.x, at.y - h);
      cairo_line_to(cr, at.x, at.y + h);
      fillable = false;
      break;
  }
  if (fillable) {
    setColor(cr, fill);
    cairo_fill_preserve(cr);
    setColor(cr, edge);
    cairo_set_line_width(cr, edgeWidth);
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_stroke(cr);
  } else {
    setColor(cr, fill);
    cairo_set_line_width(cr, std::max(edgeWidth, size / 5));
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_stroke(cr);
  }
}

void roundedRect(cairo_t* cr, double x, double y, double w, double h, double r) {
  r = std::min({r, w / 2, h / 2});
  cairo_new_sub_path(cr);
  cairo_arc(cr, x + w - r, y + r, r, -std::numbers::pi / 2, 0);
  cairo_arc(cr, x + w - r, y + h - r, r, 0, std::numbers::pi / 2);
  cairo_arc(cr, x + r, y + h - r, r, std::numbers::pi / 2, std::numbers::pi);
  cairo_arc(cr, x + r, y + r, r, std::numbers::pi, 1.5 * std::numbers::pi);
  cairo_close_path(cr);
}

}  // namespace detail

struct Overlay::Impl {
  Image* image = nullptr;
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
  ~Impl() {
    if (cr) cairo_destroy(cr);
    if (surface) cairo_surface_destroy(surface);
  }
};

Overlay::Overlay(Image& target) : mImpl(std::make_unique<Impl>()) {
  Impl& s = *mImpl;
  s.image = &target;
  const int w = target.valid() ? target.width : 1, h = target.valid() ? target.height : 1;
  s.surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  if (target.valid()) {
    cairo_surface_flush(s.surface);
    rgbaToCairo(target, cairo_image_surface_get_data(s.surface), cairo_image_surface_get_stride(s.surface));
    cairo_surface_mark_dirty(s.surface);
  } else {
    s.image = nullptr;
  }
  s.cr = cairo_create(s.surface);
}

Overlay::~Overlay() { commit(); }

void Overlay::commit() {
  Impl& s = *mImpl;
  if (!s.image) return;
  cairo_surface_flush(s.surface);
  cairoToRgba(cairo_image_surface_get_data(s.surface), cairo_image_surface_get_stride(s.surface), *s.image);
}

void Overlay::text(Point at, std::string_view t, const TextStyle& style) {
  detail::drawText(mImpl->cr, at, t, style);
}

TextExtent Overlay::measureText(std::string_view t, const TextStyle& style) {
  return detail::measure(mImpl->cr, t, style);
}

void Overlay::textBox(Point at, std::span<const std::string> lines, const TextStyle& style,
                      Color background) {
  cairo_t* cr = mImpl->cr;
  double w = 0.0, lh = 0.0;
  for (const auto& l : lines) {
    const TextExtent e = detail::measure(cr, l, style);
    w = std::max(w, e.width);
    lh = std::max(lh, e.height);
  }
  const double pad = 0.4 * style.size, gap = 0.15 * style.size;
  const double bw = w + 2 * pad, bh = static_cast<double>(lines.size()) * (lh + gap) - gap + 2 * pad;
  double x = at.x, y = at.y;
  switch (style.anchor) {
    case Anchor::TopRight: case Anchor::CentreRight: case Anchor::BottomRight: x -= bw; break;
    case Anchor::TopCentre: case Anchor::Centre: case Anchor::BottomCentre: x -= bw / 2; break;
    default: break;
  }
  switch (style.anchor) {
    case Anchor::BottomLeft: case Anchor::BottomCentre: case Anchor::BottomRight: y -= bh; break;
    case Anchor::CentreLeft: case Anchor::Centre: case Anchor::CentreRight: y -= bh / 2; break;
    default: break;
  }
  detail::roundedRect(cr, x, y, bw, bh, 0.35 * style.size);
  detail::setColor(cr, background);
  cairo_fill(cr);
  TextStyle ts = style;
  ts.anchor = Anchor::TopLeft;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    detail::drawText(cr, {x + pad, y + pad + static_cast<double>(i) * (lh + gap)}, lines[i], ts);
  }
}

void Overlay::line(Point a, Point b, const LineStyle& style) {
  cairo_t* cr = mImpl->cr;
  cairo_new_path(cr);
  cairo_move_to(cr, a.x, a.y);
  cairo_line_to(cr, b.x, b.y);
  detail::setLine(cr, style);
  cairo_stroke(cr);
}

void Overlay::polyline(std::span<const Point> pts, const LineStyle& style, bool closed) {
  if (pts.size() < 2) return;
  cairo_t* cr = mImpl->cr;
  cairo_new_path(cr);
  cairo_move_to(cr, pts[0].x, pts[0].y);
  for (std::size_t i = 1; i < pts.size(); ++i) cairo_line_to(cr, pts[i].x, pts[i].y);
  if (closed) cairo_close_path(cr);
  detail::setLine(cr, style);
  cairo_stroke(cr);
}

void Overlay::infiniteLine(Point a, Point b, const LineStyle& style) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len = std::hypot(dx, dy);
  if (len <= 0.0 || !mImpl->image) return;
  const double reach = 2.0 * std::hypot(mImpl->image->width, mImpl->image->height) +
                       std::hypot(a.x, a.y);
  const double ux = dx / len * reach, uy = dy / len * reach;
  line({a.x - ux, a.y - uy}, {a.x + ux, a.y + uy}, style);  // cairo clips to the surface
}

void Overlay::marker(Point at, MarkerShape shape, double size, Color fill, Color edge,
                     double edgeWidth) {
  detail::drawMarker(mImpl->cr, at, shape, size, fill, edge, edgeWidth);
}

void Overlay::rectangle(Point tl, double w, double h, Color fill, Color stroke, double strokeWidth) {
  cairo_t* cr = mImpl->cr;
  cairo_new_path(cr);
  cairo_rectangle(cr, tl.x, tl.y, w, h);
  if (fill.a > 0) {
    detail::setColor(cr, fill);
    cairo_fill_preserve(cr);
  }
  if (stroke.a > 0) {
    detail::setColor(cr, stroke);
    cairo_set_line_width(cr, strokeWidth);
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_stroke_preserve(cr);
  }
  cairo_new_path(cr);
}

void Overlay::circle(Point c, double radius, Color fill, Color stroke, double strokeWidth) {
  cairo_t* cr = mImpl->cr;
  cairo_new_path(cr);
  cairo_arc(cr, c.x, c.y, radius, 0, 2 * std::numbers::pi);
  if (fill.a > 0) {
    detail::setColor(cr, fill);
    cairo_fill_preserve(cr);
  }
  if (stroke.a > 0) {
    detail::setColor(cr, stroke);
    cairo_set_line_width(cr, strokeWidth);
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_stroke_preserve(cr);
  }
  cairo_new_path(cr);
}

void Overlay::scaleBar(Point bl, double lengthPx, std::string_view label, Color color) {
  cairo_t* cr = mImpl->cr;
  TextStyle ts;
  ts.size = 15.0;
  ts.color = color;
  const TextExtent e = detail::measure(cr, label, ts);
  const double barH = 6.0, pad = 6.0;
  const double boxW = std::max(lengthPx, e.width) + 2 * pad;
  const double boxH = e.height + barH + 3 * pad;
  detail::roundedRect(cr, bl.x - pad, bl.y - boxH + pad, boxW, boxH, 4.0);
  detail::setColor(cr, {1.0, 1.0, 1.0, 0.75});
  cairo_fill(cr);
  cairo_new_path(cr);
  cairo_rectangle(cr, bl.x, bl.y - barH, lengthPx, barH);
  detail::setColor(cr, color);
  cairo_fill(cr);
  ts.anchor = Anchor::BottomCentre;
  detail::drawText(cr, {bl.x + lengthPx / 2, bl.y - barH - pad}, label, ts);
}

void Overlay::banner(std::string_view title, std::string_view subtitle, Color background,
                     Color textColor) {
  if (!mImpl->image) return;
  cairo_t* cr = mImpl->cr;
  const double w = mImpl->image->width;
  const double titleSize = std::clamp(w / 36.0, 14.0, 40.0);
  const double subSize = titleSize * 0.6;
  const double h = titleSize * 1.6 + (subtitle.empty() ? 0.0 : subSize * 1.4);
  cairo_new_path(cr);
  cairo_rectangle(cr, 0, 0, w, h);
  detail::setColor(cr, background);
  cairo_fill(cr);
  TextStyle ts;
  ts.size = titleSize;
  ts.bold = true;
  ts.color = textColor;
  detail::drawText(cr, {titleSize * 0.6, titleSize * 0.3}, title, ts);
  if (!subtitle.empty()) {
    ts.size = subSize;
    ts.bold = false;
    detail::drawText(cr, {titleSize * 0.6, titleSize * 1.55}, subtitle, ts);
  }
}

}  // namespace dem::media

#if defined(__SANITIZE_ADDRESS__)
// LeakSanitizer hook for every program that draws text or renders (overlay.o is linked into
// both, and a program may define this function only once, so it lives here): fontconfig's
// cache (filled by cairo's font selection) and Mesa's OSMesa framebuffer list are process-wide
// and never freed by design, a few hundred bytes once. Leaks in our own code are still reported.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libfontconfig.so\nleak:libOSMesa.so\n";
}
#endif
