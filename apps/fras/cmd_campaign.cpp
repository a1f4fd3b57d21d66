// fras campaign: not built yet; its module is framework (issue 6).

#include "command.hpp"

#include <fmt/format.h>

#include <memory>

namespace fras::cli {

void add_campaign_command(CLI::App& app, Handler& handler) {
  auto options = std::make_shared<CommonOptions>();
  CLI::App* command = app.add_subcommand("campaign", "Many episodes in parallel, summarised like §IV-A");
  add_common_options(*command, *options);
  command->allow_extras();
  command->callback([&handler, options] {
    handler = [options] {
      options->load();  // validate the config before reporting anything
      fmt::print(stderr, "fras campaign: not available yet: module framework (issue 6) is not built\n");
      return kExitInternal;
    };
  });
}

}  // namespace fras::cli
