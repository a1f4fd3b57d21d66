// The docs match the tools: every flag each subcommand's --help lists is in README.md's rows for
// that subcommand (the common flags --config, --set, --json in the paragraph above the table,
// which names the subcommands that do not take them).

#include "cli_helpers.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fras::test {
namespace {

std::set<std::string> flags_of_help(const std::string& help) {
  std::set<std::string> flags;
  const std::regex flag(R"((?:^|[ ,])(--[a-z][a-z0-9-]*))");
  std::istringstream lines(help);
  for (std::string line; std::getline(lines, line);) {
    // Option lines start with spaces and the option's names, then its description.
    if (line.rfind("  -", 0) != 0) continue;
    const std::string names = line.substr(0, line.find("  ", 2));
    for (std::sregex_iterator m(names.begin(), names.end(), flag), end; m != end; ++m) flags.insert((*m)[1]);
  }
  flags.erase("--help");
  return flags;
}

/// The README table rows of `fras <command>`.
std::string readme_rows(const std::string& readme, const std::string& command) {
  std::string rows;
  std::istringstream lines(readme);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| `fras " + command + " ", 0) == 0 || line.rfind("| `fras " + command + "`", 0) == 0)
      rows += line + '\n';
  }
  return rows;
}

TEST(CliDocs, EveryFlagOfEverySubcommandIsInTheReadmeTable) {
  const std::string readme = slurp(std::string(FRAS_SOURCE_DIR) + "/README.md");
  const auto common = readme.find("Every subcommand but ");
  ASSERT_NE(common, std::string::npos);
  const std::string exceptions =
      readme.substr(common, readme.find("takes the common flags", common) - common);
  // Every subcommand `fras --help` lists.
  std::vector<std::string> commands;
  std::istringstream top(run_cli("--help").out);
  bool listing = false;
  for (std::string line; std::getline(top, line);) {
    if (line.rfind("Subcommands:", 0) == 0)
      listing = true;
    else if (listing && line.rfind("  ", 0) == 0)
      commands.push_back(line.substr(2, line.find(' ', 2) - 2));
  }
  ASSERT_GE(commands.size(), 7u);
  for (const std::string& command : commands) {
    const CliResult help = run_cli(command + " --help");
    ASSERT_EQ(help.exit_code, 0) << command;
    const std::set<std::string> flags = flags_of_help(help.out);
    EXPECT_FALSE(flags.empty()) << command;
    const std::string rows = readme_rows(readme, command);
    ASSERT_FALSE(rows.empty()) << "no README row for fras " << command;
    // A subcommand without the common flags is named as one in the paragraph above the table.
    const bool takes_common = flags.count("--config") == 1;
    EXPECT_EQ(exceptions.find("`fras " + command + "`") == std::string::npos, takes_common) << command;
    for (const std::string& flag : flags) {
      if (takes_common && (flag == "--config" || flag == "--set" || flag == "--json")) continue;
      EXPECT_NE(rows.find(flag), std::string::npos)
          << "fras " << command << " " << flag << " is not in README's table";
    }
  }
}

}  // namespace
}  // namespace fras::test
