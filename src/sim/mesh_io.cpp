#include "sim/mesh_io.hpp"

#include "core/errors.hpp"
#include "sim/vtu_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

namespace fras::sim {
namespace {

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the mesh file", path.string()));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

/// A cursor over a whole file that reads text tokens (tracking the line) and raw binary values.
class Cursor {
 public:
  Cursor(std::string data, std::string name) : data_(std::move(data)), name_(std::move(name)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}: line {}: {}", name_, line_at(pos_), what));
  }
  int line_at(std::size_t pos) const {
    return 1 + static_cast<int>(std::count(
                   data_.begin(), data_.begin() + static_cast<std::ptrdiff_t>(std::min(pos, data_.size())),
                   '\n'));
  }
  bool at_end() {
    skip_space();
    return pos_ >= data_.size();
  }
  void skip_space() {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
  }
  std::string token(const char* expected) {
    skip_space();
    if (pos_ >= data_.size()) fail(fmt::format("unexpected end of file, expected {}", expected));
    const std::size_t start = pos_;
    while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    return data_.substr(start, pos_ - start);
  }
  /// The rest of the current line (without the newline).
  std::string rest_of_line() {
    const std::size_t start = pos_;
    while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
    std::string line = data_.substr(start, pos_ - start);
    if (pos_ < data_.size()) ++pos_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return line;
  }
  long long integer(const char* expected) {
    const std::string t = token(expected);
    std::size_t used = 0;
    long long value = 0;
    try {
      value = std::stoll(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || t.empty()) fail(fmt::format("expected {} (an integer), got '{}'", expected, t));
    return value;
  }
  double real(const char* expected) {
    const std::string t = token(expected);
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || t.empty()) fail(fmt::format("expected {} (a number), got '{}'", expected, t));
    return value;
  }
  void expect(const std::string& word) {
    const std::string t = token(word.c_str());
    if (t != word) fail(fmt::format("expected '{}', got '{}'", word, t));
  }
  template <typename T>
  T binary(bool big_endian = false) {
    if (pos_ + sizeof(T) > data_.size()) {
      throw InputError(fmt::format("{}: byte {}: unexpected end of binary data", name_, pos_));
    }
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    if (big_endian && std::endian::native == std::endian::little) {
      auto* bytes = reinterpret_cast<unsigned char*>(&value);
      std::reverse(bytes, bytes + sizeof(T));
    }
    pos_ += sizeof(T);
    return value;
  }
  bool peek(const std::string& word) const { return data_.compare(pos_, word.size(), word) == 0; }
  void skip_one_newline() {
    if (pos_ < data_.size() && data_[pos_] == '\r') ++pos_;
    if (pos_ < data_.size() && data_[pos_] == '\n') ++pos_;
  }
  /// Moves past the next occurrence of `marker`.
  void skip_past(const std::string& marker) {
    const std::size_t found = data_.find(marker, pos_);
    if (found == std::string::npos) fail(fmt::format("missing '{}'", marker));
    pos_ = found + marker.size();
  }
  const std::string& name() const { return name_; }
  std::size_t pos() const { return pos_; }
  /// Fails unless `count` items of at least `min_bytes` bytes each fit in the rest of the file, so
  /// that a corrupt count never sizes an allocation (found by fuzz/fuzz_mesh.cpp: a node count of
  /// 2⁶³ threw std::length_error).
  std::size_t count_within(long long count, std::size_t min_bytes, const char* what) const {
    const std::size_t left = pos_ < data_.size() ? data_.size() - pos_ : 0;
    if (count < 0 || static_cast<unsigned long long>(count) > left / min_bytes) {
      fail(fmt::format("{} {}: expected a count in [0, {}], what the rest of the file can hold", what, count,
                       left / min_bytes));
    }
    return static_cast<std::size_t>(count);
  }

 private:
  std::string data_;
  std::string name_;
  std::size_t pos_ = 0;
};

int msh_nodes_per_element(int type) {
  static const std::map<int, int> kNodes{{1, 2},   {2, 3},   {3, 4},   {4, 4},  {5, 8},   {6, 6},
                                         {7, 5},   {8, 3},   {9, 6},   {10, 9}, {11, 10}, {12, 27},
                                         {13, 18}, {14, 14}, {15, 1},  {16, 8}, {17, 20}, {18, 15},
                                         {19, 13}, {20, 9},  {21, 10}, {26, 4}, {29, 20}, {36, 16}};
  const auto it = kNodes.find(type);
  return it == kNodes.end() ? -1 : it->second;
}

TetMesh read_msh(const std::filesystem::path& path) {
  Cursor in(read_file(path), path.string());
  bool binary = false;
  std::map<std::pair<int, int>, std::string> physical_names;         // (dim, tag) → name
  std::map<std::pair<int, int>, std::vector<int>> entity_physicals;  // (dim, entity) → tags
  std::unordered_map<long long, int> node_index;
  TetMesh mesh;
  mesh.source = path.string();
  std::set<int> top, bottom;
  bool have_format = false, have_nodes = false, have_elements = false;

  while (!in.at_end()) {
    const std::string section = in.token("a section like $Nodes");
    if (section.empty() || section[0] != '$')
      in.fail(fmt::format("expected a section header, got '{}'", section));
    const std::string name = section.substr(1);
    if (name == "MeshFormat") {
      const std::string version = in.token("the format version");
      if (version.rfind("4.1", 0) != 0)
        in.fail(fmt::format("MSH version {} not supported, expected 4.1", version));
      binary = in.integer("the file type") == 1;
      if (in.integer("the data size") != 8) in.fail("expected data size 8");
      if (binary) {
        in.rest_of_line();
        if (in.binary<int>() != 1) in.fail("binary MSH with foreign byte order is not supported");
      }
      in.expect("$EndMeshFormat");
      have_format = true;
    } else if (name == "PhysicalNames") {
      const long long count = in.integer("the number of physical names");
      for (long long i = 0; i < count; ++i) {
        const int dim = static_cast<int>(in.integer("a physical dimension"));
        const int tag = static_cast<int>(in.integer("a physical tag"));
        std::string label = in.rest_of_line();
        label.erase(std::remove(label.begin(), label.end(), '"'), label.end());
        label.erase(0, label.find_first_not_of(" \t"));
        label.erase(label.find_last_not_of(" \t") + 1);
        physical_names[{dim, tag}] = label;
      }
      in.expect("$EndPhysicalNames");
    } else if (name == "Entities") {
      if (!have_format) in.fail("$Entities before $MeshFormat");
      std::array<std::size_t, 4> counts{};
      if (binary) {
        in.skip_one_newline();
        for (auto& c : counts) c = in.binary<std::uint64_t>();
      } else {
        for (auto& c : counts) c = static_cast<std::size_t>(in.integer("an entity count"));
      }
      for (int dim = 0; dim < 4; ++dim) {
        for (std::size_t e = 0; e < counts[static_cast<std::size_t>(dim)]; ++e) {
          std::vector<int> phys;
          if (binary) {
            const int tag = in.binary<int>();
            for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) in.binary<double>();
            const auto nphys = in.binary<std::uint64_t>();
            for (std::uint64_t k = 0; k < nphys; ++k) phys.push_back(in.binary<int>());
            if (dim > 0) {
              const auto nbound = in.binary<std::uint64_t>();
              for (std::uint64_t k = 0; k < nbound; ++k) in.binary<int>();
            }
            entity_physicals[{dim, tag}] = phys;
          } else {
            const int tag = static_cast<int>(in.integer("an entity tag"));
            for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) in.real("an entity bound");
            const long long nphys = in.integer("the number of physical tags");
            for (long long k = 0; k < nphys; ++k)
              phys.push_back(static_cast<int>(in.integer("a physical tag")));
            if (dim > 0) {
              const long long nbound = in.integer("the number of bounding entities");
              for (long long k = 0; k < nbound; ++k) in.integer("a bounding entity");
            }
            entity_physicals[{dim, tag}] = phys;
          }
        }
      }
      in.expect("$EndEntities");
    } else if (name == "Nodes") {
      if (!have_format) in.fail("$Nodes before $MeshFormat");
      std::uint64_t blocks = 0, total = 0;
      if (binary) {
        in.skip_one_newline();
        blocks = in.binary<std::uint64_t>();
        total = in.binary<std::uint64_t>();
        in.binary<std::uint64_t>();
        in.binary<std::uint64_t>();
      } else {
        blocks = static_cast<std::uint64_t>(in.integer("the number of node blocks"));
        total = static_cast<std::uint64_t>(in.integer("the number of nodes"));
        in.integer("the minimum node tag");
        in.integer("the maximum node tag");
      }
      mesh.rest_mm.reserve(
          in.count_within(static_cast<long long>(total), binary ? 24 : 6, "the number of nodes"));
      for (std::uint64_t b = 0; b < blocks; ++b) {
        int parametric = 0, dim = 0;
        std::uint64_t count = 0;
        if (binary) {
          dim = in.binary<int>();
          in.binary<int>();
          parametric = in.binary<int>();
          count = in.binary<std::uint64_t>();
        } else {
          dim = static_cast<int>(in.integer("the entity dimension"));
          in.integer("the entity tag");
          parametric = static_cast<int>(in.integer("the parametric flag"));
          count = static_cast<std::uint64_t>(in.integer("the number of nodes in the block"));
        }
        const int extra = parametric ? std::max(0, std::min(dim, 3)) : 0;
        std::vector<long long> tags(in.count_within(static_cast<long long>(count), binary ? 8 : 2,
                                                    "the number of nodes in the block"));
        for (auto& tag : tags) {
          tag = binary ? static_cast<long long>(in.binary<std::uint64_t>()) : in.integer("a node tag");
        }
        for (std::uint64_t i = 0; i < count; ++i) {
          Vec3 p;
          for (int k = 0; k < 3; ++k) p[k] = binary ? in.binary<double>() : in.real("a node coordinate");
          for (int k = 0; k < extra; ++k) binary ? in.binary<double>() : in.real("a parametric coordinate");
          if (!node_index.emplace(tags[i], static_cast<int>(mesh.rest_mm.size())).second) {
            in.fail(fmt::format("node tag {} appears twice", tags[i]));
          }
          mesh.rest_mm.push_back(p);
        }
      }
      in.expect("$EndNodes");
      have_nodes = true;
    } else if (name == "Elements") {
      if (!have_nodes) in.fail("$Elements before $Nodes");
      std::uint64_t blocks = 0;
      if (binary) {
        in.skip_one_newline();
        blocks = in.binary<std::uint64_t>();
        for (int k = 0; k < 3; ++k) in.binary<std::uint64_t>();
      } else {
        blocks = static_cast<std::uint64_t>(in.integer("the number of element blocks"));
        for (int k = 0; k < 3; ++k) in.integer("an element count or tag");
      }
      for (std::uint64_t b = 0; b < blocks; ++b) {
        int dim = 0, entity = 0, type = 0;
        std::uint64_t count = 0;
        if (binary) {
          dim = in.binary<int>();
          entity = in.binary<int>();
          type = in.binary<int>();
          count = in.binary<std::uint64_t>();
        } else {
          dim = static_cast<int>(in.integer("the entity dimension"));
          entity = static_cast<int>(in.integer("the entity tag"));
          type = static_cast<int>(in.integer("the element type"));
          count = static_cast<std::uint64_t>(in.integer("the number of elements in the block"));
        }
        const int nodes = msh_nodes_per_element(type);
        if (nodes < 0) in.fail(fmt::format("unknown element type {}", type));
        std::string surface;
        if (type == 2 && dim == 2) {
          for (int phys : entity_physicals[{dim, entity}]) {
            const auto it = physical_names.find({2, phys});
            if (it != physical_names.end() && (it->second == "top" || it->second == "bottom"))
              surface = it->second;
          }
        }
        for (std::uint64_t e = 0; e < count; ++e) {
          if (binary) {
            in.binary<std::uint64_t>();
          } else {
            in.integer("an element tag");
          }
          std::array<int, 4> tet{};
          for (int k = 0; k < nodes; ++k) {
            const long long tag =
                binary ? static_cast<long long>(in.binary<std::uint64_t>()) : in.integer("a node tag");
            const auto it = node_index.find(tag);
            if (it == node_index.end()) in.fail(fmt::format("element refers to unknown node tag {}", tag));
            if (k < 4) tet[static_cast<std::size_t>(k)] = it->second;
            if (!surface.empty()) (surface == "top" ? top : bottom).insert(it->second);
          }
          if (type == 4) mesh.tets.push_back(tet);
        }
      }
      in.expect("$EndElements");
      have_elements = true;
    } else {
      in.skip_past("$End" + name);
    }
  }
  if (!have_format) in.fail("missing $MeshFormat");
  if (!have_nodes || !have_elements) in.fail("missing $Nodes or $Elements section");
  if (mesh.tets.empty())
    throw InputError(fmt::format("{}: no 4-node tetrahedra (element type 4) in the mesh", mesh.source));
  if (!top.empty() && !bottom.empty()) {
    mesh.top_nodes.assign(top.begin(), top.end());
    mesh.bottom_nodes.assign(bottom.begin(), bottom.end());
  } else {
    assign_surfaces_by_normals(mesh);
  }
  return mesh;
}

TetMesh read_vtk_legacy(const std::filesystem::path& path) {
  Cursor in(read_file(path), path.string());
  const std::string header = in.rest_of_line();
  if (header.rfind("# vtk DataFile", 0) != 0) in.fail("expected '# vtk DataFile Version ...'");
  in.rest_of_line();  // title
  const std::string encoding = in.token("ASCII or BINARY");
  if (encoding != "ASCII" && encoding != "BINARY")
    in.fail(fmt::format("expected ASCII or BINARY, got '{}'", encoding));
  const bool binary = encoding == "BINARY";
  in.expect("DATASET");
  const std::string dataset = in.token("UNSTRUCTURED_GRID");
  if (dataset != "UNSTRUCTURED_GRID") in.fail(fmt::format("expected UNSTRUCTURED_GRID, got '{}'", dataset));
  TetMesh mesh;
  mesh.source = path.string();
  std::vector<long long> offsets, connectivity;
  std::vector<int> types;
  const auto read_ints = [&](long long count, const std::string& type, std::vector<long long>& out) {
    out.resize(in.count_within(count, binary ? 4 : 2, "the number of integers"));
    if (binary) in.skip_one_newline();  // the data starts on the line after its keyword
    for (auto& v : out) {
      if (!binary) {
        v = in.integer("a cell index");
      } else if (type == "vtktypeint64" || type == "long") {
        v = in.binary<std::int64_t>(true);
      } else {
        v = in.binary<std::int32_t>(true);
      }
    }
  };
  bool have_points = false, have_cells = false;
  while (!in.at_end()) {
    const std::string keyword = in.token("a VTK keyword");
    if (keyword == "POINTS") {
      const long long n = in.integer("the number of points");
      const std::string type = in.token("the point data type");
      if (type != "float" && type != "double") in.fail(fmt::format("point type '{}' not supported", type));
      if (binary) in.skip_one_newline();
      mesh.rest_mm.resize(in.count_within(n, binary ? 12 : 6, "the number of points"));
      for (auto& p : mesh.rest_mm) {
        for (int k = 0; k < 3; ++k) {
          if (!binary) {
            p[k] = in.real("a point coordinate");
          } else {
            p[k] = type == "float" ? static_cast<double>(in.binary<float>(true)) : in.binary<double>(true);
          }
        }
      }
      have_points = true;
    } else if (keyword == "CELLS") {
      const long long a = in.integer("the number of cells");
      const long long b = in.integer("the size of the cell list");
      const bool vtk51 = binary ? in.peek("\nOFFSETS") : (in.skip_space(), in.peek("OFFSETS"));
      if (vtk51) {
        // VTK 5.1: "CELLS nOffsets nConnectivity", then OFFSETS and CONNECTIVITY arrays.
        in.expect("OFFSETS");
        const std::string type = in.token("the offset type");
        read_ints(a, type, offsets);
        in.expect("CONNECTIVITY");
        const std::string ctype = in.token("the connectivity type");
        read_ints(b, ctype, connectivity);
      } else {
        // VTK up to 4.2: per cell, the node count then the node indices (b integers in all).
        std::vector<long long> flat;
        read_ints(b, "int", flat);
        offsets.push_back(0);
        std::size_t k = 0;
        for (long long cell = 0; cell < a; ++cell) {
          if (k >= flat.size()) in.fail("CELLS list shorter than the number of cells");
          const long long count = flat[k++];
          if (count < 0 || k + static_cast<std::size_t>(count) > flat.size())
            in.fail("CELLS list shorter than its declared size");
          for (long long j = 0; j < count; ++j) connectivity.push_back(flat[k++]);
          offsets.push_back(static_cast<long long>(connectivity.size()));
        }
      }
      have_cells = true;
    } else if (keyword == "CELL_TYPES") {
      const long long n = in.integer("the number of cell types");
      std::vector<long long> raw;
      read_ints(n, "int", raw);
      types.assign(raw.begin(), raw.end());
    } else if (keyword == "POINT_DATA" || keyword == "CELL_DATA") {
      break;  // attribute data is not needed
    } else {
      in.fail(fmt::format("unexpected keyword '{}'", keyword));
    }
  }
  if (!have_points || !have_cells) in.fail("missing POINTS or CELLS");
  if (types.size() + 1 != offsets.size()) in.fail("CELL_TYPES count does not match CELLS");
  for (std::size_t c = 0; c < types.size(); ++c) {
    if (types[c] != 10) continue;
    const long long begin = offsets[c], end = offsets[c + 1];
    // Compared before subtracting: offsets come from the file (end − begin overflowed; fuzz_mesh_vtk).
    if (begin < 0 || end < begin || end > static_cast<long long>(connectivity.size()) || end - begin != 4) {
      throw InputError(fmt::format("{}: cell {}: a tetra (type 10) needs 4 nodes", mesh.source, c));
    }
    std::array<int, 4> tet{};
    for (int k = 0; k < 4; ++k)
      tet[static_cast<std::size_t>(k)] = static_cast<int>(connectivity[static_cast<std::size_t>(begin + k)]);
    mesh.tets.push_back(tet);
  }
  if (mesh.tets.empty())
    throw InputError(fmt::format("{}: no tetrahedra (VTK cell type 10) in the mesh", mesh.source));
  assign_surfaces_by_normals(mesh);
  return mesh;
}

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

template <typename T>
void put(std::ostream& out, T value, bool big_endian = false) {
  if (big_endian && std::endian::native == std::endian::little) {
    auto* bytes = reinterpret_cast<unsigned char*>(&value);
    std::reverse(bytes, bytes + sizeof(T));
  }
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

std::ofstream open_for_writing(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
  out.precision(17);
  return out;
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

TetMesh read_mesh(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  TetMesh mesh;
  if (ext == ".msh") {
    mesh = read_msh(path);
  } else if (ext == ".vtk") {
    mesh = read_vtk_legacy(path);
  } else if (ext == ".vtu") {
    mesh = read_vtu(path);
  } else {
    throw InputError(
        fmt::format("{}: unknown mesh format '{}', expected .msh, .vtk or .vtu", path.string(), ext));
  }
  validate_mesh(mesh);
  return mesh;
}

void write_msh(const TetMesh& mesh, const std::filesystem::path& path, bool binary) {
  auto out = open_for_writing(path);
  const auto top = surface_triangles(mesh, mesh.top_nodes);
  const auto bottom = surface_triangles(mesh, mesh.bottom_nodes);
  const auto n = static_cast<std::uint64_t>(mesh.rest_mm.size());
  const auto ntet = static_cast<std::uint64_t>(mesh.tets.size());
  out << "$MeshFormat\n4.1 " << (binary ? 1 : 0) << " 8\n";
  if (binary) {
    put<int>(out, 1);
    out << "\n";
  }
  out << "$EndMeshFormat\n$PhysicalNames\n3\n2 2 \"top\"\n2 3 \"bottom\"\n3 1 "
         "\"tissue\"\n$EndPhysicalNames\n";
  const RestBounds extent = rest_bounds(mesh);
  const Vec3 &lo = extent.low_mm, &hi = extent.high_mm;
  // Entities: surfaces 1 (top, physical 2) and 2 (bottom, physical 3), volume 1 (physical 1).
  out << "$Entities\n";
  if (binary) {
    for (std::uint64_t c : {0, 0, 2, 1}) put<std::uint64_t>(out, c);
    const auto entity = [&](int tag, int phys, std::vector<int> bounds) {
      put<int>(out, tag);
      for (int k = 0; k < 3; ++k) put<double>(out, lo[k]);
      for (int k = 0; k < 3; ++k) put<double>(out, hi[k]);
      put<std::uint64_t>(out, 1);
      put<int>(out, phys);
      put<std::uint64_t>(out, bounds.size());
      for (int b : bounds) put<int>(out, b);
    };
    entity(1, 2, {});
    entity(2, 3, {});
    entity(1, 1, {1, -2});
    out << "\n";
  } else {
    const std::string box = fmt::format("{} {} {} {} {} {}", lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z());
    out << "0 0 2 1\n1 " << box << " 1 2 0\n2 " << box << " 1 3 0\n1 " << box << " 1 1 2 1 -2\n";
  }
  out << "$EndEntities\n$Nodes\n";
  if (binary) {
    for (std::uint64_t v : {std::uint64_t{1}, n, std::uint64_t{1}, n}) put<std::uint64_t>(out, v);
    put<int>(out, 3);
    put<int>(out, 1);
    put<int>(out, 0);
    put<std::uint64_t>(out, n);
    for (std::uint64_t i = 1; i <= n; ++i) put<std::uint64_t>(out, i);
    for (const auto& p : mesh.rest_mm) {
      for (int k = 0; k < 3; ++k) put<double>(out, p[k]);
    }
    out << "\n";
  } else {
    out << "1 " << n << " 1 " << n << "\n3 1 0 " << n << "\n";
    for (std::uint64_t i = 1; i <= n; ++i) out << i << "\n";
    for (const auto& p : mesh.rest_mm) out << p.x() << " " << p.y() << " " << p.z() << "\n";
  }
  out << "$EndNodes\n$Elements\n";
  const std::uint64_t total = ntet + top.size() + bottom.size();
  std::uint64_t tag = 1;
  if (binary) {
    for (std::uint64_t v : {std::uint64_t{3}, total, std::uint64_t{1}, total}) put<std::uint64_t>(out, v);
    const auto block = [&](int dim, int entity, int type, const auto& cells) {
      put<int>(out, dim);
      put<int>(out, entity);
      put<int>(out, type);
      put<std::uint64_t>(out, cells.size());
      for (const auto& cell : cells) {
        put<std::uint64_t>(out, tag++);
        for (int v : cell) put<std::uint64_t>(out, static_cast<std::uint64_t>(v) + 1);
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

void write_vtu(const TetMesh& mesh, const std::filesystem::path& path) {
  auto out = open_for_writing(path);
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
  auto out = open_for_writing(path);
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
    for (int k = 0; k < 3; ++k) put<double>(out, p[k], true);
  }
  out << "\nCELLS " << mesh.tets.size() + 1 << " " << 4 * mesh.tets.size() << "\nOFFSETS vtktypeint64\n";
  for (std::size_t e = 0; e <= mesh.tets.size(); ++e)
    put<std::int64_t>(out, static_cast<std::int64_t>(4 * e), true);
  out << "\nCONNECTIVITY vtktypeint64\n";
  for (const auto& t : mesh.tets) {
    for (int v : t) put<std::int64_t>(out, v, true);
  }
  out << "\nCELL_TYPES " << mesh.tets.size() << "\n";
  for (std::size_t e = 0; e < mesh.tets.size(); ++e) put<std::int32_t>(out, 10, true);
  out << "\n";
}

}  // namespace fras::sim
