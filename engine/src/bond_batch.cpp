// The batched parallel-bond update (models/bond_batch.hpp): the arithmetic of computeBondForces()'s
// contact geometry and of models::updateBond(), one bond per lane, every branch a select. Compiled
// for AVX-512, AVX2 and the x86-64 baseline, picked at load time (target_clones), with IEEE +, *,
// /, sqrt and no FMA contraction (engine/CMakeLists.txt), so that every clone gives the bits of
// the scalar model. Sums are written in Eigen's order for 3-vectors: (x + y) + z.
#include <cmath>
#include <cstddef>

#include "models/bond_batch.hpp"
#include "simd8.hpp"

namespace dem::models {

namespace {

[[gnu::always_inline]] inline double dot3(double ax, double ay, double az, double bx, double by, double bz) { return ax * bx + ay * by + az * bz; }

/// reprojectOntoNormal(): v keeps its magnitude along n, with the sign of v.n.
[[gnu::always_inline]] inline void ontoNormal(double& vx, double& vy, double& vz, double nx, double ny, double nz) {
  const double along = dot3(vx, vy, vz, nx, ny, nz);
  const double mag = std::sqrt(dot3(vx, vy, vz, vx, vy, vz));
  const double s = along < 0.0 ? -mag : mag;
  vx = s * nx, vy = s * ny, vz = s * nz;
}

/// reprojectOntoTangentPlane(): v's part in the tangent plane of n, rescaled to |v| (0 if none).
[[gnu::always_inline]] inline void ontoTangentPlane(double& vx, double& vy, double& vz, double nx, double ny, double nz) {
  const double along = dot3(vx, vy, vz, nx, ny, nz);
  const double tx = vx - along * nx, ty = vy - along * ny, tz = vz - along * nz;
  const double tNorm = std::sqrt(dot3(tx, ty, tz, tx, ty, tz));
  const double mag = std::sqrt(dot3(vx, vy, vz, vx, vy, vz));
  const bool some = tNorm > 0.0;
  const double s = mag / (some ? tNorm : 1.0);
  vx = some ? s * tx : 0.0, vy = some ? s * ty : 0.0, vz = some ? s * tz : 0.0;
}

template <bool Reproject>
[[gnu::always_inline]] inline void updateLanes(const BondColumns& c, std::size_t k0, int n, const BondBatchData& d, double dt, BondBatch& o) {
  const std::int32_t *I = c.i + k0, *J = c.j + k0, *P = c.params + k0;
  double* alive = c.alive + k0;
  const double *GR = c.geometry[cBondRadius] + k0, *GA = c.geometry[cBondArea] + k0;
  const double *GJ = c.geometry[cBondPolarInertia] + k0, *GI = c.geometry[cBondInertia] + k0;
  double* S[cBondStateFields];
  for (int f = 0; f < cBondStateFields; ++f) S[f] = c.state[f] + k0;
  const double *X = d.position, *R = d.radius;
  // The motion records of the lanes' spheres i and j, one row per field: v at 0, omega at 3.
  alignas(64) double mi[8][BondBatch::cLanes], mj[8][BondBatch::cLanes];
  simd::loadRecordRows(d.motion->velocity.data(), I, n, mi);
  simd::loadRecordRows(d.motion->velocity.data(), J, n, mj);
#pragma omp simd
  for (int l = 0; l < n; ++l) {
    const int i = I[l], j = J[l], p = P[l];
    // Unit normal j -> i, overlap, and the arms from each centre to the contact point
    // x_c = x_j + (R_j - delta/2) n (physics.md 0), also for a gap (delta < 0).
    const double xix = X[3 * i], xiy = X[3 * i + 1], xiz = X[3 * i + 2], xjx = X[3 * j], xjy = X[3 * j + 1], xjz = X[3 * j + 2];
    const double dx = xix - xjx, dy = xiy - xjy, dz = xiz - xjz;
    const double dist = std::sqrt(dot3(dx, dy, dz, dx, dy, dz));
    const bool apart = dist > 0.0;
    const double dd = apart ? dist : 1.0;
    const double nx = apart ? dx / dd : 0.0, ny = apart ? dy / dd : 0.0, nz = apart ? dz / dd : 1.0;
    const double ri = R[i], rj = R[j];
    const double delta = ri + rj - dist;
    const double sj = rj - 0.5 * delta;
    const double rjx = sj * nx, rjy = sj * ny, rjz = sj * nz;
    const double rix = rjx + xjx - xix, riy = rjy + xjy - xiy, riz = rjz + xjz - xiz;
    const double wix = mi[3][l], wiy = mi[4][l], wiz = mi[5][l], wjx = mj[3][l], wjy = mj[4][l], wjz = mj[5][l];
    const double vrx = (mi[0][l] + (wiy * riz - wiz * riy)) - (mj[0][l] + (wjy * rjz - wjz * rjy));
    const double vry = (mi[1][l] + (wiz * rix - wix * riz)) - (mj[1][l] + (wjz * rjx - wjx * rjz));
    const double vrz = (mi[2][l] + (wix * riy - wiy * rix)) - (mj[2][l] + (wjx * rjy - wjy * rjx));
    const double wrx = wix - wjx, wry = wiy - wjy, wrz = wiz - wjz;

    // updateBond() (eqs. 3.2-3.4).
    double nfx = S[0][l], nfy = S[1][l], nfz = S[2][l], sfx = S[3][l], sfy = S[4][l], sfz = S[5][l];
    double twx = S[6][l], twy = S[7][l], twz = S[8][l], bmx = S[9][l], bmy = S[10][l], bmz = S[11][l];
    if constexpr (Reproject) {
      ontoNormal(nfx, nfy, nfz, nx, ny, nz);
      ontoNormal(twx, twy, twz, nx, ny, nz);
      ontoTangentPlane(sfx, sfy, sfz, nx, ny, nz);
      ontoTangentPlane(bmx, bmy, bmz, nx, ny, nz);
    }
    const double vn = dot3(vrx, vry, vrz, nx, ny, nz);
    const double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
    const double wn = dot3(wrx, wry, wrz, nx, ny, nz);
    const double wtx = wrx - wn * nx, wty = wry - wn * ny, wtz = wrz - wn * nz;
    const double sn = d.sn[p], st = d.st[p], area = GA[l], polar = GJ[l], inertia = GI[l];
    const double cn = sn * area * vn * dt, ct = st * area * dt;
    const double cw = st * polar * wn * dt, cb = sn * inertia * dt;
    nfx = nfx - cn * nx, nfy = nfy - cn * ny, nfz = nfz - cn * nz;
    sfx = sfx - ct * vtx, sfy = sfy - ct * vty, sfz = sfz - ct * vtz;
    twx = twx - cw * nx, twy = twy - cw * ny, twz = twz - cw * nz;
    bmx = bmx - cb * wtx, bmy = bmy - cb * wty, bmz = bmz - cb * wtz;
    // bondStresses(), TensionPositive.
    const double compression = dot3(nfx, nfy, nfz, nx, ny, nz);
    const double rb = GR[l];
    const double sigma = -compression / area + std::sqrt(dot3(bmx, bmy, bmz, bmx, bmy, bmz)) * rb / inertia;
    const double tau = std::sqrt(dot3(sfx, sfy, sfz, sfx, sfy, sfz)) / area + std::sqrt(dot3(twx, twy, twz, twx, twy, twz)) * rb / polar;
    const bool intact = alive[l] != 0.0;
    const bool broke = intact & ((sigma > d.sigmaC[p]) | (tau > d.tauC[p]));  // no short circuit: no branch in the loop
    // A failed bond is zeroed for good and carries no load; a broken one keeps its zero state.
    const bool keep = intact & !broke;
    nfx = keep ? nfx : 0.0, nfy = keep ? nfy : 0.0, nfz = keep ? nfz : 0.0;
    sfx = keep ? sfx : 0.0, sfy = keep ? sfy : 0.0, sfz = keep ? sfz : 0.0;
    twx = keep ? twx : 0.0, twy = keep ? twy : 0.0, twz = keep ? twz : 0.0;
    bmx = keep ? bmx : 0.0, bmy = keep ? bmy : 0.0, bmz = keep ? bmz : 0.0;
    S[0][l] = nfx, S[1][l] = nfy, S[2][l] = nfz, S[3][l] = sfx, S[4][l] = sfy, S[5][l] = sfz;
    S[6][l] = twx, S[7][l] = twy, S[8][l] = twz, S[9][l] = bmx, S[10][l] = bmy, S[11][l] = bmz;
    alive[l] = keep ? 1.0 : 0.0;
    o.status[l] = keep ? 0.0 : (broke ? 1.0 : 2.0);
    // Loads: F = F_n + F_t and M = M_n + M_t on i; torques r_ci x F + M on i, r_cj x (-F) - M on j.
    const double fx = nfx + sfx, fy = nfy + sfy, fz = nfz + sfz;
    const double mx = twx + bmx, my = twy + bmy, mz = twz + bmz;
    o.fx[l] = fx, o.fy[l] = fy, o.fz[l] = fz;
    o.tix[l] = (riy * fz - riz * fy) + mx, o.tiy[l] = (riz * fx - rix * fz) + my, o.tiz[l] = (rix * fy - riy * fx) + mz;
    o.tjx[l] = (rjy * -fz - rjz * -fy) - mx, o.tjy[l] = (rjz * -fx - rjx * -fz) - my, o.tjz[l] = (rjx * -fy - rjy * -fx) - mz;
  }
}

}  // namespace

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
[[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
void updateBondBatch(const BondColumns& c, std::size_t k0, int n, const BondBatchData& d, double dt, BondBatch& out) {
  if (d.reproject)
    updateLanes<true>(c, k0, n, d, dt, out);
  else
    updateLanes<false>(c, k0, n, d, dt, out);
}

}  // namespace dem::models
