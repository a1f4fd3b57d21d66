#include "prediction/oracle.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace fras::prediction {
namespace {

Context three_blocks() {
  Context context;
  context.grid = 2;
  for (int j = 1; j <= 2; ++j) {
    for (int i = 1; i <= 2; ++i) {
      BlockFacts b;
      b.id = BlockId{i, j};
      if (!(i == 2 && j == 2)) b.reachable_by = j == 1 ? Arm::psm2 : Arm::psm1;
      context.blocks.push_back(b);
    }
  }
  return context;
}

TEST(Oracle, CandidatesAreEveryReachableBlockWithEveryTrajectory) {
  const std::vector<Candidate> candidates = all_candidates(three_blocks());
  ASSERT_EQ(candidates.size(), 3u * std::size(kPullTrajectories));
  EXPECT_EQ(std::count_if(candidates.begin(), candidates.end(),
                          [](const Candidate& c) {
                            return c.block == BlockId{2, 2};
                          }),
            0);
  EXPECT_EQ(candidates.front().arm, Arm::psm2);
  EXPECT_EQ(candidates.back().arm, Arm::psm1);
}

// A 2 × 2 grid on a coarse tissue (10 mm elements, 0.25 s ticks) with one AP disc.
LookaheadWorld two_by_two_world() {
  Config config;
  config.tissue.element_mm = 10.0;
  config.motion.tick_s = 0.25;
  config.awareness.grid = 2;
  return make_lookahead_world(config, {sim::AttachmentDisc{Vec3(-5.0, -10.0, 0.0), 5.0}}, Vec3(5.0, 5.0, 0.0),
                              true);
}

TEST(Oracle, ItsLimitsAreTheBestOfItsCandidates) {
  const LookaheadWorld world = two_by_two_world();
  const std::vector<Candidate> candidates = all_candidates(three_blocks());
  const OracleResult oracle = run_oracle(world, candidates, 2);
  EXPECT_EQ(oracle.candidates, static_cast<int>(candidates.size()));
  for (const Candidate& c : candidates) {
    const Outcome o = simulate_candidate(world, c, true);
    if (!o.error.empty()) continue;
    EXPECT_GE(oracle.best_under_limit, o.visibility);
    EXPECT_GE(oracle.best_any, o.visibility_any_force);
  }
  // Under the limit only, every candidate stops at ε: the same limit and candidate, no limit at
  // any force.
  const OracleResult limited = run_oracle(world, candidates, 2, false);
  EXPECT_EQ(limited.best_under_limit, oracle.best_under_limit);
  EXPECT_EQ(limited.best_under_limit_outcome.candidate.block,
            oracle.best_under_limit_outcome.candidate.block);
  EXPECT_EQ(limited.best_under_limit_outcome.candidate.trajectory,
            oracle.best_under_limit_outcome.candidate.trajectory);
  EXPECT_EQ(limited.best_under_limit_outcome.force_n, oracle.best_under_limit_outcome.force_n);
  EXPECT_TRUE(std::isnan(limited.best_any));
}

Outcome outcome(Arm arm, BlockId block, PullTrajectory trajectory, double visibility, double force_n) {
  Outcome o;
  o.candidate = {arm, block, trajectory};
  o.visibility = visibility;
  o.force_n = force_n;
  return o;
}

// Each arm's best blocks (by visibility under ε, then force; a block counted once, with its best
// trajectory) paired with the other arm's; failed candidates take no part.
TEST(Oracle, PairsEachArmsBestBlocksWithTheOtherArms) {
  std::vector<Outcome> outcomes{
      outcome(Arm::psm1, {1, 1}, PullTrajectory::vertical, 0.2, 0.5),
      outcome(Arm::psm1, {1, 1}, PullTrajectory::tilt40, 0.6, 0.5),
      outcome(Arm::psm1, {2, 1}, PullTrajectory::vertical, 0.5, 0.3),
      outcome(Arm::psm1, {3, 1}, PullTrajectory::vertical, 0.5, 0.4),
      outcome(Arm::psm2, {1, 7}, PullTrajectory::tilt20, 0.1, 0.5),
      outcome(Arm::psm2, {2, 7}, PullTrajectory::vertical, 0.9, 0.5),
  };
  outcomes.push_back(outcome(Arm::psm2, {3, 7}, PullTrajectory::vertical, 1.0, 0.1));
  outcomes.back().error = "tick 2: no equilibrium";
  const auto pairs = best_pairs(outcomes, 2);
  ASSERT_EQ(pairs.size(), 4u);
  EXPECT_EQ(pairs[0].first.block, (BlockId{1, 1}));
  EXPECT_EQ(pairs[0].first.trajectory, PullTrajectory::tilt40);
  EXPECT_EQ(pairs[0].second.block, (BlockId{2, 7}));
  EXPECT_EQ(pairs[1].second.block, (BlockId{1, 7}));
  EXPECT_EQ(pairs[2].first.block, (BlockId{2, 1}));  // 0.5 at 0.3 N before 0.5 at 0.4 N
  EXPECT_TRUE(best_pairs(outcomes, 0).empty());
}

TEST(Oracle, ItsPairsAreSimulatedAndTheBestOfThemKept) {
  const LookaheadWorld world = two_by_two_world();
  const OracleResult oracle = run_oracle(world, all_candidates(three_blocks()), 2, false, 1);
  ASSERT_EQ(oracle.pairs, 1);  // psm1 has (1,2), psm2 (1,1) and (2,1): one block each
  ASSERT_TRUE(oracle.best_both_arms_outcome.partner.has_value());
  EXPECT_NE(oracle.best_both_arms_outcome.candidate.arm, oracle.best_both_arms_outcome.partner->arm);
  const Outcome again = simulate_pair(world, oracle.best_both_arms_outcome.candidate,
                                      *oracle.best_both_arms_outcome.partner, false);
  EXPECT_EQ(again.visibility, oracle.best_both_arms);
}

}  // namespace
}  // namespace fras::prediction
