#pragma once
// Files a test writes go under a directory of the system's temp directory that belongs to this
// test process (its id in the name), so that two test runs at once (the Release and ASan passes,
// two checkouts on one machine) never read or remove each other's files. ctest runs every test in
// its own process; the directory and what is left in it are removed when the process ends.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace fras::test {

/// The path `name` in this process's own temp directory (created on first use).
inline std::filesystem::path temp_path(const std::string& name) {
  struct ProcessDir {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("fras-test-" + std::to_string(::getpid()));
    ProcessDir() { std::filesystem::create_directories(path); }
    ~ProcessDir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const ProcessDir dir;
  return dir.path / name;
}

}  // namespace fras::test
