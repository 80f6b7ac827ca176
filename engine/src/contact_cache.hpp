#pragma once
/// Sphere-sphere neighbour pairs with their contact history (style.md 3: history keyed by
/// PairKey, double-buffered). The pair list is sorted by (i, j) with i < j; the history columns
/// are aligned with it. After a neighbour rebuild, transferHistory() walks the old and new sorted lists
/// once (O(N), no hashing) so tangential/rolling/JKR state survives rebuilds.
#include <cstdint>
#include <vector>

#include "dem/types.hpp"
#include "models/contact_types.hpp"

namespace dem {

/// Unique key of a sphere pair (i < j).
struct PairKey {
  SphereIndex i = 0;
  SphereIndex j = 0;
  friend bool operator<(const PairKey& a, const PairKey& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; }
  friend bool operator==(const PairKey& a, const PairKey& b) = default;
};

/// Neighbour pair list in CSR form plus its reverse index.
struct PairList {
  std::vector<SphereIndex> first;     ///< i of pair k
  std::vector<SphereIndex> second;    ///< j of pair k (> i)
  std::vector<std::int32_t> rowStart; ///< pairs of sphere s as i: [rowStart[s], rowStart[s+1])
  std::vector<std::int32_t> colStart; ///< pairs of sphere s as j: colPair[colStart[s] .. colStart[s+1])
  std::vector<std::int32_t> colPair;  ///< ascending pair indices
  /// Owner of each sphere when the list is cut into `ownerRanges` contiguous ranges of pairs
  /// (computeContactForces): the range that holds every pair of the sphere, -1 = a boundary
  /// sphere with pairs in several ranges. Computed on first use; buildIndex() clears it.
  std::vector<std::int16_t> owner;
  /// The ranges, cut at rows of about equal work (computeContactForces): range t holds the pairs
  /// [pairCut[t], pairCut[t + 1]), the rows of the spheres [sphereCut[t], sphereCut[t + 1])
  /// (ownerRanges + 1 entries each). Each thread zeroes, walks the wall entries of and
  /// integrates the spheres of its own range, so that what it writes stays in its core's cache.
  std::vector<std::int32_t> sphereCut, pairCut;
  /// Boundary spheres (owner -1): the range of a boundary sphere's first pair sums its own
  /// contributions to it in a slot of its own (partialSlot[s], -1 for the other spheres); range
  /// t's slots are [partialStart[t], partialStart[t + 1]), partialSphere[q] the sphere of slot q.
  /// The other ranges hold theirs back. The thread that integrates the sphere then sets its
  /// force to the slot's sum and adds the held results after it (partialApply: the slots
  /// grouped by the range of their spheres, [partialApplyStart[t], partialApplyStart[t + 1])).
  /// The sums are those of the pair order: the first range's contributions come first.
  std::vector<std::int32_t> partialSlot, partialStart, partialSphere, partialApplyStart, partialApply;
  /// Per range: the first pair that reaches one of its slots' spheres (its pair end if none).
  std::vector<std::int32_t> partialFirstPair;
  /// Spheres that one range owns (owner) but another's cut holds (a sphere without pairs of its
  /// own whose partners all lie before the cut): per range t, [lentStart[t], lentStart[t + 1])
  /// of lentSphere are those its cut holds, [keptStart[t], keptStart[t + 1]) of keptSphere
  /// those it owns. The owner zeroes them; the range that holds them waits for every range's
  /// pairs before it moves them (rangeWaits, with the ranges that apply slots).
  std::vector<std::int32_t> lentStart, lentSphere, keptStart, keptSphere;
  std::vector<std::uint8_t> rangeWaits;
  int ownerRanges = 0;
  std::size_t size() const { return first.size(); }
  void buildIndex(std::size_t sphereCount);
};

/// Sphere-wall candidate list: sorted by (sphere, wall).
struct WallPairList {
  std::vector<SphereIndex> sphere;
  std::vector<WallIndex> wall;
  std::vector<std::int32_t> rowStart;  ///< entries of sphere s: [rowStart[s], rowStart[s+1])
  /// Mesh walls: the triangles that entry e can touch until the next rebuild (within radius +
  /// reach + skin of the sphere at the rebuild; meshTriangles()), three shape-frame vertices each,
  /// triangles [triStart[e], triStart[e+1]). Empty for the other walls' entries. Derived from
  /// the positions and poses at the last rebuild (updateWallTriangles()).
  std::vector<std::int32_t> triStart;
  std::vector<Vec3> tri;
  std::size_t size() const { return sphere.size(); }
};

/// Up to cMaxWallFeatures simultaneous contact features of one sphere with one wall (faces of a
/// container box, mesh patches), each with its own history.
constexpr int cMaxWallFeatures = 3;
struct WallSlot {
  models::ContactHistory history;
  Vec3 normal = Vec3::Zero();   ///< last normal (matches mesh patches between steps)
  std::int32_t feature = -1;    ///< feature id (face index, -2 = mesh patch), -1 = empty
};
struct WallHistory {
  WallSlot slot[cMaxWallFeatures];
};

/// Contact history of the pair list as columns (models::ContactHistory split by use): the pair
/// filter reads only the state byte of every pair, the batch kernel only the spring of the
/// touching ones. The type C rolling spring is held only while a law of the table needs it
/// (reserveRolling); without it every rolling spring is zero. The same for the JKR contact radius
/// (reserveJkr), the warm start of models::jkrContactRadius.
struct PairHistory {
  std::vector<Vec3> xi;             ///< tangential spring (unit: m)
  std::vector<Vec3> rolling;        ///< type C spring torque (unit: N m); empty = all zero
  std::vector<double> jkrRadius;    ///< JKR contact radius of the last step (unit: m); empty = all zero
  std::vector<std::uint8_t> state;  ///< bit 0: active, bit 1: touched (ContactHistory's flags)

  bool active(std::size_t k) const { return (state[k] & 1) != 0; }
  /// n cleared entries; the rolling and JKR columns are kept if `withRolling`, `withJkr`.
  void reset(std::size_t n, bool withRolling, bool withJkr) {
    xi.assign(n, Vec3::Zero());
    state.assign(n, 0);
    rolling.assign(withRolling ? n : 0, Vec3::Zero());
    jkrRadius.assign(withJkr ? n : 0, 0.0);
  }
  void reserveRolling() { if (rolling.size() != state.size()) rolling.assign(state.size(), Vec3::Zero()); }
  void reserveJkr() { if (jkrRadius.size() != state.size()) jkrRadius.assign(state.size(), 0.0); }
  models::ContactHistory get(std::size_t k) const {
    models::ContactHistory h;
    h.xi = xi[k];
    if (!rolling.empty()) h.rolling = rolling[k];
    if (!jkrRadius.empty()) h.jkrRadius = jkrRadius[k];
    h.active = state[k] & 1;
    h.touched = (state[k] >> 1) & 1;
    return h;
  }
  /// Stores h; its rolling spring and JKR radius must be zero unless their columns are held.
  void set(std::size_t k, const models::ContactHistory& h) {
    xi[k] = h.xi;
    if (!rolling.empty()) rolling[k] = h.rolling;
    if (!jkrRadius.empty()) jkrRadius[k] = h.jkrRadius;
    state[k] = static_cast<std::uint8_t>((h.active ? 1 : 0) | (h.touched ? 2 : 0));
  }
  void clear(std::size_t k) {
    xi[k].setZero();
    if (!rolling.empty()) rolling[k].setZero();
    if (!jkrRadius.empty()) jkrRadius[k] = 0.0;
    state[k] = 0;
  }
  void release() { *this = PairHistory{}; }  ///< frees the columns (v = {} would keep their capacity)
};

/// Copies history of pairs present in both lists from `oldHist` into `newHist` (new list order).
void transferHistory(const PairList& oldList, const PairHistory& oldHist, const PairList& newList, PairHistory& newHist);
void transferWallHistory(const WallPairList& oldList, const std::vector<WallHistory>& oldHist,
                         const WallPairList& newList, std::vector<WallHistory>& newHist);

}  // namespace dem
