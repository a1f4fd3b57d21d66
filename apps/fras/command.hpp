#pragma once
/// The `fras` CLI: each subcommand lives in its own cmd_<name>.cpp and registers itself here;
/// main.cpp dispatches to them. The options they share are in common_options.hpp.

#include <CLI/CLI.hpp>

#include <functional>

namespace fras::cli {

/// Exit codes (docs/architecture.md, "Command line").
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitNoSuccess = 3;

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

}  // namespace fras::cli
