#include "prediction/lookahead.hpp"

#include <chrono>

namespace fras::prediction {

LookaheadResult Lookahead::predict(const Context& context, const std::vector<BlockId>& blocks,
                                   int threads) const {
  const auto start = std::chrono::steady_clock::now();
  std::vector<Candidate> candidates;
  for (BlockId block : blocks) {
    const BlockFacts& facts = context.block(block);
    if (!facts.reachable_by) continue;
    for (PullTrajectory trajectory : kPullTrajectories)
      candidates.push_back({*facts.reachable_by, block, trajectory});
  }
  LookaheadResult result;
  result.outcomes = simulate_candidates(world_, candidates, false, threads);
  result.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace fras::prediction
