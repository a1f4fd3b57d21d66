// Inputs that used to hang or wrap: each is refused with one error line
// naming the option or key, and exit code 2, before any work starts.

#include "cli_helpers.hpp"

#include <gtest/gtest.h>

namespace fras::test {
namespace {

void expect_refused(const std::string& args, const std::string& names) {
  const CliResult r = run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out << r.err;
  EXPECT_EQ(line_count(r.err), 1) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos) << args << "\n" << r.err;
  EXPECT_TRUE(r.out.empty() || r.out.find("fras sim:") == std::string::npos) << args << "\n" << r.out;
}

TEST(CliBadInput, NegativeSeedsDoNotWrap) {
  expect_refused("run --seed -1", "--seed");
  expect_refused("campaign --seed0 -1 --episodes 1", "--seed0");
  expect_refused("plan-bench --seed -1 --runs 1", "--seed");
  expect_refused("run --seed 18446744073709551616", "--seed");
  expect_refused("run --seed 1e3", "--seed");
}

TEST(CliBadInput, CampaignSeedsDoNotWrapPastTheLargestSeed) {
  expect_refused("campaign --seed0 18446744073709551615 --episodes 2", "--seed0");
}

TEST(CliBadInput, OracleRefusesABadCampaignFormBeforeAnyWork) {
  // Each of these used to start minutes of simulation: a count or thread number below the range
  // ran the single environment or all cores, and --seed0 alone was ignored.
  expect_refused("oracle --episodes 0", "--episodes: expected an integer >= 1, got 0");
  expect_refused("oracle --episodes -3", "--episodes");
  expect_refused("oracle --jobs -1", "--jobs: expected an integer >= 0, got -1");
  expect_refused("oracle --seed0 5", "--seed0 requires --episodes");
  expect_refused("oracle --seed 3 --episodes 2", "--seed excludes --episodes");
  expect_refused("oracle --episodes 2 --seed0 18446744073709551615", "--seed0");
}

TEST(CliBadInput, GraspOffTheTissueNamesTheNearestTissue) {
  const CliResult r = run_cli("sim --grasp 1000,0 --lift 1");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("nearest top-surface node is at (50.0, 0.0) mm, 950.0 mm away"), std::string::npos)
      << r.err;
}

TEST(CliBadInput, HugeLiftIsRefused) {
  expect_refused("sim --grasp 0,0 --lift 1e9", "--lift");
}

TEST(CliBadInput, MeshBeyondTheNodeLimitIsRefused) {
  expect_refused("config --dump --set tissue.element_mm=0.1", "tissue.max_nodes");
  expect_refused("config --dump --set tissue.size_mm=[1000,1000,5]", "tissue.max_nodes");
}

TEST(CliBadInput, MalformedBase64InAVtuMeshNamesTheFileAndTheArray) {
  expect_refused(
      "sim --mesh tests/sim/data/fuzz_vtu_base64_non_ascii.vtu --grasp 0,0 --lift 1",
      "tests/sim/data/fuzz_vtu_base64_non_ascii.vtu: line 9: DataArray 'connectivity': invalid base64");
}

TEST(CliBadInput, TickAndDeadlineOutsideTheirBounds) {
  expect_refused("config --dump --set motion.tick_s=1e-9", "motion.tick_s");
  expect_refused("config --dump --set reasoner.deadline_ms=1e300", "reasoner.deadline_ms");
}

TEST(CliBadInput, PlanBenchRefusesZeroRunsBeforePrinting) {
  const CliResult r = run_cli("plan-bench --runs 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliBadInput, UnknownFaultClassNamesTheKnownOnes) {
  expect_refused("campaign --faults no_such_fault --episodes 1", "force_noise");
}

TEST(CliBadInput, ParseErrorsAreOneLine) {
  expect_refused("run --seed abc", "--seed");
  expect_refused("run --no-such-option", "--no-such-option");
}

}  // namespace
}  // namespace fras::test
