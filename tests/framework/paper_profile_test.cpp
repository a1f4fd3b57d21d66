// The paper's three scenarios of §IV-A (Figs. 3–5) end to end with the paper-reproduction profile
// (configs/paper.yaml). Each seed was found by trying the calibration seeds (1001 onwards) for an
// episode that shows the scenario; the assertions check the action sequence and the outcome, so a
// change of the physics, the knowledge base or the loop that loses the scenario fails the test.
// Release pass only (suite name ends in Slow).

#include "framework/episode.hpp"

#include <gtest/gtest.h>

#include "core/config.hpp"
#include "episode_log.hpp"

namespace fras::framework {
namespace {

EpisodeResult run_paper(ScenarioKind scenario, std::uint64_t seed, EpisodeLog& log) {
  Config config = load_config(FRAS_SOURCE_DIR "/configs/paper.yaml");
  config.solver.threads = 1;
  EpisodeOptions options;
  options.scenario = scenario;
  options.seed = seed;
  options.observer = &log;
  return run_episode(config, options);
}

using K = ActionKind;

// Scenario A (Fig. 3): the force stays below ε, the pull exposes the ROI.
TEST(PaperProfileSlow, ScenarioAPullExposesTheRoi) {
  EpisodeLog log;
  const EpisodeResult r = run_paper(ScenarioKind::standard, 1014, log);
  EXPECT_EQ(r.end_reason, "ROI exposed");
  EXPECT_TRUE(r.visible);
  EXPECT_TRUE(r.replans.empty());
  EXPECT_EQ(log.started_kinds(), (std::vector<K>{K::reach, K::grasp, K::pull}));
  EXPECT_LT(r.max_tool_force_n, 0.5 * 1.1);  // the limit checked once per tick
}

// Scenario B (Fig. 4): ε stops the pull with the ROI still covered; the arm moves the tissue
// laterally over the ROI at that height, which exposes it.
TEST(PaperProfileSlow, ScenarioBLateralMoveAfterTheForceLimitExposesTheRoi) {
  EpisodeLog log;
  const EpisodeResult r = run_paper(ScenarioKind::standard, 1035, log);
  EXPECT_EQ(r.end_reason, "ROI exposed");
  ASSERT_EQ(r.replans.size(), 1u);
  EXPECT_EQ(r.replans[0].kind, ReplanKind::lateral);
  EXPECT_NE(r.replans[0].trigger.find("force limit"), std::string::npos) << r.replans[0].trigger;
  EXPECT_EQ(log.started_kinds(), (std::vector<K>{K::reach, K::grasp, K::pull, K::move}));
  // The move goes over the block above the ROI, with the grasped block away from the APs.
  ASSERT_GE(log.contexts.size(), 2u);
  const Context& at_limit = log.contexts[1];
  const Action& move = log.started.back();
  EXPECT_EQ(move.block, roi_block(at_limit));
  const ArmFacts& arm = at_limit.arms[static_cast<std::size_t>(arm_index(move.arm))];
  ASSERT_TRUE(arm.in_hand.has_value());
  EXPECT_FALSE(at_limit.block(*arm.in_hand).fixed);
}

// Scenario C (Fig. 5): the first grasp, closest to the ROI regardless of the APs, is close to an
// AP; ε is reached right after grasping; the arm releases and grasps away from the APs, and the
// pull there exposes the ROI.
TEST(PaperProfileSlow, ScenarioCRegraspAwayFromTheApsExposesTheRoi) {
  EpisodeLog log;
  const EpisodeResult r = run_paper(ScenarioKind::ignore_aps, 1011, log);
  EXPECT_EQ(r.end_reason, "ROI exposed");
  ASSERT_EQ(r.replans.size(), 1u);
  EXPECT_EQ(r.replans[0].kind, ReplanKind::regrasp);
  EXPECT_EQ(log.started_kinds(),
            (std::vector<K>{K::reach, K::grasp, K::pull, K::release, K::reach, K::grasp, K::pull}));
  const BlockId first = *log.started[0].block;
  const BlockId second = *log.started[4].block;
  EXPECT_TRUE(log.contexts[0].block(first).fixed);
  EXPECT_FALSE(log.contexts[1].block(second).fixed);
  EXPECT_NE(first, second);
  // "Right after grasping": the force limit stopped the first pull within a few mm of lift.
  ASSERT_FALSE(r.force_curve.empty());
  double lift_at_limit_mm = 0.0;
  for (const auto& [lift_mm, force_n] : r.force_curve) {
    if (force_n >= 0.5) {
      lift_at_limit_mm = lift_mm;
      break;
    }
  }
  EXPECT_GT(lift_at_limit_mm, 0.0);
  EXPECT_LT(lift_at_limit_mm, 5.0);
}

}  // namespace
}  // namespace fras::framework
