// libFuzzer target: the volume-mesh readers (sim/mesh/mesh_io.hpp), one binary per format chosen by
// FRAS_FUZZ_MESH_EXT (".msh", ".vtk", ".vtu"). Bad input must be an InputError; a mesh that
// reads must be valid (read_mesh validates it) and index only its own nodes.

#include "core/errors.hpp"
#include "sim/mesh/mesh.hpp"
#include "sim/mesh/mesh_io.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // In memory (/dev/shm) where there is one: the readers read a file.
  static const std::string path = std::string(access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") +
                                  "/fras_fuzz_mesh_" + std::to_string(getpid()) + FRAS_FUZZ_MESH_EXT;
  {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const fras::sim::TetMesh mesh = fras::sim::read_mesh(path);
    for (const auto& tet : mesh.tets) {
      for (int v : tet) {
        if (v < 0 || v >= mesh.node_count()) std::abort();
      }
    }
  } catch (const fras::InputError&) {
  }
  return 0;
}
