#pragma once
/// Reading and writing tetrahedral volume meshes: Gmsh MSH 4.1 (ASCII and binary), legacy VTK
/// (.vtk, ASCII and BINARY) and VTK XML unstructured grids (.vtu: ascii, inline binary or appended
/// data arrays, uncompressed or zlib-compressed; sim/mesh/vtu_reader.hpp). Coordinates are taken as mm
/// in the tissue frame.

#include "sim/mesh/mesh.hpp"

#include <filesystem>
#include <ostream>

namespace fras::sim {

/// Reads a volume mesh chosen by extension (.msh, .vtk, .vtu) and validates it. Only 4-node
/// tetrahedra are used; other cells (triangles, lines, points) are skipped. Top and bottom
/// node sets come from the MSH physical groups named "top" and "bottom" when present, and
/// from the outward normals of the boundary faces otherwise (assign_surfaces_by_normals).
/// @throws InputError naming the file and the line (text) or byte offset (binary) at fault,
///   or the element/node index for invalid geometry (see validate_mesh).
TetMesh read_mesh(const std::filesystem::path& path);

/// Writes Gmsh MSH 4.1: one volume entity (physical group "tissue") with the tets, and the
/// boundary triangles whose nodes all lie in mesh.top_nodes / mesh.bottom_nodes as surface
/// entities in the physical groups "top" and "bottom". `binary` selects the binary encoding.
void write_msh(const TetMesh& mesh, const std::filesystem::path& path, bool binary);

/// Writes a VTU (ascii data arrays) with the rest positions and the tets.
void write_vtu(const TetMesh& mesh, const std::filesystem::path& path);

/// Writes a legacy VTK unstructured grid; `binary` selects the big-endian BINARY encoding.
void write_vtk(const TetMesh& mesh, const std::filesystem::path& path, bool binary);

namespace detail {
/// The tail of an ascii VTU after its connectivity DataArray was opened: connectivity, offsets,
/// cell types (10 = tetrahedron) and the closing tags. Shared by write_vtu and VtkSeriesWriter.
void write_vtu_cells_and_close(std::ostream& out, const TetMesh& mesh);
}  // namespace detail

}  // namespace fras::sim
