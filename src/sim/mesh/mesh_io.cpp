#include "sim/mesh/mesh_io.hpp"

#include "core/errors.hpp"
#include "sim/mesh/mesh_text.hpp"
#include "sim/mesh/vtu_reader.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

namespace fras::sim {

std::string detail::read_mesh_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the mesh file", path.string()));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

TetMesh read_mesh(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  TetMesh mesh;
  if (ext == ".msh") {
    mesh = detail::read_msh(path);
  } else if (ext == ".vtk") {
    mesh = detail::read_vtk_legacy(path);
  } else if (ext == ".vtu") {
    mesh = read_vtu(path);
  } else {
    throw InputError(
        fmt::format("{}: unknown mesh format '{}', expected .msh, .vtk or .vtu", path.string(), ext));
  }
  validate_mesh(mesh);
  return mesh;
}

}  // namespace fras::sim
