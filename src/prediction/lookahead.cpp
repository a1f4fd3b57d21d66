#include "prediction/lookahead.hpp"

#include <chrono>

namespace fras::prediction {

LookaheadResult Lookahead::predict(const Context& context, const std::vector<BlockId>& blocks, int threads,
                                   const Cancel& cancel, const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const auto key = [](const Candidate& c) {
    return std::make_tuple(arm_index(c.arm), c.block.i, c.block.j, static_cast<int>(c.trajectory));
  };
  std::vector<Candidate> candidates;
  std::vector<Candidate> unknown;
  for (BlockId block : blocks) {
    const BlockFacts& facts = context.block(block);
    if (!facts.reachable_by) continue;
    for (PullTrajectory trajectory : kPullTrajectories) {
      const Candidate c{*facts.reachable_by, block, trajectory};
      candidates.push_back(c);
      if (!known_.contains(key(c))) unknown.push_back(c);
    }
  }
  const std::vector<Outcome> simulated =
      simulate_candidates(world_, unknown, false, threads, cancel, progress);
  LookaheadResult result;
  for (const Outcome& o : simulated) {
    if (o.cancelled)
      result.cancelled = true;
    else
      known_.emplace(key(o.candidate), o);
  }
  if (!result.cancelled) {
    result.simulated = static_cast<int>(simulated.size());
    result.outcomes.reserve(candidates.size());
    for (const Candidate& c : candidates) result.outcomes.push_back(known_.at(key(c)));
  }
  result.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace fras::prediction
