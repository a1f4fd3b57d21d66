// fras: the command line's dispatch to its subcommands (cmd_*.cpp; the options they share are
// common_options.cpp); see docs/architecture.md, "Command line".

#include "command.hpp"
#include "core/allocator.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <string>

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
