#include "prediction/oracle.hpp"

#include <chrono>
#include <limits>

namespace fras::prediction {

std::vector<Candidate> all_candidates(const Context& context) {
  std::vector<Candidate> candidates;
  for (const BlockFacts& b : context.blocks) {
    if (!b.reachable_by) continue;
    for (PullTrajectory trajectory : kPullTrajectories)
      candidates.push_back({*b.reachable_by, b.id, trajectory});
  }
  return candidates;
}

OracleResult run_oracle(const LookaheadWorld& world, const std::vector<Candidate>& candidates, int threads,
                        bool any_force) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Outcome> outcomes = simulate_candidates(world, candidates, any_force, threads);
  OracleResult result;
  if (!any_force) result.best_any = std::numeric_limits<double>::quiet_NaN();
  result.candidates = static_cast<int>(outcomes.size());
  bool have_limited = false, have_any = false;
  double candidate_ms = 0.0;
  for (const Outcome& o : outcomes) {
    candidate_ms += o.wall_ms;
    if (!o.error.empty()) {
      ++result.failed;
      continue;
    }
    if (!have_limited || o.visibility > result.best_under_limit ||
        (o.visibility == result.best_under_limit && o.force_n < result.best_under_limit_outcome.force_n)) {
      result.best_under_limit = o.visibility;
      result.best_under_limit_outcome = o;
      have_limited = true;
    }
    if (!any_force) continue;
    if (!have_any || o.visibility_any_force > result.best_any ||
        (o.visibility_any_force == result.best_any && o.force_any_n < result.best_any_outcome.force_any_n)) {
      result.best_any = o.visibility_any_force;
      result.best_any_outcome = o;
      have_any = true;
    }
  }
  result.candidate_ms_mean = outcomes.empty() ? 0.0 : candidate_ms / static_cast<double>(outcomes.size());
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace fras::prediction
