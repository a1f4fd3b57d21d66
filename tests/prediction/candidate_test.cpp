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

// pull_move's first segment is the vertical pull: one simulation gives both. Where ε stops the
// pull before h, the two are the same simulation tick for tick; where the pull reaches h, the
// vertical outcome is the equilibrium at h, reached through the same setpoints.
TEST(Candidate, TheVerticalPullComesFromPullMovesSimulationAsWhenSimulatedAlone) {
  for (const double limit_n : {0.5, 0.0}) {
    Config config = coarse_config();
    config.force.limit_n = limit_n;
    const LookaheadWorld world = world_with_one_ap(config);
    const BlockId block{4, 5};
    const auto [vertical, pull_move] = simulate_vertical_and_pull_move(world, Arm::psm1, block, true);
    const Outcome vertical_alone =
        simulate_candidate(world, {Arm::psm1, block, PullTrajectory::vertical}, true);
    const Outcome pull_move_alone =
        simulate_candidate(world, {Arm::psm1, block, PullTrajectory::pull_move}, true);
    ASSERT_TRUE(vertical.error.empty() && pull_move.error.empty()) << vertical.error << pull_move.error;
    EXPECT_EQ(vertical.candidate.trajectory, PullTrajectory::vertical);
    EXPECT_EQ(pull_move.candidate.trajectory, PullTrajectory::pull_move);
    EXPECT_EQ(vertical.limit_reached, limit_n > 0.0);
    for (const auto& [shared, alone] :
         {std::pair{vertical, vertical_alone}, std::pair{pull_move, pull_move_alone}}) {
      EXPECT_EQ(shared.limit_reached, alone.limit_reached);
      EXPECT_NEAR(shared.visibility, alone.visibility, 1e-9);
      EXPECT_NEAR(shared.force_n, alone.force_n, 1e-6);
      EXPECT_NEAR(shared.lift_mm, alone.lift_mm, 1e-9);
      EXPECT_NEAR(shared.visibility_any_force, alone.visibility_any_force, 1e-9);
      EXPECT_NEAR(shared.force_any_n, alone.force_any_n, 1e-6);
    }
    // simulate_candidates takes the vertical pull from pull_move's simulation.
    const std::vector<Outcome> both = simulate_candidates(
        world, {{Arm::psm1, block, PullTrajectory::vertical}, {Arm::psm1, block, PullTrajectory::pull_move}},
        true);
    EXPECT_DOUBLE_EQ(both[0].force_n, vertical.force_n);
    EXPECT_DOUBLE_EQ(both[1].force_any_n, pull_move.force_any_n);
  }
}

// Both arms together: each holds its own grasp, both rise at once, and ε stops both on the tick
// either arm's force reaches it: a grasp far from the AP that alone pulls to h stops early when the
// other arm pulls next to the AP.
TEST(Candidate, BothArmsPullTogetherAndTheLimitStopsThemOnEitherArmsForce) {
  const Config config = coarse_config();
  const LookaheadWorld world = world_with_one_ap(config);
  const Candidate far{Arm::psm1, BlockId{4, 7}, PullTrajectory::vertical};
  const Candidate near{Arm::psm2, BlockId{4, 5}, PullTrajectory::vertical};
  const Outcome far_alone = simulate_candidate(world, far, false);
  ASSERT_TRUE(far_alone.error.empty()) << far_alone.error;
  ASSERT_FALSE(far_alone.limit_reached);
  const Outcome pair = simulate_pair(world, far, near, false);
  ASSERT_TRUE(pair.error.empty()) << pair.error;
  ASSERT_TRUE(pair.partner.has_value());
  EXPECT_EQ(pair.partner->arm, Arm::psm2);
  EXPECT_EQ(pair.partner->block, near.block);
  EXPECT_TRUE(pair.limit_reached);
  EXPECT_GE(pair.force_n, config.force.limit_n);
  EXPECT_LT(pair.lift_mm, far_alone.lift_mm);  // lift_mm is the first arm's
  EXPECT_THROW(simulate_pair(world, far, {Arm::psm1, BlockId{4, 5}, PullTrajectory::vertical}, false),
               InputError);
}

// The look-ahead's progress: (0, total) first, then after each simulation (a vertical pull taken
// from its pull_move's counts with it), up to (total, total).
TEST(Candidate, ProgressCountsTheSimulatedCandidatesUpToAll) {
  const LookaheadWorld world = world_with_one_ap(coarse_config());
  const std::vector<Candidate> candidates{{Arm::psm1, BlockId{4, 5}, PullTrajectory::vertical},
                                          {Arm::psm1, BlockId{4, 5}, PullTrajectory::tilt20},
                                          {Arm::psm1, BlockId{4, 5}, PullTrajectory::pull_move}};
  std::vector<std::pair<int, int>> calls;
  simulate_candidates(world, candidates, false, 2, {},
                      [&](int done, int total) { calls.emplace_back(done, total); });
  ASSERT_EQ(calls.size(), 3u);  // the start, then two simulations for three candidates
  EXPECT_EQ(calls.front(), std::make_pair(0, 3));
  EXPECT_EQ(calls.back(), std::make_pair(3, 3));
  EXPECT_LT(calls[0].first, calls[1].first);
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
