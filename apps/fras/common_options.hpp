#pragma once
/// What the `fras` subcommands share: the --config/--set/--json options and their config, and the
/// seed check (definitions in common_options.cpp).

#include "core/config.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace fras::cli {

/// Options every subcommand takes.
struct CommonOptions {
  std::string config_path;             ///< --config paper|robust|FILE; "" = the built-in defaults
  std::vector<std::string> overrides;  ///< --set key=value
  bool json = false;                   ///< --json: one JSON object as the last line of stdout

  /// The effective config (validated; throws InputError).
  Config load() const;
};

/// Adds --config, --set and --json to a subcommand.
void add_common_options(CLI::App& command, CommonOptions& options);

/// A CLI11 check for a seed: a decimal integer in [0, 2^64 − 1]. CLI11 itself would read "-1"
/// into a std::uint64_t as 2^64 − 1.
CLI::Validator seed_check();

}  // namespace fras::cli
