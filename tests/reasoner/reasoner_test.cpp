// The clingo driver: deadline, unsat, externals reset, determinism, re-plan modes, explanations.

#include "reasoner/reasoner.hpp"
#include "core/errors.hpp"
#include "core/rng.hpp"
#include "experiments/plan_bench.hpp"
#include "test_support.hpp"
#include "test_temp.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <thread>

namespace fras::reasoner {
namespace {

using experiments::random_planning_context;
using experiments::stopped_grasp_context;
using testing::action_atoms;
using testing::asp_dir;

Context random_context(int grid, double f, std::uint64_t seed) {
  Rng rng(seed);
  return random_planning_context(grid, f, rng);
}

TEST(Reasoner, InitialPlanIsReachGraspPullAtAnAdmissibleBlock) {
  const Context c = random_context(7, 0.3, 11);
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  const Plan plan = reasoner.plan(c);
  ASSERT_EQ(plan.status, PlanStatus::found);
  ASSERT_EQ(plan.actions.size(), 3u);
  EXPECT_EQ(plan.actions[0].kind, ActionKind::reach);
  EXPECT_EQ(plan.actions[1].kind, ActionKind::grasp);
  EXPECT_EQ(plan.actions[2].kind, ActionKind::pull);
  const BlockFacts& chosen = c.block(*plan.actions[0].block);
  EXPECT_FALSE(chosen.fixed);
  EXPECT_EQ(chosen.reachable_by, plan.actions[0].arm);
  EXPECT_TRUE(plan.optimal);
  EXPECT_EQ(plan.horizon, 3);
  EXPECT_GT(plan.total_ms, 0.0);
}

TEST(Reasoner, ChosenBlockIsOptimalForTheClearanceObjective) {
  // Brute force over the blocks: max min(clearance, cap), then min ROI distance.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Context c = random_context(6, 0.5, seed);
    Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
    const int cap = static_cast<int>(testing::test_config().clearance_cap_mm);
    const Plan plan = reasoner.plan(c);
    ASSERT_EQ(plan.status, PlanStatus::found);
    const BlockId roi = *roi_block(c);
    std::pair<int, int> best{-1, 0};
    for (const BlockFacts& b : c.blocks) {
      if (b.fixed || !b.reachable_by) continue;
      const std::pair<int, int> key{clearance_mm(c, b.id, cap), -block_distance_mm(c, b.id, roi)};
      best = std::max(best, key);
    }
    const BlockId chosen = *plan.actions.front().block;
    EXPECT_EQ(clearance_mm(c, chosen, cap), best.first) << seed;
    EXPECT_EQ(-block_distance_mm(c, chosen, roi), best.second) << seed;
    ASSERT_EQ(plan.objective.size(), 3u);
    EXPECT_EQ(plan.objective[0], 255 - best.first);  // cost 255 - clearance (asp/goal.lp)
    EXPECT_EQ(plan.objective[1], -best.second);
  }
}

TEST(Reasoner, GoalReachedGivesTheEmptyPlan) {
  Context c = random_context(5, 0.3, 3);
  c.visible_roi = true;
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  const Plan plan = reasoner.plan(c);
  EXPECT_EQ(plan.status, PlanStatus::goal_reached);
  EXPECT_TRUE(plan.actions.empty());
  EXPECT_EQ(plan.horizon, 0);
}

TEST(Reasoner, UnsatisfiableContextIsReportedNotHung) {
  Context c = random_context(5, 0.3, 4);
  for (BlockFacts& b : c.blocks) b.reachable_by.reset();
  for (bool ahead : {true, false}) {
    ReasonerConfig config = testing::test_config();
    config.prepare_ahead = ahead;
    Reasoner reasoner(config, Encoding::fras, asp_dir());
    const Plan plan = reasoner.plan(c);
    EXPECT_EQ(plan.status, PlanStatus::no_plan);
    EXPECT_NE(plan.reason.find("no admissible grasp"), std::string::npos) << plan.reason;
    EXPECT_TRUE(plan.actions.empty());
    EXPECT_NE(plan.explanation.back().find("none"), std::string::npos);
  }
}

TEST(Reasoner, HeldGraspIsUsedWhenNoOtherBlockIsAdmissible) {
  // Only the grasp in hand can still expose the ROI: every other block is unreachable. "No
  // admissible grasp point" (base, asp/recovery.lp) reads the pull and lateral-move rules of
  // check(0): it holds only while base is ground together with check(0), as the driver does.
  const Context c = random_context(5, 0.3, 6);
  BlockId held{};
  for (const BlockFacts& b : c.blocks) {
    if (!b.fixed && !b.above_roi && b.reachable_by) held = b.id;
  }
  ASSERT_GT(held.i, 0);
  for (bool ahead : {true, false}) {
    Context pulling = stopped_grasp_context(c, held, *c.block(held).reachable_by);
    for (BlockFacts& b : pulling.blocks) {
      if (b.id != held) b.reachable_by.reset();
    }
    Context stopped = pulling;
    pulling.arms[arm_index(*c.block(held).reachable_by)].max_height = false;
    ReasonerConfig config = testing::test_config();
    config.prepare_ahead = ahead;
    Reasoner reasoner(config, Encoding::fras, asp_dir());
    const Plan pull = reasoner.plan(pulling);
    ASSERT_EQ(pull.status, PlanStatus::found) << ahead << ": " << pull.reason;
    EXPECT_EQ(action_atoms(pull),
              std::vector<std::string>{
                  fmt::format("pull({},{},0)", arm_name(*c.block(held).reachable_by), block_term(held))});
    const Plan move = reasoner.plan(stopped);
    ASSERT_EQ(move.status, PlanStatus::found) << ahead << ": " << move.reason;
    ASSERT_EQ(move.actions.size(), 1u);
    EXPECT_EQ(move.actions[0].kind, ActionKind::move);
    EXPECT_NE(std::find(move.atoms.begin(), move.atoms.end(),
                        fmt::format("lateral({},{})", arm_name(*c.block(held).reachable_by),
                                    block_term(*roi_block(c)))),
              move.atoms.end());
  }
}

TEST(Reasoner, HorizonLimitIsReportedAsNoPlan) {
  // Recovery C needs 4 steps; a horizon of 2 cannot hold it and the paper encoding has no
  // no_plan rule, so this exercises the driver's own limit.
  const Context c = random_context(5, 0.5, 5);
  const BlockId near_ap = *experiments::nearest_fixed_to_roi(c);
  ReasonerConfig config;
  config.max_horizon = 2;
  config.deadline_ms = 60000.0;  // the horizon, not the deadline, must end this search
  Reasoner reasoner(config, Encoding::paper, asp_dir());
  const Plan plan = reasoner.plan(stopped_grasp_context(c, near_ap, *c.block(near_ap).reachable_by));
  EXPECT_EQ(plan.status, PlanStatus::no_plan);
  EXPECT_NE(plan.reason.find("within 2 steps"), std::string::npos) << plan.reason;
}

TEST(Reasoner, DeadlineIsRespected) {
  const Context c = random_context(20, 0.3, 6);
  ReasonerConfig config;
  config.deadline_ms = 1e-3;  // passes during grounding: no solve may start
  for (bool ahead : {true, false}) {
    config.prepare_ahead = ahead;
    Reasoner reasoner(config, Encoding::fras, asp_dir());
    const Plan plan = reasoner.plan(c);
    EXPECT_EQ(plan.status, PlanStatus::no_plan);
    EXPECT_FALSE(plan.optimal);
    EXPECT_NE(plan.reason.find("deadline"), std::string::npos) << plan.reason;
  }
}

TEST(Reasoner, EarlierPlansLeaveNoTrace) {
  // A Reasoner that planned a stopped grasp, a failed block and Scenario C (on Controls prepared
  // ahead) must plan the initial context exactly as a new Reasoner does.
  const Context c = random_context(7, 0.5, 7);
  Reasoner fresh(testing::test_config(), Encoding::fras, asp_dir());
  const Plan expected = fresh.plan(c);
  ASSERT_EQ(expected.status, PlanStatus::found);
  Reasoner reused(testing::test_config(), Encoding::fras, asp_dir());
  Context noisy = stopped_grasp_context(c, *expected.actions[0].block, expected.actions[0].arm);
  noisy.block(*expected.actions[0].block).failed = true;
  noisy.ignore_aps = true;
  const Plan regrasp = reused.plan(noisy);
  ASSERT_EQ(regrasp.status, PlanStatus::found);
  EXPECT_NE(regrasp.actions.back().block, expected.actions[0].block);
  const Plan again = reused.plan(c);
  EXPECT_EQ(action_atoms(again), action_atoms(expected));
  EXPECT_EQ(again.objective, expected.objective);
}

TEST(Reasoner, ControlPreparedAheadPlansAsOneBuiltInTheCall) {
  // reasoner.prepare_ahead builds the next Control in the background, its steps ground before the
  // observation through the externals of asp/prepared.lp; plans, objectives and the answer-set
  // atoms must be those of a Control built in the call, over an episode's re-plans and the other
  // states the steps read from base (leaving out any one of those externals fails this test).
  ReasonerConfig cold_config = testing::test_config();
  cold_config.prepare_ahead = false;
  Reasoner ahead(testing::test_config(), Encoding::fras, asp_dir());
  Reasoner cold(cold_config, Encoding::fras, asp_dir());
  EXPECT_EQ(ahead.last_prepare_ms(), 0.0);
  for (std::uint64_t seed = 20; seed < 24; ++seed) {
    const Context c = random_context(7, 0.5, seed);
    const Plan a = ahead.plan(c);
    ASSERT_EQ(a.status, PlanStatus::found) << seed;
    const Context b = stopped_grasp_context(c, *a.actions[0].block, a.actions[0].arm);
    const BlockId near_ap = *experiments::nearest_fixed_to_roi(c);
    const Context r = stopped_grasp_context(c, near_ap, *c.block(near_ap).reachable_by);
    // Every other state the steps read from base through asp/prepared.lp's externals: the
    // lateral move done (moved), a jaw closed on nothing, the tool already over the ROI, the ROI
    // visible, Scenario C's first grasp (ignore_aps), no admissible grasp point left.
    Context moved = b;
    moved.arms[arm_index(a.actions[0].arm)].moved = true;
    Context empty_jaw = c;
    empty_jaw.arms[arm_index(a.actions[0].arm)].closed_gripper = true;
    Context over_roi = b;
    over_roi.arms[arm_index(a.actions[0].arm)].at = roi_block(c);
    Context visible = b;
    visible.visible_roi = true;
    Context first_grasp = c;
    first_grasp.ignore_aps = true;
    Context stuck = r;
    for (BlockFacts& block : stuck.blocks) {
      if (block.id != near_ap) block.reachable_by.reset();
    }
    // The tool already at the plan's grasp point (a re-plan after the reach), and a grasp over the
    // ROI stopped by the force limit (no lateral move to make).
    Context reached = c;
    reached.arms[arm_index(a.actions[0].arm)].at = a.actions[0].block;
    const BlockId roi = *roi_block(c);
    const Arm roi_arm = c.block(roi).reachable_by.value_or(Arm::psm1);
    Context held_roi = stopped_grasp_context(c, roi, roi_arm);
    held_roi.arms[arm_index(roi_arm)].at.reset();  // so that held_over_roi/1 alone says it
    // reasoner.prediction_choice most_visible: the stopped grasp kept (held_best, no_plan), and a new
    // grasp predicted to expose the ROI.
    Context held_best = b;
    held_best.prefer_most_visible = true;
    held_best.visibility = 0.5;
    held_best.predictions = {{*a.actions[0].block, PullTrajectory::vertical, 50, 30}};
    Context exposing = held_best;
    exposing.predictions = {{roi, PullTrajectory::tilt20, 90, 40}};
    for (const Context* context : std::initializer_list<const Context*>{
             &c, &b, &r, &moved, &empty_jaw, &over_roi, &visible, &first_grasp, &stuck, &reached, &held_roi,
             &held_best, &exposing}) {
      ahead.await_prepared();
      const Plan p = ahead.plan(*context);
      const Plan q = cold.plan(*context);
      EXPECT_EQ(p.status, q.status) << seed;
      EXPECT_EQ(action_atoms(p), action_atoms(q)) << seed;
      EXPECT_EQ(p.objective, q.objective) << seed;
      EXPECT_EQ(p.atoms, q.atoms) << seed;
    }
    EXPECT_EQ(ahead.plan(stuck).status, PlanStatus::no_plan) << seed;
    EXPECT_EQ(ahead.plan(held_best).status, PlanStatus::no_plan) << seed;
  }
  ahead.await_prepared();
  EXPECT_GT(ahead.last_prepare_ms(), 0.0);
  EXPECT_EQ(cold.last_prepare_ms(), 0.0);
}

TEST(Reasoner, MostVisibleGraspsTheBestPredictionAndKeepsItOnceNothingIsPredictedToUncoverMore) {
  // reasoner.prediction_choice most_visible (asp/predictive.lp), none predicted to expose the ROI
  // (δ = 70 %): the grasp and trajectory predicted to uncover most of it, then, once the force limit
  // stopped that pull, the grasp kept while no admissible candidate is predicted to uncover more, and
  // the paper's lateral move where one is.
  const Context c = random_context(7, 0.3, 11);
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  const Plan first = reasoner.plan(c);
  ASSERT_EQ(first.status, PlanStatus::found);
  const BlockId preferred = *first.actions[0].block;
  std::optional<BlockId> other;
  for (const BlockFacts& b : c.blocks) {
    if (b.id != preferred && b.reachable_by && !b.fixed && !b.above_roi) other = b.id;
  }
  ASSERT_TRUE(other);
  Context most = c;
  most.prefer_most_visible = true;
  most.predictions = {{preferred, PullTrajectory::vertical, 40, 20},
                      {*other, PullTrajectory::tilt40, 60, 45}};
  const Plan chosen = reasoner.plan(most);
  ASSERT_EQ(chosen.status, PlanStatus::found);
  EXPECT_EQ(chosen.actions.back().block, other);
  EXPECT_EQ(chosen.actions.back().trajectory, PullTrajectory::tilt40);
  Context least = most;  // least_force: nothing exposes, the paper's rules choose
  least.prefer_most_visible = false;
  EXPECT_EQ(action_atoms(reasoner.plan(least)), action_atoms(first));

  Context held = stopped_grasp_context(c, *other, *c.block(*other).reachable_by);
  held.prefer_most_visible = true;
  held.visibility = 0.61;
  held.predictions = {{preferred, PullTrajectory::vertical, 61, 20}};
  const Plan kept = reasoner.plan(held);
  EXPECT_EQ(kept.status, PlanStatus::no_plan);
  EXPECT_TRUE(kept.actions.empty());
  EXPECT_NE(kept.reason.find("best predicted grasp is held"), std::string::npos) << kept.reason;
  held.predictions = {{preferred, PullTrajectory::vertical, 62, 20}};  // one point more: not kept
  const Plan moved = reasoner.plan(held);
  ASSERT_EQ(moved.status, PlanStatus::found);
  EXPECT_NE(moved.actions.at(0).kind, ActionKind::grasp);
}

TEST(Reasoner, ReasonerEndsWhilePreparingAhead) {
  // Destroyed right after a plan, while its next Control is being built: no hang, no leak under
  // the sanitizers.
  const Context c = random_context(10, 0.5, 25);
  for (int k = 0; k < 20; ++k) {
    Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
    EXPECT_EQ(reasoner.plan(c).status, PlanStatus::found);
  }
}

TEST(Reasoner, SameSeedSameResult) {
  const Context a = random_context(8, 0.3, 42);
  const Context b = random_context(8, 0.3, 42);
  Reasoner r1(testing::test_config(), Encoding::fras, asp_dir());
  Reasoner r2(testing::test_config(), Encoding::fras, asp_dir());
  const Plan p1 = r1.plan(a), p2 = r2.plan(b);
  EXPECT_EQ(action_atoms(p1), action_atoms(p2));
  EXPECT_EQ(p1.objective, p2.objective);
  EXPECT_EQ(p1.explanation, p2.explanation);
  EXPECT_EQ(action_atoms(r1.plan(a)), action_atoms(p1));  // and on the next call of the episode
}

TEST(Reasoner, ConcurrentReasonersPlanAsIfAlone) {
  // Campaign threads each run a Reasoner: their plans must be those of a lone call (clingo 5.4 mixes
  // up the ground callbacks and symbols of Controls grounding at the same time in two threads).
  constexpr int kContexts = 12;
  std::vector<Context> contexts;
  std::vector<std::vector<std::string>> alone;
  Reasoner lone(testing::test_config(), Encoding::fras, asp_dir());
  for (int k = 0; k < kContexts; ++k) {
    contexts.push_back(random_context(5 + k % 6, 0.3, 100 + static_cast<std::uint64_t>(k)));
    alone.push_back(action_atoms(lone.plan(contexts.back())));
  }
  std::vector<std::vector<std::string>> got[2];
  auto worker = [&](int id) {
    Reasoner r(testing::test_config(), Encoding::fras, asp_dir());
    for (int round = 0; round < 5; ++round) {
      for (int k = 0; k < kContexts; ++k)
        got[id].push_back(action_atoms(r.plan(contexts[(k + id) % kContexts])));
    }
  };
  std::thread a(worker, 0), b(worker, 1);
  a.join();
  b.join();
  for (int id = 0; id < 2; ++id) {
    ASSERT_EQ(got[id].size(), 5u * kContexts);
    for (std::size_t n = 0; n < got[id].size(); ++n) {
      EXPECT_EQ(got[id][n], alone[(n % kContexts + static_cast<std::size_t>(id)) % kContexts])
          << id << " " << n;
    }
  }
}

TEST(Reasoner, ScenarioCFirstGraspIgnoresAttachmentPoints) {
  Context c = random_context(7, 0.5, 8);
  c.ignore_aps = true;
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  const Plan plan = reasoner.plan(c);
  ASSERT_EQ(plan.status, PlanStatus::found);
  const BlockId roi = *roi_block(c);
  int nearest = 1 << 30;
  for (const BlockFacts& b : c.blocks) {
    if (b.reachable_by) nearest = std::min(nearest, block_distance_mm(c, b.id, roi));
  }
  EXPECT_EQ(block_distance_mm(c, *plan.actions[0].block, roi), nearest);
  EXPECT_NE(plan.actions[0].reason.find("Scenario C"), std::string::npos) << plan.actions[0].reason;
}

TEST(Reasoner, ExplanationGivesContextAndReasons) {
  const Context c = random_context(7, 0.3, 9);
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  const Plan plan = reasoner.plan(c);
  ASSERT_EQ(plan.status, PlanStatus::found);
  ASSERT_GE(plan.explanation.size(), plan.actions.size() + 2);
  EXPECT_NE(plan.explanation.front().find("grid 7×7"), std::string::npos) << plan.explanation.front();
  const std::string& reach = plan.actions[0].reason;
  EXPECT_NE(reach.find("mm from the nearest attachment point"), std::string::npos) << reach;
  EXPECT_NE(reach.find("from the ROI"), std::string::npos) << reach;
  EXPECT_NE(reach.find("runner-up"), std::string::npos) << reach;
  for (const Action& a : plan.actions) EXPECT_FALSE(a.reason.empty());
}

TEST(Reasoner, ReplanKindAndAdmissibleBlocksAreTheSolvers) {
  // The re-plan kind is replan_kind/1 and the runner-up is the cheapest of the grasp_cost/4 atoms
  // of the answer set (asp/goal.lp), not re-derived from the context.
  const Context c = random_context(7, 0.5, 21);
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  const Plan initial = reasoner.plan(c);
  ASSERT_EQ(initial.status, PlanStatus::found);
  EXPECT_EQ(initial.replan_kind, ReplanKind::other);
  // A jaw closed on nothing is opened and the tissue grasped anew: a re-grasp.
  Context empty_jaw = c;
  empty_jaw.arms[arm_index(initial.actions[0].arm)].closed_gripper = true;
  const Plan regrasp = reasoner.plan(empty_jaw);
  ASSERT_EQ(regrasp.status, PlanStatus::found);
  EXPECT_EQ(regrasp.actions.front().kind, ActionKind::release);
  EXPECT_EQ(regrasp.replan_kind, ReplanKind::regrasp);
  // One admissible block left: the reach says so.
  Context alone = c;
  for (BlockFacts& b : alone.blocks) {
    if (b.id != *initial.actions[0].block) b.reachable_by.reset();
  }
  const Plan only = reasoner.plan(alone);
  ASSERT_EQ(only.status, PlanStatus::found);
  EXPECT_NE(only.actions[0].reason.find("(the only admissible block)"), std::string::npos)
      << only.actions[0].reason;
  EXPECT_EQ(only.actions[0].reason.find("runner-up"), std::string::npos) << only.actions[0].reason;
}

TEST(Reasoner, ActionsCarryTheEffectsTheProgramExpects) {
  // expected/2 of asp/actions.lp: reach → at the grasp point, grasp → tissue in hand, pull → ROI
  // visible; after a grasp the force limit stopped near an AP: release → jaw open.
  const Context c = random_context(7, 0.3, 9);
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  const Plan plan = reasoner.plan(c);
  ASSERT_EQ(plan.status, PlanStatus::found);
  const std::map<ActionKind, std::vector<ExpectedEffect>> wanted{
      {ActionKind::reach, {ExpectedEffect::at_block}},
      {ActionKind::grasp, {ExpectedEffect::in_hand_block}},
      {ActionKind::pull, {ExpectedEffect::visible_roi}},
      {ActionKind::release, {ExpectedEffect::jaw_open}}};
  for (const Action& a : plan.actions) EXPECT_EQ(a.expected, wanted.at(a.kind)) << action_atom(a);
  Context empty_jaw = c;
  empty_jaw.arms[arm_index(plan.actions[0].arm)].closed_gripper = true;
  const Plan regrasp = reasoner.plan(empty_jaw);
  ASSERT_EQ(regrasp.actions.front().kind, ActionKind::release);
  EXPECT_EQ(regrasp.actions.front().expected, wanted.at(ActionKind::release));
  EXPECT_NE(regrasp.actions.front().reason.find("open the jaw"), std::string::npos);
  // The executable actions of a caller that chooses (asp/agent/executable.lp) carry them too.
  for (const Action& a : reasoner.executable_actions(c))
    EXPECT_EQ(a.expected, wanted.at(a.kind)) << action_atom(a);
  // The paper's encoding shows them for its own actions.
  Reasoner paper(testing::test_config(), Encoding::paper, asp_dir());
  for (const Action& a : paper.plan(c).actions) EXPECT_EQ(a.expected, wanted.at(a.kind)) << action_atom(a);
}

TEST(Reasoner, ExportedContextPlansLikeTheContext) {
  const Context c = random_context(7, 0.3, 10);
  const auto path = fras::test::temp_path("fras_reasoner_test_ctx.lp");
  write_context_file(path, c, testing::test_config());
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  EXPECT_EQ(action_atoms(reasoner.plan_asp(testing::read_file(path))), action_atoms(reasoner.plan(c)));
  std::filesystem::remove(path);
}

TEST(Reasoner, BadInputThrowsInputError) {
  ReasonerConfig config;
  config.clearance_cap_mm = 1000.0;
  EXPECT_THROW(Reasoner(config, Encoding::fras, asp_dir()), InputError);
  EXPECT_THROW(Reasoner(testing::test_config(), Encoding::fras, "/nonexistent"), InputError);
  Reasoner reasoner(testing::test_config(), Encoding::fras, asp_dir());
  EXPECT_THROW(reasoner.plan_asp("grid(2). block(b(1,1))."), InputError);
  EXPECT_THROW(reasoner.plan_asp("grid(2"), InputError);
  EXPECT_THROW(encoding_from_string("clingo"), InputError);
  // The knowledge base moves laterally over the one block above the ROI (asp/actions.lp).
  Context two_rois = random_context(5, 0.3, 3);
  int rois = 0;
  for (BlockFacts& b : two_rois.blocks) {
    if (rois < 2 && (b.above_roi || !b.fixed)) b.above_roi = true, ++rois;
  }
  try {
    reasoner.plan(two_rois);
    ADD_FAILURE() << "a context with two blocks above the ROI was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one block above the ROI"), std::string::npos) << e.what();
  }
}

TEST(Reasoner, KnowledgeBaseThatDoesNotParseIsInputError) {
  // A copy of asp/ with one rule broken: the error names the file and line, and clingo's message.
  const auto dir = fras::test::temp_path("fras_reasoner_test_bad_kb");
  std::filesystem::remove_all(dir);
  std::filesystem::copy(asp_dir(), dir, std::filesystem::copy_options::recursive);
  {
    std::ofstream out(dir / "recovery.lp", std::ios::app);
    out << "broken(X :- block(X).\n";
  }
  try {
    Reasoner reasoner(testing::test_config(), Encoding::fras, dir);
    ADD_FAILURE() << "a knowledge base that does not parse was accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    std::ifstream original(asp_dir() / "recovery.lp");
    const auto lines = std::count(std::istreambuf_iterator<char>(original), {}, '\n');
    EXPECT_EQ(message.find(fmt::format("{}:{}:", (dir / "recovery.lp").string(), lines + 1)), 0u) << message;
    EXPECT_NE(message.find("syntax error"), std::string::npos) << message;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fras::reasoner
