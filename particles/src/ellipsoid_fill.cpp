// Ellipsoid filling by medial balls, a greedy symmetric layout and one common inflation; see
// the algorithm in ellipsoid_fill.hpp. Volume integrals over the (x, y) columns are exact in z
// because every candidate centre lies in z = 0, so the union's chord in a column is
// [-u, u] with u = max_i sqrt(r_i^2 - dx_i^2 - dy_i^2); the layout is mirror-symmetric, so
// only the quadrant x, y > 0 is integrated (column counts are even, the grid is symmetric).
#include "particles/ellipsoid_fill.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace dem::particles {
namespace {

/// A sphere centred in the plane z = 0 (unit: m).
struct Ball {
  double x = 0.0, y = 0.0, r = 0.0;
};

struct Semi {
  double a, b, c;
};

/// Quadrant column grid over [0, a] x [0, b] with the ellipsoid's half chord per column.
struct QuadGrid {
  int nx = 0, ny = 0;
  double hx = 0.0, hy = 0.0;
  std::vector<double> ell;  ///< ellipsoid half chord c sqrt(1 - x^2/a^2 - y^2/b^2) per column
  double x(int i) const { return (i + 0.5) * hx; }
  double y(int j) const { return (j + 0.5) * hy; }
};

QuadGrid makeGrid(const Semi& s, int columnsAcrossLength) {
  QuadGrid g;
  g.nx = std::max(4, columnsAcrossLength / 2);
  g.ny = std::max(4, static_cast<int>(std::ceil(g.nx * s.b / s.a)));
  g.hx = s.a / g.nx;
  g.hy = s.b / g.ny;
  g.ell.resize(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny));
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j) {
      const double q = 1.0 - (g.x(i) * g.x(i)) / (s.a * s.a) - (g.y(j) * g.y(j)) / (s.b * s.b);
      g.ell[static_cast<std::size_t>(i * g.ny + j)] = q > 0.0 ? s.c * std::sqrt(q) : 0.0;
    }
  return g;
}

double halfChord(const Ball& b, double x, double y) {
  const double q = b.r * b.r - (x - b.x) * (x - b.x) - (y - b.y) * (y - b.y);
  return q > 0.0 ? std::sqrt(q) : 0.0;
}

/// Union half chord per quadrant column.
std::vector<double> unionChords(const QuadGrid& g, const std::vector<Ball>& balls) {
  std::vector<double> u(g.ell.size(), 0.0);
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j) {
      double m = 0.0;
      for (const Ball& b : balls) m = std::max(m, halfChord(b, g.x(i), g.y(j)));
      u[static_cast<std::size_t>(i * g.ny + j)] = m;
    }
  return u;
}

/// Union volume and symmetric-difference volume (full solid, unit: m^3).
std::pair<double, double> volumes(const QuadGrid& g, const std::vector<Ball>& balls) {
  const std::vector<double> u = unionChords(g, balls);
  double vu = 0.0, vd = 0.0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    vu += u[k];
    vd += std::abs(u[k] - g.ell[k]);
  }
  const double w = 4.0 * 2.0 * g.hx * g.hy;  // 4 quadrants, chord = 2 half chords
  return {vu * w, vd * w};
}

/// The mirror images of (x, y) (x, y >= 0): 1, 2 or 4 points.
std::vector<std::pair<double, double>> orbit(double x, double y) {
  std::vector<std::pair<double, double>> o{{x, y}};
  if (x > 0.0) o.emplace_back(-x, y);
  if (y > 0.0) {
    const std::size_t n = o.size();
    for (std::size_t k = 0; k < n; ++k) o.emplace_back(o[k].first, -y);
  }
  return o;
}

/// Medial ball radius at (x, y, 0) (section 1 of the header).
double medialRadius(const Semi& s, double x, double y) {
  const double ac = s.a * s.a - s.c * s.c, bc = s.b * s.b - s.c * s.c;
  double q = 1.0;
  if (ac > 0.0) q -= x * x / ac;
  if (bc > 0.0) q -= y * y / bc;
  return s.c * std::sqrt(std::max(q, 0.0));
}

/// Step 3: common inflation delta, then pushed back into the bounding box.
std::vector<Ball> inflate(const std::vector<Ball>& balls, const Semi& s, double delta) {
  std::vector<Ball> out = balls;
  for (Ball& b : out) {
    b.r = std::min(b.r + delta, s.c);
    const double xmax = s.a - b.r, ymax = s.b - b.r;
    b.x = std::copysign(std::min(std::abs(b.x), xmax), b.x);
    b.y = std::copysign(std::min(std::abs(b.y), ymax), b.y);
  }
  return out;
}

Vec3 fibonacciPoint(int k, int n) {
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - 2.0 * (k + 0.5) / n;
  const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = golden * k;
  return {rho * std::cos(phi), rho * std::sin(phi), z};
}

std::expected<std::vector<Ball>, std::string> layout(const Semi& s, int n, const FillOptions& o) {
  const double A = (s.a * s.a - s.c * s.c) / s.a;
  const double B = (s.b * s.b - s.c * s.c) / s.b;
  const double eps = 1e-9 * s.a;
  std::vector<Ball> balls;
  std::vector<std::pair<double, double>> used;  // quadrant representatives
  auto addOrbit = [&](double x, double y) {
    for (const auto& [px, py] : orbit(x, y)) balls.push_back({px, py, medialRadius(s, px, py)});
    used.emplace_back(x, y);
  };
  if (n % 2 == 1) addOrbit(0.0, 0.0);
  if (n >= 2 && A > eps) addOrbit(A, 0.0);
  if (n >= 4 && B > eps) addOrbit(0.0, B);

  // Candidate grid on the medial disc (quadrant), in a fixed order.
  struct Candidate {
    double x, y;
    int size;
  };
  std::vector<Candidate> cands;
  const int kx = A > eps ? std::max(1, o.candidateColumns / 2) : 0;
  const int ky = B > eps ? std::max(1, static_cast<int>(std::lround(std::max(1, o.candidateColumns / 2) * B / std::max(A, B)))) : 0;
  for (int i = 0; i <= kx; ++i)
    for (int j = 0; j <= ky; ++j) {
      const double x = kx > 0 ? A * i / kx : 0.0;
      const double y = ky > 0 ? B * j / ky : 0.0;
      const double e = (A > eps ? (x / A) * (x / A) : 0.0) + (B > eps ? (y / B) * (y / B) : 0.0);
      if (e > 1.0 + 1e-12) continue;
      if (x == 0.0 && y == 0.0) continue;  // the centre is fixed (odd N) or absent (even N)
      bool dup = false;
      for (const auto& [ux, uy] : used) dup = dup || (std::abs(ux - x) < eps && std::abs(uy - y) < eps);
      if (dup) continue;
      cands.push_back({x, y, static_cast<int>(orbit(x, y).size())});
    }

  const QuadGrid g = makeGrid(s, o.gridColumns);
  std::vector<double> u = unionChords(g, balls);
  int remaining = n - static_cast<int>(balls.size());
  std::vector<bool> taken(cands.size(), false);
  while (remaining > 0) {
    double bestGain = -1.0;
    std::size_t best = cands.size();
    for (std::size_t k = 0; k < cands.size(); ++k) {
      if (taken[k] || cands[k].size > remaining) continue;
      std::vector<Ball> members;
      for (const auto& [px, py] : orbit(cands[k].x, cands[k].y)) members.push_back({px, py, medialRadius(s, px, py)});
      // Only the quadrant columns the orbit's balls can reach.
      const double r = members.front().r;
      const int i0 = std::max(0, static_cast<int>(std::floor((cands[k].x - r) / g.hx)));
      const int i1 = std::min(g.nx - 1, static_cast<int>(std::ceil((cands[k].x + r) / g.hx)));
      const int j0 = std::max(0, static_cast<int>(std::floor((cands[k].y - r) / g.hy)));
      const int j1 = std::min(g.ny - 1, static_cast<int>(std::ceil((cands[k].y + r) / g.hy)));
      double gain = 0.0;
      for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) {
          double m = 0.0;
          for (const Ball& b : members) m = std::max(m, halfChord(b, g.x(i), g.y(j)));
          gain += std::max(0.0, m - u[static_cast<std::size_t>(i * g.ny + j)]);
        }
      gain /= cands[k].size;
      if (gain > bestGain) {
        bestGain = gain;
        best = k;
      }
    }
    if (best == cands.size())
      return std::unexpected(fmt::format("fillEllipsoid: cannot place {} more spheres symmetrically on the candidate "
                                         "grid (candidateColumns = {}); use a finer grid or another sphere count",
                                         remaining, o.candidateColumns));
    taken[best] = true;
    addOrbit(cands[best].x, cands[best].y);
    remaining -= cands[best].size;
    u = unionChords(g, balls);
  }
  return balls;
}

}  // namespace

double distanceOutsideEllipsoid(const Vec3& p, const Vec3& semiAxes) {
  const Vec3 y = p.cwiseAbs();
  const Vec3 e = semiAxes;
  const double f0 = (y.array() / e.array()).square().sum();
  if (f0 <= 1.0) return 0.0;
  // F(t) = sum (e_i y_i / (t + e_i^2))^2 - 1 is decreasing for t >= 0 with F(0) > 0 and
  // F(|e .* y|) <= 0; the root gives the closest point x_i = e_i^2 y_i / (t + e_i^2).
  auto F = [&](double t) {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double r = e[i] * y[i] / (t + e[i] * e[i]);
      s += r * r;
    }
    return s - 1.0;
  };
  double lo = 0.0, hi = (e.array() * y.array()).matrix().norm();
  for (int it = 0; it < 200 && hi - lo > 1e-16 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (F(mid) > 0.0) lo = mid; else hi = mid;
  }
  const double t = 0.5 * (lo + hi);
  Vec3 x;
  for (int i = 0; i < 3; ++i) x[i] = e[i] * e[i] * y[i] / (t + e[i] * e[i]);
  return (y - x).norm();
}

FitReport assessEllipsoidFit(const ClumpTemplate& t, double length, double width, double thickness,
                             const FillOptions& o) {
  FitReport rep;
  const Vec3 semi(0.5 * length, 0.5 * width, 0.5 * thickness);
  const double vEll = 4.0 / 3.0 * std::numbers::pi * semi.prod();
  const std::size_t n = t.size();
  if (n == 0) return rep;

  // Volume and principal frame from the union mass properties.
  const MassProperties mp = computeMassProperties(t, 1.0, o.massCellsPerMinRadius);
  rep.volumeError = mp.volume / vEll - 1.0;
  for (int k = 0; k < 3; ++k) {
    const Vec3 axis = mp.principalAxes.col(k);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = t.centres[i].dot(axis);
      lo = std::min(lo, d - t.radii[i]);
      hi = std::max(hi, d + t.radii[i]);
    }
    rep.boundingLengths[k] = hi - lo;
  }
  std::sort(rep.boundingLengths.data(), rep.boundingLengths.data() + 3, std::greater<>());

  // Symmetric difference on (x, y) columns, exact in z (merged sphere chords vs [-e, e]).
  {
    Vec3 lo = -semi, hi = semi;
    for (std::size_t i = 0; i < n; ++i) {
      lo = lo.cwiseMin(t.centres[i] - Vec3::Constant(t.radii[i]));
      hi = hi.cwiseMax(t.centres[i] + Vec3::Constant(t.radii[i]));
    }
    const int nx = std::max(8, o.gridColumns * 2);
    const int ny = std::max(8, static_cast<int>(std::ceil(nx * (hi.y() - lo.y()) / (hi.x() - lo.x()))));
    const double hx = (hi.x() - lo.x()) / nx, hy = (hi.y() - lo.y()) / ny;
    std::vector<std::pair<double, double>> ch;
    double diff = 0.0;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) {
        const double x = lo.x() + (i + 0.5) * hx, y = lo.y() + (j + 0.5) * hy;
        ch.clear();
        for (std::size_t k = 0; k < n; ++k) {
          const double dx = x - t.centres[k].x(), dy = y - t.centres[k].y();
          const double q = t.radii[k] * t.radii[k] - dx * dx - dy * dy;
          if (q > 0.0) ch.emplace_back(t.centres[k].z() - std::sqrt(q), t.centres[k].z() + std::sqrt(q));
        }
        const double qe = 1.0 - (x * x) / (semi.x() * semi.x()) - (y * y) / (semi.y() * semi.y());
        const double e = qe > 0.0 ? semi.z() * std::sqrt(qe) : 0.0;
        std::sort(ch.begin(), ch.end());
        double lenU = 0.0, lenI = 0.0;
        std::size_t k = 0;
        while (k < ch.size()) {
          double z0 = ch[k].first, z1 = ch[k].second;
          while (++k < ch.size() && ch[k].first <= z1) z1 = std::max(z1, ch[k].second);
          lenU += z1 - z0;
          lenI += std::max(0.0, std::min(z1, e) - std::max(z0, -e));
        }
        diff += lenU + 2.0 * e - 2.0 * lenI;
      }
    rep.symmetricDifference = diff * hx * hy / vEll;
  }

  // Surface deviation: samples on dE (distance to U where outside U) and on the exposed part
  // of dU (distance to E where outside E), area weighted.
  double maxDev = 0.0;
  double sumE = 0.0, wE = 0.0;
  const int ne = std::max(100, o.ellipsoidSamples);
  for (int k = 0; k < ne; ++k) {
    const Vec3 uvec = fibonacciPoint(k, ne);
    const Vec3 p = semi.cwiseProduct(uvec);
    const double w = (uvec.array() / semi.array()).matrix().norm();  // area element / (abc dOmega)
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) d = std::min(d, (p - t.centres[i]).norm() - t.radii[i]);
    d = std::max(d, 0.0);
    maxDev = std::max(maxDev, d);
    sumE += w * d;
    wE += w;
  }
  const double areaE = 4.0 * std::numbers::pi * semi.prod() * wE / ne;
  const double meanE = sumE / wE;
  double sumU = 0.0, areaU = 0.0;
  const int ns = std::max(50, o.sphereSamples);
  for (std::size_t i = 0; i < n; ++i) {
    const double dA = 4.0 * std::numbers::pi * t.radii[i] * t.radii[i] / ns;
    for (int k = 0; k < ns; ++k) {
      const Vec3 q = t.centres[i] + t.radii[i] * fibonacciPoint(k, ns);
      bool hidden = false;
      for (std::size_t j = 0; j < n && !hidden; ++j)
        hidden = j != i && (q - t.centres[j]).norm() < t.radii[j] * (1.0 - 1e-12);
      if (hidden) continue;
      const double d = distanceOutsideEllipsoid(q, semi);
      maxDev = std::max(maxDev, d);
      sumU += dA * d;
      areaU += dA;
    }
  }
  rep.maxSurfaceDeviation = maxDev;
  rep.meanSurfaceDeviation = (areaE * meanE + sumU) / (areaE + areaU);
  return rep;
}

namespace {

std::expected<EllipsoidFill, std::string> fillOnly(double length, double width, double thickness, int nSpheres,
                                                   const FillOptions& o) {
  if (!(thickness > 0.0) || !(width >= thickness) || !(length >= width) || !std::isfinite(length))
    return std::unexpected(fmt::format("fillEllipsoid: need length >= width >= thickness > 0 (m), got L = {}, W = {}, T = {}",
                                       length, width, thickness));
  if (nSpheres < 1) return std::unexpected(fmt::format("fillEllipsoid: nSpheres = {} must be >= 1", nSpheres));
  if (o.gridColumns < 8 || o.candidateColumns < 2)
    return std::unexpected(fmt::format("fillEllipsoid: gridColumns = {} must be >= 8 and candidateColumns = {} >= 2",
                                       o.gridColumns, o.candidateColumns));
  const Semi s{0.5 * length, 0.5 * width, 0.5 * thickness};
  auto base = layout(s, nSpheres, o);
  if (!base) return std::unexpected(base.error());

  const QuadGrid g = makeGrid(s, o.gridColumns);
  const double vEll = 4.0 / 3.0 * std::numbers::pi * s.a * s.b * s.c;
  double delta = 0.0;
  if (o.objective == FillObjective::MatchVolume) {
    double lo = 0.0, hi = s.c;
    if (volumes(g, inflate(*base, s, lo)).first >= vEll) {
      delta = lo;
    } else if (volumes(g, inflate(*base, s, hi)).first <= vEll) {
      delta = hi;
    } else {
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (volumes(g, inflate(*base, s, mid)).first < vEll) lo = mid; else hi = mid;
      }
      delta = 0.5 * (lo + hi);
    }
  } else {
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    double lo = 0.0, hi = s.c;
    double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
    double f1 = volumes(g, inflate(*base, s, x1)).second, f2 = volumes(g, inflate(*base, s, x2)).second;
    for (int it = 0; it < 60; ++it) {
      if (f1 <= f2) {
        hi = x2; x2 = x1; f2 = f1;
        x1 = hi - gr * (hi - lo);
        f1 = volumes(g, inflate(*base, s, x1)).second;
      } else {
        lo = x1; x1 = x2; f1 = f2;
        x2 = lo + gr * (hi - lo);
        f2 = volumes(g, inflate(*base, s, x2)).second;
      }
    }
    delta = 0.5 * (lo + hi);
  }

  EllipsoidFill out;
  out.inflation = delta;
  out.clump.name = fmt::format("ellipsoid_{}", nSpheres);
  for (const Ball& b : inflate(*base, s, delta)) {
    out.clump.centres.emplace_back(b.x, b.y, 0.0);
    out.clump.radii.push_back(b.r);
  }
  return out;
}

}  // namespace

std::expected<EllipsoidFill, std::string> fillEllipsoidWithReport(double length, double width, double thickness,
                                                                   int nSpheres, const FillOptions& o) {
  auto f = fillOnly(length, width, thickness, nSpheres, o);
  if (!f) return f;
  f->report = assessEllipsoidFit(f->clump, length, width, thickness, o);
  return f;
}

std::expected<ClumpTemplate, std::string> fillEllipsoid(double length, double width, double thickness, int nSpheres,
                                                        const FillOptions& o) {
  auto f = fillOnly(length, width, thickness, nSpheres, o);
  if (!f) return std::unexpected(f.error());
  return std::move(f->clump);
}

}  // namespace dem::particles
