#pragma once
/// What a rendered frame shows and how it is coloured.
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "media/colormap.hpp"
#include "media/image.hpp"

namespace dem::render {

/// How spheres are coloured.
enum class ColorMode {
  PerBody,     ///< one categorical colour per rigid body (all spheres of a clump alike)
  ByMaterial,  ///< RenderStyle::materialColors[material], categorical palette beyond
  BySpeed,     ///< body speed |v| through the colour map (unit of the range: m/s)
  ByScalar,    ///< RenderStyle::scalar[sphere] through the colour map
  Uniform,     ///< RenderStyle::uniformColor
};

/// Rendering options. Defaults give a white background, per-body colours, translucent walls.
struct RenderStyle {
  ColorMode colorMode = ColorMode::PerBody;       ///< sphere colouring
  media::Colormap colormap = media::Colormap::Viridis;  ///< for BySpeed and ByScalar
  double rangeMin = 0.0;  ///< value at the colour map's low end (unit: as the quantity)
  double rangeMax = 0.0;  ///< value at the high end; rangeMax <= rangeMin: the data's min..max
  std::span<const double> scalar;            ///< per-sphere values for ByScalar (size = spheres)
  std::vector<media::Color> materialColors;  ///< per material id for ByMaterial
  media::Color uniformColor{0.80, 0.55, 0.25, 1.0};  ///< for Uniform
  media::Color fixedBodyColor{0.62, 0.58, 0.52, 1.0};  ///< PerBody colour of fixed (frozen) bodies
  media::Color background{1.0, 1.0, 1.0, 1.0};  ///< clear colour
  bool lighting = true;    ///< false: flat colours (e.g. for silhouette segmentation)
  bool showWalls = true;   ///< draw visible walls
  double wallOpacity = 0.25;  ///< wall alpha (0 = invisible .. 1 = opaque)
  media::Color wallColor{0.55, 0.62, 0.75, 1.0};  ///< wall tint (alpha is wallOpacity)
  double planeExtent = 0.0;  ///< half size of the patch drawn for infinite planes (unit: m);
                             ///< 0 = 1.5 x the spheres' extent
  bool groundGrid = false;   ///< draw grid lines on a horizontal plane
  double gridSpacing = 0.01;  ///< grid line spacing (unit: m)
  double gridHeight = std::numeric_limits<double>::quiet_NaN();  ///< grid z (unit: m); NaN = the
                                                                 ///< lowest point of the scene
  media::Color gridColor{0.55, 0.55, 0.55, 1.0};  ///< grid line colour
  bool scaleBar = false;     ///< draw a scale bar (bottom left) valid at the camera target
  double scaleBarLength = 0.0;  ///< (unit: m); 0 = a round length near 1/5 of the image width
  bool cullHidden = true;    ///< skip spheres a conservative CPU occlusion test proves hidden
};

/// Per-pixel depth of a rendered frame, rows top-down like media::Image.
struct DepthImage {
  int width = 0;   ///< (unit: px)
  int height = 0;  ///< (unit: px)
  /// Distance along the camera's viewing direction (unit: m); +infinity where nothing was drawn.
  /// Walls are translucent and never write depth: this is the depth of the nearest sphere.
  std::vector<float> depth;
  /// Depth at column x, row y (row 0 at the top).
  double at(int x, int y) const {
    return depth[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(x)];
  }
};

}  // namespace dem::render
