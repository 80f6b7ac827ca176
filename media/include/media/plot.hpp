#pragma once
/// Scientific plots with cairo, written as PNG or SVG: line and scatter series with markers and
/// error bars, horizontal bands (the lab's mean +/- SD), reference lines (y = x for predicted
/// against actual, a horizontal lab mean), grouped bar charts over categories (the gap per rig
/// before/after), axes with "nice" ticks, labels, a title and a legend.
///
/// Enough for the paper's single-factor sweeps (Figs 10, 12, 14), shear stress against
/// displacement (Fig 6) and predicted against actual (Fig 8).
#include <cmath>
#include <expected>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "media/image.hpp"
#include "media/overlay.hpp"

namespace dem::media {

/// How a series is drawn.
enum class SeriesKind {
  Line,         ///< polyline through the points
  Scatter,      ///< markers only
  LineMarkers,  ///< polyline and markers
  Bars,         ///< bars at x = category index (grouped with the other Bars series)
};

/// One data series. x and y have the same length; yError is empty or that length too.
struct Series {
  std::string label;           ///< legend text (empty: not in the legend)
  std::vector<double> x;       ///< abscissae (unit: the x axis's); for Bars the category index
  std::vector<double> y;       ///< ordinates (unit: the y axis's)
  std::vector<double> yError;  ///< symmetric error bar half-lengths (e.g. SD); empty: none
  SeriesKind kind = SeriesKind::LineMarkers;  ///< drawing style
  Color color{0, 0, 0, 0};     ///< alpha 0: the next categorical colour
  MarkerShape marker = MarkerShape::Circle;  ///< marker shape
  double markerSize = 8.0;     ///< (unit: px)
  double lineWidth = 2.0;      ///< (unit: px)
  bool dashed = false;         ///< dashed line
};

/// A horizontal band between two y values, e.g. the lab's mean +/- SD.
struct Band {
  double yLow = 0.0;   ///< lower edge (unit: the y axis's)
  double yHigh = 0.0;  ///< upper edge
  std::string label;   ///< legend text
  Color color{0.5, 0.5, 0.5, 0.25};  ///< fill (translucent)
  double yCentre = std::numeric_limits<double>::quiet_NaN();  ///< a line drawn inside (e.g. the
                                                              ///< mean); NaN: none
};

/// A straight reference line.
struct RefLine {
  enum class Kind { Horizontal, Vertical, Identity };  ///< y = value, x = value, or y = x
  Kind kind = Kind::Identity;  ///< which line
  double value = 0.0;          ///< for Horizontal / Vertical (unit: that axis's)
  std::string label;           ///< legend text
  Color color{0.3, 0.3, 0.3, 1.0};  ///< stroke colour
  bool dashed = true;          ///< dashed stroke
};

/// A 2-D plot. Fill the fields, then savePng / saveSvg / render.
struct Plot {
  std::string title;   ///< above the axes
  std::string xLabel;  ///< e.g. "Normal stiffness kn (N/m^3)"
  std::string yLabel;  ///< e.g. "Restitution coefficient e (-)"
  int width = 900;     ///< (unit: px; SVG user units)
  int height = 600;    ///< (unit: px)
  double xMin = std::numeric_limits<double>::quiet_NaN();  ///< axis range; NaN: from the data
  double xMax = std::numeric_limits<double>::quiet_NaN();  ///< "
  double yMin = std::numeric_limits<double>::quiet_NaN();  ///< "
  double yMax = std::numeric_limits<double>::quiet_NaN();  ///< "
  bool legend = true;  ///< draw the legend (top right inside the axes)
  bool grid = true;    ///< light grid lines at the ticks
  std::vector<std::string> categories;  ///< x tick labels at 0, 1, ... (bar charts)
  std::vector<Series> series;           ///< data
  std::vector<Band> bands;              ///< horizontal bands (drawn below the data)
  std::vector<RefLine> lines;           ///< reference lines

  /// Adds a series and returns it for further settings.
  Series& add(std::string label, std::vector<double> x, std::vector<double> y,
              SeriesKind kind = SeriesKind::LineMarkers);
  /// Checks sizes: width/height 100..8000 px, x/y/yError lengths per series, finite ranges.
  std::expected<void, std::string> validate() const;
  /// Renders to an RGBA image (white background).
  std::expected<Image, std::string> render() const;
  /// Writes a PNG.
  std::expected<void, std::string> savePng(const std::filesystem::path& path) const;
  /// Writes an SVG (vector; text stays text).
  std::expected<void, std::string> saveSvg(const std::filesystem::path& path) const;
};

/// "Nice" tick positions (steps of 1, 2 or 5 x 10^k) covering [lo, hi] with about `target`
/// intervals. Returns at least two values.
std::vector<double> niceTicks(double lo, double hi, int target = 6);

}  // namespace dem::media
