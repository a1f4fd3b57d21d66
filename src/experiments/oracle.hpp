#pragma once
/// The oracle of the physical limit per environment (src/prediction/oracle.hpp) over a range of
/// seeds, as `fras oracle` runs it: each environment's candidates in parallel (TBB), the seeds
/// shared among MPI ranks like a campaign's.

#include "core/config.hpp"
#include "experiments/distributed.hpp"
#include "prediction/oracle.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace fras::experiments {

struct OracleEnvironment {
  std::uint64_t seed = 0;
  prediction::OracleResult result;
  double threshold = 0.7;  ///< δ: the environment can be exposed under ε when best_under_limit > δ
};

/// The oracle of the standard scenario's environment of `seed` on the episode's own mesh.
/// @param any_force also the limit at any force; @param pair_top both arms together from each arm's
/// pair_top best blocks (prediction::run_oracle).
/// @throws InputError for a bad config or environment.
OracleEnvironment oracle_environment(const Config& config, std::uint64_t seed, int threads,
                                     bool any_force = true, int pair_top = 0);

/// Seeds seed0 … seed0 + count − 1; with `mpi`, rank r takes the seeds k with k mod size = r and
/// rank 0 returns them all (in seed order), the other ranks nothing.
std::vector<OracleEnvironment> oracle_campaign(const Config& config, std::uint64_t seed0, int count,
                                               int threads, const Distributed* mpi, bool any_force = true,
                                               int pair_top = 0);

/// One environment as JSON: seed, best_under_limit, best_any, candidate (block, arm, trajectory,
/// force_N, lift_mm, limit_reached) and candidate_any (best_any and candidate_any null when the
/// oracle ran under the limit only), pairs, best_both_arms, both_arms_raise_the_limit and
/// candidate_both_arms (with its partner; null without pairs), candidates, failed, wall_s,
/// candidate_ms_mean.
std::string oracle_json(const OracleEnvironment& environment);
OracleEnvironment oracle_from_json(const std::string& text);
/// The campaign's summary: environments, exposable_under_limit (share with best_under_limit > δ),
/// best_under_limit_mean/std, best_any_mean/std, with pairs both_arms_raise_the_limit (share),
/// exposable_with_both_arms and best_with_both_arms_mean (the better of one arm and two), wall_s_mean,
/// candidate_ms_mean, and the per-seed list.
std::string oracle_campaign_json(const std::vector<OracleEnvironment>& environments);

}  // namespace fras::experiments
