#pragma once
/// Multi-sphere filling of a triaxial ellipsoid (the paper's seed models: 9 spheres for
/// soybean and red bean, 17 for kidney bean, section 3.1 and Figure 3), with a fit report.
///
/// Algorithm (deterministic: a fixed candidate grid, fixed tie-breaking, no random numbers).
/// Semi-axes a = L/2 >= b = W/2 >= c = T/2 along x, y, z.
///  1. Medial disc. The medial surface of the ellipsoid is the elliptic disc in z = 0 with
///     semi-axes A = (a^2 - c^2)/a and B = (b^2 - c^2)/b; the ball centred at (x, y, 0) on it
///     with radius r(x, y) = c sqrt(1 - x^2/(a^2 - c^2) - y^2/(b^2 - c^2)) touches the surface
///     from inside, and the union of all those balls is the ellipsoid. Every sphere of the
///     filling is such a medial ball (before step 3), so the union starts inside the ellipsoid.
///  2. Layout (mirror-symmetric about x = 0 and y = 0). Fixed: the centre ball (radius c,
///     reaches z = +-T/2) when N is odd, the two tip balls (+-A, 0) (radius c^2/a, reach
///     x = +-L/2) and, for N >= 4, the two side balls (0, +-B) (radius c^2/b, reach y = +-W/2).
///     The other spheres are chosen greedily in symmetric orbits (4 points (+-x, +-y), or 2 on
///     an axis) from a regular candidate grid on the medial disc: each step adds the orbit that
///     adds the most union volume per sphere (exact in z, columns in x, y). Ties keep the
///     first candidate in grid order.
///  3. Inflation. All radii grow by one common delta (then every sphere is pushed back inside
///     the box [-a, a] x [-b, b] x [-c, c]: a sphere that would pass x = +-a or y = +-b is moved
///     toward the axis, radii are capped at c), so the bounding lengths stay exactly L, W, T
///     (T exactly for odd N). delta is chosen by bisection so that the union volume equals the
///     ellipsoid's (FillObjective::MatchVolume, default) or by golden-section search to
///     minimise the symmetric-difference volume (FillObjective::MinSymmetricDifference).
/// The template is returned centred on the ellipsoid's centre with its axes along x, y, z,
/// which (by the mirror symmetry) is its centre of mass and principal frame.
#include <expected>
#include <string>

#include "dem/clump_template.hpp"

namespace dem::particles {

/// How the common radius inflation (step 3) is chosen.
enum class FillObjective {
  MatchVolume,             ///< union volume = ellipsoid volume (default; the paper draws seeds by volume)
  MinSymmetricDifference   ///< minimise vol(U \ E) + vol(E \ U)
};

/// Settings of the filling and of its fit report.
struct FillOptions {
  FillObjective objective = FillObjective::MatchVolume;  ///< how the inflation delta is chosen
  int gridColumns = 96;          ///< columns across the length L for the volume integrals (>= 8)
  int candidateColumns = 32;     ///< candidate centres across the medial disc's length (>= 2)
  int ellipsoidSamples = 4000;   ///< fit report: Fibonacci samples on the ellipsoid surface
  int sphereSamples = 400;       ///< fit report: Fibonacci samples on each element sphere
  int massCellsPerMinRadius = 40;///< fit report: resolution of computeMassProperties
};

/// Fit quality of a sphere union U against an ellipsoid E.
struct FitReport {
  double volumeError = 0.0;          ///< (vol U - vol E) / vol E (dimensionless)
  double symmetricDifference = 0.0;  ///< (vol U\E + vol E\U) / vol E (dimensionless)
  Vec3 boundingLengths = Vec3::Zero();  ///< extents of U along its principal axes, descending (unit: m)
  /// Hausdorff distance between E and U as solids, max(max_{p in dE} d(p, U), max_{q in dU} d(q, E)),
  /// estimated on the surface samples (unit: m).
  double maxSurfaceDeviation = 0.0;
  /// Area-weighted mean over both boundaries (dE, exposed dU) of the distance to the other
  /// solid (0 where a boundary point lies inside it) (unit: m).
  double meanSurfaceDeviation = 0.0;
};

/// A filling together with its fit report.
struct EllipsoidFill {
  ClumpTemplate clump;  ///< spheres in the ellipsoid frame (x along L, y along W, z along T)
  FitReport report;
  double inflation = 0.0;  ///< the common radius increase delta of step 3 (unit: m)
};

/// Fills the ellipsoid of length >= width >= thickness > 0 (unit: m, full axis lengths) with
/// nSpheres >= 1 spheres. Errors name the bad argument and its allowed range.
std::expected<ClumpTemplate, std::string> fillEllipsoid(double length, double width, double thickness, int nSpheres,
                                                        const FillOptions& options = {});

/// As fillEllipsoid, with the fit report.
std::expected<EllipsoidFill, std::string> fillEllipsoidWithReport(double length, double width, double thickness,
                                                                   int nSpheres, const FillOptions& options = {});

/// Fit report of any sphere union `t` (template frame) against the ellipsoid of full axis
/// lengths (length, width, thickness) along the template's x, y, z axes, centred at the origin.
FitReport assessEllipsoidFit(const ClumpTemplate& t, double length, double width, double thickness,
                             const FillOptions& options = {});

/// Distance (m) from point p to the ellipsoid surface x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 for p
/// outside it (0 inside), by Eberly's bisection on the Lagrange parameter.
double distanceOutsideEllipsoid(const Vec3& p, const Vec3& semiAxes);

}  // namespace dem::particles
