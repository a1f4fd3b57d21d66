#pragma once
/// The oracle of the physical limit: every candidate of an environment (each block an arm can
/// reach × every pull trajectory, core/plan.hpp) simulated on the episode's own mesh with the force
/// limit active and run on past it; the best visibility reached with the force ≤ ε throughout (the
/// pull stopped where the force reached ε, as the episode's force limit stops it) and the best at
/// any force. No strategy that grasps once with a trajectory of the family can beat the first.

#include "prediction/candidate.hpp"

#include <utility>
#include <vector>

namespace fras::prediction {

struct OracleResult {
  int candidates = 0;
  int failed = 0;  ///< candidates whose FE solve failed (they count as predicting nothing)
  /// Best visibility with the tool force ≤ ε throughout (the pull ended where ε stopped it), the
  /// candidate that reached it and its largest force.
  double best_under_limit = 0.0;
  Outcome best_under_limit_outcome;
  /// Best visibility at the end of the whole pull whatever the force, its candidate and force
  /// (NaN when the oracle ran under the limit only).
  double best_any = 0.0;
  Outcome best_any_outcome;
  /// Both arms together (simulate_pair): the pairs simulated (each arm's best blocks, see
  /// run_oracle), the best visibility under ε among them and its pair (0 and none without pairs).
  int pairs = 0;
  double best_both_arms = 0.0;
  Outcome best_both_arms_outcome;
  double wall_s = 0.0;
  double candidate_ms_mean = 0.0;  ///< mean wall time of one candidate
};

/// The candidates of a context: every block an arm can reach (reachable_by) × every trajectory.
std::vector<Candidate> all_candidates(const Context& context);

/// Simulates `candidates` (simulate_candidates) and keeps the best of each kind; ties go to the
/// lower force, then to the earlier candidate.
/// @param any_force also run each pull on past ε to its end (best_any); false stops every candidate
/// where ε stops it, which leaves best_under_limit and its candidate as they are and costs less.
/// @param pair_top both arms together: each arm's `pair_top` best blocks under ε (each with its best
/// trajectory) are paired with the other arm's, pair_top² pairs pulled at once (0 = no pairs). The
/// pairs are a sample of the two-arm family, not all of it: best_both_arms is what two arms reach
/// at least.
OracleResult run_oracle(const LookaheadWorld& world, const std::vector<Candidate>& candidates,
                        int threads = 0, bool any_force = true, int pair_top = 0);

/// The pairs run_oracle simulates for `outcomes` (see pair_top): {psm1's grasp, psm2's grasp}.
std::vector<std::pair<Candidate, Candidate>> best_pairs(const std::vector<Outcome>& outcomes, int pair_top);

}  // namespace fras::prediction
