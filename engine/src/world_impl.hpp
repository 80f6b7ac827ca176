#pragma once
/// Internal state of dem::World (never included outside engine/src).
#include <functional>
#include <vector>

#include "bonds.hpp"
#include "contact_cache.hpp"
#include "dem/world.hpp"
#include "merged_contacts.hpp"
#include "models/contact_types.hpp"
#include "models/hertz_batch.hpp"
#include "particle_store.hpp"
#include "walls.hpp"

namespace dem {

/// Mixed parameters of every material pair, row-major [a * count + b].
struct PairTable {
  std::size_t count = 0;
  std::vector<models::PairParams> params;
  models::HertzParamColumns columns;  ///< params as columns for the batch kernel
  std::vector<std::uint8_t> batchable;  ///< 1: models::batchable(params[q]), 2: models::jkrBatchable, 0: neither
  bool anyTypeC = false;                ///< a law with the type C rolling spring (PairHistory::rolling)
  bool anyJkr = false;                  ///< a JKR law (PairHistory::jkrRadius)
  /// The row-major index of the pair (a, b): params, columns and batchable.
  std::size_t index(MaterialId a, MaterialId b) const { return static_cast<std::size_t>(a) * count + static_cast<std::size_t>(b); }
  const models::PairParams& at(MaterialId a, MaterialId b) const { return params[index(a, b)]; }
};

/// One pair's force and torque on a boundary sphere (PairList::owner), held back by its range
/// and added after the parallel pass, in range order.
struct Contribution {
  std::int32_t sphere = 0;
  Vec3 force = Vec3::Zero();   ///< (unit: N)
  Vec3 torque = Vec3::Zero();  ///< about the sphere centre (unit: N m)
};

/// Adds the held contributions to their spheres, range by range and in order within each (the
/// boundary spheres of the contact pass and of the bond update).
inline void addHeld(SphereStore& s, const std::vector<std::vector<Contribution>>& held) {
  for (const auto& h : held)
    for (const Contribution& c : h) {
      s.force[static_cast<std::size_t>(c.sphere)] += c.force;
      s.torque[static_cast<std::size_t>(c.sphere)] += c.torque;
    }
}

/// Per wall-entry outputs.
struct WallPairForces {
  std::vector<Vec3> force;      ///< on the sphere (unit: N)
  std::vector<Vec3> torque;     ///< about the sphere centre (unit: N m)
  std::vector<Vec3> wallTorque; ///< torque on the wall about its origin (unit: N m)
};

/// Fixed bodies that follow a prescribed rigid motion (World::addKinematicGroup).
struct KinematicGroup {
  std::vector<BodyIndex> bodies;
  std::vector<Pose> local;  ///< body pose relative to the motion's pose at registration
  std::function<WallState(double)> motion;
};

struct WorldImpl {
  WorldSettings settings;
  std::vector<Material> materials;
  std::vector<std::vector<std::optional<InteractionParams>>> interactions;
  PairTable table;
  bool tableDirty = true;

  std::vector<std::optional<BondParams>> bondTable;  ///< [a * count + b], a <= b
  std::vector<std::uint8_t> bondFormed;             ///< bonds of the pair were formed
  BondStore bonds;
  std::vector<double> bondParams;  ///< bondTable as columns for the bond kernel: S_n, S_t, sigma_c, tau_c, bondTable.size() each (rebuildTable)
  /// computeBondForces on several threads: the range of bond batches that holds every bond of a
  /// sphere (-1: a boundary sphere, -2: no bonds), for bondOwnerRanges ranges of bondOwnerBonds bonds.
  std::vector<std::int16_t> bondOwner;
  int bondOwnerRanges = 0;
  std::size_t bondOwnerBonds = 0;
  std::vector<std::vector<Contribution>> bondHeld;  ///< per range: the loads for boundary spheres
  std::size_t brokenBonds = 0;

  SphereStore spheres;
  BodyStore bodies;
  std::vector<WallData> walls;
  mutable std::vector<WallView> wallViews;

  // Neighbour lists and contact cache (double-buffered).
  PairList pairs, oldPairs;
  PairHistory history, oldHistory;
  std::vector<std::vector<Contribution>> boundary;  ///< per pair range (computeContactForces)
  std::vector<Vec3> partialForce, partialTorque;    ///< per boundary slot (PairList::partialSlot)
  /// The threads' shares of the contact pass's modelled work (PairList::sphereCut), corrected
  /// from the time each thread was busy: which core is slower on which part of the bed is not
  /// in the model (lines another core holds, the integration in the pass). Only how fast the
  /// step runs depends on them, not its bits.
  struct RangeBalance {
    struct alignas(64) Busy {
      double seconds = 0.0;
    };
    std::vector<double> share;  ///< per range, summing to 1; empty: equal shares
    std::vector<Busy> busy;     ///< per range, over the passes since the last correction
    int passes = 0;
  } balance;
  std::vector<double> pairScale, pairDampScale;   ///< multi-contact weights per pair (physics.md 4)
  std::vector<double> wallScale, wallDampScale;   ///< per wall entry x cMaxWallFeatures
  WallPairList wallPairs, oldWallPairs;
  std::vector<WallHistory> wallHistory, oldWallHistory;
  std::vector<KinematicGroup> kinematic;
  std::vector<MergedContact> merged;              ///< MultiContact::Merge contacts, sorted by key
  WallPairForces wallForces;
  std::vector<int> wallCount;  ///< contacts of each wall entry in the last contact pass
  std::vector<std::int32_t> bodyCut;  ///< threads' body ranges for the integration (threadBodyCut)
  std::vector<Vec3> positionAtBuild;
  // Spheres and bodies the per-step passes visit (updateLiveSets): a frozen sphere that is in no
  // pair, wall entry or bond has zero force until the next rebuild, and one that no motion moves
  // needs no displacement check. Empty lists with the *All flags set mean every index.
  std::vector<std::int32_t> liveSpheres, liveBodies, movingSpheres;
  bool liveAll = true, movingAll = true;
  bool allLone = false;    ///< every sphere is a lone sphere (SphereStore::simple), set with the live sets
  /// Every sphere is live and body k is the lone sphere k: the body force and torque columns are
  /// the sphere columns, so accumulateBodyForces swaps them instead of copying (set with the live sets).
  bool swapForces = false;
  /// A bed of at least WorldSettings::prefetchSpheres spheres, whose columns outgrow the cache:
  /// the pair loop prefetches, the first half streams the motion records (the same bits).
  bool largeBed() const { return static_cast<std::int64_t>(spheres.size()) >= settings.prefetchSpheres; }
  bool liveValid = false;  ///< false after a rebuild, a restart or a change of the particle set
  bool needRebuild = true;
  bool kickPending = false;  ///< the last step left its second half kick to the next (World::steps)
  /// The last step's contact pass also ran this step's first half (FusedDrift, World::steps):
  /// driftPlaced is its result, driftMoved2 the largest squared displacement since the rebuild.
  bool drifted = false, driftPlaced = true;
  double driftMoved2 = 0.0;
  double skin = 0.0;
  double reach = 0.0;            ///< extra detection reach beyond touch (JKR) (unit: m)
  double wallReachRadius = 0.0;  ///< max distance of any point of interest from a wall origin (m)

  double time = 0.0;
  std::int64_t stepCount = 0;
  bool forcesValid = false;
  bool dtChecked = false;
  double minRadius = 0.0;
  double mergeCos = 0.94;  ///< cos(settings.mergeAngle)

  // Energy bookkeeping.
  double elasticEnergy = 0.0;
  double dissipated = 0.0;
  double wallWork = 0.0;
  double dissipatedCarry = 0.0;  ///< dissipation before the last change of particles (J)
  double energyInput = 0.0;     ///< mechanical energy + dissipation at the last reset (J)

  std::vector<ContactEvent> events;
  std::size_t activeContacts = 0;
  PhaseTimes times;

  void rebuildTable();
  void shrink();  ///< release spare vector capacity (after particles were added)
  double autoSkin() const;
};

}  // namespace dem
