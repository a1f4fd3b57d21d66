#pragma once
/// Where fras finds the data it ships (the asp/ knowledge base, the configs/ profiles, the web/
/// console): next to the installed library, in the source tree it was built from, or at the
/// install prefix it was configured for, so that the CLI and the Python module work from any
/// folder and from a relocated `cmake --install` prefix.

#include <filesystem>
#include <optional>
#include <string>

namespace fras {

/// The folder of the shipped data `name` ("asp", "configs" or "web") holding `probe` (a file that
/// must be in it), looked for in this order: PREFIX/share/fras/<name> where PREFIX is the parent
/// of the folder libfras was loaded from (an installed prefix, wherever it was moved); the source
/// tree's <name>/; CMAKE_INSTALL_PREFIX/share/fras/<name>. nullopt when none holds `probe`.
std::optional<std::filesystem::path> find_data_dir(const std::string& name, const std::string& probe);

/// What `--config TEXT` (or Python's `config=`) means: "" = the built-in defaults (returns an
/// empty path: the robust profile without a file); a bare name (no '/', no '.') = the shipped
/// profile configs/NAME.yaml in find_data_dir("configs", ...) (paper, robust, predictive);
/// anything else = a path to a YAML file.
/// @throws InputError naming the shipped profiles when a bare name is none of them.
std::filesystem::path resolve_config(const std::string& text);

}  // namespace fras
