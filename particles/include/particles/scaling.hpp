#pragma once
/// Geometric scaling of templates and of their mass properties (exact: lengths x s, volume and
/// mass x s^3, inertia x s^5), so one integrated template serves every particle size.
#include "dem/clump_template.hpp"

namespace dem::particles {

/// The template with every centre and radius multiplied by s > 0 (about the template origin).
ClumpTemplate scaleTemplate(const ClumpTemplate& t, double s);

/// Mass properties of scaleTemplate(t, s) from those of t at the same density.
MassProperties scaleMassProperties(const MassProperties& mp, double s);

/// Largest extent (unit: m) of the sphere union along each of the template axes x, y, z.
Vec3 axisExtents(const ClumpTemplate& t);

/// Bounding radius (unit: m): max_i |c_i| + r_i about the template origin.
double boundingRadius(const ClumpTemplate& t);

}  // namespace dem::particles
