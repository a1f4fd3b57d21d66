#include "core/data_dir.hpp"

#include "core/errors.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <set>
#include <system_error>

namespace fras {
namespace {

/// The folder of the shared object (or executable) this function is linked into.
std::optional<std::filesystem::path> own_folder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&own_folder), &info) == 0 || info.dli_fname == nullptr)
    return std::nullopt;
  std::error_code error;
  const std::filesystem::path file = std::filesystem::canonical(info.dli_fname, error);
  if (error) return std::nullopt;
  return file.parent_path();
}

bool holds(const std::filesystem::path& dir, const std::string& probe) {
  std::error_code error;
  return std::filesystem::is_regular_file(dir / probe, error);
}

}  // namespace

std::optional<std::filesystem::path> find_data_dir(const std::string& name, const std::string& probe) {
  if (const auto folder = own_folder()) {
    // PREFIX/lib/libfras.so -> PREFIX/share/fras/<name>.
    const std::filesystem::path installed = folder->parent_path() / FRAS_DATADIR_REL / "fras" / name;
    if (holds(installed, probe)) return installed;
  }
  const std::filesystem::path source = std::filesystem::path(FRAS_SOURCE_DIR) / name;
  if (holds(source, probe)) return source;
  const std::filesystem::path configured = std::filesystem::path(FRAS_INSTALL_DATADIR) / "fras" / name;
  if (holds(configured, probe)) return configured;
  return std::nullopt;
}

std::filesystem::path resolve_config(const std::string& text) {
  if (text.empty()) return {};
  if (text.find_first_of("/.") != std::string::npos) return text;
  const std::string file = text + ".yaml";
  const std::optional<std::filesystem::path> dir = find_data_dir("configs", "robust.yaml");
  if (dir && holds(*dir, file)) return *dir / file;
  std::set<std::string> shipped;
  std::error_code error;
  if (dir) {
    for (const auto& entry : std::filesystem::directory_iterator(*dir, error))
      if (entry.path().extension() == ".yaml") shipped.insert(entry.path().stem().string());
  }
  std::string names;
  for (const std::string& name : shipped) names += (names.empty() ? "" : ", ") + name;
  throw InputError(
      fmt::format("'{}': expected a shipped profile ({}) or a path to a YAML file", text,
                  names.empty() ? "none found: no share/fras/configs or source configs/" : names));
}

}  // namespace fras
