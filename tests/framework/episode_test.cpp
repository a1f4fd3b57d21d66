// End-to-end episodes of the FRAS loop on the paper's setup (default mesh, N = 7, ε = 0.5 N,
// δ = 70%), seeded. Each seed was picked because its environment shows the behaviour named in
// the test; the assertions check that behaviour, so a change in the physics, the knowledge
// base or the loop that loses it makes the test fail. Suites end in "Slow": Release pass only.

#include "framework/episode.hpp"
#include "experiments/campaign.hpp"

#include "episode_log.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace fras::framework {
namespace {

/// What a test changes in the paper's setup.
struct Setup {
  /// 0 stops the episode at its first re-plan, after that plan is made: enough for the tests
  /// that check how the loop recovers.
  int max_replans = 5;
  /// 0: the literal environment, where the ROI may lie next to an AP disc, so that pulls near
  /// it reach the force limit and the recoveries B and C are needed.
  double roi_clearance_mm = Config{}.roi.attachment_clearance_mm;
  bool stop_at_exposure = false;
};

/// One episode of the paper's setup.
EpisodeResult run(ScenarioKind scenario, std::uint64_t seed, EpisodeLog* log = nullptr,
                  const Setup& setup = {}) {
  Config config;
  config.solver.threads = 1;
  config.reasoner.max_replans = setup.max_replans;
  config.roi.attachment_clearance_mm = setup.roi_clearance_mm;
  config.motion.stop_at_exposure = setup.stop_at_exposure;
  EpisodeOptions options;
  options.scenario = scenario;
  options.seed = seed;
  options.observer = log;
  return run_episode(config, options);
}

std::vector<ActionKind> kinds(const Plan& plan) {
  std::vector<ActionKind> out;
  for (const Action& a : plan.actions) out.push_back(a.kind);
  return out;
}

/// The episode's JSON without its timing fields.
std::string outcome(const EpisodeResult& r) {
  nlohmann::json j = nlohmann::json::parse(to_json(r, true));
  for (const char* timing : {"wall_s", "plan_ms", "sim_ms_per_tick", "safety_ms_per_tick"}) j.erase(timing);
  return j.dump();
}

constexpr std::uint64_t kSeedStandard = 1;
constexpr std::uint64_t kSeedLateral = 4;
constexpr std::uint64_t kSeedRegrasp = 4;
constexpr std::uint64_t kSeedNolimit = 1;

TEST(EpisodeSlow, StandardExposesRoiWithReachGraspPull) {
  EpisodeLog log;
  const EpisodeResult r = run(ScenarioKind::standard, kSeedStandard, &log);
  ASSERT_FALSE(log.plans.empty());
  EXPECT_EQ(kinds(log.plans.front()),
            (std::vector<ActionKind>{ActionKind::reach, ActionKind::grasp, ActionKind::pull}));
  EXPECT_TRUE(r.replans.empty()) << r.end_reason;
  EXPECT_TRUE(r.visible) << r.end_reason;
  EXPECT_GE(r.visibility, 0.7);
  EXPECT_EQ(r.end_reason, "ROI exposed");
  EXPECT_LT(r.max_tool_force_n, 0.5 + 0.05);  // stopped at the limit at most one tick late
  EXPECT_EQ(log.plans.back().status, PlanStatus::goal_reached);
}

TEST(EpisodeSlow, ForceLimitDuringPullTriggersLateralMove) {
  EpisodeLog log;
  const EpisodeResult r =
      run(ScenarioKind::standard, kSeedLateral, &log, {.max_replans = 0, .roi_clearance_mm = 0});
  ASSERT_TRUE(r.replanned(ReplanKind::lateral)) << r.end_reason;
  ASSERT_GE(log.plans.size(), 2u);
  EXPECT_NE(log.triggers[1].find("force limit"), std::string::npos) << log.triggers[1];
  const Context& at_limit = log.contexts[1];
  const Plan& replan = log.plans[1];
  ASSERT_FALSE(replan.actions.empty());
  EXPECT_EQ(replan.actions.front().kind, ActionKind::move);
  // Scenario B: the grasp was away from the APs and the move goes to the block above the ROI.
  const ArmFacts& arm = at_limit.arms[static_cast<std::size_t>(arm_index(replan.actions.front().arm))];
  ASSERT_TRUE(arm.in_hand.has_value());
  EXPECT_TRUE(arm.max_height);
  EXPECT_FALSE(at_limit.block(*arm.in_hand).fixed);
  EXPECT_EQ(replan.actions.front().block, roi_block(at_limit));
}

// Seed 5003 under the paper's objective: psm1 grasps block (1,7), the pull stops at ε and the
// lateral move at its force guard, by then the tissue has been carried away from the block's
// centre. Awareness read block points at the fixed centres then, so the context lost the grasped
// block ("not at any block") and every re-plan released and grasped (1,7) again until the re-plan
// limit. Block points are material points now: the held block stays in hand, and once released it
// is never chosen again.
TEST(EpisodeSlow, GraspedBlockIsTrackedThroughTheLateralMoveAndNotGraspedAgain) {
  Config config;
  config.solver.threads = 1;
  config.reasoner.objective = Objective::paper;
  config.reasoner.max_replans = 2;
  EpisodeLog log;
  EpisodeOptions options;
  options.seed = 5003;
  options.observer = &log;
  run_episode(config, options);
  ASSERT_GE(log.plans.size(), 3u);
  ASSERT_EQ(log.plans[1].actions.front().kind, ActionKind::move);  // B after the pull's force stop
  const BlockId grasped = *log.plans[0].actions.front().block;
  const ArmFacts& after_move =
      log.contexts[2].arms[static_cast<std::size_t>(arm_index(log.plans[1].actions.front().arm))];
  EXPECT_EQ(after_move.in_hand, grasped);
  EXPECT_TRUE(after_move.moved);
  std::vector<BlockId> released;
  for (std::size_t k = 1; k < log.plans.size(); ++k) {
    for (const Action& a : log.plans[k].actions) {
      if (a.kind == ActionKind::release) {
        const ArmFacts& releasing = log.contexts[k].arms[static_cast<std::size_t>(arm_index(a.arm))];
        ASSERT_TRUE(releasing.in_hand.has_value())
            << "plan " << k << " releases an arm holding no known block";
        released.push_back(*releasing.in_hand);
      }
      if (a.kind == ActionKind::grasp) {
        EXPECT_EQ(std::find(released.begin(), released.end(), *a.block), released.end())
            << "plan " << k << " grasps the released block " << block_label(*a.block) << " again";
      }
    }
  }
  EXPECT_FALSE(released.empty());
}

TEST(EpisodeSlow, IgnoreApsRegraspsAfterGraspingNearAnAttachmentPoint) {
  EpisodeLog log;
  const EpisodeResult r =
      run(ScenarioKind::ignore_aps, kSeedRegrasp, &log, {.max_replans = 0, .roi_clearance_mm = 0});
  ASSERT_TRUE(r.replanned(ReplanKind::regrasp)) << r.end_reason;
  ASSERT_GE(log.plans.size(), 2u);
  // The first selection ignored the APs and took a fixed block; the re-plan releases it and
  // takes another block that is not fixed.
  EXPECT_TRUE(log.contexts[0].ignore_aps);
  const BlockId first = *log.plans[0].actions.front().block;
  EXPECT_TRUE(log.contexts[0].block(first).fixed);
  const Plan& replan = log.plans[1];
  EXPECT_FALSE(log.contexts[1].ignore_aps);
  ASSERT_FALSE(replan.actions.empty());
  EXPECT_EQ(replan.actions.front().kind, ActionKind::release);
  for (const Action& a : replan.actions) {
    if (a.kind == ActionKind::reach) {
      EXPECT_NE(*a.block, first);
      EXPECT_FALSE(log.contexts[1].block(*a.block).fixed);
    }
  }
}

TEST(EpisodeSlow, StopAtExposureEndsThePullOnceTheRoiIsVisible) {
  EpisodeLog log;
  const EpisodeResult full = run(ScenarioKind::standard, kSeedStandard);
  const EpisodeResult stopped = run(ScenarioKind::standard, kSeedStandard, &log, {.stop_at_exposure = true});
  EXPECT_TRUE(stopped.visible) << stopped.end_reason;
  EXPECT_TRUE(stopped.replans.empty());
  // It stops at the first tick above δ, so it pulls less high and loads the tissue less than the
  // paper's pull on to h (which the force limit ends).
  EXPECT_LT(stopped.visibility, full.visibility);
  EXPECT_LT(stopped.max_tool_force_n, full.max_tool_force_n);
  EXPECT_LT(stopped.force_curve.back()[0], full.force_curve.back()[0]);
  EXPECT_EQ(log.plans.back().status, PlanStatus::goal_reached);
}

TEST(EpisodeSlow, NolimitForcePassesTheLimitItWouldHaveHad) {
  const EpisodeResult r = run(ScenarioKind::nolimit, kSeedNolimit);
  EXPECT_GT(r.max_tool_force_n, 0.5);
  EXPECT_TRUE(r.replans.empty());
}

TEST(EpisodeSlow, CampaignResultsIdenticalWhateverTheThreads) {
  const std::vector<std::uint64_t> seeds{kSeedStandard, 2, kSeedRegrasp};
  const auto runner = [](std::uint64_t seed) {
    return run(ScenarioKind::ignore_aps, seed, nullptr, {.max_replans = 0});
  };
  const auto one = experiments::run_episodes(seeds, 1, runner);
  const auto two = experiments::run_episodes(seeds, 2, runner);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t k = 0; k < one.size(); ++k) EXPECT_EQ(outcome(one[k]), outcome(two[k])) << seeds[k];
}

}  // namespace
}  // namespace fras::framework
