// The ROS transport's conversions: metres ↔ mm, quaternions, and messages validated like a file.

#include "ros/conversions.hpp"
#include "robot/psm_setup.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace fras::ros {
namespace {

TEST(Conversions, PoseRoundTripsThroughMetres) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = robot::tool_down_orientation();
  pose.translation() = Eigen::Vector3d(12.5, -30.0, -95.25);
  const wire::Pose msg = to_wire(pose);
  EXPECT_NEAR(msg.position_m[0], 0.0125, 1e-15);
  EXPECT_NEAR(msg.position_m[2], -0.09525, 1e-15);
  std::string why;
  const auto back = from_wire(msg, why);
  ASSERT_TRUE(back) << why;
  EXPECT_LT((back->translation() - pose.translation()).norm(), 1e-12);
  EXPECT_LT((back->linear() - pose.linear()).norm(), 1e-12);
}

TEST(Conversions, NanPoseIsRejectedWithItsReason) {
  wire::Pose msg;
  msg.position_m[1] = std::numeric_limits<double>::quiet_NaN();
  std::string why;
  EXPECT_FALSE(from_wire(msg, why));
  EXPECT_NE(why.find("NaN"), std::string::npos);
}

TEST(Conversions, ZeroQuaternionIsRejected) {
  wire::Pose msg;
  msg.orientation_xyzw = {0.0, 0.0, 0.0, 0.0};
  std::string why;
  EXPECT_FALSE(from_wire(msg, why));
  EXPECT_NE(why.find("norm 0"), std::string::npos) << why;
}

TEST(Conversions, WrongJointCountIsRejected) {
  wire::Joints js;
  js.position = {0.1, 0.2, 0.3};
  std::string why;
  EXPECT_FALSE(joint_positions(js, 6, why));
  EXPECT_NE(why.find("3 positions (expected 6)"), std::string::npos) << why;
  js.position = {0.0, 0.0, 0.1, std::numeric_limits<double>::infinity(), 0.0, 0.0};
  EXPECT_FALSE(joint_positions(js, 6, why));
}

TEST(Conversions, InsertionIsMetresOnTheWireAndMmInFras) {
  const std::vector<double> fras_q{0.1, -0.2, 120.0, 0.3, 0.0, -0.1};
  const std::vector<double> wire_q = psm_joints_to_wire(fras_q);
  EXPECT_DOUBLE_EQ(wire_q[2], 0.12);
  EXPECT_DOUBLE_EQ(wire_q[0], 0.1);
  EXPECT_NEAR(psm_joints_from_wire(wire_q)[2], 120.0, 1e-12);
}

}  // namespace
}  // namespace fras::ros
