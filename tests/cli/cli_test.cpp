#include "cli_helpers.hpp"
#include "test_temp.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fras::test {
namespace {

TEST(Cli, VersionPrintsVersionAndExitsZero) {
  const CliResult r = run_cli("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind("fras ", 0), 0u) << r.out;
  // The heap the timings ran on (core/allocator.hpp): tcmalloc unless built without it.
  EXPECT_NE(r.out.find(FRAS_TCMALLOC ? "heap: tcmalloc (gperftools " : "heap: glibc malloc"),
            std::string::npos)
      << r.out;
}

TEST(Cli, HelpListsEverySubcommand) {
  const CliResult r = run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* command : {"run", "campaign", "plan", "plan-bench", "sim", "config"}) {
    EXPECT_NE(r.out.find(command), std::string::npos) << command;
  }
}

TEST(Cli, NoSubcommandIsBadInput) {
  EXPECT_EQ(run_cli("").exit_code, 2);
}

TEST(Cli, UnknownOptionIsBadInput) {
  EXPECT_EQ(run_cli("config --no-such-flag").exit_code, 2);
}

TEST(Cli, ConfigDumpPrintsEffectiveYamlWithOverrides) {
  const CliResult r = run_cli("config --dump --set awareness.grid=9 --set force.limit_n=0");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("grid: 9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("limit_n: 0"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(Cli, DumpedConfigLoadsBack) {
  const CliResult dumped = run_cli("config --dump --set awareness.grid=8");
  ASSERT_EQ(dumped.exit_code, 0);
  const auto path = fras::test::temp_path("fras_cli_dumped.yaml");
  std::ofstream(path) << dumped.out;
  const CliResult again = run_cli("config --dump --config '" + path.string() + "'");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out, dumped.out);
}

TEST(Cli, BadSetValueIsOneErrorLineAndExitTwo) {
  const CliResult r = run_cli("config --dump --set awareness.visibility_threshold=2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("awareness.visibility_threshold"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[0, 1]"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "nothing is printed when the config is invalid: " << r.out;
}

TEST(Cli, BadConfigFileNamesFileAndKey) {
  const auto path = fras::test::temp_path("fras_cli_bad.yaml");
  std::ofstream(path) << "tissue:\n  layers: -2\n";
  const CliResult r = run_cli("config --config '" + path.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(path.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tissue.layers"), std::string::npos) << r.err;
}

TEST(Cli, BadConfigStopsEveryCommandBeforeItRuns) {
  for (const char* command :
       {"run --scenario standard --seed 1", "sim --grasp 0,0 --lift 5", "campaign --episodes 1"}) {
    const CliResult r = run_cli(std::string(command) + " --set awareness.grid=1");
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("awareness.grid"), std::string::npos) << command << ": " << r.err;
  }
}

}  // namespace
}  // namespace fras::test
