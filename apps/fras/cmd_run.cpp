// fras run: not built yet; its module is framework (issue 6).

#include "command.hpp"

#include <fmt/format.h>

#include <memory>

namespace fras::cli {

void add_run_command(CLI::App& app, Handler& handler) {
  auto options = std::make_shared<CommonOptions>();
  CLI::App* command = app.add_subcommand("run", "One tissue-retraction episode with its interpretable trace");
  add_common_options(*command, *options);
  command->allow_extras();
  command->callback([&handler, options] {
    handler = [options] {
      options->load();  // validate the config before reporting anything
      fmt::print(stderr, "fras run: not available yet: module framework (issue 6) is not built\n");
      return kExitInternal;
    };
  });
}

}  // namespace fras::cli
