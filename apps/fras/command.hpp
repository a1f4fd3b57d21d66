#pragma once
/// The `fras` CLI: each subcommand lives in its own cmd_<name>.cpp and registers itself here.

#include "core/config.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace fras::cli {

/// Exit codes (docs/architecture.md, "Command line").
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNoSuccess = 3;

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

/// A subcommand's body: returns the exit code. InputError → 2 and other errors → 1 are mapped
/// by main().
using Handler = std::function<int()>;

/// Each registers its subcommand on `app` and sets `handler` to run when it is selected.
void add_config_command(CLI::App& app, Handler& handler);
void add_sim_command(CLI::App& app, Handler& handler);
void add_plan_command(CLI::App& app, Handler& handler);
void add_plan_bench_command(CLI::App& app, Handler& handler);
void add_run_command(CLI::App& app, Handler& handler);
void add_campaign_command(CLI::App& app, Handler& handler);
void add_monitor_command(CLI::App& app, Handler& handler);
void add_psm_command(CLI::App& app, Handler& handler);
void add_oracle_command(CLI::App& app, Handler& handler);

/// A CLI11 check for a seed: a decimal integer in [0, 2^64 − 1]. CLI11 itself would read "-1"
/// into a std::uint64_t as 2^64 − 1.
CLI::Validator seed_check();

}  // namespace fras::cli
