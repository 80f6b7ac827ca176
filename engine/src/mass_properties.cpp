// Mass properties of a multi-sphere union (physics.md 5.1).
//
// Rationale. Summing sphere masses double-counts overlaps, so we integrate the union. Instead
// of Monte Carlo (LIGGGHTS `fix_template_multisphere::calc_inertia`) we use a deterministic
// grid that is exact along one axis:
//   * The chord axis `a` is the axis with the largest extent of the bounding box; the other two
//     axes (u, v) are cut into square columns of side h <= R_min / cellsPerMinRadius, tiling the
//     bounding box exactly (h is shrunk so an integer number of columns fits), so the grid is
//     symmetric about the box centre and a mirror-symmetric clump gives symmetric sums.
//   * In each column (at its centre u, v) every sphere gives an exact chord [c - s, c + s],
//     s = sqrt(r^2 - du^2 - dv^2). The chords are merged (a point inside several spheres is
//     counted once) and the moments int 1, int a, int a^2 along the merged intervals are exact.
//   * Across the column the integrand is taken at the column centre (midpoint rule); the
//     column's own second moment h^2/12 is added to int u^2 and int v^2.
//   * Columns crossed by a sphere's silhouette circle are sampled on a cRefine x cRefine
//     sub-grid, because there the chord has its square-root edge.
// The midpoint error across the silhouette band still goes like (h/R)^1.5 with one sign (the
// chord is concave), so the moments from grids h and 2h are Richardson-extrapolated with that
// exponent. Measured on a sphere and on two-sphere lenses: volume and inertia within ~7e-5
// relative at 40 cells per minimum radius, ~1e-3 at 10 cells.
// Work is O(columns * spheres), columns ~ (extent_u/h)(extent_v/h), and the loop order is
// fixed, so results are bit-reproducible.
// Moments are accumulated about the bounding-box centre to limit cancellation, then moved to
// the centre of mass by the parallel-axis theorem.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "dem/clump_template.hpp"

namespace dem {
namespace {

/// Sub-grid factor for columns crossed by a sphere silhouette.
constexpr int cRefine = 4;
/// Extrapolate the h^1.5 error away from grids h and 2h.
constexpr bool cRichardson = true;

/// Volume, first and second moments of the union about the reference point (unit: m^3,
/// m^4, m^5) on one grid of column size ~h, and the actual column size used.
struct GridMoments {
  double volume = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
  double h = 0.0;
};

GridMoments integrateGrid(const ClumpTemplate& t, const std::vector<Vec3>& c, const Vec3& extent, int ia,
                          double hTarget) {
  const std::size_t n = c.size();
  const int iu = (ia + 1) % 3;
  const int iv = (ia + 2) % 3;
  const double loU = -0.5 * extent[iu], loV = -0.5 * extent[iv];
  const int nu = std::max(1, static_cast<int>(std::ceil(extent[iu] / hTarget - 1e-9)));
  const int nv = std::max(1, static_cast<int>(std::ceil(extent[iv] / hTarget - 1e-9)));
  const double hu = extent[iu] / nu;
  const double hv = extent[iv] / nv;
  const double cellArea = hu * hv;
  const double halfDiag = 0.5 * std::hypot(hu, hv);

  // Plain arrays in the hot loop (fast in unoptimised builds too).
  std::vector<double> ca(n), cu(n), cv(n), rr(n);
  for (std::size_t i = 0; i < n; ++i) {
    ca[i] = c[i][ia];
    cu[i] = c[i][iu];
    cv[i] = c[i][iv];
    rr[i] = t.radii[i];
  }
  // Accumulators about the reference point, axes (a, u, v).
  double s0 = 0.0, sa = 0.0, su1 = 0.0, sv1 = 0.0;
  double saa = 0.0, suu = 0.0, svv = 0.0, sau = 0.0, sav = 0.0, suv = 0.0;
  std::vector<std::pair<double, double>> chords;
  chords.reserve(n);
  std::vector<std::size_t> active;  // spheres that reach the current u row
  active.reserve(n);

  // One column (or sub-column) at (u, v) of area weight w and side lengths lu, lv.
  auto column = [&](double u, double v, double w, double lu, double lv) {
    chords.clear();
    for (std::size_t i : active) {
      const double du = u - cu[i];
      const double dv = v - cv[i];
      const double q = rr[i] * rr[i] - du * du - dv * dv;
      if (q <= 0.0) continue;
      const double s = std::sqrt(q);
      chords.emplace_back(ca[i] - s, ca[i] + s);
    }
    if (chords.empty()) return;
    std::sort(chords.begin(), chords.end());
    // Merge and integrate exactly along a: int 1, int a, int a^2.
    double m0 = 0.0, m1 = 0.0, m2 = 0.0;
    double z0 = chords[0].first, z1 = chords[0].second;
    for (std::size_t k = 1; k <= chords.size(); ++k) {
      if (k < chords.size() && chords[k].first <= z1) {
        z1 = std::max(z1, chords[k].second);
        continue;
      }
      m0 += z1 - z0;
      m1 += 0.5 * (z1 * z1 - z0 * z0);
      m2 += (z1 * z1 * z1 - z0 * z0 * z0) / 3.0;
      if (k < chords.size()) {
        z0 = chords[k].first;
        z1 = chords[k].second;
      }
    }
    m0 *= w;
    m1 *= w;
    m2 *= w;
    s0 += m0;
    sa += m1;
    su1 += u * m0;
    sv1 += v * m0;
    saa += m2;
    suu += (u * u + lu * lu / 12.0) * m0;
    svv += (v * v + lv * lv / 12.0) * m0;
    sau += u * m1;
    sav += v * m1;
    suv += u * v * m0;
  };

  for (int iU = 0; iU < nu; ++iU) {
    const double u = loU + (iU + 0.5) * hu;
    active.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(u - cu[i]) < rr[i] + hu) active.push_back(i);
    for (int iV = 0; iV < nv; ++iV) {
      const double v = loV + (iV + 0.5) * hv;
      // A column that a sphere's silhouette circle crosses carries the square-root edge of
      // the chord; sample it on a finer sub-grid (cRefine^2 sub-columns).
      bool edge = false;
      for (std::size_t i : active) {
        const double d2 = (u - cu[i]) * (u - cu[i]) + (v - cv[i]) * (v - cv[i]);
        const double rin = std::max(0.0, rr[i] - halfDiag), rout = rr[i] + halfDiag;
        if (d2 > rin * rin && d2 < rout * rout) {
          edge = true;
          break;
        }
      }
      if (!edge) {
        column(u, v, 1.0, hu, hv);
        continue;
      }
      const double lu = hu / cRefine, lv = hv / cRefine;
      for (int a2 = 0; a2 < cRefine; ++a2)
        for (int b2 = 0; b2 < cRefine; ++b2)
          column(u - 0.5 * hu + (a2 + 0.5) * lu, v - 0.5 * hv + (b2 + 0.5) * lv, 1.0 / (cRefine * cRefine), lu, lv);
    }
  }
  Vec3 s1 = Vec3::Zero();
  Mat3 s2 = Mat3::Zero();
  s1[ia] = sa;
  s1[iu] = su1;
  s1[iv] = sv1;
  s2(ia, ia) = saa;
  s2(iu, iu) = suu;
  s2(iv, iv) = svv;
  s2(ia, iu) = s2(iu, ia) = sau;
  s2(ia, iv) = s2(iv, ia) = sav;
  s2(iu, iv) = s2(iv, iu) = suv;
  GridMoments g;
  g.volume = s0 * cellArea;
  g.first = s1 * cellArea;
  g.second = s2 * cellArea;
  g.h = std::sqrt(cellArea);
  return g;
}

/// Picks a canonical, right-handed set of principal axes from the eigenvectors (columns):
/// the largest-magnitude component of the first two axes is made positive, the third is
/// their cross product. A tensor that is already diagonal (to round-off) keeps the template
/// axes, sorted by moment, so axis-aligned templates stay axis-aligned.
void canonicalAxes(const Mat3& inertia, Vec3& moments, Mat3& axes) {
  const double scale = std::max(inertia.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  const double offDiag = std::max({std::abs(inertia(0, 1)), std::abs(inertia(0, 2)), std::abs(inertia(1, 2))});
  if (offDiag <= 1e-12 * scale) {
    std::array<int, 3> order{0, 1, 2};
    std::stable_sort(order.begin(), order.end(),
                     [&](int i, int j) { return inertia(i, i) < inertia(j, j); });
    for (int k = 0; k < 3; ++k) {
      moments[k] = inertia(order[static_cast<std::size_t>(k)], order[static_cast<std::size_t>(k)]);
      axes.col(k) = Vec3::Unit(order[static_cast<std::size_t>(k)]);
    }
  } else {
    Eigen::SelfAdjointEigenSolver<Mat3> solver(inertia);
    moments = solver.eigenvalues();
    axes = solver.eigenvectors();
  }
  for (int k = 0; k < 2; ++k) {
    Eigen::Index idx = 0;
    axes.col(k).cwiseAbs().maxCoeff(&idx);
    if (axes(idx, k) < 0.0) axes.col(k) = -axes.col(k);
  }
  axes.col(2) = axes.col(0).cross(axes.col(1)).normalized();
}

}  // namespace

MassProperties computeMassProperties(const ClumpTemplate& t, double density, int cellsPerMinRadius) {
  MassProperties mp;
  const std::size_t n = std::min(t.centres.size(), t.radii.size());
  if (n == 0) return mp;

  if (n == 1) {  // closed form: V = 4/3 pi r^3, I = 2/5 m r^2
    const double r = t.radii[0];
    mp.volume = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    mp.mass = density * mp.volume;
    mp.centreOfMass = t.centres[0];
    mp.inertia = Mat3::Identity() * (0.4 * mp.mass * r * r);
    mp.principalMoments = Vec3::Constant(0.4 * mp.mass * r * r);
    mp.principalAxes = Mat3::Identity();
    return mp;
  }

  const int cells = std::max(cellsPerMinRadius, 1);
  double rMin = t.radii[0];
  Vec3 lo = t.centres[0] - Vec3::Constant(t.radii[0]);
  Vec3 hi = t.centres[0] + Vec3::Constant(t.radii[0]);
  for (std::size_t i = 1; i < n; ++i) {
    rMin = std::min(rMin, t.radii[i]);
    lo = lo.cwiseMin(t.centres[i] - Vec3::Constant(t.radii[i]));
    hi = hi.cwiseMax(t.centres[i] + Vec3::Constant(t.radii[i]));
  }
  const Vec3 ref = 0.5 * (lo + hi);
  const Vec3 extent = hi - lo;

  // Chord axis = the longest extent (fewest columns); u, v = the other two, cyclic order.
  Eigen::Index a = 0;
  extent.maxCoeff(&a);
  const int ia = static_cast<int>(a);

  std::vector<Vec3> c(n);  // sphere centres relative to the reference point
  for (std::size_t i = 0; i < n; ++i) c[i] = t.centres[i] - ref;
  const GridMoments fine = integrateGrid(t, c, extent, ia, rMin / cells);
  GridMoments m = fine;
  if (cRichardson) {
    const GridMoments coarse = integrateGrid(t, c, extent, ia, 2.0 * rMin / cells);
    const double k = std::pow(coarse.h / fine.h, 1.5);
    m.volume = (k * fine.volume - coarse.volume) / (k - 1.0);
    m.first = (k * fine.first - coarse.first) / (k - 1.0);
    m.second = (k * fine.second - coarse.second) / (k - 1.0);
  }
  mp.volume = m.volume;
  mp.mass = density * mp.volume;
  const Vec3 comRel = m.first / m.volume;
  mp.centreOfMass = ref + comRel;
  // Covariance about the COM: int (x - c)(x - c)^T = S2 - V c c^T; I = tr(C) 1 - C.
  const Mat3 cov = density * (m.second - m.volume * comRel * comRel.transpose());
  mp.inertia = Mat3::Identity() * cov.trace() - cov;
  mp.inertia = 0.5 * (mp.inertia + mp.inertia.transpose()).eval();
  canonicalAxes(mp.inertia, mp.principalMoments, mp.principalAxes);
  return mp;
}

ClumpTemplate toPrincipalFrame(const ClumpTemplate& t, const MassProperties& mp) {
  ClumpTemplate out;
  out.name = t.name;
  out.radii = t.radii;
  out.centres.reserve(t.centres.size());
  for (const Vec3& x : t.centres) out.centres.push_back(mp.principalAxes.transpose() * (x - mp.centreOfMass));
  return out;
}

}  // namespace dem
