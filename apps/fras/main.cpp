// fras: the command line. Subcommands are in cmd_*.cpp; see docs/architecture.md, "Command line".

#include "command.hpp"
#include "core/allocator.hpp"
#include "core/data_dir.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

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

int main(int argc, char** argv) {
  using namespace fras::cli;
  CLI::App app{
      "fras — autonomous tissue retraction with ASP task reasoning, situation awareness "
      "and FE tissue simulation"};
  app.set_version_flag("--version",
                       std::string("fras ") + FRAS_VERSION + ", heap: " + fras::allocator_name());
  app.require_subcommand(1);
  Handler handler;
  add_run_command(app, handler);
  add_campaign_command(app, handler);
  add_oracle_command(app, handler);
  add_monitor_command(app, handler);
  add_plan_command(app, handler);
  add_plan_bench_command(app, handler);
  add_sim_command(app, handler);
  add_config_command(app, handler);
  add_psm_command(app, handler);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One error line, like every other bad input (docs/architecture.md, "Command line").
    fmt::print(stderr, "fras: error: {}\n", e.what());
    return kExitBadInput;
  }
  try {
    return handler ? handler() : kExitInternal;
  } catch (const fras::InputError& e) {
    std::fflush(stdout);
    fmt::print(stderr, "fras: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    fmt::print(stderr, "fras: internal error: {}\n", e.what());
    return kExitInternal;
  }
}
