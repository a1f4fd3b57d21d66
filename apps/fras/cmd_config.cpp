// fras config --dump: the effective configuration as YAML.

#include "command.hpp"
#include "common_options.hpp"

#include <fmt/format.h>

#include <memory>

namespace fras::cli {

void add_config_command(CLI::App& app, Handler& handler) {
  auto options = std::make_shared<CommonOptions>();
  auto dump = std::make_shared<bool>(false);
  CLI::App* command = app.add_subcommand("config", "Validate a config and print the effective settings");
  add_common_options(*command, *options);
  command->add_flag("--dump", *dump, "Print the effective config (file + --set) as YAML");
  command->callback([&handler, options, dump] {
    handler = [options, dump] {
      const Config config = options->load();
      if (*dump) {
        fmt::print("{}", dump_config(config));
      } else {
        fmt::print("{}: ok\n", options->config_path.empty() ? "built-in defaults" : options->config_path);
      }
      return kExitOk;
    };
  });
}

}  // namespace fras::cli
