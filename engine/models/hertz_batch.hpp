#pragma once
/// Batched Hertz-Mindlin kernel: the law LawHertzCdt / LawHertzNoRolling of contact_law.hpp
/// (Hertz normal with EDEM damping, Mindlin spring with the Coulomb limit of variant A or B,
/// EDEM type A rolling torque) evaluated for a batch of sphere-sphere contacts at once, one
/// contact per SIMD lane (struct-of-arrays lanes, branch-free selects; LAMMPS's OPT/INTEL
/// packages take the same route). The scalar sub-models stay the reference: the batch computes
/// the same formulas in the same order, and tests/engine/hertz_batch_test.cpp checks it against
/// models::evaluateContact for every switch the batch accepts.
///
/// The JKR laws LawJkrCdt / LawJkrNoRolling (EDEM "Hertz-Mindlin with JKR") go through the same
/// lanes between sphere pairs: the contact radius comes from models::jkrContactRadius, lane by lane,
/// and the JKR force replaces the elastic one as JkrCohesion does. Contacts the batch does not take
/// (type C rolling, Coulomb variant C, multi-contact weights, two frozen bodies, coincident
/// centres, JKR against walls) go through the scalar path.
#include <cstdint>
#include <vector>

#include "models/contact_types.hpp"

namespace dem::models {

/// Whether the batch kernel evaluates pairs of this law (everything else: evaluateContact).
inline bool batchable(const PairParams& p) {
  return (p.law == LawId::HertzCdt || p.law == LawId::HertzNoRolling) && p.coulomb != Coulomb::IncludeDamping;
}

/// Whether the batch kernel evaluates sphere-sphere pairs of this JKR law (the pair filter decides
/// whether the pair interacts, models::jkrInteraction; walls keep the scalar path).
inline bool jkrBatchable(const PairParams& p) {
  return (p.law == LawId::HertzJkrCdt || p.law == LawId::HertzJkrNoRolling) && p.coulomb != Coulomb::IncludeDamping;
}

/// The batchable laws' parameters of every material pair, as number columns (index = the pair
/// table's a * count + b).
struct HertzParamColumns {
  std::vector<double> eStar, gStar, dampFactor, tangentialDampRatio, mu;
  std::vector<double> muR;          ///< 0 for the laws without rolling resistance
  std::vector<double> gamma;        ///< JKR surface energy, 0 for the Hertz laws (unit: J/m^2)
  std::vector<double> totalNormal;  ///< 1 = Coulomb variant B (|F_n| with damping), 0 = A
  std::vector<double> clip, rescale, torqueCap;  ///< 1 = on
  void build(const std::vector<PairParams>& params);
};

/// A sphere's motion, as the engine stores it (SphereStore::motion): one cache line per sphere,
/// so that the kernel's gathers for a sphere j touch one line instead of one per quantity. The
/// kernel reads it as eight doubles: velocity at 0, omega at 3, |omega| at 6, 1/|omega| at 7 (Vec3
/// is three doubles with no padding).
struct alignas(64) SphereMotion {
  Vec3 velocity = Vec3::Zero();  ///< of the sphere centre (unit: m/s)
  Vec3 omega = Vec3::Zero();     ///< angular velocity of the owning body (unit: rad/s)
  double omegaMag = 0.0;         ///< |omega| (unit: rad/s)
  double omegaInv = 0.0;         ///< CdtRolling::inverseSpin(omegaMag) (unit: s/rad)
};
static_assert(sizeof(SphereMotion) == 64 && sizeof(Vec3) == 3 * sizeof(double));

/// Where the batch reads its spheres and writes its results (raw columns: Vec3 arrays are three
/// doubles per entry).
struct HertzBatchData {
  // position, radius and invMass feed setGeometry (the pair filter's geometry); the kernel itself
  // reads them from the lanes.
  const double* position = nullptr;   ///< sphere centres, stride 3 (unit: m)
  const SphereMotion* motion = nullptr;
  const double* comOffset = nullptr;  ///< centre - body centre of mass, stride 3 (unit: m)
  const double* radius = nullptr;
  const double* invMass = nullptr;    ///< 1 / body mass, 0 = frozen (never both of a pair)
  const double* inertia = nullptr;    ///< scalar moment for the type A cap (0 = none)
  const std::uint8_t* simple = nullptr;  ///< 1 = a lone sphere (comOffset 0); nullptr = unknown
  bool allLone = false;  ///< every sphere is a lone sphere: simple is not read
  bool uniform = false;  ///< every lane has the same p (one material pair): the per-lane check is skipped
  const HertzParamColumns* params = nullptr;
  const double* spring = nullptr;     ///< ContactHistory array as doubles: xi of contact k at k * springStride
  int springStride = 0;
};

/// One batch of touching sphere pairs: lane l = spheres i[l], j[l] (x_i != x_j), contact history
/// k[l], parameter column p[l], and the geometry that the pair filter has already loaded (setGeometry).
/// evaluateHertzBatch() gathers the other inputs through HertzBatchData and writes every result into
/// the lanes (contiguous stores; the caller scatters them: AVX2 has gathers but no scatters).
struct HertzBatch {
  static constexpr int cLanes = 32;
  alignas(64) std::int32_t i[cLanes], j[cLanes], k[cLanes], p[cLanes];
  // Inputs from the filter: x_i - x_j, its squared norm, the radii, 1/m_i + 1/m_j.
  alignas(64) double dx[cLanes], dy[cLanes], dz[cLanes], r2[cLanes], ri[cLanes], rj[cLanes], invMassSum[cLanes];
  /// JKR lanes (gamma > 0): in, the contact radius of the last step (the warm start, 0 = none);
  /// out, this step's. Not read or written for the Hertz lanes (unit: m).
  alignas(64) double jkrA[cLanes];
  alignas(64) double xix[cLanes], xiy[cLanes], xiz[cLanes];  ///< the updated spring (unit: m)
  alignas(64) double fx[cLanes], fy[cLanes], fz[cLanes];     ///< force on i (unit: N)
  alignas(64) double tix[cLanes], tiy[cLanes], tiz[cLanes];  ///< torque about the centre of i (unit: N m)
  alignas(64) double tjx[cLanes], tjy[cLanes], tjz[cLanes];  ///< torque about the centre of j (unit: N m)
  // What a contact event needs (for walls, the normal and the overlap are inputs).
  alignas(64) double nx[cLanes], ny[cLanes], nz[cLanes], delta[cLanes], ai[cLanes], fn[cLanes];
  alignas(64) double ftx[cLanes], fty[cLanes], ftz[cLanes];
  alignas(64) double vwx[cLanes], vwy[cLanes], vwz[cLanes];  ///< walls: the wall's velocity at the contact point (unit: m/s)
};

/// Fills the geometry inputs of lanes [0, n) from their i, j (what the pair filter writes inline).
inline void setGeometry(HertzBatch& b, int n, const HertzBatchData& d) {
  for (int l = 0; l < n; ++l) {
    const double* xi = d.position + 3 * b.i[l];
    const double* xj = d.position + 3 * b.j[l];
    b.dx[l] = xi[0] - xj[0];
    b.dy[l] = xi[1] - xj[1];
    b.dz[l] = xi[2] - xj[2];
    b.r2[l] = b.dx[l] * b.dx[l] + b.dy[l] * b.dy[l] + b.dz[l] * b.dz[l];
    b.ri[l] = d.radius[b.i[l]];
    b.rj[l] = d.radius[b.j[l]];
    b.invMassSum[l] = d.invMass[b.i[l]] + d.invMass[b.j[l]];
  }
}

/// Evaluates lanes [0, n) (n <= cLanes) with time step dt (unit: s); the geometry inputs must be set.
void evaluateHertzBatch(HertzBatch& b, int n, const HertzBatchData& d, double dt);

/// The same law for sphere-wall contacts (the engine's sphereWall): lane l = sphere i[l] against a
/// wall feature with unit normal (nx, ny, nz)[l] towards the sphere, overlap delta[l] > 0, the
/// wall's velocity at the contact point vw[l], the sphere's radius ri[l] and 1/m in invMassSum[l]
/// (not frozen), spring k[l] (d.spring, d.springStride), parameters p[l]. R* = r_i, and the wall
/// takes no rolling torque (the scalar path's lever 0). Writes the force on the sphere, its
/// torque about its centre, the spring, ai, fn and ft; not tj, and not j's rows.
void evaluateHertzWallBatch(HertzBatch& b, int n, const HertzBatchData& d, double dt);

}  // namespace dem::models
