// Cell grid broad phase. The cell size follows the mean diameter plus skin, so small spheres meet
// few candidates while a large sphere simply covers several cells. Pairs are collected per thread
// and then put into one canonical order (counting sort by i, then sort by j), so the list is
// identical for any thread count.
#include "broad_phase.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace dem {

void updateBroadPhase(const SphereStore& s, const BodyStore& bodies, double skin, double reach, int threads, PairList& pairs) {
  const std::size_t n = s.size();
  pairs.first.clear();
  pairs.second.clear();
  if (n < 2) {
    pairs.buildIndex(n);
    return;
  }
  const double inflate = 0.5 * (skin + reach);
  auto isFixed = [&](std::size_t k) { return bodies.fixed[static_cast<std::size_t>(s.body[k])] != 0; };
  // The grid covers the moving spheres' boxes only: pairs of two fixed spheres are excluded, so a
  // fixed sphere whose box misses that region has no pair (a large frozen bed under a small heap
  // then costs one box test per sphere and rebuild).
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (std::size_t k = 0; k < n; ++k) {
    if (isFixed(k)) continue;
    const double r = s.radius[k] + inflate;
    lo = lo.cwiseMin(s.position[k] - Vec3::Constant(r));
    hi = hi.cwiseMax(s.position[k] + Vec3::Constant(r));
  }
  std::vector<std::uint8_t> binned(n, 0);
  double sumR = 0.0;
  std::size_t nBinned = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = s.radius[k] + inflate;
    const Vec3& p = s.position[k];
    if (isFixed(k) && ((p - Vec3::Constant(r)).array() > hi.array()).any()) continue;
    if (isFixed(k) && ((p + Vec3::Constant(r)).array() < lo.array()).any()) continue;
    binned[k] = 1;
    sumR += s.radius[k];
    ++nBinned;
  }
  if (nBinned < 2) {
    pairs.buildIndex(n);
    return;
  }
  const double meanR = sumR / static_cast<double>(nBinned);
  double h = 2.0 * meanR + skin + reach;
  const Vec3 ext = hi - lo;
  // Keep the grid at most ~8 cells per sphere (far-flung particles would otherwise blow it up).
  const double maxCells = std::max(64.0, 8.0 * static_cast<double>(nBinned));
  auto cellsFor = [&](double cell) {
    return std::ceil(ext.x() / cell + 1e-9) * std::ceil(ext.y() / cell + 1e-9) * std::ceil(ext.z() / cell + 1e-9);
  };
  while (cellsFor(h) > maxCells) h *= 1.26;
  const std::int64_t nx = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(ext.x() / h + 1e-9)));
  const std::int64_t ny = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(ext.y() / h + 1e-9)));
  const std::int64_t nz = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(ext.z() / h + 1e-9)));
  const double inv = 1.0 / h;
  auto cellCoord = [&](double x, double l, std::int64_t m) {
    const auto c = static_cast<std::int64_t>((x - l) * inv);
    return std::clamp<std::int64_t>(c, 0, m - 1);
  };
  struct Range { std::int64_t x0, x1, y0, y1, z0, z1; };
  std::vector<Range> range(n);
  const std::size_t ncell = static_cast<std::size_t>(nx * ny * nz);
  std::vector<std::int32_t> cellStart(ncell + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!binned[k]) continue;
    const double r = s.radius[k] + inflate;
    const Vec3& p = s.position[k];
    Range& g = range[k];
    g = {cellCoord(p.x() - r, lo.x(), nx), cellCoord(p.x() + r, lo.x(), nx), cellCoord(p.y() - r, lo.y(), ny),
         cellCoord(p.y() + r, lo.y(), ny), cellCoord(p.z() - r, lo.z(), nz), cellCoord(p.z() + r, lo.z(), nz)};
    for (auto z = g.z0; z <= g.z1; ++z)
      for (auto y = g.y0; y <= g.y1; ++y)
        for (auto x = g.x0; x <= g.x1; ++x) ++cellStart[static_cast<std::size_t>((z * ny + y) * nx + x) + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cellStart[c + 1] += cellStart[c];
  std::vector<std::int32_t> cellItems(static_cast<std::size_t>(cellStart[ncell]));
  {
    // Moving spheres first in every cell, fixed ones after: the pair loop below then stops at a
    // cell's first fixed sphere, so a large frozen bed costs its binning, not its k^2 pairs.
    std::vector<std::int32_t> fill(cellStart.begin(), cellStart.end() - 1);
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t k = 0; k < n; ++k) {
        if (!binned[k] || isFixed(k) != (pass == 1)) continue;
        const Range& g = range[k];
        for (auto z = g.z0; z <= g.z1; ++z)
          for (auto y = g.y0; y <= g.y1; ++y)
            for (auto x = g.x0; x <= g.x1; ++x)
              cellItems[static_cast<std::size_t>(fill[static_cast<std::size_t>((z * ny + y) * nx + x)]++)] = static_cast<std::int32_t>(k);
      }
  }
  const int nt = std::max(1, threads);
  std::vector<std::vector<std::uint64_t>> found(static_cast<std::size_t>(nt));
#pragma omp parallel num_threads(nt)
  {
    auto& mine = found[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (std::int64_t c = 0; c < static_cast<std::int64_t>(ncell); ++c) {
      const std::int32_t b0 = cellStart[static_cast<std::size_t>(c)], b1 = cellStart[static_cast<std::size_t>(c) + 1];
      if (b1 - b0 < 2) continue;
      const std::int64_t cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
      for (std::int32_t u = b0; u < b1; ++u) {
        const auto a = static_cast<std::size_t>(cellItems[static_cast<std::size_t>(u)]);
        const Range& ga = range[a];
        const BodyIndex bodyA = s.body[a];
        if (isFixed(a)) break;  // the rest of the cell is fixed
        for (std::int32_t v = u + 1; v < b1; ++v) {
          const auto b = static_cast<std::size_t>(cellItems[static_cast<std::size_t>(v)]);
          const Range& gb = range[b];
          // Owner cell = lower corner of the overlap of the two cell ranges.
          if (std::max(ga.x0, gb.x0) != cx || std::max(ga.y0, gb.y0) != cy || std::max(ga.z0, gb.z0) != cz) continue;
          if (s.body[b] == bodyA) continue;
          const double cut = s.radius[a] + s.radius[b] + skin + reach;
          if ((s.position[a] - s.position[b]).squaredNorm() >= cut * cut) continue;
          const auto i = static_cast<std::uint64_t>(std::min(a, b)), j = static_cast<std::uint64_t>(std::max(a, b));
          mine.push_back((i << 32) | j);
        }
      }
    }
  }
  std::size_t total = 0;
  for (auto& f : found) total += f.size();
  // Canonical order: counting sort by i, then sort each row by j.
  std::vector<std::int32_t> row(n + 1, 0);
  for (auto& f : found)
    for (std::uint64_t key : f) ++row[static_cast<std::size_t>(key >> 32) + 1];
  for (std::size_t k = 0; k < n; ++k) row[k + 1] += row[k];
  std::vector<std::int32_t> cols(total);
  {
    std::vector<std::int32_t> fill(row.begin(), row.end() - 1);
    for (auto& f : found)
      for (std::uint64_t key : f)
        cols[static_cast<std::size_t>(fill[static_cast<std::size_t>(key >> 32)]++)] = static_cast<std::int32_t>(key & 0xffffffffu);
  }
  pairs.first.resize(total);
  pairs.second.resize(total);
#pragma omp parallel for schedule(static) num_threads(nt)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(n); ++i) {
    const auto b = static_cast<std::size_t>(row[static_cast<std::size_t>(i)]), e = static_cast<std::size_t>(row[static_cast<std::size_t>(i) + 1]);
    std::sort(cols.begin() + static_cast<std::ptrdiff_t>(b), cols.begin() + static_cast<std::ptrdiff_t>(e));
    for (std::size_t k = b; k < e; ++k) {
      pairs.first[k] = static_cast<SphereIndex>(i);
      pairs.second[k] = cols[k];
    }
  }
  pairs.buildIndex(n);
}

void updateWallCandidates(const SphereStore& s, const BodyStore& bodies, const std::vector<WallData>& walls, double skin,
                          double reach, int threads, WallPairList& wp) {
  const std::size_t n = s.size();
  const std::size_t nw = walls.size();
  std::vector<std::uint8_t> hit(n * nw, 0);
  const int nt = std::max(1, threads);
#pragma omp parallel for schedule(static) num_threads(nt)
  for (std::int64_t k = 0; k < static_cast<std::int64_t>(n); ++k) {
    const auto sk = static_cast<std::size_t>(k);
    if (bodies.fixed[static_cast<std::size_t>(s.body[sk])]) continue;
    for (std::size_t w = 0; w < nw; ++w) {
      if (wallGap(walls[w], s.position[sk], s.radius[sk], skin + reach) < skin + reach) hit[sk * nw + w] = 1;
    }
  }
  wp.sphere.clear();
  wp.wall.clear();
  wp.rowStart.assign(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t w = 0; w < nw; ++w) {
      if (hit[k * nw + w]) {
        wp.sphere.push_back(static_cast<SphereIndex>(k));
        wp.wall.push_back(static_cast<WallIndex>(w));
      }
    }
    wp.rowStart[k + 1] = static_cast<std::int32_t>(wp.sphere.size());
  }
}

void updateWallTriangles(const std::vector<Vec3>& positionAtBuild, const SphereStore& spheres, const std::vector<WallData>& walls,
                         double skin, double reach, WallPairList& wp) {
  wp.triStart.assign(wp.size() + 1, 0);
  wp.tri.clear();
  for (std::size_t e = 0; e < wp.size(); ++e) {
    const auto si = static_cast<std::size_t>(wp.sphere[e]);
    const WallData& wall = walls[static_cast<std::size_t>(wp.wall[e])];
    // A relative margin of 1e-9 over the bound covers the rounding of the displacement sums.
    if (wall.kind == WallKind::Mesh)
      meshTriangles(wall, wall.poseAtBuild, positionAtBuild[si], (spheres.radius[si] + reach + skin) * (1.0 + 1e-9), wp.tri);
    wp.triStart[e + 1] = static_cast<std::int32_t>(wp.tri.size() / 3);
  }
}

}  // namespace dem
