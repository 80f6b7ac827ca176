#pragma once
// Test-only reference: brute-force mass properties of a sphere union on a regular 3-D grid of
// voxel centres (a voxel counts once if its centre lies in any sphere). Independent of
// engine/src/mass_properties.cpp (no chords, no extrapolation), used as the "fine voxel
// integration" of the acceptance criteria.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/clump_template.hpp"

namespace seedlab_test {

struct VoxelMass {
  double volume = 0.0;
  dem::Vec3 com = dem::Vec3::Zero();
  dem::Mat3 inertia = dem::Mat3::Zero();  // about the COM, unit density
};

/// `cells` voxels across the largest extent of the union.
inline VoxelMass voxelMass(const dem::ClumpTemplate& t, int cells) {
  dem::Vec3 lo = dem::Vec3::Constant(1e300), hi = -lo;
  for (std::size_t i = 0; i < t.size(); ++i) {
    lo = lo.cwiseMin(t.centres[i] - dem::Vec3::Constant(t.radii[i]));
    hi = hi.cwiseMax(t.centres[i] + dem::Vec3::Constant(t.radii[i]));
  }
  const double h = (hi - lo).maxCoeff() / cells;
  int n[3];
  for (int k = 0; k < 3; ++k) n[k] = static_cast<int>(std::ceil((hi[k] - lo[k]) / h)) + 1;
  std::vector<std::uint8_t> mark(static_cast<std::size_t>(n[0]) * n[1] * n[2], 0);
  auto at = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(i) * n[1] + static_cast<std::size_t>(j)) * n[2] + static_cast<std::size_t>(k);
  };
  // Plain doubles in the loops: this runs in sanitizer builds too.
  for (std::size_t s = 0; s < t.size(); ++s) {
    const double cx = t.centres[s].x(), cy = t.centres[s].y(), cz = t.centres[s].z();
    const double c[3] = {cx, cy, cz};
    const double r = t.radii[s];
    int i0[3], i1[3];
    for (int k = 0; k < 3; ++k) {
      i0[k] = std::max(0, static_cast<int>(std::floor((c[k] - r - lo[k]) / h - 0.5)));
      i1[k] = std::min(n[k] - 1, static_cast<int>(std::ceil((c[k] + r - lo[k]) / h - 0.5)));
    }
    const double lx = lo.x(), ly = lo.y(), lz = lo.z();
    for (int i = i0[0]; i <= i1[0]; ++i) {
      const double dx = lx + h * (i + 0.5) - cx;
      for (int j = i0[1]; j <= i1[1]; ++j) {
        const double dy = ly + h * (j + 0.5) - cy;
        for (int k = i0[2]; k <= i1[2]; ++k) {
          const double dz = lz + h * (k + 0.5) - cz;
          if (dx * dx + dy * dy + dz * dz <= r * r) mark[at(i, j, k)] = 1;
        }
      }
    }
  }
  double v = 0.0;
  double m1[3] = {0, 0, 0}, m2[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k)
        if (mark[at(i, j, k)]) {
          const double p[3] = {lo.x() + h * (i + 0.5), lo.y() + h * (j + 0.5), lo.z() + h * (k + 0.5)};
          v += 1.0;
          for (int a = 0; a < 3; ++a) {
            m1[a] += p[a];
            for (int b = 0; b < 3; ++b) m2[a][b] += p[a] * p[b];
          }
        }
  dem::Vec3 m1v(m1[0], m1[1], m1[2]);
  dem::Mat3 m2v;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) m2v(a, b) = m2[a][b];
  const double dv = h * h * h;
  VoxelMass out;
  out.volume = v * dv;
  out.com = m1v / v;
  const dem::Mat3 cov = (m2v / v - out.com * out.com.transpose()) * out.volume;
  out.inertia = dem::Mat3::Identity() * cov.trace() - cov;
  return out;
}

}  // namespace seedlab_test
