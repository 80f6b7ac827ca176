#pragma once
/// The paper's six soil particle shapes (section 3.2, Figure 4: EDEM 2018 irregular particles,
/// "dimensions ranged from 2.4 to 3.0 mm") as multi-sphere templates, and the shape mix.
///
/// Geometry (assumptions: the paper shows the shapes only as pictures). All element spheres of
/// a shape have the same radius r except the cone; neighbouring centres are r apart (so each
/// pair overlaps by half a radius):
///   - Sphere:    one sphere.
///   - Cylinder2: 2 spheres on a line, centres r apart (length 3r).
///   - Cylinder3: 3 spheres on a line, centres r apart (length 4r).
///   - Cone3:     3 spheres on a line with radii r, 0.75r, 0.5r, neighbours (r_i + r_j)/2 apart.
///   - Pie4:      a flat disc: one sphere at the centre and 3 around it in its plane at 120 deg,
///                r from the centre.
///   - Pyramid4:  a regular tetrahedron of 4 spheres, edge r.
/// Templates are returned in their principal frame (centre of mass at the origin) and scaled so
/// that their size (SizeMeasure) equals the requested value.
#include <array>
#include <expected>
#include <optional>
#include <string>
#include <string_view>

#include "dem/clump_template.hpp"
#include "particles/distributions.hpp"
#include "particles/random.hpp"

namespace dem::particles {

/// The six shapes of Figure 4.
enum class SoilShape { Sphere, Cylinder2, Cylinder3, Cone3, Pie4, Pyramid4 };

/// Number of soil shapes.
inline constexpr std::size_t cSoilShapeCount = 6;

/// All shapes in the order of Figure 4 (a)-(f).
inline constexpr std::array<SoilShape, cSoilShapeCount> cSoilShapes{
    SoilShape::Sphere, SoilShape::Cylinder2, SoilShape::Cylinder3,
    SoilShape::Cone3,  SoilShape::Pie4,      SoilShape::Pyramid4};

/// "sphere", "cylinder2", "cylinder3", "cone", "pie", "pyramid" (materials.json names).
std::string_view soilShapeName(SoilShape s);
/// Inverse of soilShapeName; also accepts "cone3", "pie4", "pyramid4".
std::optional<SoilShape> soilShapeFromName(std::string_view name);
/// Number of element spheres of the shape (1, 2, 3, 3, 4, 4).
int soilShapeSpheres(SoilShape s);

/// The size of template t by the given measure (unit: m): largest principal-axis extent or
/// equivalent-volume diameter (union volume).
double templateSize(const ClumpTemplate& t, SizeMeasure measure);

/// The template of a shape with the given size (unit: m, > 0), in its principal frame, named
/// "soil_<name>". Errors for size <= 0.
std::expected<ClumpTemplate, std::string> soilTemplate(SoilShape shape, double size,
                                                       SizeMeasure measure = SizeMeasure::BoundingLength);

/// Relative frequencies of the six shapes (any non-negative numbers, not all 0; normalised
/// when drawing). The paper does not state the mix; the default is equal.
struct ShapeMix {
  std::array<double, cSoilShapeCount> weights{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};  ///< in cSoilShapes order

  /// Error naming the shape with a negative or non-finite weight, or an all-zero mix.
  std::expected<void, std::string> validate() const;
  /// Probability of shape s (weight / sum).
  double probability(SoilShape s) const;
  /// One draw (one engine call): the shape whose cumulative probability interval holds u.
  SoilShape draw(Rng& rng) const;
};

}  // namespace dem::particles
