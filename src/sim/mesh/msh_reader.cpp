// Gmsh MSH 4.1 (ASCII and binary; Gmsh reference manual, "MSH file format"): one reader per
// section, $MeshFormat, $PhysicalNames, $Entities, $Nodes and $Elements; other sections are skipped.
#include "sim/mesh/mesh_text.hpp"

#include <array>
#include <cstdint>
#include <map>
#include <set>
#include <unordered_map>
#include <vector>

namespace fras::sim::detail {
namespace {

int msh_nodes_per_element(int type) {
  static const std::map<int, int> kNodes{{1, 2},   {2, 3},   {3, 4},   {4, 4},  {5, 8},   {6, 6},
                                         {7, 5},   {8, 3},   {9, 6},   {10, 9}, {11, 10}, {12, 27},
                                         {13, 18}, {14, 14}, {15, 1},  {16, 8}, {17, 20}, {18, 15},
                                         {19, 13}, {20, 9},  {21, 10}, {26, 4}, {29, 20}, {36, 16}};
  const auto it = kNodes.find(type);
  return it == kNodes.end() ? -1 : it->second;
}

/// The header of a $Nodes or $Elements entity block.
struct MshBlockHeader {
  int dim = 0;
  int entity = 0;
  int parametric_or_type = 0;  ///< the parametric flag of a node block, the type of an element block
  std::uint64_t count = 0;
};

/// The state of one MSH read: what the sections read so far declared.
class MshReader {
 public:
  explicit MshReader(const std::filesystem::path& path) : in_(read_mesh_file(path), path.string()) {
    mesh_.source = path.string();
  }

  TetMesh read() {
    while (!in_.at_end()) {
      const std::string section = in_.token("a section like $Nodes");
      if (section.empty() || section[0] != '$')
        in_.fail(fmt::format("expected a section header, got '{}'", section));
      read_section(section.substr(1));
    }
    return finish();
  }

 private:
  void read_section(const std::string& name) {
    if (name == "MeshFormat") {
      read_format();
    } else if (name == "PhysicalNames") {
      read_physical_names();
    } else if (name == "Entities") {
      read_entities();
    } else if (name == "Nodes") {
      read_nodes();
    } else if (name == "Elements") {
      read_elements();
    } else {
      in_.skip_past("$End" + name);
    }
  }

  void read_format() {
    const std::string version = in_.token("the format version");
    if (version.rfind("4.1", 0) != 0)
      in_.fail(fmt::format("MSH version {} not supported, expected 4.1", version));
    binary_ = in_.integer("the file type") == 1;
    if (in_.integer("the data size") != 8) in_.fail("expected data size 8");
    if (binary_) {
      in_.rest_of_line();
      if (in_.binary<int>() != 1) in_.fail("binary MSH with foreign byte order is not supported");
    }
    in_.expect("$EndMeshFormat");
    have_format_ = true;
  }

  void read_physical_names() {
    const long long count = in_.integer("the number of physical names");
    for (long long i = 0; i < count; ++i) {
      const int dim = static_cast<int>(in_.integer("a physical dimension"));
      const int tag = static_cast<int>(in_.integer("a physical tag"));
      std::string label = in_.rest_of_line();
      label.erase(std::remove(label.begin(), label.end(), '"'), label.end());
      label.erase(0, label.find_first_not_of(" \t"));
      label.erase(label.find_last_not_of(" \t") + 1);
      physical_names_[{dim, tag}] = label;
    }
    in_.expect("$EndPhysicalNames");
  }

  void read_entities() {
    if (!have_format_) in_.fail("$Entities before $MeshFormat");
    std::array<std::size_t, 4> counts{};
    if (binary_) {
      in_.skip_one_newline();
      for (auto& c : counts) c = in_.binary<std::uint64_t>();
    } else {
      for (auto& c : counts) c = static_cast<std::size_t>(in_.integer("an entity count"));
    }
    for (int dim = 0; dim < 4; ++dim) {
      for (std::size_t e = 0; e < counts[static_cast<std::size_t>(dim)]; ++e) {
        if (binary_) {
          read_binary_entity(dim);
        } else {
          read_text_entity(dim);
        }
      }
    }
    in_.expect("$EndEntities");
  }

  void read_binary_entity(int dim) {
    std::vector<int> phys;
    const int tag = in_.binary<int>();
    for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) in_.binary<double>();
    const auto nphys = in_.binary<std::uint64_t>();
    for (std::uint64_t k = 0; k < nphys; ++k) phys.push_back(in_.binary<int>());
    if (dim > 0) {
      const auto nbound = in_.binary<std::uint64_t>();
      for (std::uint64_t k = 0; k < nbound; ++k) in_.binary<int>();
    }
    entity_physicals_[{dim, tag}] = phys;
  }

  void read_text_entity(int dim) {
    std::vector<int> phys;
    const int tag = static_cast<int>(in_.integer("an entity tag"));
    for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) in_.real("an entity bound");
    const long long nphys = in_.integer("the number of physical tags");
    for (long long k = 0; k < nphys; ++k) phys.push_back(static_cast<int>(in_.integer("a physical tag")));
    if (dim > 0) {
      const long long nbound = in_.integer("the number of bounding entities");
      for (long long k = 0; k < nbound; ++k) in_.integer("a bounding entity");
    }
    entity_physicals_[{dim, tag}] = phys;
  }

  /// The entity block header of $Nodes and $Elements: dim, entity tag, parametric flag or element
  /// type, and count; `third` and `count_what` name the last two in the text error messages.
  MshBlockHeader read_block_header(const char* third, const char* count_what) {
    MshBlockHeader h;
    if (binary_) {
      h.dim = in_.binary<int>();
      h.entity = in_.binary<int>();
      h.parametric_or_type = in_.binary<int>();
      h.count = in_.binary<std::uint64_t>();
    } else {
      h.dim = static_cast<int>(in_.integer("the entity dimension"));
      h.entity = static_cast<int>(in_.integer("the entity tag"));
      h.parametric_or_type = static_cast<int>(in_.integer(third));
      h.count = static_cast<std::uint64_t>(in_.integer(count_what));
    }
    return h;
  }

  void read_nodes() {
    if (!have_format_) in_.fail("$Nodes before $MeshFormat");
    std::uint64_t blocks = 0, total = 0;
    if (binary_) {
      in_.skip_one_newline();
      blocks = in_.binary<std::uint64_t>();
      total = in_.binary<std::uint64_t>();
      in_.binary<std::uint64_t>();
      in_.binary<std::uint64_t>();
    } else {
      blocks = static_cast<std::uint64_t>(in_.integer("the number of node blocks"));
      total = static_cast<std::uint64_t>(in_.integer("the number of nodes"));
      in_.integer("the minimum node tag");
      in_.integer("the maximum node tag");
    }
    mesh_.rest_mm.reserve(
        in_.count_within(static_cast<long long>(total), binary_ ? 24 : 6, "the number of nodes"));
    for (std::uint64_t b = 0; b < blocks; ++b) read_node_block();
    in_.expect("$EndNodes");
    have_nodes_ = true;
  }

  void read_node_block() {
    const MshBlockHeader h = read_block_header("the parametric flag", "the number of nodes in the block");
    const int extra = h.parametric_or_type ? std::max(0, std::min(h.dim, 3)) : 0;
    std::vector<long long> tags(in_.count_within(static_cast<long long>(h.count), binary_ ? 8 : 2,
                                                 "the number of nodes in the block"));
    for (auto& tag : tags) {
      tag = binary_ ? static_cast<long long>(in_.binary<std::uint64_t>()) : in_.integer("a node tag");
    }
    for (std::uint64_t i = 0; i < h.count; ++i) {
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = binary_ ? in_.binary<double>() : in_.real("a node coordinate");
      for (int k = 0; k < extra; ++k) binary_ ? in_.binary<double>() : in_.real("a parametric coordinate");
      if (!node_index_.emplace(tags[i], static_cast<int>(mesh_.rest_mm.size())).second) {
        in_.fail(fmt::format("node tag {} appears twice", tags[i]));
      }
      mesh_.rest_mm.push_back(p);
    }
  }

  void read_elements() {
    if (!have_nodes_) in_.fail("$Elements before $Nodes");
    std::uint64_t blocks = 0;
    if (binary_) {
      in_.skip_one_newline();
      blocks = in_.binary<std::uint64_t>();
      for (int k = 0; k < 3; ++k) in_.binary<std::uint64_t>();
    } else {
      blocks = static_cast<std::uint64_t>(in_.integer("the number of element blocks"));
      for (int k = 0; k < 3; ++k) in_.integer("an element count or tag");
    }
    for (std::uint64_t b = 0; b < blocks; ++b) read_element_block();
    in_.expect("$EndElements");
    have_elements_ = true;
  }

  /// "top" or "bottom" when the triangles of surface entity (dim, entity) carry that physical
  /// name, else empty.
  std::string surface_of(int dim, int entity) {
    std::string surface;
    for (int phys : entity_physicals_[{dim, entity}]) {
      const auto it = physical_names_.find({2, phys});
      if (it != physical_names_.end() && (it->second == "top" || it->second == "bottom"))
        surface = it->second;
    }
    return surface;
  }

  void read_element_block() {
    const MshBlockHeader h = read_block_header("the element type", "the number of elements in the block");
    const int type = h.parametric_or_type;
    const int nodes = msh_nodes_per_element(type);
    if (nodes < 0) in_.fail(fmt::format("unknown element type {}", type));
    const std::string surface = type == 2 && h.dim == 2 ? surface_of(h.dim, h.entity) : std::string();
    for (std::uint64_t e = 0; e < h.count; ++e) {
      if (binary_) {
        in_.binary<std::uint64_t>();
      } else {
        in_.integer("an element tag");
      }
      std::array<int, 4> tet{};
      for (int k = 0; k < nodes; ++k) {
        const long long tag =
            binary_ ? static_cast<long long>(in_.binary<std::uint64_t>()) : in_.integer("a node tag");
        const auto it = node_index_.find(tag);
        if (it == node_index_.end()) in_.fail(fmt::format("element refers to unknown node tag {}", tag));
        if (k < 4) tet[static_cast<std::size_t>(k)] = it->second;
        if (!surface.empty()) (surface == "top" ? top_ : bottom_).insert(it->second);
      }
      if (type == 4) mesh_.tets.push_back(tet);
    }
  }

  TetMesh finish() {
    if (!have_format_) in_.fail("missing $MeshFormat");
    if (!have_nodes_ || !have_elements_) in_.fail("missing $Nodes or $Elements section");
    if (mesh_.tets.empty())
      throw InputError(fmt::format("{}: no 4-node tetrahedra (element type 4) in the mesh", mesh_.source));
    if (!top_.empty() && !bottom_.empty()) {
      mesh_.top_nodes.assign(top_.begin(), top_.end());
      mesh_.bottom_nodes.assign(bottom_.begin(), bottom_.end());
    } else {
      assign_surfaces_by_normals(mesh_);
    }
    return std::move(mesh_);
  }

  Cursor in_;
  bool binary_ = false;
  std::map<std::pair<int, int>, std::string> physical_names_;         // (dim, tag) → name
  std::map<std::pair<int, int>, std::vector<int>> entity_physicals_;  // (dim, entity) → tags
  std::unordered_map<long long, int> node_index_;                     // node tag → index
  TetMesh mesh_;
  std::set<int> top_, bottom_;
  bool have_format_ = false, have_nodes_ = false, have_elements_ = false;
};

}  // namespace

TetMesh read_msh(const std::filesystem::path& path) {
  return MshReader(path).read();
}

}  // namespace fras::sim::detail
