#include "robot/psm_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace fras::robot {
namespace {

JointVector random_joints(const PsmKinematics& k, std::mt19937& rng, double shrink) {
  JointVector q;
  for (int i = 0; i < kPsmJoints; ++i) {
    const DhLink& l = k.links()[i];
    const double mid = 0.5 * (l.q_min + l.q_max);
    const double half = 0.5 * (l.q_max - l.q_min) * shrink;
    q(i) = std::uniform_real_distribution<double>(mid - half, mid + half)(rng);
  }
  return q;
}

TEST(PsmKinematics, ZeroPoseShaftPointsDownTheBaseZ) {
  const PsmKinematics k = PsmKinematics::large_needle_driver();
  JointVector q = JointVector::Zero();
  q(2) = 100.0;
  const Eigen::Isometry3d tip = k.forward(q);
  // Wrist pitch point at q3 − 431.8 + 416.2 mm along −z; the tip 9.1 mm further.
  EXPECT_NEAR(tip.translation().x(), 0.0, 1e-9);
  EXPECT_NEAR(tip.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(tip.translation().z(), -(100.0 - 15.6 + 9.1), 1e-9);
  // ISI convention: z_tip along the jaws, i.e. along the shaft at zero wrist angles.
  EXPECT_NEAR(tip.linear().col(2).z(), -1.0, 1e-12);
}

// Random joints over 98 % of every range, insertion ≥ 30 mm: IK of FK returns a pose equal to the
// sampled one. Returns the number of round trips.
int round_trips(int count) {
  const PsmKinematics k = PsmKinematics::large_needle_driver();
  std::mt19937 rng(7);
  int solved = 0;
  for (int n = 0; n < count; ++n) {
    JointVector q = random_joints(k, rng, 0.98);
    q(2) = std::max(q(2), 30.0);  // keep the wrist out of the RCM
    const Eigen::Isometry3d tip = k.forward(q);
    const IkSolution ik = k.inverse(tip, q);
    EXPECT_TRUE(ik) << ik.reason << " for q = " << q.transpose();
    if (!ik) continue;
    const Eigen::Isometry3d back = k.forward(*ik.joints);
    EXPECT_LT((back.translation() - tip.translation()).norm(), 0.1);
    EXPECT_LT((back.linear() - tip.linear()).norm(), 1e-6);
    ++solved;
  }
  return solved;
}

TEST(PsmKinematics, ForwardInverseRoundTripOverJointSpace) {
  EXPECT_EQ(round_trips(300), 300);
}

TEST(PsmKinematicsSlow, ForwardInverseRoundTripOverJointSpaceDensely) {
  EXPECT_EQ(round_trips(20000), 20000);
}

}  // namespace
}  // namespace fras::robot
