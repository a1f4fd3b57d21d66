// Legacy VTK unstructured grids (.vtk; "VTK File Formats", legacy format), ASCII or BINARY
// (big-endian): POINTS, CELLS in the layout up to 4.2 or in 5.1's OFFSETS/CONNECTIVITY, and
// CELL_TYPES; attribute data (POINT_DATA, CELL_DATA) ends the read.
#include "sim/mesh/mesh_text.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace fras::sim::detail {
namespace {

class VtkLegacyReader {
 public:
  explicit VtkLegacyReader(const std::filesystem::path& path) : in_(read_mesh_file(path), path.string()) {
    mesh_.source = path.string();
  }

  TetMesh read() {
    read_header();
    bool have_points = false, have_cells = false;
    while (!in_.at_end()) {
      const std::string keyword = in_.token("a VTK keyword");
      if (keyword == "POINTS") {
        read_points();
        have_points = true;
      } else if (keyword == "CELLS") {
        read_cells();
        have_cells = true;
      } else if (keyword == "CELL_TYPES") {
        read_cell_types();
      } else if (keyword == "POINT_DATA" || keyword == "CELL_DATA") {
        break;  // attribute data is not needed
      } else {
        in_.fail(fmt::format("unexpected keyword '{}'", keyword));
      }
    }
    if (!have_points || !have_cells) in_.fail("missing POINTS or CELLS");
    return tetrahedra();
  }

 private:
  void read_header() {
    const std::string header = in_.rest_of_line();
    if (header.rfind("# vtk DataFile", 0) != 0) in_.fail("expected '# vtk DataFile Version ...'");
    in_.rest_of_line();  // title
    const std::string encoding = in_.token("ASCII or BINARY");
    if (encoding != "ASCII" && encoding != "BINARY")
      in_.fail(fmt::format("expected ASCII or BINARY, got '{}'", encoding));
    binary_ = encoding == "BINARY";
    in_.expect("DATASET");
    const std::string dataset = in_.token("UNSTRUCTURED_GRID");
    if (dataset != "UNSTRUCTURED_GRID")
      in_.fail(fmt::format("expected UNSTRUCTURED_GRID, got '{}'", dataset));
  }

  /// `count` integers of VTK type `type` (int32 unless vtktypeint64 or long, when binary).
  void read_ints(long long count, const std::string& type, std::vector<long long>& out) {
    out.resize(in_.count_within(count, binary_ ? 4 : 2, "the number of integers"));
    if (binary_) in_.skip_one_newline();  // the data starts on the line after its keyword
    for (auto& v : out) {
      if (!binary_) {
        v = in_.integer("a cell index");
      } else if (type == "vtktypeint64" || type == "long") {
        v = in_.binary<std::int64_t>(true);
      } else {
        v = in_.binary<std::int32_t>(true);
      }
    }
  }

  void read_points() {
    const long long n = in_.integer("the number of points");
    const std::string type = in_.token("the point data type");
    if (type != "float" && type != "double") in_.fail(fmt::format("point type '{}' not supported", type));
    if (binary_) in_.skip_one_newline();
    mesh_.rest_mm.resize(in_.count_within(n, binary_ ? 12 : 6, "the number of points"));
    for (auto& p : mesh_.rest_mm) {
      for (int k = 0; k < 3; ++k) {
        if (!binary_) {
          p[k] = in_.real("a point coordinate");
        } else {
          p[k] = type == "float" ? static_cast<double>(in_.binary<float>(true)) : in_.binary<double>(true);
        }
      }
    }
  }

  void read_cells() {
    const long long a = in_.integer("the number of cells");
    const long long b = in_.integer("the size of the cell list");
    const bool vtk51 = binary_ ? in_.peek("\nOFFSETS") : (in_.skip_space(), in_.peek("OFFSETS"));
    if (vtk51) {
      // VTK 5.1: "CELLS nOffsets nConnectivity", then OFFSETS and CONNECTIVITY arrays.
      in_.expect("OFFSETS");
      const std::string type = in_.token("the offset type");
      read_ints(a, type, offsets_);
      in_.expect("CONNECTIVITY");
      const std::string ctype = in_.token("the connectivity type");
      read_ints(b, ctype, connectivity_);
      return;
    }
    // VTK up to 4.2: per cell, the node count then the node indices (b integers in all).
    std::vector<long long> flat;
    read_ints(b, "int", flat);
    offsets_.push_back(0);
    std::size_t k = 0;
    for (long long cell = 0; cell < a; ++cell) {
      if (k >= flat.size()) in_.fail("CELLS list shorter than the number of cells");
      const long long count = flat[k++];
      if (count < 0 || k + static_cast<std::size_t>(count) > flat.size())
        in_.fail("CELLS list shorter than its declared size");
      for (long long j = 0; j < count; ++j) connectivity_.push_back(flat[k++]);
      offsets_.push_back(static_cast<long long>(connectivity_.size()));
    }
  }

  void read_cell_types() {
    const long long n = in_.integer("the number of cell types");
    std::vector<long long> raw;
    read_ints(n, "int", raw);
    types_.assign(raw.begin(), raw.end());
  }

  /// The cells of type 10 (tetra) as the mesh's tets, and its surfaces from the normals.
  TetMesh tetrahedra() {
    if (types_.size() + 1 != offsets_.size()) in_.fail("CELL_TYPES count does not match CELLS");
    for (std::size_t c = 0; c < types_.size(); ++c) {
      if (types_[c] != 10) continue;
      const long long begin = offsets_[c], end = offsets_[c + 1];
      // Compared before subtracting: offsets come from the file (end − begin overflowed; fuzz_mesh_vtk).
      if (begin < 0 || end < begin || end > static_cast<long long>(connectivity_.size()) ||
          end - begin != 4) {
        throw InputError(fmt::format("{}: cell {}: a tetra (type 10) needs 4 nodes", mesh_.source, c));
      }
      std::array<int, 4> tet{};
      for (int k = 0; k < 4; ++k)
        tet[static_cast<std::size_t>(k)] =
            static_cast<int>(connectivity_[static_cast<std::size_t>(begin + k)]);
      mesh_.tets.push_back(tet);
    }
    if (mesh_.tets.empty())
      throw InputError(fmt::format("{}: no tetrahedra (VTK cell type 10) in the mesh", mesh_.source));
    assign_surfaces_by_normals(mesh_);
    return std::move(mesh_);
  }

  Cursor in_;
  bool binary_ = false;
  TetMesh mesh_;
  std::vector<long long> offsets_, connectivity_;
  std::vector<int> types_;
};

}  // namespace

TetMesh read_vtk_legacy(const std::filesystem::path& path) {
  return VtkLegacyReader(path).read();
}

}  // namespace fras::sim::detail
