// Comparison views, composed with cairo (bilinear filtering for scaled and rotated images).
#include "media/compare.hpp"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "cairo_util.hpp"

namespace dem::media {

namespace {

// An owning cairo surface holding an image (premultiplied copy).
struct Surface {
  cairo_surface_t* s = nullptr;
  explicit Surface(const Image& img) {
    s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, std::max(img.width, 1), std::max(img.height, 1));
    cairo_surface_flush(s);
    if (img.valid()) rgbaToCairo(img, cairo_image_surface_get_data(s), cairo_image_surface_get_stride(s));
    cairo_surface_mark_dirty(s);
  }
  Surface(int w, int h) { s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h); }
  ~Surface() { cairo_surface_destroy(s); }
  Surface(const Surface&) = delete;
  Surface& operator=(const Surface&) = delete;
  Image toImage() const {
    cairo_surface_flush(s);
    Image img = Image::filled(cairo_image_surface_get_width(s), cairo_image_surface_get_height(s));
    cairoToRgba(cairo_image_surface_get_data(s), cairo_image_surface_get_stride(s), img);
    return img;
  }
};

// Draws `src` scaled into the rectangle (x, y, w, h) of `cr`.
void drawScaled(cairo_t* cr, const Image& src, double x, double y, double w, double h) {
  if (!src.valid()) return;
  Surface s(src);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_scale(cr, w / src.width, h / src.height);
  cairo_set_source_surface(cr, s.s, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_BILINEAR);
  cairo_rectangle(cr, 0, 0, src.width, src.height);
  cairo_fill(cr);
  cairo_restore(cr);
}

void labelTile(cairo_t* cr, const std::string& text, double x, double y, double tileW) {
  if (text.empty()) return;
  TextStyle ts;
  ts.size = std::clamp(tileW / 28.0, 11.0, 24.0);
  const TextExtent e = detail::measure(cr, text, ts);
  const double pad = ts.size * 0.35;
  detail::roundedRect(cr, x + pad, y + pad, e.width + 2 * pad, e.height + 2 * pad, pad);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.8);
  cairo_fill(cr);
  detail::drawText(cr, {x + 2 * pad, y + 2 * pad}, text, ts);
}

}  // namespace

Alignment Alignment::scaleOffset(double scale, Point offset) {
  Alignment a;
  a.scale = scale;
  a.offset = offset;
  return a;
}

std::expected<Alignment, std::string> Alignment::fromPointPairs(Point simA, Point simB, Point labA,
                                                                Point labB) {
  const double sx = simB.x - simA.x, sy = simB.y - simA.y;
  const double lx = labB.x - labA.x, ly = labB.y - labA.y;
  const double sLen = std::hypot(sx, sy), lLen = std::hypot(lx, ly);
  if (sLen < 1e-9 || lLen < 1e-9) {
    return std::unexpected(std::string("Alignment::fromPointPairs: the two reference points coincide"));
  }
  Alignment a;
  a.scale = lLen / sLen;
  // Screen y points down, so a counter-clockwise screen rotation is a negative math angle.
  a.rotation = -(std::atan2(ly, lx) - std::atan2(sy, sx));
  const Point r = Alignment{a.scale, a.rotation, {0, 0}}.apply(simA);
  a.offset = {labA.x - r.x, labA.y - r.y};
  return a;
}

Point Alignment::apply(Point p) const {
  const double c = std::cos(-rotation), s = std::sin(-rotation);
  return {scale * (c * p.x - s * p.y) + offset.x, scale * (s * p.x + c * p.y) + offset.y};
}

Image resize(const Image& img, int width, int height) {
  Surface out(std::max(width, 1), std::max(height, 1));
  cairo_t* cr = cairo_create(out.s);
  drawScaled(cr, img, 0, 0, width, height);
  cairo_destroy(cr);
  return out.toImage();
}

Image sideBySide(const Image& a, const Image& b, const std::string& labelA, const std::string& labelB) {
  const int h = std::max(a.height, 1);
  const int bw = b.valid() ? static_cast<int>(std::lround(static_cast<double>(b.width) * h / b.height)) : 0;
  const int gap = 4;
  Surface out(std::max(a.width, 0) + gap + bw, h);
  cairo_t* cr = cairo_create(out.s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  drawScaled(cr, a, 0, 0, a.width, h);
  drawScaled(cr, b, a.width + gap, 0, bw, h);
  labelTile(cr, labelA, 0, 0, a.width);
  labelTile(cr, labelB, a.width + gap, 0, bw);
  cairo_destroy(cr);
  return out.toImage();
}

Image blend(const Image& sim, const Image& lab, double alpha, const Alignment& al) {
  Surface out(lab);
  if (!sim.valid()) return out.toImage();
  Surface s(sim);
  cairo_t* cr = cairo_create(out.s);
  cairo_translate(cr, al.offset.x, al.offset.y);
  cairo_rotate(cr, -al.rotation);
  cairo_scale(cr, al.scale, al.scale);
  cairo_set_source_surface(cr, s.s, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_BILINEAR);
  cairo_rectangle(cr, 0, 0, sim.width, sim.height);
  cairo_clip(cr);
  cairo_paint_with_alpha(cr, std::clamp(alpha, 0.0, 1.0));
  cairo_destroy(cr);
  return out.toImage();
}

std::expected<Image, std::string> montage(std::span<const Image> images, int cols,
                                          std::span<const std::string> labels, int tileWidth,
                                          int tileHeight) {
  if (images.empty()) return std::unexpected(std::string("montage: no images"));
  if (cols < 1) return std::unexpected(fmt::format("montage: cols {} must be >= 1", cols));
  const int tw = tileWidth > 0 ? tileWidth : images[0].width;
  const int th = tileHeight > 0 ? tileHeight : images[0].height;
  if (tw < 1 || th < 1) return std::unexpected(std::string("montage: tile size must be positive"));
  const int n = static_cast<int>(images.size());
  const int c = std::min(cols, n), rows = (n + c - 1) / c;
  Surface out(c * tw, rows * th);
  cairo_t* cr = cairo_create(out.s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  for (int i = 0; i < n; ++i) {
    const double x = (i % c) * tw, y = (i / c) * th;
    drawScaled(cr, images[static_cast<std::size_t>(i)], x, y, tw, th);
    if (static_cast<std::size_t>(i) < labels.size()) labelTile(cr, labels[static_cast<std::size_t>(i)], x, y, tw);
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, x + 0.5, y + 0.5, tw - 1.0, th - 1.0);
    cairo_stroke(cr);
  }
  cairo_destroy(cr);
  return out.toImage();
}

std::expected<void, std::string> MontageVideo::open(const std::filesystem::path& path, int tiles,
                                                    int cols, int tileWidth, int tileHeight,
                                                    int fps, std::vector<std::string> labels) {
  if (tiles < 1 || cols < 1) {
    return std::unexpected(fmt::format("MontageVideo::open({}): tiles {} and cols {} must be >= 1",
                                       path.string(), tiles, cols));
  }
  mTiles = tiles;
  mCols = std::min(cols, tiles);
  mTileWidth = tileWidth;
  mTileHeight = tileHeight;
  mLabels = std::move(labels);
  const int rows = (tiles + mCols - 1) / mCols;
  return mWriter.open(path, mCols * tileWidth, rows * tileHeight, fps);
}

std::expected<void, std::string> MontageVideo::write(std::span<const Image> frames) {
  if (static_cast<int>(frames.size()) != mTiles) {
    return std::unexpected(fmt::format("MontageVideo::write: {} frames given for {} tiles",
                                       frames.size(), mTiles));
  }
  auto grid = montage(frames, mCols, mLabels, mTileWidth, mTileHeight);
  if (!grid) return std::unexpected(grid.error());
  return mWriter.write(*grid);
}

std::expected<void, std::string> MontageVideo::close() { return mWriter.close(); }

}  // namespace dem::media
