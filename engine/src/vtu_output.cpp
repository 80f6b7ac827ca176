// VTK XML unstructured-grid output (ASCII) for ParaView: particles as vertices with point data,
// walls as triangles at their current pose.
#include <fmt/format.h>

#include <fstream>

#include "dem/world.hpp"
#include "world_impl.hpp"

namespace dem {
namespace {

void vectors(std::ofstream& f, const char* name, const std::vector<Vec3>& v) {
  f << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& x : v) f << fmt::format("{:.9g} {:.9g} {:.9g}\n", x.x(), x.y(), x.z());
  f << "</DataArray>\n";
}

}  // namespace

std::expected<void, std::string> World::writeParticlesVtu(const std::string& path) const {
  const WorldImpl& w = *mImpl;
  std::ofstream f(path);
  if (!f) return std::unexpected("writeParticlesVtu: cannot open '" + path + "'");
  const SphereStore& s = w.spheres;
  const std::size_t n = s.size();
  std::vector<Vec3> vel(n), force(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto b = static_cast<std::size_t>(s.body[k]);
    vel[k] = s.motion[k].velocity;
    force[k] = w.bodies.force[b];
  }
  f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n";
  f << fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n<Points>\n", n, n);
  vectors(f, "Points", s.position);
  f << "</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) f << k << '\n';
  f << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) f << k + 1 << '\n';
  f << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) f << "1\n";
  f << "</DataArray>\n</Cells>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  f << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (double r : s.radius) f << fmt::format("{:.9g}\n", r);
  f << "</DataArray>\n";
  vectors(f, "velocity", vel);
  vectors(f, "force", force);
  f << "<DataArray type=\"Int32\" Name=\"clump_id\" format=\"ascii\">\n";
  for (auto b : s.body) f << b << '\n';
  f << "</DataArray>\n<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">\n";
  for (auto m : s.material) f << m << '\n';
  f << "</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  if (!f) return std::unexpected("writeParticlesVtu: write error on '" + path + "'");
  return {};
}

std::expected<void, std::string> World::writeWallsVtu(const std::string& path) const {
  const WorldImpl& w = *mImpl;
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  std::vector<int> wallId;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  if (!w.spheres.position.empty()) {
    lo = hi = w.spheres.position[0];
    for (const auto& p : w.spheres.position) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  }
  const double planeSize = std::max(1e-3, 1.5 * (hi - lo).norm());
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const std::size_t before = t.size();
    triangulateWall(w.walls[k], planeSize, v, t);
    wallId.insert(wallId.end(), t.size() - before, static_cast<int>(k));
  }
  std::ofstream f(path);
  if (!f) return std::unexpected("writeWallsVtu: cannot open '" + path + "'");
  f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n";
  f << fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n<Points>\n", v.size(), t.size());
  vectors(f, "Points", v);
  f << "</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& tri : t) f << tri[0] << ' ' << tri[1] << ' ' << tri[2] << '\n';
  f << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < t.size(); ++k) f << 3 * (k + 1) << '\n';
  f << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < t.size(); ++k) f << "5\n";
  f << "</DataArray>\n</Cells>\n<CellData Scalars=\"wall\">\n<DataArray type=\"Int32\" Name=\"wall\" format=\"ascii\">\n";
  for (int id : wallId) f << id << '\n';
  f << "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  if (!f) return std::unexpected("writeWallsVtu: write error on '" + path + "'");
  return {};
}

}  // namespace dem
