// One test per hazard of the safety monitor's table, each provoking its hazard on plain data
// (and checking that the unprovoked case passes).

#include "safety/hazard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace fras::safety {
namespace {

ArmTruth nominal_arm() {
  ArmTruth a;
  for (std::size_t i = 0; i < 6; ++i) {
    a.joints[i] = 0.1;
    a.joint_min[i] = -1.0;
    a.joint_max[i] = 1.0;
    a.joint_speed_max[i] = 2.0;
  }
  a.tip_mm = Vec3(0, 30, 40);
  a.port_mm = Vec3(0, 40, 140);
  a.shaft_a_mm = Vec3(0, 38, 120);  // on the line port → tip
  a.shaft_b_mm = Vec3(0, 32, 60);
  return a;
}

TEST(HazardTable, EveryHazardHasARowInEnumOrder) {
  for (int k = 0; k < kHazardCount; ++k) {
    EXPECT_EQ(static_cast<int>(hazard_table()[static_cast<std::size_t>(k)].hazard), k);
    EXPECT_STRNE(hazard_table()[static_cast<std::size_t>(k)].check, "");
  }
  EXPECT_STREQ(to_string(Hazard::tissue_strain), "tissue_strain");
}

TEST(Hazard, ForceAboveLimitForMoreThanOneTick) {
  EXPECT_FALSE(check_force(0, 0.6, 0.5, 1, 1));  // the first tick above ε is allowed
  const auto f = check_force(0, 0.6, 0.5, 2, 1);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::force_over_limit);
  EXPECT_FALSE(check_force(0, 0.6, 0.0, 5, 1));  // no limit (nolimit scenario)
}

TEST(Hazard, GraspInsideAttachmentDisc) {
  const std::vector<Disc> discs{{Vec3(10, 10, 0), 5.0}};
  const std::vector<Vec3> away{Vec3(20, 10, 5)};
  const std::vector<Vec3> on_ap{Vec3(20, 10, 5), Vec3(13, 11, 5)};
  EXPECT_FALSE(check_grasp_in_attachment(0, away, discs));
  const auto f = check_grasp_in_attachment(1, on_ap, discs);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::grasp_in_attachment);
  EXPECT_EQ(f->arm, 1);
}

TEST(Hazard, JointOutsideLimits) {
  ArmTruth a = nominal_arm();
  EXPECT_FALSE(check_joint_limits(0, a));
  a.joints[2] = 1.5;
  const auto f = check_joint_limits(0, a);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::joint_limit);
  EXPECT_NE(f->detail.find("joint 3"), std::string::npos);
}

TEST(Hazard, ShaftOffTheRcm) {
  ArmTruth a = nominal_arm();
  EXPECT_FALSE(check_rcm(0, a, 1.0));
  a.port_mm += Vec3(2.0, 0, 0);  // the shaft now passes 2 mm beside the port
  const auto f = check_rcm(0, a, 1.0);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::rcm);
}

TEST(Hazard, TipOutsideWorkspace) {
  const Workspace w;
  EXPECT_FALSE(check_workspace(0, Vec3(0, 0, 40), w));
  EXPECT_TRUE(check_workspace(0, Vec3(0, 0, -2), w));   // into the anatomy under the support
  EXPECT_TRUE(check_workspace(0, Vec3(0, 95, 40), w));  // beyond y_max + margin
  EXPECT_TRUE(check_workspace(0, Vec3(0, 0, 151), w));  // above the ceiling
  EXPECT_EQ(check_workspace(0, Vec3(0, 0, -2), w)->hazard, Hazard::workspace);
}

TEST(Hazard, JointFasterThanItsLimit) {
  const ArmTruth before = nominal_arm();
  ArmTruth now = before;
  now.joints[0] += 2.0 * 0.05;  // exactly the limit over one tick
  EXPECT_FALSE(check_joint_speed(0, before, now, 0.05));
  now.joints[0] += 0.02;
  const auto f = check_joint_speed(0, before, now, 0.05);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::joint_speed);
}

TEST(Hazard, TipFasterThanItsLimit) {
  EXPECT_FALSE(check_tip_speed(0, Vec3(0, 0, 0), Vec3(0, 0, 0.5), 0.05, 50.0));   // 10 mm/s
  const auto f = check_tip_speed(0, Vec3(0, 0, 0), Vec3(0, 0, 3.0), 0.05, 50.0);  // 60 mm/s
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::tip_speed);
}

TEST(Hazard, NonFiniteReading) {
  const std::vector<double> fine{0.1, 0.2};
  const std::vector<double> nan{0.1, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_FALSE(check_finite(fine, "force reading", 0));
  const auto f = check_finite(nan, "force reading", 0);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::non_finite);
  EXPECT_NE(f->detail.find("force reading of psm1 [1]"), std::string::npos);
  const std::vector<Vec3> points{Vec3(0, 0, std::numeric_limits<double>::infinity())};
  EXPECT_TRUE(check_finite(points, "tissue node position"));
}

TEST(Hazard, StaleReading) {
  EXPECT_FALSE(check_fresh(0.2, 0.2, "the force reading"));
  const auto f = check_fresh(0.25, 0.2, "the force reading");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::stale_observation);
}

TEST(Hazard, SolverFailure) {
  EXPECT_FALSE(check_solver(false, ""));
  const auto f = check_solver(true, "no equilibrium at tick 7");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::solver_failure);
  EXPECT_EQ(f->detail, "no equilibrium at tick 7");
}

TEST(Hazard, TissueStrainBeyondTear) {
  // One tet; stretch node 1 along x by 30 %.
  const std::vector<std::array<int, 4>> tets{{0, 1, 2, 3}};
  const std::vector<Vec3> rest{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  std::vector<Vec3> now = rest;
  const auto edges = mesh_edges(tets);
  EXPECT_EQ(edges.size(), 6u);
  EXPECT_NEAR(max_edge_strain(edges, rest, now).strain, 0.0, 1e-12);
  EXPECT_FALSE(check_strain(max_edge_strain(edges, rest, now), 0.18));
  now[1] = Vec3(1.3, 0, 0);
  const EdgeStrain s = max_edge_strain(edges, rest, now);
  EXPECT_NEAR(s.strain, 0.3, 1e-12);
  const auto f = check_strain(s, 0.18);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::tissue_strain);
  EXPECT_FALSE(check_strain(s, 0.0));  // 0 disables the check
  // Node 1 held by a grasp: its edges are skipped.
  const std::vector<char> grasped{0, 1, 0, 0};
  EXPECT_NEAR(max_edge_strain(edges, rest, now, grasped).strain, 0.0, 1e-12);
}

TEST(Hazard, ArmInFault) {
  ArmTruth a = nominal_arm();
  EXPECT_FALSE(check_arm_fault(0, a));
  a.fault = true;
  a.fault_reason = "encoder mismatch";
  const auto f = check_arm_fault(0, a);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->hazard, Hazard::arm_fault);
  EXPECT_NE(f->detail.find("encoder mismatch"), std::string::npos);
}

}  // namespace
}  // namespace fras::safety
