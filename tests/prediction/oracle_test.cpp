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

TEST(Oracle, ItsLimitsAreTheBestOfItsCandidates) {
  Config config;
  config.tissue.element_mm = 10.0;
  config.motion.tick_s = 0.25;
  config.awareness.grid = 2;
  const LookaheadWorld world = make_lookahead_world(
      config, {sim::AttachmentDisc{Vec3(-5.0, -10.0, 0.0), 5.0}}, Vec3(5.0, 5.0, 0.0), true);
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

}  // namespace
}  // namespace fras::prediction
