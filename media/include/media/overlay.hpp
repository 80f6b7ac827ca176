#pragma once
/// Annotations drawn on an image with cairo (anti-aliased vector drawing, real fonts through
/// fontconfig, "DejaVu Sans" by default): text, lines and polylines (a tracked trajectory, a
/// fitted repose line), markers, a scale bar and a titled banner for teaching demos.
///
/// All coordinates are image pixels: x to the right, y downwards, (0, 0) the top-left corner.
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "media/image.hpp"

namespace dem::media {

/// A point in image or plot pixels (unit: px).
struct Point {
  double x = 0.0;  ///< (unit: px) rightwards
  double y = 0.0;  ///< (unit: px) downwards
};

/// Which point of a text's box the anchor position refers to.
enum class Anchor {
  TopLeft, TopCentre, TopRight,
  CentreLeft, Centre, CentreRight,
  BottomLeft, BottomCentre, BottomRight,
};

/// Font and colour of a text.
struct TextStyle {
  double size = 18.0;                  ///< font size (unit: px)
  Color color{0.0, 0.0, 0.0, 1.0};     ///< text colour
  bool bold = false;                   ///< bold weight
  Anchor anchor = Anchor::TopLeft;     ///< what the position means
  Color halo{1.0, 1.0, 1.0, 0.0};      ///< outline drawn under the text (alpha 0 = none)
  double angle = 0.0;                  ///< rotation, counter-clockwise (unit: rad)
  std::string family = "DejaVu Sans";  ///< fontconfig family name
};

/// Stroke of lines and outlines.
struct LineStyle {
  Color color{0.85, 0.10, 0.10, 1.0};  ///< stroke colour
  double width = 2.0;                  ///< (unit: px)
  std::vector<double> dash;            ///< on/off lengths (unit: px); empty = solid
};

/// Marker shapes for points.
enum class MarkerShape { Circle, Square, Diamond, TriangleUp, TriangleDown, Cross, Plus };

/// Size of a laid-out text (unit: px).
struct TextExtent {
  double width = 0.0;   ///< advance width (unit: px)
  double height = 0.0;  ///< ascent + descent of the font (unit: px)
};

/// Draws onto an Image. Drawing happens on a cairo copy; the pixels are written back by
/// commit() and by the destructor. Keep the Image alive and unresized while the Overlay lives.
class Overlay {
 public:
  /// Starts drawing on `target` (which must be valid(); an invalid one is left untouched).
  explicit Overlay(Image& target);
  ~Overlay();
  Overlay(const Overlay&) = delete;
  Overlay& operator=(const Overlay&) = delete;

  /// Writes the drawing back into the image now.
  void commit();

  /// Draws `text` (UTF-8) at `at`.
  void text(Point at, std::string_view text, const TextStyle& style = {});
  /// Measures `text` as text() would draw it.
  TextExtent measureText(std::string_view text, const TextStyle& style = {});
  /// Draws several lines of text in a rounded box with a background colour (e.g. time, rig
  /// and measured value in a corner). The box's anchor corner is at `at`.
  void textBox(Point at, std::span<const std::string> lines, const TextStyle& style = {},
               Color background = {1.0, 1.0, 1.0, 0.8});
  /// A straight segment.
  void line(Point a, Point b, const LineStyle& style = {});
  /// A connected line through `points` (closed: back to the first).
  void polyline(std::span<const Point> points, const LineStyle& style = {}, bool closed = false);
  /// The part of the infinite line through `a` and `b` that lies inside the image.
  void infiniteLine(Point a, Point b, const LineStyle& style = {});
  /// A marker of `size` px (width of its box) centred on `at`.
  void marker(Point at, MarkerShape shape, double size, Color fill,
              Color edge = {0.0, 0.0, 0.0, 1.0}, double edgeWidth = 1.0);
  /// An axis-aligned rectangle (top-left corner, size in px); alpha 0 skips fill or stroke.
  void rectangle(Point topLeft, double width, double height, Color fill,
                 Color stroke = {0, 0, 0, 0}, double strokeWidth = 1.0);
  /// A circle outline/fill of radius `radius` px.
  void circle(Point centre, double radius, Color fill, Color stroke = {0, 0, 0, 0},
              double strokeWidth = 1.0);
  /// A scale bar of `lengthPx` px starting at `bottomLeft`, labelled e.g. "10 mm", on a
  /// translucent white background.
  void scaleBar(Point bottomLeft, double lengthPx, std::string_view label,
                Color color = {0.0, 0.0, 0.0, 1.0});
  /// A full-width opaque banner across the top with a title and an optional subtitle (teaching
  /// demos); it hides whatever caption the frame had underneath.
  void banner(std::string_view title, std::string_view subtitle = {},
              Color background = {0.10, 0.20, 0.35, 1.0}, Color textColor = {1.0, 1.0, 1.0, 1.0});

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

/// Converts an RGBA image into a cairo ARGB32 (premultiplied) buffer with `stride` bytes per
/// row, and back. Shared by Overlay, Plot and the comparison views.
void rgbaToCairo(const Image& img, unsigned char* data, int stride);
/// See rgbaToCairo.
void cairoToRgba(const unsigned char* data, int stride, Image& img);

}  // namespace dem::media
