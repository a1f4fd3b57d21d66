// The safety monitor on synthetic ticks: it reacts on the ground truth, not on the readings,
// counts violations only in shadow mode, and exempts Scenario C's first grasp.

#include "safety/monitor.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace fras::safety {
namespace {

ArmTruth arm_at(const Vec3& tip) {
  ArmTruth a;
  for (std::size_t i = 0; i < 6; ++i) {
    a.joint_min[i] = -1.0;
    a.joint_max[i] = 1.0;
    a.joint_speed_max[i] = 2.0;
  }
  a.tip_mm = tip;
  a.port_mm = tip + Vec3(0, 0, 100);
  a.shaft_a_mm = tip + Vec3(0, 0, 20);
  a.shaft_b_mm = tip + Vec3(0, 0, 50);
  return a;
}

struct Fixture {
  std::vector<Vec3> rest{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  std::vector<std::array<int, 4>> tets{{0, 1, 2, 3}};
  std::vector<Vec3> grasped_on_ap{Vec3(10, 10, 5)};

  MonitorSetup setup(bool react, bool first_grasp_exempt = false) const {
    MonitorSetup s;
    s.safety.react = react;
    s.force_limit_n = 0.5;
    s.tick_s = 0.05;
    s.rest_mm = rest;
    s.tets = tets;
    s.attachments = {{Vec3(10, 10, 0), 5.0}};
    s.first_grasp_exempt = first_grasp_exempt;
    return s;
  }
  TickInputs tick(double t_s, double true_force_n, double observed_force_n) const {
    TickInputs in;
    in.t_s = t_s;
    in.tool_force_n = {true_force_n, 0.0};
    in.observed_force_n = {observed_force_n, 0.0};
    in.arms = {arm_at(Vec3(0, 30, 40)), arm_at(Vec3(0, -30, 40))};
    in.observed_tip_mm = {in.arms[0].tip_mm, in.arms[1].tip_mm};
    in.positions_mm = rest;
    in.force_sample_t_s = t_s;
    in.kinematics_sample_t_s = t_s;
    return in;
  }
};

TEST(SafetyMonitor, QuietTicksFindNothing) {
  const Fixture fx;
  SafetyMonitor monitor(fx.setup(true));
  for (int k = 1; k <= 5; ++k) EXPECT_TRUE(monitor.check(fx.tick(0.05 * k, 0.3, 0.3)).empty());
  EXPECT_FALSE(monitor.stop_requested());
  EXPECT_EQ(monitor.summary().violations, 0);
  EXPECT_EQ(monitor.summary().ticks, 5);
}

TEST(SafetyMonitor, StopsOnTheTrueForceWhenTheReadingIsBiasedLow) {
  const Fixture fx;
  SafetyMonitor monitor(fx.setup(true));
  EXPECT_TRUE(monitor.check(fx.tick(0.05, 0.6, 0.2)).empty());  // first tick above ε: allowed
  const auto found = monitor.check(fx.tick(0.10, 0.7, 0.2));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found.front().hazard, Hazard::force_over_limit);
  EXPECT_TRUE(monitor.stop_requested());
  EXPECT_EQ(monitor.summary().violations, 0);  // the stop started on the hazard's first tick
  EXPECT_NE(monitor.summary().safe_stop_reason.find("force_over_limit (psm1)"), std::string::npos);
  EXPECT_DOUBLE_EQ(monitor.summary().max_true_force_n, 0.7);
}

TEST(SafetyMonitor, ShadowModeCountsEveryHazardTickAsAViolation) {
  const Fixture fx;
  SafetyMonitor monitor(fx.setup(false));
  for (int k = 1; k <= 4; ++k) monitor.check(fx.tick(0.05 * k, 0.6, 0.6));
  EXPECT_FALSE(monitor.stop_requested());
  EXPECT_EQ(monitor.summary().violations, 3);  // ticks 2, 3, 4
  EXPECT_EQ(monitor.summary().per_hazard[static_cast<std::size_t>(Hazard::force_over_limit)], 3);
}

TEST(SafetyMonitor, StaleForceReadingStops) {
  const Fixture fx;
  SafetyMonitor monitor(fx.setup(true));
  TickInputs in = fx.tick(0.5, 0.1, 0.1);
  in.force_sample_t_s = 0.25;
  const auto found = monitor.check(in);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found.front().hazard, Hazard::stale_observation);
}

TEST(SafetyMonitor, GraspOnAnAttachmentPointExceptScenarioCFirstGrasp) {
  const Fixture fx;
  {
    SafetyMonitor monitor(fx.setup(true));
    TickInputs in = fx.tick(0.05, 0.1, 0.1);
    in.grasped_rest_mm[0] = fx.grasped_on_ap;
    const auto found = monitor.check(in);
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found.front().hazard, Hazard::grasp_in_attachment);
  }
  SafetyMonitor monitor(fx.setup(true, /*first_grasp_exempt=*/true));
  TickInputs in = fx.tick(0.05, 0.1, 0.1);
  in.grasped_rest_mm[0] = fx.grasped_on_ap;
  EXPECT_TRUE(monitor.check(in).empty());  // the first grasp of Scenario C
  in = fx.tick(0.10, 0.1, 0.1);            // released
  EXPECT_TRUE(monitor.check(in).empty());
  in = fx.tick(0.15, 0.1, 0.1);  // grasps the AP again: the second grasp is not exempt
  in.grasped_rest_mm[0] = fx.grasped_on_ap;
  const auto found = monitor.check(in);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found.front().hazard, Hazard::grasp_in_attachment);
}

TEST(SafetyMonitor, SolverFailureSkipsTheStrainOfTheUnsolvedState) {
  const Fixture fx;
  SafetyMonitor monitor(fx.setup(true));
  TickInputs in = fx.tick(0.05, 0.1, 0.1);
  in.solver_failed = true;
  in.solver_reason = "no equilibrium (injected)";
  const auto found = monitor.check(in);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found.front().hazard, Hazard::solver_failure);
}

TEST(SafetyMonitor, SolverFailureStopsInShadowModeToo) {
  // Shadow mode (the nolimit scenario) counts the force hazard, but a failed solve leaves nothing
  // to simulate on from: the monitor starts the safe stop and names the solver, not the force.
  const Fixture fx;
  SafetyMonitor monitor(fx.setup(/*react=*/false));
  EXPECT_TRUE(monitor.check(fx.tick(0.05, 2.0, 2.0)).empty());  // one tick above ε is allowed
  EXPECT_FALSE(monitor.check(fx.tick(0.10, 2.0, 2.0)).empty());
  EXPECT_FALSE(monitor.stop_requested());
  EXPECT_EQ(monitor.summary().violations, 1);
  TickInputs in = fx.tick(0.15, 2.0, 2.0);
  in.solver_failed = true;
  in.solver_reason = "no equilibrium (injected)";
  const auto found = monitor.check(in);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found.front().hazard, Hazard::force_over_limit);
  EXPECT_TRUE(monitor.stop_requested());
  EXPECT_EQ(monitor.summary().safe_stop_reason, "solver_failure: no equilibrium (injected)");
  EXPECT_EQ(monitor.summary().violations, 1) << "the tick that starts the stop is not a violation";
}

TEST(SafetyMonitor, NonFiniteReadingStopsInShadowModeToo) {
  // Situation awareness cannot reason on a NaN force: in shadow mode the monitor stops there too,
  // instead of leaving the loop to end on awareness's error without a safe stop.
  const Fixture fx;
  SafetyMonitor monitor(fx.setup(/*react=*/false));
  EXPECT_TRUE(monitor.check(fx.tick(0.05, 0.2, 0.2)).empty());
  const auto found = monitor.check(fx.tick(0.10, 0.2, std::numeric_limits<double>::quiet_NaN()));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found.front().hazard, Hazard::non_finite);
  EXPECT_TRUE(monitor.stop_requested());
  EXPECT_EQ(monitor.summary().safe_stop_reason.rfind("non_finite", 0), 0u)
      << monitor.summary().safe_stop_reason;
}

TEST(SafetyMonitor, TipJumpIsASpeedHazard) {
  const Fixture fx;
  SafetyMonitor monitor(fx.setup(true));
  EXPECT_TRUE(monitor.check(fx.tick(0.05, 0.1, 0.1)).empty());
  TickInputs in = fx.tick(0.10, 0.1, 0.1);
  in.arms[1] = arm_at(Vec3(0, -30, 45));  // 5 mm in one 50 ms tick = 100 mm/s
  const auto found = monitor.check(in);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found.front().hazard, Hazard::tip_speed);
  EXPECT_EQ(found.front().arm, 1);
}

}  // namespace
}  // namespace fras::safety
