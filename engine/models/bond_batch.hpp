#pragma once
/// The parallel-bond update of bond_parallel.hpp (updateBond(), physics.md 3) for a batch of bonds,
/// one lane per bond, written so that the compiler vectorises it (the scalar model's branches are
/// selects). The arithmetic is the scalar model's, operation for operation and without FMA
/// contraction, so a bond's bits do not depend on its lane, its batch or the CPU's clone; the
/// bit-for-bit test against updateBond() is in tests/engine/models/bond_batch_test.cpp.
///
/// Only the engine's configuration is batched: TensionPositive failure, either frame mode.
#include <cstdint>

#include "models/hertz_batch.hpp"  // SphereMotion

namespace dem::models {

/// BondGeometry's fields as columns: radius, area, polar and second moment of area.
enum BondGeometryField { cBondRadius, cBondArea, cBondPolarInertia, cBondInertia, cBondGeometryFields };
/// BondState's fields as columns: normal force, shear force, twist and bending moment (x, y, z each).
enum BondStateField { cNormalForceX, cShearForceX = 3, cTwistMomentX = 6, cBendMomentX = 9, cBondStateFields = 12 };

/// The bonds' columns (raw pointers, bond k at index k).
struct BondColumns {
  const std::int32_t* i = nullptr;
  const std::int32_t* j = nullptr;
  const std::int32_t* params = nullptr;  ///< row of BondBatchData's parameter columns
  double* alive = nullptr;               ///< 1 = intact, 0 = broken (the kernel sets 0 when one fails)
  const double* geometry[cBondGeometryFields] = {};
  double* state[cBondStateFields] = {};  ///< read and written in place
};

/// What the kernel reads besides the bonds.
struct BondBatchData {
  const double* position = nullptr;  ///< sphere centres, stride 3 (unit: m)
  const double* radius = nullptr;    ///< (unit: m)
  const SphereMotion* motion = nullptr;
  // Bond parameters by row (BondColumns::params): S_n, S_t (unit: N/m^3), sigma_c, tau_c (unit: Pa).
  const double* sn = nullptr;
  const double* st = nullptr;
  const double* sigmaC = nullptr;
  const double* tauC = nullptr;
  bool reproject = true;  ///< BondFrameMode::Reproject, else EdemRawVectors
};

/// One batch's results, lane l = bond k0 + l: the force on sphere i, the torques about the centres
/// of i and j (j takes -f), and what became of the bond.
struct BondBatch {
  static constexpr int cLanes = 32;
  alignas(64) double fx[cLanes], fy[cLanes], fz[cLanes], tix[cLanes], tiy[cLanes], tiz[cLanes], tjx[cLanes], tjy[cLanes], tjz[cLanes];
  /// 0 = intact (add the loads), 1 = failed in this update, 2 = broken before (a double: one lane width)
  alignas(64) double status[cLanes];
};

/// Updates bonds [k0, k0 + n) (n <= BondBatch::cLanes) over dt (unit: s): their state in place, their
/// loads into out. A bond that fails is zeroed and marked broken (alive 0) for good.
void updateBondBatch(const BondColumns& c, std::size_t k0, int n, const BondBatchData& d, double dt, BondBatch& out);

}  // namespace dem::models
