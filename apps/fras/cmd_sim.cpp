// fras sim: not built yet; its module is sim (issue 3).

#include "command.hpp"

#include <fmt/format.h>

#include <memory>

namespace fras::cli {

void add_sim_command(CLI::App& app, Handler& handler) {
  auto options = std::make_shared<CommonOptions>();
  CLI::App* command = app.add_subcommand("sim", "Grasp the tissue at a point and lift it (FE simulation)");
  add_common_options(*command, *options);
  command->allow_extras();
  command->callback([&handler] {
    handler = [] {
      fmt::print(stderr, "fras sim: not available yet: module sim (issue 3) is not built\n");
      return kExitInternal;
    };
  });
}

}  // namespace fras::cli
