// Plot drawing with cairo. One draw routine serves the image surface (PNG) and the SVG surface.
// Layout: fixed margins for tick labels, axis labels and title; data clipped to the axes box.
#include "media/plot.hpp"

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "cairo_util.hpp"
#include "media/colormap.hpp"
#include "media/png_io.hpp"

namespace dem::media {

std::vector<double> niceTicks(double lo, double hi, int target) {
  if (!(hi > lo)) hi = lo + 1.0;
  const double raw = (hi - lo) / std::max(target, 1);
  const double e = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / e;
  const double step = (m < 1.5 ? 1.0 : m < 3.0 ? 2.0 : m < 7.0 ? 5.0 : 10.0) * e;
  std::vector<double> t;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  if (t.size() < 2) t = {lo, hi};
  return t;
}

Series& Plot::add(std::string label, std::vector<double> x, std::vector<double> y, SeriesKind kind) {
  Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.kind = kind;
  series.push_back(std::move(s));
  return series.back();
}

std::expected<void, std::string> Plot::validate() const {
  if (width < 100 || width > 8000 || height < 100 || height > 8000) {
    return std::unexpected(fmt::format("Plot '{}': size {}x{} out of range 100..8000 px", title, width, height));
  }
  for (const auto& s : series) {
    if (s.x.size() != s.y.size()) {
      return std::unexpected(fmt::format("Plot '{}': series '{}' has {} x values but {} y values",
                                         title, s.label, s.x.size(), s.y.size()));
    }
    if (!s.yError.empty() && s.yError.size() != s.y.size()) {
      return std::unexpected(fmt::format("Plot '{}': series '{}' has {} error bars for {} points",
                                         title, s.label, s.yError.size(), s.y.size()));
    }
  }
  for (const double v : {xMin, xMax, yMin, yMax}) {
    if (std::isinf(v)) return std::unexpected(fmt::format("Plot '{}': axis limits must be finite or NaN", title));
  }
  return {};
}

namespace {

std::string tickLabel(double v, double step) {
  if (v == 0.0) return "0";
  const double a = std::abs(v);
  if (a >= 1e5 || a < 1e-3) return fmt::format("{:.3g}", v);
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", v, decimals);
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  bool valid() const { return hi >= lo; }
};

void drawPlot(cairo_t* cr, const Plot& p) {
  const double W = p.width, H = p.height;
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  const bool bars = std::any_of(p.series.begin(), p.series.end(),
                                [](const Series& s) { return s.kind == SeriesKind::Bars; });
  const std::size_t nCat = p.categories.size();
  Range xr, yr;
  for (const auto& s : p.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      xr.add(s.x[i]);
      const double e = s.yError.empty() ? 0.0 : std::abs(s.yError[i]);
      yr.add(s.y[i] - e);
      yr.add(s.y[i] + e);
    }
  }
  for (const auto& b : p.bands) {
    yr.add(b.yLow);
    yr.add(b.yHigh);
  }
  for (const auto& l : p.lines) {
    if (l.kind == RefLine::Kind::Horizontal) yr.add(l.value);
    if (l.kind == RefLine::Kind::Vertical) xr.add(l.value);
  }
  if (bars || nCat > 0) {
    xr.add(-0.5);
    xr.add(std::max<double>(static_cast<double>(nCat), xr.valid() ? xr.hi + 1.0 : 1.0) - 0.5);
    if (bars) yr.add(0.0);
  }
  if (!xr.valid()) xr = {0.0, 1.0};
  if (!yr.valid()) yr = {0.0, 1.0};
  if (xr.hi == xr.lo) xr = {xr.lo - 0.5 * std::max(1.0, std::abs(xr.lo)), xr.hi + 0.5 * std::max(1.0, std::abs(xr.hi))};
  if (yr.hi == yr.lo) yr = {yr.lo - 0.5 * std::max(1.0, std::abs(yr.lo)), yr.hi + 0.5 * std::max(1.0, std::abs(yr.hi))};
  // Identity line plots want equal ranges.
  const bool identity = std::any_of(p.lines.begin(), p.lines.end(),
                                    [](const RefLine& l) { return l.kind == RefLine::Kind::Identity; });
  if (identity) {
    const double lo = std::min(xr.lo, yr.lo), hi = std::max(xr.hi, yr.hi);
    xr = yr = {lo, hi};
  }
  const double xPad = (bars || nCat > 0) ? 0.0 : 0.05 * (xr.hi - xr.lo);
  const double yPad = 0.06 * (yr.hi - yr.lo);
  double x0 = std::isnan(p.xMin) ? xr.lo - xPad : p.xMin, x1 = std::isnan(p.xMax) ? xr.hi + xPad : p.xMax;
  double y0 = std::isnan(p.yMin) ? (bars && yr.lo >= 0.0 ? 0.0 : yr.lo - yPad) : p.yMin;
  double y1 = std::isnan(p.yMax) ? yr.hi + yPad : p.yMax;
  if (!(x1 > x0)) x1 = x0 + 1.0;
  if (!(y1 > y0)) y1 = y0 + 1.0;

  const double tickSize = std::clamp(H / 40.0, 11.0, 18.0);
  const double left = 4.6 * tickSize + (p.yLabel.empty() ? 0.0 : 1.8 * tickSize);
  const double right = 1.6 * tickSize;
  const double top = p.title.empty() ? 1.5 * tickSize : 3.0 * tickSize;
  const double bottom = 2.4 * tickSize + (p.xLabel.empty() ? 0.0 : 1.8 * tickSize);
  const double pw = W - left - right, ph = H - top - bottom;
  auto X = [&](double v) { return left + (v - x0) / (x1 - x0) * pw; };
  auto Y = [&](double v) { return top + ph - (v - y0) / (y1 - y0) * ph; };

  TextStyle tick;
  tick.size = tickSize;
  tick.color = {0.15, 0.15, 0.15, 1};
  const auto xt = nCat > 0 ? std::vector<double>{} : niceTicks(x0, x1, std::max(3, static_cast<int>(pw / 110)));
  const auto yt = niceTicks(y0, y1, std::max(3, static_cast<int>(ph / 70)));
  // grid
  cairo_set_line_width(cr, 1.0);
  if (p.grid) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    for (double v : xt) if (v >= x0 && v <= x1) { cairo_move_to(cr, X(v), top); cairo_line_to(cr, X(v), top + ph); }
    for (double v : yt) if (v >= y0 && v <= y1) { cairo_move_to(cr, left, Y(v)); cairo_line_to(cr, left + pw, Y(v)); }
    cairo_stroke(cr);
  }
  // data, clipped to the axes
  cairo_save(cr);
  cairo_rectangle(cr, left, top, pw, ph);
  cairo_clip(cr);
  for (const auto& b : p.bands) {
    detail::setColor(cr, b.color);
    cairo_rectangle(cr, left, Y(b.yHigh), pw, Y(b.yLow) - Y(b.yHigh));
    cairo_fill(cr);
    if (!std::isnan(b.yCentre)) {
      Color c = b.color;
      c.a = std::min(1.0, c.a * 3.0);
      detail::setLine(cr, {c, 1.5, {6.0, 4.0}});
      cairo_move_to(cr, left, Y(b.yCentre));
      cairo_line_to(cr, left + pw, Y(b.yCentre));
      cairo_stroke(cr);
    }
  }
  for (const auto& l : p.lines) {
    detail::setLine(cr, {l.color, 1.5, l.dashed ? std::vector<double>{7.0, 5.0} : std::vector<double>{}});
    if (l.kind == RefLine::Kind::Horizontal) { cairo_move_to(cr, left, Y(l.value)); cairo_line_to(cr, left + pw, Y(l.value)); }
    if (l.kind == RefLine::Kind::Vertical) { cairo_move_to(cr, X(l.value), top); cairo_line_to(cr, X(l.value), top + ph); }
    if (l.kind == RefLine::Kind::Identity) {
      const double a = std::min(x0, y0), b = std::max(x1, y1);
      cairo_move_to(cr, X(a), Y(a));
      cairo_line_to(cr, X(b), Y(b));
    }
    cairo_stroke(cr);
  }
  std::size_t colorIndex = 0, barIndex = 0;
  const std::size_t nBars = static_cast<std::size_t>(std::count_if(
      p.series.begin(), p.series.end(), [](const Series& s) { return s.kind == SeriesKind::Bars; }));
  std::vector<Color> colors;
  for (const auto& s : p.series) {
    const Color c = s.color.a > 0 ? s.color : categoricalColor(colorIndex++);
    colors.push_back(c);
    if (s.kind == SeriesKind::Bars) {
      const double group = 0.8, bw = group / static_cast<double>(nBars);
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const double xl = s.x[i] - group / 2 + static_cast<double>(barIndex) * bw;
        const double yb = std::max(y0, std::min(0.0, y1));
        detail::setColor(cr, c);
        cairo_rectangle(cr, X(xl), Y(std::max(s.y[i], yb)), X(xl + bw) - X(xl), std::abs(Y(s.y[i]) - Y(yb)));
        cairo_fill_preserve(cr);
        detail::setColor(cr, {0.2, 0.2, 0.2, 1});
        cairo_set_line_width(cr, 1.0);
        cairo_set_dash(cr, nullptr, 0, 0);
        cairo_stroke(cr);
        if (!s.yError.empty()) {
          const double xc = X(xl + bw / 2);
          cairo_move_to(cr, xc, Y(s.y[i] - s.yError[i]));
          cairo_line_to(cr, xc, Y(s.y[i] + s.yError[i]));
          cairo_set_line_width(cr, 1.5);
          cairo_stroke(cr);
        }
      }
      ++barIndex;
      continue;
    }
    if (!s.yError.empty()) {
      detail::setLine(cr, {c, 1.5, {}});
      const double cap = s.markerSize * 0.6;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const double xc = X(s.x[i]), ya = Y(s.y[i] - s.yError[i]), yb = Y(s.y[i] + s.yError[i]);
        cairo_move_to(cr, xc, ya); cairo_line_to(cr, xc, yb);
        cairo_move_to(cr, xc - cap, ya); cairo_line_to(cr, xc + cap, ya);
        cairo_move_to(cr, xc - cap, yb); cairo_line_to(cr, xc + cap, yb);
      }
      cairo_stroke(cr);
    }
    if ((s.kind == SeriesKind::Line || s.kind == SeriesKind::LineMarkers) && s.x.size() >= 2) {
      detail::setLine(cr, {c, s.lineWidth, s.dashed ? std::vector<double>{8.0, 5.0} : std::vector<double>{}});
      bool pen = false;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) { pen = false; continue; }
        if (pen) cairo_line_to(cr, X(s.x[i]), Y(s.y[i])); else cairo_move_to(cr, X(s.x[i]), Y(s.y[i]));
        pen = true;
      }
      cairo_stroke(cr);
    }
    if (s.kind == SeriesKind::Scatter || s.kind == SeriesKind::LineMarkers) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        detail::drawMarker(cr, {X(s.x[i]), Y(s.y[i])}, s.marker, s.markerSize, c, {0.1, 0.1, 0.1, 1}, 1.0);
      }
    }
  }
  cairo_restore(cr);

  // axes box and ticks
  cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
  cairo_set_line_width(cr, 1.2);
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_rectangle(cr, left, top, pw, ph);
  cairo_stroke(cr);
  tick.anchor = Anchor::TopCentre;
  if (nCat > 0) {
    for (std::size_t i = 0; i < nCat; ++i) {
      const double v = static_cast<double>(i);
      if (v < x0 || v > x1) continue;
      cairo_move_to(cr, X(v), top + ph); cairo_line_to(cr, X(v), top + ph + 5); cairo_stroke(cr);
      detail::drawText(cr, {X(v), top + ph + 7}, p.categories[i], tick);
    }
  } else {
    const double step = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
    for (double v : xt) {
      if (v < x0 - 1e-12 || v > x1 + 1e-12) continue;
      cairo_move_to(cr, X(v), top + ph); cairo_line_to(cr, X(v), top + ph + 5); cairo_stroke(cr);
      detail::drawText(cr, {X(v), top + ph + 7}, tickLabel(v, step), tick);
    }
  }
  tick.anchor = Anchor::CentreRight;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double v : yt) {
    if (v < y0 - 1e-12 || v > y1 + 1e-12) continue;
    cairo_move_to(cr, left - 5, Y(v)); cairo_line_to(cr, left, Y(v)); cairo_stroke(cr);
    detail::drawText(cr, {left - 8, Y(v)}, tickLabel(v, ystep), tick);
  }
  TextStyle label = tick;
  label.size = tickSize * 1.15;
  label.color = {0, 0, 0, 1};
  if (!p.xLabel.empty()) {
    label.anchor = Anchor::BottomCentre;
    detail::drawText(cr, {left + pw / 2, H - 0.4 * tickSize}, p.xLabel, label);
  }
  if (!p.yLabel.empty()) {
    label.anchor = Anchor::TopCentre;
    label.angle = 1.5707963267948966;
    detail::drawText(cr, {0.4 * tickSize, top + ph / 2}, p.yLabel, label);
    label.angle = 0.0;
  }
  if (!p.title.empty()) {
    TextStyle ts = label;
    ts.size = tickSize * 1.35;
    ts.bold = true;
    ts.anchor = Anchor::TopCentre;
    detail::drawText(cr, {left + pw / 2, 0.6 * tickSize}, p.title, ts);
  }

  // legend
  if (p.legend) {
    struct Entry { std::string text; int kind; std::size_t index; };  // 0 series, 1 band, 2 line
    std::vector<Entry> entries;
    for (std::size_t i = 0; i < p.series.size(); ++i) if (!p.series[i].label.empty()) entries.push_back({p.series[i].label, 0, i});
    for (std::size_t i = 0; i < p.bands.size(); ++i) if (!p.bands[i].label.empty()) entries.push_back({p.bands[i].label, 1, i});
    for (std::size_t i = 0; i < p.lines.size(); ++i) if (!p.lines[i].label.empty()) entries.push_back({p.lines[i].label, 2, i});
    if (!entries.empty()) {
      TextStyle lt = tick;
      lt.anchor = Anchor::CentreLeft;
      double tw = 0;
      for (const auto& e : entries) tw = std::max(tw, detail::measure(cr, e.text, lt).width);
      const double rowH = tickSize * 1.5, sw = tickSize * 2.2, pad = tickSize * 0.5;
      const double bw = tw + sw + 3 * pad, bh = rowH * static_cast<double>(entries.size()) + pad;
      const double bx = left + pw - bw - pad, by = top + pad;
      detail::roundedRect(cr, bx, by, bw, bh, 4);
      cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
      cairo_set_line_width(cr, 1);
      cairo_stroke(cr);
      for (std::size_t k = 0; k < entries.size(); ++k) {
        const double cy = by + pad / 2 + rowH * (static_cast<double>(k) + 0.5);
        const double sx = bx + pad;
        const auto& e = entries[k];
        if (e.kind == 0) {
          const Series& s = p.series[e.index];
          const Color c = colors[e.index];
          if (s.kind == SeriesKind::Bars) {
            detail::setColor(cr, c);
            cairo_rectangle(cr, sx + sw * 0.2, cy - tickSize * 0.4, sw * 0.6, tickSize * 0.8);
            cairo_fill(cr);
          } else {
            if (s.kind != SeriesKind::Scatter) {
              detail::setLine(cr, {c, s.lineWidth, s.dashed ? std::vector<double>{8.0, 5.0} : std::vector<double>{}});
              cairo_move_to(cr, sx, cy); cairo_line_to(cr, sx + sw, cy); cairo_stroke(cr);
            }
            if (s.kind != SeriesKind::Line) detail::drawMarker(cr, {sx + sw / 2, cy}, s.marker, s.markerSize, c, {0.1, 0.1, 0.1, 1}, 1.0);
          }
        } else if (e.kind == 1) {
          detail::setColor(cr, p.bands[e.index].color);
          cairo_rectangle(cr, sx, cy - tickSize * 0.45, sw, tickSize * 0.9);
          cairo_fill(cr);
        } else {
          const RefLine& l = p.lines[e.index];
          detail::setLine(cr, {l.color, 1.5, l.dashed ? std::vector<double>{7.0, 5.0} : std::vector<double>{}});
          cairo_move_to(cr, sx, cy); cairo_line_to(cr, sx + sw, cy); cairo_stroke(cr);
        }
        detail::drawText(cr, {sx + sw + pad, cy}, e.text, lt);
      }
    }
  }
}

}  // namespace

std::expected<Image, std::string> Plot::render() const {
  if (auto v = validate(); !v) return std::unexpected(v.error());
  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  cairo_t* cr = cairo_create(surf);
  drawPlot(cr, *this);
  cairo_destroy(cr);
  cairo_surface_flush(surf);
  Image img = Image::filled(width, height);
  cairoToRgba(cairo_image_surface_get_data(surf), cairo_image_surface_get_stride(surf), img);
  cairo_surface_destroy(surf);
  return img;
}

std::expected<void, std::string> Plot::savePng(const std::filesystem::path& path) const {
  auto img = render();
  if (!img) return std::unexpected(img.error());
  return writePng(path, *img);
}

std::expected<void, std::string> Plot::saveSvg(const std::filesystem::path& path) const {
  if (auto v = validate(); !v) return std::unexpected(v.error());
  cairo_surface_t* surf = cairo_svg_surface_create(path.string().c_str(), width, height);
  cairo_t* cr = cairo_create(surf);
  drawPlot(cr, *this);
  cairo_destroy(cr);
  cairo_surface_finish(surf);
  const cairo_status_t st = cairo_surface_status(surf);
  cairo_surface_destroy(surf);
  if (st != CAIRO_STATUS_SUCCESS) {
    return std::unexpected(fmt::format("Plot::saveSvg({}): {}", path.string(), cairo_status_to_string(st)));
  }
  return {};
}

}  // namespace dem::media
