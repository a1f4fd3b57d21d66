// The fixtures of asp/tests: exported contexts and their expected plans.

#include "reasoner/reasoner.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace fras::reasoner {
namespace {

using testing::action_atoms;
using testing::action_subset;
using testing::asp_dir;
using testing::clingo_cli_answer;
using testing::read_file;

std::vector<std::string> fixture_names() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(asp_dir() / "tests")) {
    if (entry.path().extension() == ".lp") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> expected_lines(const std::string& name) {
  std::istringstream in(read_file(asp_dir() / "tests" / (name + ".expected")));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

void expect_fixture(const std::string& name, const Plan& plan) {
  const std::vector<std::string> expected = expected_lines(name);
  ASSERT_FALSE(expected.empty()) << name;
  if (expected.front() == "goal_reached") {
    EXPECT_EQ(plan.status, PlanStatus::goal_reached) << name;
    EXPECT_TRUE(plan.actions.empty()) << name;
  } else if (expected.front() == "no_plan") {
    EXPECT_EQ(plan.status, PlanStatus::no_plan) << name;
    EXPECT_TRUE(plan.actions.empty()) << name;
    EXPECT_FALSE(plan.reason.empty()) << name;
  } else {
    EXPECT_EQ(plan.status, PlanStatus::found) << name;
    EXPECT_EQ(action_atoms(plan), expected) << name;
    EXPECT_TRUE(plan.optimal) << name;
    EXPECT_EQ(plan.horizon, static_cast<int>(expected.size())) << name;
  }
}

TEST(ReasonerFixtures, EveryFixtureHasAnExpectedPlan) {
  const auto names = fixture_names();
  EXPECT_GE(names.size(), 8u);
  for (const auto& name : names) {
    EXPECT_TRUE(std::filesystem::exists(asp_dir() / "tests" / (name + ".expected"))) << name;
  }
}

TEST(ReasonerFixtures, FreshControlGivesTheExpectedPlans) {
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  for (const auto& name : fixture_names()) {
    expect_fixture(name, reasoner.plan_asp(read_file(asp_dir() / "tests" / (name + ".lp"))));
  }
}

TEST(ReasonerFixtures, RecoveryRulesAreNamedInTheAnswerSet) {
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  const Plan b = reasoner.plan_asp(read_file(asp_dir() / "tests" / "scenario_b.lp"));
  EXPECT_NE(std::find(b.atoms.begin(), b.atoms.end(), "lateral(psm1,b(2,3))"), b.atoms.end());
  EXPECT_EQ(b.replan_kind, ReplanKind::lateral);
  const Plan c = reasoner.plan_asp(read_file(asp_dir() / "tests" / "scenario_c.lp"));
  EXPECT_NE(std::find(c.atoms.begin(), c.atoms.end(), "regrasp(psm1)"), c.atoms.end());
  EXPECT_EQ(c.replan_kind, ReplanKind::regrasp);
  // replan_kind/1 (asp/actions.lp): a lateral move, a grasp after a release, or neither.
  EXPECT_EQ(reasoner.plan_asp(read_file(asp_dir() / "tests" / "scenario_a.lp")).replan_kind,
            ReplanKind::other);
  EXPECT_EQ(reasoner.plan_asp(read_file(asp_dir() / "tests" / "lateral_done.lp")).replan_kind,
            ReplanKind::regrasp);
  ASSERT_FALSE(c.actions.empty());
  EXPECT_NE(c.actions.front().reason.find("close to an attachment point"), std::string::npos)
      << c.actions.front().reason;
}

TEST(ReasonerFixtures, ClingoCliOnTheSameFilesGivesTheSameActions) {
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  for (const auto& name : fixture_names()) {
    const auto file = asp_dir() / "tests" / (name + ".lp");
    const auto cli = clingo_cli_answer(file);
    if (!cli) GTEST_SKIP() << "clingo CLI not installed";
    std::vector<std::string> driver = action_atoms(reasoner.plan_asp(read_file(file)));
    std::sort(driver.begin(), driver.end());
    EXPECT_EQ(action_subset(*cli), driver) << name;
  }
}

}  // namespace
}  // namespace fras::reasoner
