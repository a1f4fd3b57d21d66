// A project outside fras: links fras::fras found by find_package and uses its public API.
#include "core/config.hpp"
#include "core/context.hpp"

#include <filesystem>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) return 1;
  const std::filesystem::path prefix = argv[1];
  const fras::Config config =
      fras::load_config(prefix / "share/fras/configs/robust.yaml", {"awareness.grid=9"});
  if (config.awareness.grid != 9) return 1;
  if (!std::filesystem::exists(FRAS_ASP_DIR)) {
    std::cerr << "installed knowledge base missing: " << FRAS_ASP_DIR << "\n";
    return 1;
  }
  std::cout << "consumer: grid " << config.awareness.grid << ", knowledge base in " << FRAS_ASP_DIR << "\n";
  return 0;
}
