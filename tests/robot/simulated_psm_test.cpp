#include "robot/simulated_psm.hpp"

#include "core/errors.hpp"
#include "robot/psm_setup.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace fras::robot {
namespace {

const std::array<double, 3> kTissue{100.0, 120.0, 5.0};

Eigen::Isometry3d down_pose(const Vec3& tip_mm) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = tool_down_orientation();
  pose.translation() = tip_mm;
  return pose;
}

// Runs update() until the arm settles; returns the number of ticks.
int settle(SimulatedPsm& psm, double dt_s, int max_ticks = 100000) {
  int ticks = 0;
  while (psm.is_busy() && ticks < max_ticks) {
    psm.update(dt_s);
    ++ticks;
  }
  return ticks;
}

TEST(PsmSetup, ArmsStandOnEitherSideAboveTheTissue) {
  auto arms = make_psm_pair(kTissue);
  EXPECT_GT(arms[0]->rcm_in_tissue().translation().y(), 0.0);
  EXPECT_LT(arms[1]->rcm_in_tissue().translation().y(), 0.0);
  EXPECT_GT(arms[0]->rcm_in_tissue().translation().z(), kTissue[2] + 60.0);
  EXPECT_EQ(arms[0]->name(), "psm1");
  EXPECT_EQ(arms[1]->name(), "psm2");
  // Home: above the arm's own half, jaws pointing down, gripper open.
  EXPECT_GT(arms[0]->tip_mm().y(), 0.0);
  EXPECT_LT(arms[1]->tip_mm().y(), 0.0);
  EXPECT_NEAR(arms[0]->measured_cp().linear().col(2).z(), -1.0, 1e-9);
  EXPECT_NEAR(arms[1]->jaw_deg(), 60.0, 1e-9);
  const std::array<double, 2> y = arm_base_y_mm(*arms[0], *arms[1]);
  EXPECT_DOUBLE_EQ(y[0], 40.0);
  EXPECT_DOUBLE_EQ(y[1], -40.0);
}

// Samples each arm's half of the top surface and up to 65 mm above it (plus 15 mm across the
// x-axis and down to the support) on a `step_mm` lattice: every point is reachable with the fixed
// orientation, and FK of the IK solution lands on the target. Returns the number of samples.
int expect_half_workspace_reachable(double step_mm) {
  auto arms = make_psm_pair(kTissue);
  int samples = 0;
  for (Arm arm : kArms) {
    const SimulatedPsm& psm = *arms[arm_index(arm)];
    const double side = arm == Arm::psm1 ? 1.0 : -1.0;
    for (double x = -50.0; x <= 50.0 + 1e-9; x += step_mm) {
      for (double y_own = -15.0; y_own <= 60.0 + 1e-9; y_own += step_mm) {
        for (double z = 0.0; z <= 70.0 + 1e-9; z += step_mm) {
          const Vec3 target(x, side * y_own, z);
          const IkSolution ik = psm.inverse(down_pose(target));
          EXPECT_TRUE(ik) << psm.name() << " at " << target.transpose() << ": " << ik.reason;
          if (!ik) continue;
          const Eigen::Isometry3d back = psm.rcm_in_tissue() * psm.kinematics().forward(*ik.joints);
          EXPECT_LT((back.translation() - target).norm(), 0.1);
          EXPECT_LT((back.linear() - tool_down_orientation()).norm(), 1e-6);
          ++samples;
        }
      }
    }
  }
  return samples;
}

TEST(PsmSetup, EachArmReachesItsHalfOfTheTissueWorkspace) {
  EXPECT_EQ(expect_half_workspace_reachable(25.0), 2 * 5 * 4 * 3);  // corners and mid-planes
}

// The same on a 2.5 mm lattice (about 23 000 IK solves; excluded from the sanitizer run).
TEST(PsmSetupSlow, EachArmReachesItsHalfOfTheTissueWorkspaceDensely) {
  EXPECT_EQ(expect_half_workspace_reachable(2.5), 2 * 41 * 31 * 29);
}

TEST(SimulatedPsm, RefusesTargetsOutsideTheWorkspaceWithAReason) {
  auto arms = make_psm_pair(kTissue);
  SimulatedPsm& psm1 = *arms[0];
  const Vec3 before = psm1.tip_mm();
  // 300 mm below the RCM: beyond the 240 mm insertion.
  const CommandResult deep = psm1.servo_tip(Vec3(0.0, 40.0, -300.0));
  EXPECT_FALSE(deep);
  EXPECT_NE(deep.reason.find("outer_insertion"), std::string::npos) << deep.reason;
  // Far out along y at the RCM's height: the outer pitch limit (±53°).
  const std::optional<std::string> lateral = psm1.check_reach(Vec3(0.0, 40.0 + 300.0, 100.0));
  ASSERT_TRUE(lateral.has_value());
  EXPECT_NE(lateral->find("outer_pitch"), std::string::npos) << *lateral;
  // Jaws pointing up below the RCM: the wrist would bend beyond ±80°.
  Eigen::Isometry3d up = Eigen::Isometry3d::Identity();
  up.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                tool_down_orientation();
  up.translation() = Vec3(0.0, 40.0, 40.0);
  const CommandResult flipped = psm1.servo_cp(up);
  EXPECT_FALSE(flipped);
  EXPECT_NE(flipped.reason.find("wrist"), std::string::npos) << flipped.reason;
  // A refused command leaves the arm where it was.
  psm1.update(0.05);
  EXPECT_LT((psm1.tip_mm() - before).norm(), 1e-9);
}

TEST(SimulatedPsm, RefusesJointTargetsOutsideTheLimits) {
  auto arms = make_psm_pair(kTissue);
  SimulatedPsm& psm = *arms[1];
  std::vector<double> q(psm.measured_js().position);
  q[1] = 60.0 * kDeg;  // outer pitch limit ±53°
  const CommandResult pitch = psm.servo_jp(q);
  EXPECT_FALSE(pitch);
  EXPECT_NE(pitch.reason.find("outer_pitch would be 60.0°"), std::string::npos) << pitch.reason;
  q[1] = 0.0;
  q[2] = 250.0;  // insertion 0–240 mm
  EXPECT_FALSE(psm.move_jp(q));
  EXPECT_FALSE(psm.servo_jp({0.0, 0.0}));
  EXPECT_FALSE(psm.jaw().move_jp(90.0 * kDeg));  // jaw −20°…80°
  EXPECT_THROW(SimulatedPsm("bad", PsmKinematics::large_needle_driver(), Eigen::Isometry3d::Identity(),
                            tool_down_orientation(), JointVector::Constant(2.0)),
               InputError);
}

TEST(SimulatedPsm, ServoTracksAtTheJointVelocityLimits) {
  auto arms = make_psm_pair(kTissue);
  SimulatedPsm& psm = *arms[0];
  const Vec3 goal(45.0, 55.0, 5.0);
  ASSERT_TRUE(psm.servo_tip(goal));
  EXPECT_LT((psm.setpoint_cp().translation() - goal).norm(), 1e-6);
  const double dt = 0.01;
  JointVector previous = psm.measured_joints();
  int ticks = 0;
  while (psm.is_busy()) {
    psm.update(dt);
    const JointVector step = psm.measured_joints() - previous;
    for (int i = 0; i < kPsmJoints; ++i) {
      EXPECT_LE(std::abs(step(i)), psm.kinematics().links()[i].speed_max * dt * (1.0 + 1e-12));
    }
    previous = psm.measured_joints();
    ASSERT_LT(++ticks, 10000);
  }
  EXPECT_GT(ticks, 1);  // a jump that large takes more than one tick at the limits
  EXPECT_LT((psm.tip_mm() - goal).norm(), 1e-6);
}

TEST(SimulatedPsm, MoveCpFollowsASynchronisedProfileToTheGoal) {
  auto arms = make_psm_pair(kTissue);
  SimulatedPsm& psm = *arms[1];
  const Vec3 goal(-40.0, -10.0, 20.0);
  ASSERT_TRUE(psm.move_cp(down_pose(goal)));
  EXPECT_TRUE(psm.is_busy());
  const double dt = 0.005;
  JointVector previous_velocity = JointVector::Zero();
  int ticks = 0;
  while (psm.is_busy()) {
    psm.update(dt);
    const JointState js = psm.measured_js();
    for (int i = 0; i < kPsmJoints; ++i) {
      const DhLink& link = psm.kinematics().links()[i];
      EXPECT_LE(std::abs(js.velocity[i]), link.speed_max * (1.0 + 1e-9));
      // Velocity changes by at most the acceleration limit over one tick (two half-ticks of slack
      // for the phase switches falling inside a tick).
      EXPECT_LE(std::abs(js.velocity[i] - previous_velocity(i)), 2.0 * link.accel_max * dt + 1e-9);
      previous_velocity(i) = js.velocity[i];
    }
    ASSERT_LT(++ticks, 100000);
  }
  EXPECT_LT((psm.tip_mm() - goal).norm(), 1e-6);
}

TEST(SimulatedPsm, OperatingStateGatesMotion) {
  auto arms = make_psm_pair(kTissue);
  SimulatedPsm& psm = *arms[0];
  EXPECT_EQ(psm.operating_state(), OperatingState::enabled);
  const Vec3 start = psm.tip_mm();
  const Vec3 goal = start + Vec3(20.0, 0.0, 0.0);
  ASSERT_TRUE(psm.move_cp(down_pose(goal)));
  psm.update(0.05);
  ASSERT_TRUE(psm.pause());
  EXPECT_EQ(psm.operating_state(), OperatingState::paused);
  const Vec3 paused_at = psm.tip_mm();
  for (int i = 0; i < 10; ++i) psm.update(0.05);
  EXPECT_LT((psm.tip_mm() - paused_at).norm(), 1e-12);
  EXPECT_FALSE(psm.servo_tip(start));  // commands are refused while paused
  EXPECT_FALSE(psm.enable());          // resume, not enable, leaves PAUSED
  ASSERT_TRUE(psm.resume());
  settle(psm, 0.05);
  EXPECT_LT((psm.tip_mm() - goal).norm(), 1e-6);

  ASSERT_TRUE(psm.disable());
  EXPECT_EQ(psm.operating_state(), OperatingState::disabled);
  const CommandResult refused = psm.servo_tip(start);
  EXPECT_FALSE(refused);
  EXPECT_NE(refused.reason.find("DISABLED"), std::string::npos);
  EXPECT_FALSE(psm.jaw().servo_jp(0.0));
  EXPECT_FALSE(psm.resume());
  ASSERT_TRUE(psm.enable());
  EXPECT_TRUE(psm.servo_tip(start));
}

TEST(SimulatedPsm, FaultHoldsAndRefusesMotionUntilEnabled) {
  auto arms = make_psm_pair(kTissue);
  SimulatedPsm& psm = *arms[0];
  const Vec3 start = psm.tip_mm();
  ASSERT_TRUE(psm.servo_tip(start + Vec3(0.0, 0.0, 20.0)));
  psm.update(0.05);
  const Vec3 here = psm.tip_mm();
  psm.fault("safe stop: force_over_limit");
  EXPECT_EQ(psm.operating_state(), OperatingState::fault);
  EXPECT_EQ(psm.fault_reason(), "safe stop: force_over_limit");
  for (int i = 0; i < 10; ++i) psm.update(0.05);
  EXPECT_LT((psm.tip_mm() - here).norm(), 1e-12);  // holds its pose
  const CommandResult refused = psm.servo_tip(start);
  EXPECT_FALSE(refused);
  EXPECT_NE(refused.reason.find("FAULT"), std::string::npos);
  ASSERT_TRUE(psm.enable());
  EXPECT_EQ(psm.fault_reason(), "");
  EXPECT_TRUE(psm.servo_tip(start));
}

TEST(SimulatedPsm, HoldStopsWhereTheArmIs) {
  auto arms = make_psm_pair(kTissue);
  SimulatedPsm& psm = *arms[0];
  ASSERT_TRUE(psm.move_cp(down_pose(psm.tip_mm() + Vec3(0.0, 0.0, 20.0))));
  for (int i = 0; i < 3; ++i) psm.update(0.05);
  const Vec3 here = psm.tip_mm();
  ASSERT_TRUE(psm.hold());
  EXPECT_FALSE(psm.is_busy());
  psm.update(0.05);
  EXPECT_LT((psm.tip_mm() - here).norm(), 1e-12);
}

TEST(SimulatedPsm, JawMovesWithinItsVelocityLimit) {
  auto arms = make_psm_pair(kTissue);
  SimulatedPsm& psm = *arms[0];
  ASSERT_TRUE(psm.jaw().move_jp(0.0));
  const double dt = 0.01;
  double previous = psm.jaw().measured_js().position[0];
  while (psm.is_busy()) {
    psm.update(dt);
    const double now = psm.jaw().measured_js().position[0];
    EXPECT_LE(std::abs(now - previous), psm.kinematics().jaw_limits().speed_max * dt * (1.0 + 1e-12));
    EXPECT_LE(now, previous + 1e-12);  // closing monotonically
    previous = now;
  }
  EXPECT_NEAR(psm.jaw_deg(), 0.0, 1e-9);
  ASSERT_TRUE(psm.jaw().servo_jp(30.0 * kDeg));
  settle(psm, dt);
  EXPECT_NEAR(psm.jaw_deg(), 30.0, 1e-9);
}

TEST(PsmSetup, RobotStateAndReachCheckComeFromTheArms) {
  auto arms = make_psm_pair(kTissue);
  ASSERT_TRUE(arms[1]->jaw().servo_jp(10.0 * kDeg));
  settle(*arms[1], 0.05);
  const RobotState state = robot_state(*arms[0], *arms[1]);
  EXPECT_LT((state.tip_mm[0] - arms[0]->tip_mm()).norm(), 1e-12);
  EXPECT_LT((state.tip_mm[1] - arms[1]->tip_mm()).norm(), 1e-12);
  EXPECT_NEAR(state.jaw_deg[0], 60.0, 1e-9);
  EXPECT_NEAR(state.jaw_deg[1], 10.0, 1e-9);
  const ReachCheck reach = make_reach_check(*arms[0], *arms[1]);
  EXPECT_FALSE(reach(Arm::psm2, Vec3(30.0, -50.0, 5.0)).has_value());
  const std::optional<std::string> far = reach(Arm::psm1, Vec3(0.0, 40.0, -300.0));
  ASSERT_TRUE(far.has_value());
  EXPECT_FALSE(far->empty());
}

TEST(SimulatedPsm, UpdateRejectsBadTimeSteps) {
  auto arms = make_psm_pair(kTissue);
  EXPECT_THROW(arms[0]->update(0.0), InputError);
  EXPECT_THROW(arms[0]->update(std::nan("")), InputError);
}

}  // namespace
}  // namespace fras::robot
