// The Table I protocol's instance generator and statistics (src/experiments/plan_bench).

#include "experiments/plan_bench.hpp"
#include "core/errors.hpp"

#include <gtest/gtest.h>

namespace fras::experiments {
namespace {

TEST(PlanBench, RandomContextHasTheRequestedApShareAndAFreeRoi) {
  Rng rng(3);
  const Context c = random_planning_context(10, 0.3, rng);
  ASSERT_EQ(c.blocks.size(), 100u);
  int fixed = 0, above = 0;
  for (const BlockFacts& b : c.blocks) {
    fixed += b.fixed;
    above += b.above_roi;
    if (b.above_roi) {
      EXPECT_FALSE(b.fixed);
    }
    ASSERT_TRUE(b.reachable_by);
    EXPECT_EQ(*b.reachable_by, b.point_mm.y() >= 0 ? Arm::psm1 : Arm::psm2);
  }
  EXPECT_EQ(fixed, 30);
  EXPECT_EQ(above, 1);
  EXPECT_GE(c.roi_mm.x(), -35.0);
  EXPECT_LE(c.roi_mm.x(), 35.0);
  EXPECT_GE(c.roi_mm.y(), -45.0);
  EXPECT_LE(c.roi_mm.y(), 45.0);
}

TEST(PlanBench, SameSeedSameContext) {
  Rng a(9), b(9), other(10);
  const Context ca = random_planning_context(7, 0.5, a), cb = random_planning_context(7, 0.5, b);
  const Context co = random_planning_context(7, 0.5, other);
  bool differs = false;
  for (std::size_t k = 0; k < ca.blocks.size(); ++k) {
    EXPECT_EQ(ca.blocks[k].fixed, cb.blocks[k].fixed);
    EXPECT_EQ(ca.blocks[k].above_roi, cb.blocks[k].above_roi);
    differs = differs || ca.blocks[k].fixed != co.blocks[k].fixed;
  }
  EXPECT_TRUE(differs);
}

TEST(PlanBench, RejectsBadArguments) {
  Rng rng(1);
  EXPECT_THROW(random_planning_context(0, 0.3, rng), InputError);
  EXPECT_THROW(random_planning_context(5, 1.0, rng), InputError);
}

TEST(PlanBench, TimeStatsIsMeanAndSampleStd) {
  const TimeStats s = time_stats({1.0, 2.0, 3.0});
  EXPECT_EQ(s.count, 3);
  EXPECT_DOUBLE_EQ(s.mean_ms, 2.0);
  EXPECT_DOUBLE_EQ(s.std_ms, 1.0);
}

TEST(PlanBench, SmallRunFillsEveryRowWithoutFailures) {
  PlanBenchOptions options;
  options.grids = {5};
  options.aps_percent = {30, 50};
  options.runs = 3;
  options.reasoner.deadline_ms = 60000.0;  // plans, not speed, are checked here
  const auto rows = run_plan_bench(options);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].plan.count, 3);
  EXPECT_EQ(rows[0].replan_lateral.count, 0);
  EXPECT_EQ(rows[1].replan_lateral.count, 3);
  EXPECT_EQ(rows[1].replan_regrasp.count, 3);
  for (const auto& row : rows) {
    EXPECT_EQ(row.no_plan, 0);
    EXPECT_EQ(row.not_optimal, 0);
  }
}

}  // namespace
}  // namespace fras::experiments
