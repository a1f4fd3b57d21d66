// The mesh writers of mesh_io.hpp: Gmsh MSH 4.1 (ASCII and binary), VTU (ascii) and legacy VTK
// (ASCII 4.2 and big-endian BINARY 5.1).
#include "sim/mesh/mesh_io.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <fstream>
#include <map>
#include <vector>

namespace fras::sim {
namespace {

/// Boundary triangles (outward orientation) whose three nodes are all in `nodes`.
std::vector<std::array<int, 3>> surface_triangles(const TetMesh& mesh, const std::vector<int>& nodes) {
  static constexpr std::array<std::array<int, 3>, 4> kFaces{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
  std::vector<char> in_set(mesh.rest_mm.size(), 0);
  for (int v : nodes) in_set[static_cast<std::size_t>(v)] = 1;
  std::map<std::array<int, 3>, std::pair<int, std::array<int, 3>>> faces;
  for (const auto& tet : mesh.tets) {
    for (const auto& f : kFaces) {
      std::array<int, 3> oriented{tet[static_cast<std::size_t>(f[0])], tet[static_cast<std::size_t>(f[1])],
                                  tet[static_cast<std::size_t>(f[2])]};
      auto key = oriented;
      std::sort(key.begin(), key.end());
      ++faces.try_emplace(key, 0, oriented).first->second.first;
    }
  }
  std::vector<std::array<int, 3>> out;
  for (const auto& [key, value] : faces) {
    if (value.first == 1 && in_set[static_cast<std::size_t>(key[0])] &&
        in_set[static_cast<std::size_t>(key[1])] && in_set[static_cast<std::size_t>(key[2])]) {
      out.push_back(value.second);
    }
  }
  return out;
}

/// Writes `value`'s bytes, big-endian if asked, else in the machine's order.
template <typename T>
void put_bytes(std::ostream& out, T value, bool big_endian = false) {
  if (big_endian && std::endian::native == std::endian::little) {
    auto* bytes = reinterpret_cast<unsigned char*>(&value);
    std::reverse(bytes, bytes + sizeof(T));
  }
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

std::ofstream open_mesh_for_writing(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
  out.precision(17);
  return out;
}

/// $Entities: surfaces 1 (top, physical 2) and 2 (bottom, physical 3), volume 1 (physical 1),
/// each with the mesh's bounding box.
void write_msh_entities(std::ostream& out, const TetMesh& mesh, bool binary) {
  const RestBounds extent = rest_bounds(mesh);
  const Vec3 &lo = extent.low_mm, &hi = extent.high_mm;
  out << "$Entities\n";
  if (binary) {
    for (std::uint64_t c : {0, 0, 2, 1}) put_bytes<std::uint64_t>(out, c);
    const auto entity = [&](int tag, int phys, std::vector<int> bounds) {
      put_bytes<int>(out, tag);
      for (int k = 0; k < 3; ++k) put_bytes<double>(out, lo[k]);
      for (int k = 0; k < 3; ++k) put_bytes<double>(out, hi[k]);
      put_bytes<std::uint64_t>(out, 1);
      put_bytes<int>(out, phys);
      put_bytes<std::uint64_t>(out, bounds.size());
      for (int b : bounds) put_bytes<int>(out, b);
    };
    entity(1, 2, {});
    entity(2, 3, {});
    entity(1, 1, {1, -2});
    out << "\n";
  } else {
    const std::string box = fmt::format("{} {} {} {} {} {}", lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z());
    out << "0 0 2 1\n1 " << box << " 1 2 0\n2 " << box << " 1 3 0\n1 " << box << " 1 1 2 1 -2\n";
  }
  out << "$EndEntities\n";
}

/// $Nodes: one block in volume 1, tags 1..n.
void write_msh_nodes(std::ostream& out, const TetMesh& mesh, bool binary) {
  const auto n = static_cast<std::uint64_t>(mesh.rest_mm.size());
  out << "$Nodes\n";
  if (binary) {
    for (std::uint64_t v : {std::uint64_t{1}, n, std::uint64_t{1}, n}) put_bytes<std::uint64_t>(out, v);
    put_bytes<int>(out, 3);
    put_bytes<int>(out, 1);
    put_bytes<int>(out, 0);
    put_bytes<std::uint64_t>(out, n);
    for (std::uint64_t i = 1; i <= n; ++i) put_bytes<std::uint64_t>(out, i);
    for (const auto& p : mesh.rest_mm) {
      for (int k = 0; k < 3; ++k) put_bytes<double>(out, p[k]);
    }
    out << "\n";
  } else {
    out << "1 " << n << " 1 " << n << "\n3 1 0 " << n << "\n";
    for (std::uint64_t i = 1; i <= n; ++i) out << i << "\n";
    for (const auto& p : mesh.rest_mm) out << p.x() << " " << p.y() << " " << p.z() << "\n";
  }
  out << "$EndNodes\n";
}

/// $Elements: the top and bottom triangles (surface entities 1 and 2), then the tets (volume 1),
/// tagged 1.. in that order.
void write_msh_elements(std::ostream& out, const TetMesh& mesh, bool binary) {
  const auto top = surface_triangles(mesh, mesh.top_nodes);
  const auto bottom = surface_triangles(mesh, mesh.bottom_nodes);
  const std::uint64_t total = static_cast<std::uint64_t>(mesh.tets.size()) + top.size() + bottom.size();
  std::uint64_t tag = 1;
  out << "$Elements\n";
  if (binary) {
    for (std::uint64_t v : {std::uint64_t{3}, total, std::uint64_t{1}, total})
      put_bytes<std::uint64_t>(out, v);
    const auto block = [&](int dim, int entity, int type, const auto& cells) {
      put_bytes<int>(out, dim);
      put_bytes<int>(out, entity);
      put_bytes<int>(out, type);
      put_bytes<std::uint64_t>(out, cells.size());
      for (const auto& cell : cells) {
        put_bytes<std::uint64_t>(out, tag++);
        for (int v : cell) put_bytes<std::uint64_t>(out, static_cast<std::uint64_t>(v) + 1);
      }
    };
    block(2, 1, 2, top);
    block(2, 2, 2, bottom);
    block(3, 1, 4, mesh.tets);
    out << "\n";
  } else {
    out << "3 " << total << " 1 " << total << "\n";
    const auto block = [&](int dim, int entity, int type, const auto& cells) {
      out << dim << " " << entity << " " << type << " " << cells.size() << "\n";
      for (const auto& cell : cells) {
        out << tag++;
        for (int v : cell) out << " " << v + 1;
        out << "\n";
      }
    };
    block(2, 1, 2, top);
    block(2, 2, 2, bottom);
    block(3, 1, 4, mesh.tets);
  }
  out << "$EndElements\n";
}

}  // namespace

namespace detail {

void write_vtu_cells_and_close(std::ostream& out, const TetMesh& mesh) {
  for (const auto& t : mesh.tets) out << t[0] << " " << t[1] << " " << t[2] << " " << t[3] << "\n";
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t e = 0; e < mesh.tets.size(); ++e) out << 4 * (e + 1) << "\n";
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t e = 0; e < mesh.tets.size(); ++e) out << "10\n";
  out << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}

}  // namespace detail

void write_msh(const TetMesh& mesh, const std::filesystem::path& path, bool binary) {
  auto out = open_mesh_for_writing(path);
  out << "$MeshFormat\n4.1 " << (binary ? 1 : 0) << " 8\n";
  if (binary) {
    put_bytes<int>(out, 1);
    out << "\n";
  }
  out << "$EndMeshFormat\n$PhysicalNames\n3\n2 2 \"top\"\n2 3 \"bottom\"\n3 1 "
         "\"tissue\"\n$EndPhysicalNames\n";
  write_msh_entities(out, mesh, binary);
  write_msh_nodes(out, mesh, binary);
  write_msh_elements(out, mesh, binary);
}

void write_vtu(const TetMesh& mesh, const std::filesystem::path& path) {
  auto out = open_mesh_for_writing(path);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
         "byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << mesh.rest_mm.size() << "\" NumberOfCells=\""
      << mesh.tets.size()
      << "\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& p : mesh.rest_mm) out << p.x() << " " << p.y() << " " << p.z() << "\n";
  out << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
  detail::write_vtu_cells_and_close(out, mesh);
}

void write_vtk(const TetMesh& mesh, const std::filesystem::path& path, bool binary) {
  auto out = open_mesh_for_writing(path);
  if (!binary) {
    out << "# vtk DataFile Version 4.2\nfras tissue mesh\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS "
        << mesh.rest_mm.size() << " double\n";
    for (const auto& p : mesh.rest_mm) out << p.x() << " " << p.y() << " " << p.z() << "\n";
    out << "CELLS " << mesh.tets.size() << " " << 5 * mesh.tets.size() << "\n";
    for (const auto& t : mesh.tets) out << "4 " << t[0] << " " << t[1] << " " << t[2] << " " << t[3] << "\n";
    out << "CELL_TYPES " << mesh.tets.size() << "\n";
    for (std::size_t e = 0; e < mesh.tets.size(); ++e) out << "10\n";
    return;
  }
  // Binary: VTK 5.1 layout (OFFSETS / CONNECTIVITY), big-endian as the format requires.
  out << "# vtk DataFile Version 5.1\nfras tissue mesh\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS "
      << mesh.rest_mm.size() << " double\n";
  for (const auto& p : mesh.rest_mm) {
    for (int k = 0; k < 3; ++k) put_bytes<double>(out, p[k], true);
  }
  out << "\nCELLS " << mesh.tets.size() + 1 << " " << 4 * mesh.tets.size() << "\nOFFSETS vtktypeint64\n";
  for (std::size_t e = 0; e <= mesh.tets.size(); ++e)
    put_bytes<std::int64_t>(out, static_cast<std::int64_t>(4 * e), true);
  out << "\nCONNECTIVITY vtktypeint64\n";
  for (const auto& t : mesh.tets) {
    for (int v : t) put_bytes<std::int64_t>(out, v, true);
  }
  out << "\nCELL_TYPES " << mesh.tets.size() << "\n";
  for (std::size_t e = 0; e < mesh.tets.size(); ++e) put_bytes<std::int32_t>(out, 10, true);
  out << "\n";
}

}  // namespace fras::sim
