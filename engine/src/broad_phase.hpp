#pragma once
/// Broad phase: cell grid over the sphere AABBs (inflated by half the skin) -> sorted neighbour
/// pair list, and sphere-wall candidate list. O(N) for bounded size ratios; mixed sizes are
/// handled by inserting each sphere in every cell its AABB overlaps and emitting a pair only in
/// the cell that holds the lower corner of the two AABBs' intersection (so exactly once).
#include <vector>

#include "contact_cache.hpp"
#include "particle_store.hpp"
#include "walls.hpp"

namespace dem {

/// Rebuilds `pairs` (sorted by (i, j), i < j, spheres of one body excluded, pairs of two fixed
/// bodies excluded) with every pair closer than R_i + R_j + skin + reach.
void updateBroadPhase(const SphereStore& spheres, const BodyStore& bodies, double skin, double reach, int threads,
                      PairList& pairs);

/// Rebuilds `wallPairs`: every (sphere, wall) with a gap below skin + reach, sorted by (sphere, wall).
void updateWallCandidates(const SphereStore& spheres, const BodyStore& bodies, const std::vector<WallData>& walls,
                          double skin, double reach, int threads, WallPairList& wallPairs);

/// Fills wallPairs.triStart and .tri (the mesh entries' candidate triangles) from the sphere
/// positions and the wall poses at the last rebuild (`positionAtBuild`, WallData::poseAtBuild):
/// until the next rebuild a sphere moves at most `skin` relative to a wall (needsRebuild), so the
/// triangles within its radius + reach + skin then hold every triangle it can touch.
void updateWallTriangles(const std::vector<Vec3>& positionAtBuild, const SphereStore& spheres, const std::vector<WallData>& walls,
                         double skin, double reach, WallPairList& wallPairs);

}  // namespace dem
