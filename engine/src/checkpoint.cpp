// Exact binary checkpoint: every array that influences the next step is written raw, so a
// restarted run continues to the same bits (including contact history, neighbour lists, the
// positions at the last rebuild and the forces of the last step, which velocity Verlet needs).
#include <cstring>
#include <fstream>
#include <type_traits>

#include "broad_phase.hpp"
#include "dem/world.hpp"
#include "world_impl.hpp"

namespace dem {
namespace {

constexpr char cMagic[8] = {'S', 'L', 'D', 'E', 'M', 'C', 'K', '6'};  // last byte: format version

struct Writer {
  std::ofstream out;
  template <class T> void pod(const T& v) { out.write(reinterpret_cast<const char*>(&v), sizeof(T)); }
  template <class T> void vec(const std::vector<T>& v) {
    const std::uint64_t n = v.size();
    pod(n);
    if (n) out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  }
};

struct Reader {
  std::ifstream in;
  bool ok = true;
  template <class T> void pod(T& v) { if (!in.read(reinterpret_cast<char*>(&v), sizeof(T))) ok = false; }
  template <class T> void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (!ok || n > (std::uint64_t{1} << 34)) { ok = false; return; }
    v.resize(n);
    if (n && !in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)))) ok = false;
  }
};

template <class IO, class W, class SS, class BS>
void fields(IO& io, W& w, SS& s, BS& b) {
  io.pod(w.time); io.pod(w.stepCount); io.pod(w.skin); io.pod(w.reach); io.pod(w.wallReachRadius); io.pod(w.minRadius);
  io.pod(w.wallWork); io.pod(w.energyInput); io.pod(w.dissipatedCarry); io.pod(w.settings.timeStep);
  s.forEachColumn([&](auto& c) { io.vec(c); });
  b.forEachColumn([&](auto& c) { io.vec(c); });
  io.vec(w.pairs.first); io.vec(w.pairs.second); io.vec(w.history.xi); io.vec(w.history.rolling); io.vec(w.history.jkrRadius); io.vec(w.history.state);
  io.vec(w.wallPairs.sphere); io.vec(w.wallPairs.wall); io.vec(w.wallPairs.rowStart); io.vec(w.wallHistory);
  io.vec(w.wallForces.force); io.vec(w.wallForces.torque); io.vec(w.wallForces.wallTorque);
  io.vec(w.positionAtBuild);
  w.bonds.forEachColumn([&](auto& c) { io.vec(c); });
  io.vec(w.bondFormed); io.pod(w.brokenBonds);
  io.vec(w.merged);
}

}  // namespace

std::expected<void, std::string> World::saveCheckpoint(const std::string& path) const {
  const WorldImpl& w = *mImpl;
  if (!w.forcesValid) return std::unexpected("saveCheckpoint: take at least one step after the last change before saving ('" + path + "')");
  Writer io;
  io.out.open(path, std::ios::binary | std::ios::trunc);
  if (!io.out) return std::unexpected("saveCheckpoint: cannot open '" + path + "' for writing");
  io.out.write(cMagic, sizeof cMagic);
  const std::uint64_t nm = w.materials.size(), nw = w.walls.size();
  io.pod(nm);
  io.pod(nw);
  fields(io, w, w.spheres, w.bodies);
  for (const auto& wall : w.walls) {
    const Mat3 r = wall.state.pose.linear();
    const Vec3 t = wall.state.pose.translation();
    const Mat3 rb = wall.poseAtBuild.linear();
    const Vec3 tb = wall.poseAtBuild.translation();
    io.pod(r); io.pod(t); io.pod(rb); io.pod(tb);
    io.pod(wall.state.velocity); io.pod(wall.state.angularVelocity); io.pod(wall.load.force); io.pod(wall.load.torque);
  }
  if (!io.out) return std::unexpected("saveCheckpoint: write error on '" + path + "'");
  return {};
}

std::expected<void, std::string> World::loadCheckpoint(const std::string& path) {
  WorldImpl& w = *mImpl;
  Reader io;
  io.in.open(path, std::ios::binary);
  if (!io.in) return std::unexpected("loadCheckpoint: cannot open '" + path + "'");
  char magic[8];
  io.in.read(magic, sizeof magic);
  if (!io.in || std::memcmp(magic, cMagic, sizeof magic - 1) != 0) return std::unexpected("loadCheckpoint: '" + path + "' is not a seedlab engine checkpoint");
  if (magic[7] != cMagic[7])
    return std::unexpected("loadCheckpoint: '" + path + "' has checkpoint format " + std::string(1, magic[7]) + ", this build reads format " +
                           std::string(1, cMagic[7]) + " (it was written by another seedlab version; rerun from the start)");
  std::uint64_t nm = 0, nw = 0;
  io.pod(nm);
  io.pod(nw);
  if (nm != w.materials.size()) return std::unexpected("loadCheckpoint: '" + path + "' has " + std::to_string(nm) + " materials, this world " + std::to_string(w.materials.size()));
  if (nw != w.walls.size()) return std::unexpected("loadCheckpoint: '" + path + "' has " + std::to_string(nw) + " walls, this world " + std::to_string(w.walls.size()));
  fields(io, w, w.spheres, w.bodies);
  for (auto& wall : w.walls) {
    Mat3 r, rb;
    Vec3 t, tb;
    io.pod(r); io.pod(t); io.pod(rb); io.pod(tb);
    wall.state.pose.linear() = r;
    wall.state.pose.translation() = t;
    wall.poseAtBuild.linear() = rb;
    wall.poseAtBuild.translation() = tb;
    wall.refresh();
    io.pod(wall.state.velocity); io.pod(wall.state.angularVelocity); io.pod(wall.load.force); io.pod(wall.load.torque);
  }
  const std::size_t np = w.pairs.first.size();
  bool bondsAligned = true;
  w.bonds.forEachColumn([&](const auto& c) { bondsAligned = bondsAligned && c.size() == w.bonds.size(); });
  const bool aligned = w.pairs.second.size() == np && w.history.xi.size() == np && w.history.state.size() == np &&
                       (w.history.rolling.empty() || w.history.rolling.size() == np) &&
                       (w.history.jkrRadius.empty() || w.history.jkrRadius.size() == np) && bondsAligned;
  if (!io.ok || !aligned) return std::unexpected("loadCheckpoint: '" + path + "' is truncated or corrupt");
  w.pairs.buildIndex(w.spheres.size());
  // The mesh entries' candidate triangles are derived from the state at the last rebuild, which
  // the checkpoint holds (positionAtBuild, poseAtBuild, skin, reach).
  for (const SphereIndex si : w.wallPairs.sphere)
    if (static_cast<std::size_t>(si) >= w.positionAtBuild.size()) return std::unexpected("loadCheckpoint: '" + path + "' is truncated or corrupt");
  updateWallTriangles(w.positionAtBuild, w.spheres, w.walls, w.skin, w.reach, w.wallPairs);
  w.bondOwnerRanges = 0;  // the bonds' owners are recomputed for the loaded bonds
  w.liveValid = false;
  w.oldPairs = PairList{};
  w.oldHistory.release();
  w.oldWallPairs = WallPairList{};
  w.oldWallHistory.clear();
  w.tableDirty = true;
  w.rebuildTable();
  // rebuildTable resets the formation flags' size only; the loaded flags stay.
  w.dtChecked = false;
  w.needRebuild = false;
  w.forcesValid = true;
  return {};
}

}  // namespace dem
