#pragma once
/// Reading VTK XML unstructured grids (.vtu) with pugixml: DataArrays in ascii, inline base64
/// binary, or appended (raw or base64) format, uncompressed or compressed with zlib
/// (vtkZLibDataCompressor); UInt32 or UInt64 headers, little- or big-endian. Other compressors
/// (LZ4, LZMA) are rejected with an error naming them.

#include "sim/mesh/mesh.hpp"

#include <filesystem>
#include <string>
#include <string_view>

namespace fras::sim {

/// Parses the text of a .vtu file; `name` (the file's path) leads every error message. Only
/// 4-node tetrahedra (VTK cell type 10) are used; top and bottom node sets come from the outward
/// normals of the boundary faces (assign_surfaces_by_normals). The mesh is not validated yet
/// (read_mesh does that).
/// @throws InputError naming the file and the line of the element at fault (malformed XML, a
///   missing or inconsistent array, a bad number, malformed base64 (a byte outside the alphabet,
///   misplaced padding, an incomplete group of four), data shorter than declared, an unsupported
///   compressor or type).
TetMesh parse_vtu(std::string_view text, const std::string& name);

/// Reads and parses a .vtu file. @throws InputError as parse_vtu, or when the file cannot be read.
TetMesh read_vtu(const std::filesystem::path& path);

}  // namespace fras::sim
