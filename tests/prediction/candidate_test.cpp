#include "prediction/candidate.hpp"

#include "core/config.hpp"
#include "core/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fras::prediction {
namespace {

// A coarse tissue (10 mm elements) so that a candidate takes well under a second.
Config coarse_config() {
  Config config;
  config.tissue.element_mm = 10.0;
  config.motion.tick_s = 0.25;
  config.solver.threads = 1;
  return config;
}

// One AP disc at (0, 0); the ROI 20 mm beside it.
LookaheadWorld world_with_one_ap(const Config& config) {
  return make_lookahead_world(config, {sim::AttachmentDisc{Vec3(0.0, 0.0, 0.0), 5.0}}, Vec3(0.0, 20.0, 0.0),
                              true);
}

// N = 7 blocks of 14.3 × 17.1 mm: block (4,4) holds the disc at the centre, (4,5) is the ROI's.
TEST(Candidate, ThePullNextToAnApStopsWhereTheForceReachesTheLimit) {
  const Config config = coarse_config();
  const LookaheadWorld world = world_with_one_ap(config);
  const Outcome near = simulate_candidate(world, {Arm::psm1, BlockId{4, 5}, PullTrajectory::vertical}, true);
  ASSERT_TRUE(near.error.empty()) << near.error;
  EXPECT_TRUE(near.limit_reached);
  EXPECT_GE(near.force_n, config.force.limit_n);
  EXPECT_LT(near.lift_mm, config.motion.pull_height_mm);
  // Run on past ε, the force only grows and the pull reaches h.
  EXPECT_GE(near.force_any_n, near.force_n);
  EXPECT_TRUE(std::isfinite(near.visibility_any_force));
}

TEST(Candidate, WithoutTheLimitThePullRunsToItsEnd) {
  Config config = coarse_config();
  config.force.limit_n = 0.0;  // no limit
  const LookaheadWorld world = world_with_one_ap(config);
  const Outcome o = simulate_candidate(world, {Arm::psm1, BlockId{4, 6}, PullTrajectory::vertical}, false);
  ASSERT_TRUE(o.error.empty()) << o.error;
  EXPECT_FALSE(o.limit_reached);
  EXPECT_NEAR(o.lift_mm, config.motion.pull_height_mm, 1e-6);
  EXPECT_GE(o.visibility, 0.0);
  EXPECT_LE(o.visibility, 1.0);
  EXPECT_GT(o.force_n, 0.0);
}

// Leaning away from the AP over the same path length stretches the tissue between the AP and the
// grasp more: 20 mm from the AP, a vertical 50 mm pull ends 54 mm from it, one tilted 40° away 64 mm.
TEST(Candidate, TheTiltedPullLeaningAwayFromTheApLoadsItMoreThanTheVerticalOne) {
  Config config = coarse_config();
  config.force.limit_n = 0.0;
  const LookaheadWorld world = world_with_one_ap(config);
  const Outcome vertical =
      simulate_candidate(world, {Arm::psm1, BlockId{4, 5}, PullTrajectory::vertical}, false);
  const Outcome tilted = simulate_candidate(world, {Arm::psm1, BlockId{4, 5}, PullTrajectory::tilt40}, false);
  ASSERT_TRUE(vertical.error.empty() && tilted.error.empty()) << vertical.error << tilted.error;
  EXPECT_GT(tilted.force_n, vertical.force_n);
}

TEST(Candidate, ParallelCandidatesGiveTheSameOutcomesAsOneByOne) {
  const Config config = coarse_config();
  const LookaheadWorld world = world_with_one_ap(config);
  const std::vector<Candidate> candidates{{Arm::psm1, BlockId{4, 5}, PullTrajectory::tilt20},
                                          {Arm::psm2, BlockId{3, 2}, PullTrajectory::pull_move}};
  const std::vector<Outcome> together = simulate_candidates(world, candidates, false, 2);
  ASSERT_EQ(together.size(), 2u);
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Outcome alone = simulate_candidate(world, candidates[k], false);
    EXPECT_DOUBLE_EQ(together[k].visibility, alone.visibility);
    EXPECT_DOUBLE_EQ(together[k].force_n, alone.force_n);
  }
}

TEST(Candidate, RejectsABlockOutsideTheGrid) {
  const LookaheadWorld world = world_with_one_ap(coarse_config());
  EXPECT_THROW(simulate_candidate(world, {Arm::psm1, BlockId{8, 1}, PullTrajectory::vertical}, false),
               InputError);
}

TEST(Prediction, RoundsVisibilityDownAndForceUp) {
  Outcome o;
  o.candidate = {Arm::psm2, BlockId{2, 3}, PullTrajectory::tilt40};
  o.visibility = 0.709;
  o.force_n = 0.4101;
  const Prediction p = to_prediction(o, 0.5);
  EXPECT_EQ(p.block, (BlockId{2, 3}));
  EXPECT_EQ(p.trajectory, PullTrajectory::tilt40);
  EXPECT_EQ(p.visible_pct, 70);  // not above δ = 70 %: a prediction never claims more than it saw
  EXPECT_EQ(p.force_centi_n, 42);
  o.error = "tick 3: no equilibrium";
  const Prediction failed = to_prediction(o, 0.5);
  EXPECT_EQ(failed.visible_pct, 0);
  EXPECT_EQ(failed.force_centi_n, 50);
}

TEST(LookaheadWorld, CoarsensTheMeshAndTheTickOnlyWhenAsked) {
  Config config;
  config.reasoner.lookahead_element_mm = 10.0;
  config.reasoner.lookahead_tick_s = 0.2;
  const LookaheadWorld coarse = make_lookahead_world(config, {}, Vec3::Zero(), false);
  EXPECT_DOUBLE_EQ(coarse.config.tissue.element_mm, 10.0);
  EXPECT_DOUBLE_EQ(coarse.config.motion.tick_s, 0.2);
  const LookaheadWorld own = make_lookahead_world(config, {}, Vec3::Zero(), true);
  EXPECT_DOUBLE_EQ(own.config.tissue.element_mm, config.tissue.element_mm);
  EXPECT_DOUBLE_EQ(own.config.motion.tick_s, config.motion.tick_s);
  EXPECT_GT(own.mesh.node_count(), coarse.mesh.node_count());
}

}  // namespace
}  // namespace fras::prediction
