// The CLI as a user runs it from any folder: no --config needs no file (the built-in defaults),
// --config paper|robust names the shipped profiles, anything else is a path.

#include "cli_helpers.hpp"
#include "test_temp.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fras::test {
namespace {

/// A folder outside the source tree, with no configs/ or asp/ in it.
std::filesystem::path elsewhere() {
  const auto dir = temp_path("elsewhere");
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(CliAnywhere, NoConfigIsTheBuiltInDefaultsFromAnyFolder) {
  const CliResult defaults = run_cli_in(elsewhere(), "config --dump");
  ASSERT_EQ(defaults.exit_code, 0) << defaults.err;
  // The built-in defaults are the robust profile, file for file.
  const CliResult robust = run_cli_in(elsewhere(), "config --dump --config robust");
  ASSERT_EQ(robust.exit_code, 0) << robust.err;
  EXPECT_EQ(defaults.out, robust.out);
  const CliResult ok = run_cli_in(elsewhere(), "config");
  EXPECT_EQ(ok.out, "built-in defaults: ok\n");
}

TEST(CliAnywhere, ProfileNamesFindTheShippedProfiles) {
  const CliResult paper = run_cli_in(elsewhere(), "config --dump --config paper");
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_NE(paper.out.find("material: corotated"), std::string::npos) << paper.out;
  const CliResult file = run_cli("config --dump --config configs/paper.yaml");
  EXPECT_EQ(paper.out, file.out);
  EXPECT_EQ(run_cli_in(elsewhere(), "config --config predictive").exit_code, 0);
  const CliResult bogus = run_cli_in(elsewhere(), "config --config bogus");
  EXPECT_EQ(bogus.exit_code, 2);
  EXPECT_EQ(bogus.err,
            "fras: error: --config 'bogus': expected a shipped profile (paper, predictive, robust) or a "
            "path to a YAML file\n");
}

TEST(CliAnywhere, AnythingElseIsAPathRelativeToTheFolder) {
  std::ofstream(elsewhere() / "mine.yaml") << "awareness:\n  grid: 9\n";
  const CliResult mine = run_cli_in(elsewhere(), "config --dump --config mine.yaml");
  ASSERT_EQ(mine.exit_code, 0) << mine.err;
  EXPECT_NE(mine.out.find("grid: 9"), std::string::npos);
  const CliResult missing = run_cli_in(elsewhere(), "config --config robust.yaml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, "fras: error: robust.yaml: cannot open config file\n");
}

TEST(CliAnywhere, PlanFindsTheKnowledgeBaseFromAnyFolder) {
  const CliResult r = run_cli_in(
      elsewhere(), std::string("plan --context '") + FRAS_SOURCE_DIR + "/asp/tests/scenario_a.lp'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("reach(psm1,b(1,3),0)\n", 0), 0u) << r.out;
}

}  // namespace
}  // namespace fras::test
