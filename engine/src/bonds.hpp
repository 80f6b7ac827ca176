#pragma once
/// Bonded-particle phase (EDEM bonding, Potyondy & Cundall 2004 parallel bond; physics.md 3):
/// persistent sphere-sphere edges formed once at the formation time, updated incrementally each
/// step, broken permanently by the stress criterion. Kernels in models/bond_parallel.hpp (one
/// bond) and models/bond_batch.hpp (the engine's batches).
#include <cstdint>
#include <vector>

#include "dem/types.hpp"
#include "models/bond_batch.hpp"
#include "models/bond_parallel.hpp"

namespace dem {

struct WorldImpl;

/// The bonds, one column per field (bond k joins spheres i[k] < j[k]): the batch kernel reads and
/// writes its state rows in place (models::BondColumns).
struct BondStore {
  std::vector<std::int32_t> i, j;
  std::vector<std::int32_t> params;  ///< index into the material-pair bond table
  std::vector<double> alive;         ///< 1 = intact, 0 = broken for good (a double: one lane width in the kernel)
  std::vector<double> geometry[models::cBondGeometryFields];  ///< BondGeometry, fixed at formation
  std::vector<double> state[models::cBondStateFields];        ///< BondState's four vectors
  std::size_t size() const { return i.size(); }
  bool empty() const { return i.empty(); }
  /// An intact bond with zero loads.
  void add(SphereIndex si, SphereIndex sj, const models::BondGeometry& g, std::int32_t paramIndex);
  /// Raw columns for the kernel.
  models::BondColumns columns();
  /// Every column, for checkpoints and memory counts: f(column) for each.
  template <class F> void forEachColumn(F&& f) { eachColumn(*this, f); }
  template <class F> void forEachColumn(F&& f) const { eachColumn(*this, f); }

 private:
  template <class Self, class F> static void eachColumn(Self& s, F& f) {
    f(s.i), f(s.j), f(s.params), f(s.alive);
    for (auto& c : s.geometry) f(c);
    for (auto& c : s.state) f(c);
  }
};

/// Forms the bonds of every material pair whose formation time has come (once per pair).
void formBonds(WorldImpl& w);
/// Updates all intact bonds (batched, over the threads) and adds their forces and torques to the
/// spheres, each sphere's in bond order.
void computeBondForces(WorldImpl& w);

}  // namespace dem
