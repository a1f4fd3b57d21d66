// fras plan: not built yet; its module is reasoner (issue 4).

#include "command.hpp"

#include <fmt/format.h>

#include <memory>

namespace fras::cli {

void add_plan_command(CLI::App& app, Handler& handler) {
  auto options = std::make_shared<CommonOptions>();
  CLI::App* command = app.add_subcommand("plan", "Plan for an exported context with the ASP task reasoner");
  add_common_options(*command, *options);
  command->allow_extras();
  command->callback([&handler] {
    handler = [] {
      fmt::print(stderr, "fras plan: not available yet: module reasoner (issue 4) is not built\n");
      return kExitInternal;
    };
  });
}

}  // namespace fras::cli
