#pragma once
/// Tetrahedral meshes of the tissue (docs/architecture.md, "Simulation"). Positions are in mm in the tissue
/// frame: centred at the origin in x–y, bottom face at z = 0, z up.

#include "core/config.hpp"
#include "core/types.hpp"

#include <array>
#include <string>
#include <vector>

namespace fras::sim {

/// A linear tetrahedral mesh with its top and bottom surface node sets.
struct TetMesh {
  std::vector<Vec3> rest_mm;             ///< rest node positions, mm, tissue frame
  std::vector<std::array<int, 4>> tets;  ///< node indices (0-based), positive orientation
  std::vector<int> top_nodes;            ///< nodes on the upward-facing surface (sorted)
  std::vector<int> bottom_nodes;         ///< nodes on the downward-facing surface (sorted)
  std::string source = "box";            ///< file name or "box", for error messages

  int node_count() const { return static_cast<int>(rest_mm.size()); }
  int tet_count() const { return static_cast<int>(tets.size()); }
};

/// Axis-aligned bounding box of a mesh's rest positions, mm.
struct RestBounds {
  Vec3 low_mm = Vec3::Zero();
  Vec3 high_mm = Vec3::Zero();
};

/// The bounding box of mesh.rest_mm (all zero for a mesh without nodes).
RestBounds rest_bounds(const TetMesh& mesh);

/// Signed volume of tetrahedron (a, b, c, d) in the units of the points cubed; positive when
/// (b−a, c−a, d−a) is right-handed.
double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// A structured conforming mesh of the box size_mm: round(size/element_mm) cells along x and
/// y, `layers` cells along z, each hexahedral cell cut into 6 tetrahedra around its main
/// diagonal (Kuhn subdivision, conforming between translated cells). Centred in x–y, bottom
/// face at z = 0. Top/bottom sets are the nodes at z = size_z and z = 0.
/// @throws InputError if a size, the element size or the layer count is not positive.
TetMesh make_box_mesh(const TissueConfig& tissue);

/// Checks indices, orientation (every tet positive, volume above 1e-9 of the mean), and that
/// every node is referenced; names the element or node at fault.
/// @throws InputError "<source>: element K: ..." or "<source>: node K: ...".
void validate_mesh(const TetMesh& mesh);

/// Top and bottom sets from the boundary faces (faces of exactly one tet): a face whose outward
/// unit normal has n_z > 0.7 contributes its nodes to the top set, n_z < −0.7 to the bottom set.
void assign_surfaces_by_normals(TetMesh& mesh);

}  // namespace fras::sim
