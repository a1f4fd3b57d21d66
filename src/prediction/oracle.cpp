#include "prediction/oracle.hpp"

#include <algorithm>
#include <array>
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

namespace {

/// Better under ε: more visible, then less force.
bool better_under_limit(const Outcome& a, const Outcome& b) {
  return a.visibility > b.visibility || (a.visibility == b.visibility && a.force_n < b.force_n);
}

}  // namespace

std::vector<std::pair<Candidate, Candidate>> best_pairs(const std::vector<Outcome>& outcomes, int pair_top) {
  // Per arm, each block's best outcome, best first.
  std::array<std::vector<Outcome>, 2> best;
  for (const Outcome& o : outcomes) {
    if (!o.error.empty() || o.partner) continue;
    auto& mine = best[static_cast<std::size_t>(arm_index(o.candidate.arm))];
    auto same = std::find_if(mine.begin(), mine.end(),
                             [&](const Outcome& b) { return b.candidate.block == o.candidate.block; });
    if (same == mine.end())
      mine.push_back(o);
    else if (better_under_limit(o, *same))
      *same = o;
  }
  for (auto& mine : best) {
    std::stable_sort(mine.begin(), mine.end(), better_under_limit);
    if (mine.size() > static_cast<std::size_t>(std::max(pair_top, 0)))
      mine.resize(static_cast<std::size_t>(pair_top));
  }
  std::vector<std::pair<Candidate, Candidate>> pairs;
  for (const Outcome& a : best[0]) {
    for (const Outcome& b : best[1]) pairs.emplace_back(a.candidate, b.candidate);
  }
  return pairs;
}

OracleResult run_oracle(const LookaheadWorld& world, const std::vector<Candidate>& candidates, int threads,
                        bool any_force, int pair_top) {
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
    if (!have_limited || better_under_limit(o, result.best_under_limit_outcome)) {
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
  const std::vector<std::pair<Candidate, Candidate>> pairs = best_pairs(outcomes, pair_top);
  const std::vector<Outcome> together = simulate_pairs(world, pairs, false, threads);
  result.pairs = static_cast<int>(pairs.size());
  bool have_pair = false;
  for (const Outcome& o : together) {
    if (!o.error.empty()) continue;
    if (!have_pair || better_under_limit(o, result.best_both_arms_outcome)) {
      result.best_both_arms = o.visibility;
      result.best_both_arms_outcome = o;
      have_pair = true;
    }
  }
  result.candidate_ms_mean = outcomes.empty() ? 0.0 : candidate_ms / static_cast<double>(outcomes.size());
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace fras::prediction
