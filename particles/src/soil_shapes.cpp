// Soil shape templates: unit-radius layouts (see soil_shapes.hpp), moved to the principal frame
// by the union mass properties, then scaled to the requested size.
#include "particles/soil_shapes.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "particles/scaling.hpp"

namespace dem::particles {
namespace {

ClumpTemplate unitLayout(SoilShape s) {
  ClumpTemplate t;
  switch (s) {
    case SoilShape::Sphere:
      t.centres = {Vec3::Zero()};
      t.radii = {1.0};
      break;
    case SoilShape::Cylinder2:
      t.centres = {Vec3(-0.5, 0, 0), Vec3(0.5, 0, 0)};
      t.radii = {1.0, 1.0};
      break;
    case SoilShape::Cylinder3:
      t.centres = {Vec3(-1, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)};
      t.radii = {1.0, 1.0, 1.0};
      break;
    case SoilShape::Cone3: {
      const double r0 = 1.0, r1 = 0.75, r2 = 0.5;
      const double x1 = 0.5 * (r0 + r1), x2 = x1 + 0.5 * (r1 + r2);
      t.centres = {Vec3(0, 0, 0), Vec3(x1, 0, 0), Vec3(x2, 0, 0)};
      t.radii = {r0, r1, r2};
      break;
    }
    case SoilShape::Pie4: {
      t.centres = {Vec3::Zero()};
      for (int k = 0; k < 3; ++k) {
        const double a = 2.0 * std::numbers::pi * k / 3.0;
        t.centres.emplace_back(std::cos(a), std::sin(a), 0.0);
      }
      t.radii = {1.0, 1.0, 1.0, 1.0};
      break;
    }
    case SoilShape::Pyramid4: {
      // Regular tetrahedron of edge 1: alternate cube corners scaled by 1 / (2 sqrt 2).
      const double k = 1.0 / (2.0 * std::sqrt(2.0));
      t.centres = {Vec3(k, k, k), Vec3(k, -k, -k), Vec3(-k, k, -k), Vec3(-k, -k, k)};
      t.radii = {1.0, 1.0, 1.0, 1.0};
      break;
    }
  }
  t.name = fmt::format("soil_{}", soilShapeName(s));
  return t;
}

}  // namespace

std::string_view soilShapeName(SoilShape s) {
  switch (s) {
    case SoilShape::Sphere: return "sphere";
    case SoilShape::Cylinder2: return "cylinder2";
    case SoilShape::Cylinder3: return "cylinder3";
    case SoilShape::Cone3: return "cone";
    case SoilShape::Pie4: return "pie";
    case SoilShape::Pyramid4: return "pyramid";
  }
  return "unknown";
}

std::optional<SoilShape> soilShapeFromName(std::string_view name) {
  for (SoilShape s : cSoilShapes)
    if (name == soilShapeName(s)) return s;
  if (name == "cone3") return SoilShape::Cone3;
  if (name == "pie4") return SoilShape::Pie4;
  if (name == "pyramid4") return SoilShape::Pyramid4;
  return std::nullopt;
}

int soilShapeSpheres(SoilShape s) {
  switch (s) {
    case SoilShape::Sphere: return 1;
    case SoilShape::Cylinder2: return 2;
    case SoilShape::Cylinder3: return 3;
    case SoilShape::Cone3: return 3;
    case SoilShape::Pie4: return 4;
    case SoilShape::Pyramid4: return 4;
  }
  return 0;
}

double templateSize(const ClumpTemplate& t, SizeMeasure measure) {
  const MassProperties mp = computeMassProperties(t, 1.0);
  if (measure == SizeMeasure::EquivalentDiameter) return std::cbrt(6.0 * mp.volume / std::numbers::pi);
  double best = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Vec3 axis = mp.principalAxes.col(k);
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < t.size(); ++i) {
      lo = std::min(lo, t.centres[i].dot(axis) - t.radii[i]);
      hi = std::max(hi, t.centres[i].dot(axis) + t.radii[i]);
    }
    best = std::max(best, hi - lo);
  }
  return best;
}

std::expected<ClumpTemplate, std::string> soilTemplate(SoilShape shape, double size, SizeMeasure measure) {
  if (!(size > 0.0) || !std::isfinite(size))
    return std::unexpected(fmt::format("soil shape '{}': size = {} m must be > 0", soilShapeName(shape), size));
  const ClumpTemplate unit = unitLayout(shape);
  const MassProperties mp = computeMassProperties(unit, 1.0);
  ClumpTemplate principal = toPrincipalFrame(unit, mp);
  const double s = size / templateSize(principal, measure);
  ClumpTemplate out = scaleTemplate(principal, s);
  out.name = unit.name;
  return out;
}

std::expected<void, std::string> ShapeMix::validate() const {
  double sum = 0.0;
  for (std::size_t k = 0; k < cSoilShapeCount; ++k) {
    if (!(weights[k] >= 0.0) || !std::isfinite(weights[k]))
      return std::unexpected(fmt::format("shape mix: weight of '{}' = {} must be a finite number >= 0",
                                         soilShapeName(cSoilShapes[k]), weights[k]));
    sum += weights[k];
  }
  if (!(sum > 0.0)) return std::unexpected("shape mix: at least one shape weight must be > 0");
  return {};
}

double ShapeMix::probability(SoilShape s) const {
  double sum = 0.0;
  for (double w : weights) sum += w;
  return weights[static_cast<std::size_t>(s)] / sum;
}

SoilShape ShapeMix::draw(Rng& rng) const {
  double sum = 0.0;
  for (double w : weights) sum += w;
  const double u = uniform01(rng) * sum;
  double acc = 0.0;
  for (std::size_t k = 0; k < cSoilShapeCount; ++k) {
    acc += weights[k];
    if (u < acc && weights[k] > 0.0) return cSoilShapes[k];
  }
  for (std::size_t k = cSoilShapeCount; k-- > 0;)  // round-off at the top end
    if (weights[k] > 0.0) return cSoilShapes[k];
  return SoilShape::Sphere;
}

}  // namespace dem::particles
