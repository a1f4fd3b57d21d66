// The options and checks every `fras` subcommand shares (common_options.hpp).

#include "common_options.hpp"

#include "core/data_dir.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>

#include <filesystem>

namespace fras::cli {

Config CommonOptions::load() const {
  std::filesystem::path path;
  try {
    path = resolve_config(config_path);
  } catch (const InputError& e) {
    throw InputError(fmt::format("--config {}", e.what()));
  }
  return load_config(path, overrides);
}

void add_common_options(CLI::App& command, CommonOptions& options) {
  command.add_option("--config", options.config_path,
                     "A shipped profile (paper, robust, predictive) or a YAML config file; default: the "
                     "built-in defaults (= the robust profile, no file needed)");
  command.add_option("--set", options.overrides, "Override a setting: key=value (dotted key)")
      ->take_all()
      ->allow_extra_args(false);
  command.add_flag("--json", options.json, "Print one JSON object as the last line of stdout");
}

CLI::Validator seed_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits =
            !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos;
        if (digits && (text.size() < 20 || text <= "18446744073709551615")) return {};
        return fmt::format("expected an integer in [0, 18446744073709551615], got '{}'", text);
      },
      "SEED");
}

}  // namespace fras::cli
