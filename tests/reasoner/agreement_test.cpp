// Agreement tests: the clingo CLI and the driver plan alike, and so do the paper's encoding and
// fras's with objective: paper.

#include "core/rng.hpp"
#include "experiments/plan_bench.hpp"
#include "reasoner/reasoner.hpp"
#include "test_support.hpp"
#include "test_temp.hpp"

#include <gtest/gtest.h>

namespace fras::reasoner {
namespace {

using experiments::nearest_fixed_to_roi;
using experiments::random_planning_context;
using experiments::stopped_grasp_context;
using testing::action_atoms;
using testing::asp_dir;

TEST(ReasonerAgreement, ClingoCliPlansExportedRandomContextsAlike) {
  const auto path = fras::test::temp_path("fras_agreement_ctx.lp");
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Rng rng(seed);
    Context c = random_planning_context(7, 0.3, rng);
    const Plan initial = reasoner.plan(c);
    ASSERT_EQ(initial.status, PlanStatus::found);
    if (seed % 2 == 0) c = stopped_grasp_context(c, *initial.actions[0].block, initial.actions[0].arm);
    write_context_file(path, c, testing::test_config());
    const auto cli = testing::clingo_cli_answer(path);
    if (!cli) GTEST_SKIP() << "clingo CLI not installed";
    std::vector<std::string> driver = action_atoms(reasoner.plan(c));
    std::sort(driver.begin(), driver.end());
    EXPECT_EQ(testing::action_subset(*cli), driver) << seed;
  }
  std::filesystem::remove(path);
}

/// Initial and Scenario C plans on the benchmark's instances: the paper's encoding and fras's
/// with objective: paper must reach a block of equal objective value.
TEST(ReasonerAgreementSlow, PaperEncodingAndFrasPaperObjectiveChooseEqualValue) {
  ReasonerConfig config;
  config.objective = Objective::paper;
  config.deadline_ms = 60000.0;  // equal value is the point here, not speed
  int compared = 0;
  for (int grid : {5, 6}) {
    for (int aps : {10, 30, 50, 70}) {
      for (std::uint64_t run = 0; run < 2; ++run) {
        Rng rng(1000 + static_cast<std::uint64_t>(grid * 100 + aps) + run);
        const Context c = random_planning_context(grid, aps / 100.0, rng);
        Reasoner paper(config, Encoding::paper, asp_dir());
        Reasoner fras(config, Encoding::fras, asp_dir());
        std::vector<Context> contexts{c};
        if (const auto near_ap = nearest_fixed_to_roi(c)) {
          contexts.push_back(stopped_grasp_context(c, *near_ap, *c.block(*near_ap).reachable_by));
        }
        for (const Context& context : contexts) {
          const Plan p = paper.plan(context);
          const Plan f = fras.plan(context);
          ASSERT_EQ(p.status, PlanStatus::found);
          ASSERT_EQ(f.status, PlanStatus::found);
          EXPECT_EQ(p.actions.size(), f.actions.size());
          ASSERT_GE(p.objective.size(), 2u);
          ASSERT_GE(f.objective.size(), 2u);
          // priority 2: the paper's distance sum, maximised there (cost -sum) and minimised as
          // 65535 - sum by fras (asp/goal.lp); priority 1: the ROI distance.
          EXPECT_EQ(p.objective[0] + 65535, f.objective[0]) << grid << " " << aps << " " << run;
          EXPECT_EQ(p.objective[1], f.objective[1]) << grid << " " << aps << " " << run;
          EXPECT_TRUE(p.optimal) << grid << " " << aps << " " << run << " " << p.total_ms;
          EXPECT_TRUE(f.optimal) << grid << " " << aps << " " << run;
          ++compared;
        }
      }
    }
  }
  EXPECT_GE(compared, 16);
}

}  // namespace
}  // namespace fras::reasoner
