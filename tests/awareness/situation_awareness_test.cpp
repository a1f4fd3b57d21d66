#include "awareness/situation_awareness.hpp"

#include "core/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fras::awareness {
namespace {

// Arms' RCMs at y = ±40 mm as placed by robot::make_psm_pair.
constexpr std::array<double, 2> kArmY{40.0, -40.0};

// A hand-made tissue on the 100 × 120 mm extent: top nodes on a 5 × 6 mm lattice at z = 5
// (so the centres of a 5 × 5 grid, x ∈ {−40, −20, 0, 20, 40}, y ∈ {−48, −24, 0, 24, 48}, are
// nodes), and the same lattice at z = 0 as the bottom nodes.
TissueObservation lattice(const Vec3& roi) {
  TissueObservation o;
  for (double y = -60.0; y <= 60.0; y += 6.0) {
    for (double x = -50.0; x <= 50.0; x += 5.0) {
      o.top_points_mm.emplace_back(x, y, 5.0);
      o.rest_top_points_mm.emplace_back(x, y, 5.0);
    }
  }
  o.tissue_points_mm = o.top_points_mm;
  for (const Vec3& p : o.top_points_mm) o.tissue_points_mm.emplace_back(p.x(), p.y(), 0.0);
  o.roi_mm = roi;
  return o;
}

AwarenessConfig grid5() {
  AwarenessConfig c;
  c.grid = 5;
  return c;
}

RobotState parked() {
  RobotState r;
  r.tip_mm = {Vec3(0.0, 30.0, 45.0), Vec3(0.0, -30.0, 45.0)};
  r.jaw_deg = {60.0, 60.0};
  return r;
}

TEST(SituationAwareness, EmptyPcloseIsAnInputError) {
  const TissueObservation o = lattice(Vec3(200.0, 0.0, 0.0));  // ROI outside the tissue
  EXPECT_THROW(SituationAwareness(grid5(), ForceConfig{}, o, kArmY), InputError);
}

TEST(SituationAwareness, RejectsInvalidConfig) {
  AwarenessConfig c = grid5();
  c.visibility_threshold = 1.5;
  EXPECT_THROW(SituationAwareness(c, ForceConfig{}, lattice(Vec3::Zero()), kArmY), InputError);
}

TEST(SituationAwareness, PcloseIsDrawnFromTheTopSurfacePointCloudByDefault) {
  TissueObservation o;
  o.roi_mm = Vec3::Zero();
  o.top_points_mm = {Vec3(3.0, 0.0, 5.0), Vec3(9.0, 0.0, 5.0), Vec3(30.0, 0.0, 5.0)};
  o.tissue_points_mm = o.top_points_mm;
  o.tissue_points_mm.emplace_back(0.0, 0.0, 0.0);  // a bottom node on the ROI: not in P_t
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  EXPECT_EQ(sa.p_close(), (std::vector<std::size_t>{0}));  // |(9, 0, 5)| = 10.3 mm
  o.top_points_mm[0] = Vec3(3.0, 0.0, 16.0);               // lifted: now more than 10 mm away
  EXPECT_EQ(sa.visible_count(o), (std::pair<std::size_t, std::size_t>{1, 1}));
  AwarenessConfig all = grid5();
  all.close_points = ClosePoints::all;
  EXPECT_EQ(SituationAwareness(all, ForceConfig{}, o, kArmY).p_close(), (std::vector<std::size_t>{0, 3}));
}

TEST(SituationAwareness, PcloseIsFixedAtStartStrictlyWithinTheRadius) {
  TissueObservation o;
  o.roi_mm = Vec3::Zero();
  o.top_points_mm = {Vec3(0.0, 0.0, 5.0)};
  o.tissue_points_mm = {Vec3(9.0, 0.0, 0.0), Vec3(10.0, 0.0, 0.0), Vec3(0.0, 0.0, 5.0), Vec3(30.0, 0.0, 0.0)};
  AwarenessConfig all = grid5();
  all.close_points = ClosePoints::all;
  const SituationAwareness sa(all, ForceConfig{}, o, kArmY);
  EXPECT_EQ(sa.p_close(), (std::vector<std::size_t>{0, 2}));  // 10 mm exactly is not < 10 mm
  // The far point coming close later does not join P_close.
  o.tissue_points_mm[3] = Vec3(1.0, 0.0, 0.0);
  EXPECT_EQ(sa.visible_count(o), (std::pair<std::size_t, std::size_t>{0, 2}));
}

// Ten points of P_close; k of them moved out to exactly `distance` from the ROI.
TissueObservation ten_close_points(int moved, double distance) {
  TissueObservation o;
  o.roi_mm = Vec3::Zero();
  for (int k = 0; k < 10; ++k) o.top_points_mm.emplace_back(0.5 * k, 0.0, 1.0);
  for (int k = 0; k < moved; ++k) o.top_points_mm[static_cast<std::size_t>(k)] = Vec3(0.0, 0.0, distance);
  o.tissue_points_mm = o.top_points_mm;
  return o;
}

TEST(SituationAwareness, VisibilityAtExactlyDeltaIsNotVisible) {
  const SituationAwareness sa(grid5(), ForceConfig{}, ten_close_points(0, 0.0), kArmY);
  const Context at_delta = sa.compute_fluents(ten_close_points(7, 20.0), parked());
  EXPECT_DOUBLE_EQ(at_delta.visibility, 0.7);
  EXPECT_FALSE(at_delta.visible_roi);  // Alg. 2 line 6: strictly greater than δ
  const Context above = sa.compute_fluents(ten_close_points(8, 20.0), parked());
  EXPECT_DOUBLE_EQ(above.visibility, 0.8);
  EXPECT_TRUE(above.visible_roi);
}

TEST(SituationAwareness, PointsExactlyAtTheFarDistanceAreNotVisible) {
  const SituationAwareness sa(grid5(), ForceConfig{}, ten_close_points(0, 0.0), kArmY);
  // All ten at exactly 10 mm: not "> 10 mm".
  EXPECT_DOUBLE_EQ(sa.compute_fluents(ten_close_points(10, 10.0), parked()).visibility, 0.0);
  EXPECT_DOUBLE_EQ(sa.compute_fluents(ten_close_points(10, std::nextafter(10.0, 11.0)), parked()).visibility,
                   1.0);
}

TEST(SituationAwareness, GripperIsClosedStrictlyBelowTheJawThreshold) {
  const TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  RobotState r = parked();
  r.jaw_deg = {19.9, 20.0};
  const Context c = sa.compute_fluents(o, r);
  EXPECT_TRUE(c.arms[0].closed_gripper);
  EXPECT_FALSE(c.arms[1].closed_gripper);
}

TEST(SituationAwareness, BlockPointIsTheTopNodeNearestTheCentreAtRest) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  Context c = sa.compute_fluents(o, parked());
  ASSERT_EQ(c.blocks.size(), 25u);
  EXPECT_EQ(c.grid, 5);
  EXPECT_TRUE(c.block({2, 4}).point_mm.isApprox(Vec3(-20.0, 24.0, 5.0)));
  EXPECT_EQ(c.blocks[c.index({2, 4})].id, (BlockId{2, 4}));
}

TEST(SituationAwareness, BlockPointIsAMaterialPointFollowedAsTheTissueDeforms) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  // The node at the centre of block (4,2) is carried 30 mm sideways and lifted; another node moves
  // onto the centre. The block point stays the tissue chosen at rest, wherever it is now.
  for (Vec3& p : o.top_points_mm) {
    if (p.isApprox(Vec3(20.0, -24.0, 5.0))) p = Vec3(-10.0, -24.0, 40.0);
    if (p.isApprox(Vec3(25.0, -24.0, 5.0))) p = Vec3(20.0, -24.0, 30.0);
  }
  const Context c = sa.compute_fluents(o, parked());
  EXPECT_TRUE(c.block({4, 2}).point_mm.isApprox(Vec3(-10.0, -24.0, 40.0)));
  // fixed and above_roi stay on the cells at rest: the ROI is still under block (3,3).
  EXPECT_TRUE(c.block({3, 3}).above_roi);
}

TEST(SituationAwareness, GraspedBlockStaysInHandWhereverTheTissueIsCarried) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  RobotState r = parked();
  r.tip_mm[0] = Vec3(20.0, 24.0, 5.0);  // at block (4,4)'s point
  r.jaw_deg[0] = 10.0;
  sa.note_grasp(Arm::psm1, BlockId{4, 4}, true);
  // The grasp lifts the block's tissue 20 mm and carries it 25 mm toward the ROI.
  for (Vec3& p : o.top_points_mm) {
    if (p.isApprox(Vec3(20.0, 24.0, 5.0))) p = Vec3(-5.0, 24.0, 25.0);
  }
  r.tip_mm[0] = Vec3(-5.0, 24.0, 25.0);
  Context c = sa.compute_fluents(o, r);
  EXPECT_EQ(c.arms[0].at, (BlockId{4, 4}));
  EXPECT_EQ(c.arms[0].in_hand, (BlockId{4, 4}));
  // Released elsewhere: the grasped block is marked failed, not the one under the tool.
  r.tip_mm[0] = Vec3(-20.0, 24.0, 5.0);
  sa.note_release(Arm::psm1, std::nullopt);
  r.jaw_deg[0] = 60.0;
  c = sa.compute_fluents(o, r);
  EXPECT_TRUE(c.block({4, 4}).failed);
  EXPECT_FALSE(c.block({2, 4}).failed);
  EXPECT_FALSE(c.arms[0].in_hand);
}

TEST(SituationAwareness, AboveRoiMarksTheBlockHoldingTheRoi) {
  const TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  const Context c = sa.compute_fluents(o, parked());
  int count = 0;
  for (const BlockFacts& b : c.blocks) count += b.above_roi ? 1 : 0;
  EXPECT_EQ(count, 1);
  EXPECT_TRUE(c.block({3, 3}).above_roi);
}

TEST(SituationAwareness, RoiOnABlockBorderBelongsToOneBlock) {
  // x = −10 is the border between columns 2 and 3, y = 12 between rows 3 and 4.
  const TissueObservation o = lattice(Vec3(-10.0, 12.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  const Context c = sa.compute_fluents(o, parked());
  int count = 0;
  for (const BlockFacts& b : c.blocks) count += b.above_roi ? 1 : 0;
  EXPECT_EQ(count, 1);
  EXPECT_TRUE(c.block({3, 4}).above_roi);
  EXPECT_EQ(roi_block(c), (BlockId{3, 4}));
}

TEST(SituationAwareness, FixedWhenAnApCentreLiesInTheBlock) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  o.attachment_points_mm = {Vec3(-41.0, -50.0, 0.0),  // inside (1,1)
                            Vec3(30.0, 0.0, 0.0),     // on the x border of columns 4/5 → (5,3)
                            Vec3(10.0, 36.0, 0.0),    // on a corner → (4,5)
                            Vec3(80.0, 0.0, 0.0)};    // outside the tissue: no block
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  const Context c = sa.compute_fluents(o, parked());
  std::vector<BlockId> fixed;
  for (const BlockFacts& b : c.blocks) {
    if (b.fixed) fixed.push_back(b.id);
  }
  EXPECT_EQ(fixed, (std::vector<BlockId>{{1, 1}, {5, 3}, {4, 5}}));
}

TEST(SituationAwareness, ReachableByTheArmOnTheBlocksSideAtRest) {
  const TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  const Context c = sa.compute_fluents(o, parked());
  EXPECT_EQ(c.block({1, 5}).reachable_by, Arm::psm1);  // y = 48
  EXPECT_EQ(c.block({5, 1}).reachable_by, Arm::psm2);  // y = −48
  EXPECT_EQ(c.block({2, 3}).reachable_by, Arm::psm1);  // y = 0: a tie goes to PSM1
  // A block point that sags across the midline keeps the arm of its side at rest, so that a plan's
  // reach and grasp name the same admissible block.
  TissueObservation moved = o;
  for (Vec3& p : moved.top_points_mm) {
    if (p.isApprox(Vec3(0.0, 0.0, 5.0))) p = Vec3(0.0, -0.1, 5.0);
  }
  EXPECT_EQ(sa.compute_fluents(moved, parked()).block({3, 3}).reachable_by, Arm::psm1);
}

TEST(SituationAwareness, UnreachableBlocksCarryTheRefusalReason) {
  const TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  std::vector<std::pair<Arm, Vec3>> asked;
  const ReachCheck check = [&asked](Arm arm, const Vec3& p) -> std::optional<std::string> {
    asked.emplace_back(arm, p);
    if (p.x() > 30.0) return "outer_yaw would be 95.0°";
    return std::nullopt;
  };
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY, check);
  const Context c = sa.compute_fluents(o, parked());
  EXPECT_EQ(asked.size(), 25u);  // one check per block, for its nearest arm only
  const BlockFacts& far = c.block({5, 4});
  EXPECT_FALSE(far.reachable_by.has_value());
  EXPECT_EQ(far.unreachable_reason, "psm1: outer_yaw would be 95.0°");
  EXPECT_FALSE(c.block({5, 1}).reachable_by.has_value());  // no fallback to the other arm
  EXPECT_EQ(c.block({4, 4}).reachable_by, Arm::psm1);
  EXPECT_TRUE(c.block({4, 4}).unreachable_reason.empty());
  EXPECT_EQ(context_to_asp(c, 30).find("reachable(psm1,b(5,4))"), std::string::npos);
}

TEST(SituationAwareness, AtWithinTheRadiusOfTheBlockPointAndInHandWhenClosed) {
  const TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  RobotState r = parked();
  r.tip_mm = {Vec3(-20.0, 24.0 + 4.9, 5.0), Vec3(20.0, -24.0, 10.0)};  // 4.9 mm and exactly 5 mm
  r.jaw_deg = {10.0, 10.0};
  Context c = sa.compute_fluents(o, r);
  EXPECT_EQ(c.arms[0].at, (BlockId{2, 4}));
  EXPECT_EQ(c.arms[0].in_hand, (BlockId{2, 4}));
  EXPECT_FALSE(c.arms[1].at.has_value());  // ||p − b|| < 5 mm is strict
  EXPECT_FALSE(c.arms[1].in_hand.has_value());
  EXPECT_TRUE(c.arms[0].tip_mm.isApprox(r.tip_mm[0]));
  // Open gripper: at but not in hand.
  r.jaw_deg[0] = 45.0;
  c = sa.compute_fluents(o, r);
  EXPECT_EQ(c.arms[0].at, (BlockId{2, 4}));
  EXPECT_FALSE(c.arms[0].in_hand.has_value());
}

TEST(SituationAwareness, AtPicksTheNearestOfSeveralBlocksInRange) {
  // On a 10 × 10 grid (10 × 12 mm blocks) a pull gathers the points of blocks (5,6) and (6,6),
  // centred at (−5, 6) and (5, 6), near the tool.
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  for (Vec3& p : o.top_points_mm) {
    if (p.isApprox(Vec3(-5.0, 6.0, 5.0))) p = Vec3(-3.0, 6.0, 50.0);
    if (p.isApprox(Vec3(5.0, 6.0, 5.0))) p = Vec3(4.0, 6.0, 50.0);
  }
  AwarenessConfig config;
  config.grid = 10;
  const SituationAwareness sa(config, ForceConfig{}, o, kArmY);
  RobotState r = parked();
  r.tip_mm[0] = Vec3(1.0, 6.0, 50.0);  // 4 mm from one, 3 mm from the other
  const Context c = sa.compute_fluents(o, r);
  ASSERT_TRUE(c.block({5, 6}).point_mm.isApprox(Vec3(-3.0, 6.0, 50.0)));
  ASSERT_TRUE(c.block({6, 6}).point_mm.isApprox(Vec3(4.0, 6.0, 50.0)));
  EXPECT_EQ(c.arms[0].at, (BlockId{6, 6}));
}

TEST(SituationAwareness, RememberedFluentsStartUnset) {
  const TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  const Context c = sa.compute_fluents(o, parked());
  EXPECT_FALSE(c.arms[0].max_height || c.arms[1].max_height || c.ignore_aps);
  for (const BlockFacts& b : c.blocks) EXPECT_FALSE(b.failed);
}

TEST(SituationAwareness, RemembersForceStopsMovesFailedGraspsAndTheFirstGraspOfScenarioC) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  sa.set_ignore_aps_until_first_grasp(true);
  EXPECT_TRUE(sa.compute_fluents(o, parked()).ignore_aps);
  sa.note_grasp(Arm::psm2, BlockId{2, 2}, false);  // captured nothing
  Context c = sa.compute_fluents(o, parked());
  EXPECT_FALSE(c.ignore_aps);
  EXPECT_TRUE(c.block({2, 2}).failed);
  Action pull;
  pull.kind = ActionKind::pull;
  pull.block = BlockId{4, 4};
  o.tool_force_n = {0.49, 0.0};
  EXPECT_FALSE(sa.action_failure(o, pull, 10.0));
  o.tool_force_n = {0.5, 0.0};
  EXPECT_TRUE(sa.action_failure(o, pull, 11.0));
  EXPECT_TRUE(sa.compute_fluents(o, parked()).arms[0].max_height);
  // The lateral move starts at the limit and is stopped 10% of ε above its start.
  Action move;
  move.kind = ActionKind::move;
  move.block = BlockId{3, 3};
  sa.note_action_start();
  o.tool_force_n = {0.6, 0.0};
  EXPECT_FALSE(sa.action_failure(o, move, 0.0));
  o.tool_force_n = {0.64, 0.0};
  EXPECT_FALSE(sa.action_failure(o, move, 0.0));
  o.tool_force_n = {0.65, 0.0};
  EXPECT_TRUE(sa.action_failure(o, move, 0.0));
  sa.note_moved(Arm::psm1);
  EXPECT_TRUE(sa.compute_fluents(o, parked()).arms[0].moved);
  sa.note_release(Arm::psm1, std::nullopt);
  c = sa.compute_fluents(o, parked());
  EXPECT_FALSE(c.arms[0].max_height || c.arms[0].moved);
}

TEST(SituationAwareness, LateralMoveGuardAllowsForceMoveGuardFractionOfTheLimit) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  ForceConfig force;
  force.move_guard_fraction = 0.3;  // the move may rise 0.15 N above max(ε, its start force)
  SituationAwareness sa(grid5(), force, o, kArmY);
  Action move;
  move.kind = ActionKind::move;
  move.block = BlockId{3, 3};
  sa.note_action_start();
  o.tool_force_n = {0.55, 0.0};
  EXPECT_FALSE(sa.action_failure(o, move, 0.0));
  o.tool_force_n = {0.69, 0.0};
  EXPECT_FALSE(sa.action_failure(o, move, 0.0));
  o.tool_force_n = {0.71, 0.0};
  const std::optional<std::string> stop = sa.action_failure(o, move, 0.0);
  ASSERT_TRUE(stop);
  EXPECT_NE(stop->find("30% of ε above its start at 0.550 N"), std::string::npos) << *stop;
}

TEST(SituationAwareness, CheckFailureOnTheMostLoadedApDisc) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  ForceConfig force;
  force.measure = ForceMeasure::ap_reaction;
  const SituationAwareness sa(grid5(), force, o, kArmY);
  o.tool_force_n = {2.0, 2.0};
  o.ap_reaction_n = 0.3;
  EXPECT_DOUBLE_EQ(sa.measured_force_n(o, Arm::psm1), 0.3);
  EXPECT_FALSE(sa.check_failure(o, Arm::psm1));
  o.ap_reaction_n = 0.5;
  EXPECT_TRUE(sa.check_failure(o, Arm::psm1));
}

TEST(SituationAwareness, CheckFailureOnToolForceByDefault) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);  // ε = 0.5 N on the tool force
  o.tool_force_n = {0.49, 0.5};
  o.max_node_force_n = 3.0;
  EXPECT_FALSE(sa.check_failure(o, Arm::psm1));
  EXPECT_TRUE(sa.check_failure(o, Arm::psm2));  // max Σ < ε fails at equality
  o.tool_force_n[1] = std::nan("");
  EXPECT_THROW(sa.check_failure(o, Arm::psm2), SimulationError);
}

TEST(SituationAwareness, CheckFailureOnMaxNodalForceOption) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  ForceConfig force;
  force.measure = ForceMeasure::max_node;
  force.limit_n = 0.2;
  const SituationAwareness sa(grid5(), force, o, kArmY);
  o.tool_force_n = {0.0, 0.0};
  o.max_node_force_n = 0.25;
  EXPECT_TRUE(sa.check_failure(o, Arm::psm1));
  EXPECT_DOUBLE_EQ(sa.measured_force_n(o, Arm::psm2), 0.25);
  o.max_node_force_n = 0.1;
  EXPECT_FALSE(sa.check_failure(o, Arm::psm1));
}

TEST(SituationAwareness, ZeroLimitDisablesTheFailureCheck) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  ForceConfig force;
  force.limit_n = 0.0;
  const SituationAwareness sa(grid5(), force, o, kArmY);
  o.tool_force_n = {100.0, 100.0};
  EXPECT_FALSE(sa.check_failure(o, Arm::psm1));
}

TEST(SituationAwareness, ComputeTargetForReachAndMove) {
  const TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  RobotState r = parked();
  r.tip_mm[0] = Vec3(1.0, 2.0, 33.0);
  const Context c = sa.compute_fluents(o, r);
  Action reach{ActionKind::reach, Arm::psm1, BlockId{2, 4}, 0, ""};
  EXPECT_TRUE(sa.compute_target(reach, c, r).isApprox(Vec3(-20.0, 24.0, 5.0)));
  Action move{ActionKind::move, Arm::psm1, BlockId{3, 3}, 3, ""};
  EXPECT_TRUE(sa.compute_target(move, c, r).isApprox(Vec3(0.0, 0.0, 33.0)));  // (x_B, y_B, z_i)
  Action pull{ActionKind::pull, Arm::psm1, BlockId{2, 4}, 2, ""};
  EXPECT_TRUE(sa.compute_target(pull, c, r).isApprox(r.tip_mm[0]));
  reach.block.reset();
  EXPECT_THROW(sa.compute_target(reach, c, r), InputError);
  move.block = BlockId{6, 1};
  EXPECT_THROW(sa.compute_target(move, c, r), InputError);
}

TEST(SituationAwareness, AspRenderingCarriesTheFluents) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  o.attachment_points_mm = {Vec3(-41.0, -50.0, 0.0)};
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  RobotState r = parked();
  r.tip_mm[1] = Vec3(20.0, -24.0, 6.0);
  r.jaw_deg[1] = 5.0;
  const std::string asp = SituationAwareness::to_asp(sa.compute_fluents(o, r), 30);
  for (const char* atom : {"grid(5).", "fixed(b(1,1)).", "above_roi(b(3,3)).", "reachable(psm2,b(4,2)).",
                           "reachable(psm1,b(4,4)).", "closed_gripper(psm2).", "at(psm2,b(4,2)).",
                           "in_hand(psm2,b(4,2)).", "block_point(b(2,4),-20,24,5)."}) {
    EXPECT_NE(asp.find(atom), std::string::npos) << atom << "\n" << asp;
  }
  EXPECT_EQ(asp.find("visible_roi"), std::string::npos);
}

TEST(SituationAwareness, DescribesTheContextInWords) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  o.attachment_points_mm = {Vec3(-41.0, -50.0, 0.0)};
  const ReachCheck check = [](Arm, const Vec3& p) -> std::optional<std::string> {
    if (p.x() > 30.0 && p.y() > 30.0) return "outer_yaw would be 95.0°";
    return std::nullopt;
  };
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY, check);
  RobotState r = parked();
  r.tip_mm[1] = Vec3(20.0, -24.0, 6.0);
  r.jaw_deg[1] = 5.0;
  o.tool_force_n = {0.0, 0.7};
  const Context c = sa.compute_fluents(o, r);
  std::string text;
  for (const std::string& line : sa.describe(c, o)) text += line + "\n";
  for (const char* phrase :
       {"still covered", "0%", "psm2: gripper closed", "holding the tissue at block (4,2)",
        "psm1: gripper open", "fixed by attachment points: (1,1)",
        "psm1 can reach:", "Out of reach: (5,5) (psm1: outer_yaw would be 95.0°)",
        "psm2 0.700 N (AT THE LIMIT)", "limit 0.500 N"}) {
    EXPECT_NE(text.find(phrase), std::string::npos) << phrase << "\n" << text;
  }
}

TEST(SituationAwareness, RejectsObservationsThatDoNotMatchTheStart) {
  TissueObservation o = lattice(Vec3(2.0, 3.0, 0.0));
  const SituationAwareness sa(grid5(), ForceConfig{}, o, kArmY);
  TissueObservation fewer = o;
  fewer.top_points_mm.pop_back();
  EXPECT_THROW(sa.compute_fluents(fewer, parked()), InputError);
  AwarenessConfig all = grid5();
  all.close_points = ClosePoints::all;
  const SituationAwareness sa_all(all, ForceConfig{}, o, kArmY);
  fewer = o;
  fewer.tissue_points_mm.pop_back();
  EXPECT_THROW(sa_all.compute_fluents(fewer, parked()), InputError);
  TissueObservation broken = o;
  broken.top_points_mm[3].z() = std::nan("");
  EXPECT_THROW(sa.compute_fluents(broken, parked()), SimulationError);
}

}  // namespace
}  // namespace fras::awareness
