// The primitives' setpoints are executable by the simulated dVRK PSM: every servo_cp is accepted
// and the measured tip follows the setpoint within the joint velocity limits.

#include "motion/primitive.hpp"
#include "robot/psm_setup.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace fras::motion {
namespace {

TEST(MotionOnPsm, ReachGraspPullRunOnTheSimulatedArm) {
  auto arms = robot::make_psm_pair({100.0, 120.0, 5.0});
  robot::SimulatedPsm& psm = *arms[arm_index(Arm::psm2)];
  const MotionConfig config;
  const Vec3 block_point(35.0, -52.0, 5.0);  // near a corner of PSM2's half
  const std::vector<Action> plan{{ActionKind::reach, Arm::psm2, BlockId{7, 1}, 0, ""},
                                 {ActionKind::grasp, Arm::psm2, BlockId{7, 1}, 1, ""},
                                 {ActionKind::pull, Arm::psm2, BlockId{7, 1}, 2, ""}};
  const double deg = std::numbers::pi / 180.0;
  double max_error_mm = 0.0;
  for (const Action& action : plan) {
    auto primitive = make_primitive(action, psm.tip_mm(), block_point, psm.jaw_deg(), config, 5.0);
    while (!primitive->done()) {
      const Setpoint s = primitive->tick(config.tick_s);
      ASSERT_TRUE(psm.servo_tip(s.tip_mm)) << primitive->describe();
      ASSERT_TRUE(psm.jaw().servo_jp(s.jaw_deg * deg));
      psm.update(config.tick_s);
      max_error_mm = std::max(max_error_mm, (psm.tip_mm() - s.tip_mm).norm());
    }
    if (action.kind == ActionKind::reach) {
      EXPECT_LT((psm.tip_mm() - block_point).norm(), 1e-6);
    }
  }
  EXPECT_LT(max_error_mm, 1e-6);
  EXPECT_NEAR(psm.jaw_deg(), kJawClosedDeg, 1e-9);
  EXPECT_LT((psm.tip_mm() - (block_point + Vec3(0.0, 0.0, config.pull_height_mm))).norm(), 1e-6);
}

}  // namespace
}  // namespace fras::motion
