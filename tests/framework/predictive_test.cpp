// The predictive strategy (configs/predictive.yaml, asp/predictive.lp) and the oracle end to end.
// The suite whose name ends in Slow runs in the Release pass only.

#include "framework/episode.hpp"

#include <gtest/gtest.h>

#include <atomic>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "experiments/oracle.hpp"

namespace fras::framework {
namespace {

EpisodeResult run_profile(const std::string& profile, std::uint64_t seed,
                          const std::vector<std::string>& overrides) {
  Config config = load_config(FRAS_SOURCE_DIR "/configs/" + profile + ".yaml", overrides);
  config.solver.threads = 1;
  EpisodeOptions options;
  options.seed = seed;
  return run_episode(config, options);
}

// The oracle's limit under ε is at least what each strategy reaches, on a coarse mesh and tick so
// that the whole family of candidates stays cheap (the same mesh and tick for the episodes).
TEST(PredictiveSlow, TheOraclesLimitIsAtLeastEveryStrategysResult) {
  const std::vector<std::string> coarse{"tissue.element_mm=10", "motion.tick_s=0.25"};
  for (std::uint64_t seed : {1u, 2u}) {
    Config config = load_config(FRAS_SOURCE_DIR "/configs/paper.yaml", coarse);
    const experiments::OracleEnvironment oracle = experiments::oracle_environment(config, seed, 2);
    for (const std::string profile : {"paper", "predictive"}) {
      std::vector<std::string> overrides = coarse;
      overrides.emplace_back("reasoner.lookahead_element_mm=10");
      const EpisodeResult r = run_profile(profile, seed, overrides);
      EXPECT_GE(oracle.result.best_under_limit + 1e-9, r.visibility) << profile << " seed " << seed;
    }
  }
}

// On seed 10's environment (the coarse mesh and tick above, for speed) the paper's strategy ends at
// the re-plan limit: every grasp it tries is stopped by ε with the ROI covered. The predictive one
// simulates its candidates first and exposes the ROI, with the force limit holding throughout.
TEST(PredictiveSlow, ExposesTheROIWhereThePaperStrategyEndsAtTheReplanLimit) {
  const std::vector<std::string> coarse{"tissue.element_mm=10", "motion.tick_s=0.25"};
  const EpisodeResult paper = run_profile("paper", 10, coarse);
  EXPECT_FALSE(paper.visible);
  EXPECT_EQ(paper.end_reason.rfind("re-plan limit", 0), 0u) << paper.end_reason;
  const EpisodeResult predictive = run_profile("predictive", 10, coarse);
  EXPECT_TRUE(predictive.visible) << predictive.end_reason;
  EXPECT_EQ(predictive.end_reason, "ROI exposed");
  EXPECT_LT(predictive.replans.size(), paper.replans.size());
  EXPECT_FALSE(predictive.lookahead_ms.empty());
  EXPECT_FALSE(predictive.prediction_checks.empty());
  EXPECT_EQ(predictive.safety_violations, 0);
}

// reasoner.lookahead_widen with reasoner.prediction_choice most_visible, on the coarse mesh and tick
// above. Seed 16: none of the objective's 8 best exposes the ROI and the paper's rules end at the
// re-plan limit; the wider look-ahead finds a grasp further down the objective that does, and it is
// exposed with no re-plan. Seed 17: nothing exposes it under ε (the oracle's limit is 50 %); the
// grasp predicted to uncover most is pulled and kept, reaching the oracle's limit with no re-plan
// where the least-force choice falls back to the paper's rules and ends at the re-plan limit.
TEST(PredictiveSlow, AWiderLookaheadAndTheMostVisibleChoiceReachTheOraclesLimit) {
  const std::vector<std::string> coarse{"tissue.element_mm=10", "motion.tick_s=0.25",
                                        "reasoner.lookahead_element_mm=10"};
  std::vector<std::string> most_visible = coarse;
  most_visible.insert(most_visible.end(),
                      {"reasoner.lookahead_widen=true", "reasoner.prediction_choice=most_visible"});
  const EpisodeResult narrow = run_profile("predictive", 16, coarse);
  EXPECT_FALSE(narrow.visible);
  EXPECT_EQ(narrow.end_reason.rfind("re-plan limit", 0), 0u) << narrow.end_reason;
  const EpisodeResult wide = run_profile("predictive", 16, most_visible);
  EXPECT_EQ(wide.end_reason, "ROI exposed");
  EXPECT_TRUE(wide.replans.empty());
  EXPECT_EQ(wide.safety_violations, 0);

  Config config = load_config(FRAS_SOURCE_DIR "/configs/paper.yaml", coarse);
  const experiments::OracleEnvironment oracle = experiments::oracle_environment(config, 17, 2);
  ASSERT_LE(oracle.result.best_under_limit, config.awareness.visibility_threshold);
  const EpisodeResult least = run_profile("predictive", 17, coarse);
  const EpisodeResult held = run_profile("predictive", 17, most_visible);
  EXPECT_EQ(held.end_reason.rfind("no plan: the best predicted grasp is held", 0), 0u) << held.end_reason;
  EXPECT_TRUE(held.replans.empty());
  EXPECT_DOUBLE_EQ(held.visibility, oracle.result.best_under_limit);
  EXPECT_GE(held.visibility, least.visibility);
  EXPECT_LT(held.replans.size(), least.replans.size());
  EXPECT_EQ(held.safety_violations, 0);
}

/// A supervisor who asks to stop at the `stop_at`-th poll of the look-ahead.
class StopDuringLookahead final : public EpisodeControl {
 public:
  explicit StopDuringLookahead(int stop_at) : stop_at_(stop_at) {}
  bool stop_requested() override { return ++polls_ >= stop_at_; }
  int polls() const { return polls_.load(); }

 private:
  int stop_at_;
  std::atomic<int> polls_{0};
};

// The look-ahead polls the supervisor before every tick of every candidate: a stop asked for in the
// middle of the first decision ends the episode there, "aborted by the supervisor", before anything
// moved, with no plan run and no half-simulated candidate taken as a prediction.
TEST(EpisodeLookahead, TheSupervisorsStopEndsTheEpisodeDuringTheLookahead) {
  Config config =
      load_config(FRAS_SOURCE_DIR "/configs/predictive.yaml", {"tissue.element_mm=10", "motion.tick_s=0.25"});
  config.solver.threads = 1;
  StopDuringLookahead control(10);
  EpisodeOptions options;
  options.seed = 10;
  options.control = &control;
  const EpisodeResult stopped = run_episode(config, options);
  EXPECT_EQ(stopped.end_reason, "aborted by the supervisor");
  EXPECT_EQ(stopped.ticks, 0);
  EXPECT_TRUE(stopped.plan_ms.empty()) << "no plan was made from incomplete predictions";
  EXPECT_TRUE(stopped.prediction_checks.empty());
  // Each thread polls once more at most after the stop (its candidate's next tick, or the next
  // candidate's start) where a whole decision polls hundreds of times.
  EXPECT_LE(control.polls(), 10 + 2 * 32);
  StopDuringLookahead never(1 << 30);
  options.control = &never;
  const EpisodeResult full = run_episode(config, options);
  EXPECT_EQ(full.end_reason, "ROI exposed");
  EXPECT_GT(never.polls(), 10 + 2 * 32);
}

TEST(EpisodePredict, PredictsACandidateAndRefusesABlockOutsideTheGrid) {
  Config config = load_config(FRAS_SOURCE_DIR "/configs/robust.yaml",
                              {"reasoner.lookahead_element_mm=10", "reasoner.lookahead_tick_s=0.25"});
  config.solver.threads = 1;
  EpisodeOptions options;
  options.seed = 3;
  Episode episode(config, options);
  const prediction::Outcome o = episode.predict(BlockId{4, 4}, PullTrajectory::tilt20);
  EXPECT_TRUE(o.error.empty()) << o.error;
  EXPECT_GE(o.visibility, 0.0);
  EXPECT_LE(o.visibility, 1.0);
  EXPECT_GT(o.ticks, 0);
  EXPECT_EQ(o.candidate.trajectory, PullTrajectory::tilt20);
  EXPECT_THROW(episode.predict(BlockId{0, 4}, PullTrajectory::vertical), InputError);
  // Asking for a prediction does not make the paper's strategy predictive.
  const Plan plan = episode.plan("initial plan");
  EXPECT_TRUE(episode.finish("test").lookahead_ms.empty());
  EXPECT_EQ(plan.status, PlanStatus::found);
}

}  // namespace
}  // namespace fras::framework
