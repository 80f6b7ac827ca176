#pragma once
/// MultiContact::Merge (physics.md 4, option 3): one contact per body pair and normal cluster.
#include <cstdint>
#include <vector>

#include "dem/types.hpp"
#include "models/contact_types.hpp"

namespace dem {

struct WorldImpl;

/// One merged contact and its history. `key` names the body pair: (body A << 32) | body B with
/// A < B, or (body << 32) | cMergedWallBit | wall for a body-wall pair. The vector of them is kept
/// sorted by key (clusters of one key in the order they were found); `normal` matches a cluster to
/// its history from one step to the next.
struct MergedContact {
  std::uint64_t key = 0;
  Vec3 normal = Vec3::Zero();
  models::ContactHistory history;
  double elasticEnergy = 0.0;  ///< energy stored in the contact after the last force pass (unit: J)
};
constexpr std::uint64_t cMergedWallBit = std::uint64_t{1} << 31;

/// True when the element contacts of spheres i and j go through the merged pass (at least one of
/// them belongs to a multi-sphere body).
bool mergesPair(const WorldImpl& w, std::size_t i, std::size_t j);
bool mergesWallEntry(const WorldImpl& w, std::size_t sphere);

/// The merged pass: groups the touching element contacts of every merged body pair, clusters them
/// by normal (within settings.mergeAngle), evaluates one contact law per cluster at the
/// overlap-weighted contact point and adds its force and torque to the deepest element spheres
/// and to the wall loads. Serial and in key order, so bit-identical for any thread count. Returns
/// the number of merged contacts.
std::size_t computeMergedContacts(WorldImpl& w);

}  // namespace dem
