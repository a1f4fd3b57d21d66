// Fault injection: seeded, each fault on its own stream, readings delayed, dropped and noisy as
// configured.

#include "safety/fault_injector.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fras::safety {
namespace {

const std::array<Vec3, 2> kTips{Vec3(0, 30, 40), Vec3(0, -30, 40)};

TEST(FaultInjector, NoFaultsPassTheTruthThrough) {
  FaultInjector injector(FaultConfig{}, 7);
  EXPECT_FALSE(injector.active());
  injector.sample(0.05, {0.3, 0.1}, 0.4, kTips);
  EXPECT_DOUBLE_EQ(injector.force().tool_force_n[0], 0.3);
  EXPECT_DOUBLE_EQ(injector.force().sample_t_s, 0.05);
  EXPECT_EQ(injector.kinematics().tip_mm[1], kTips[1]);
  EXPECT_FALSE(injector.fe_fails());
  EXPECT_FALSE(injector.arm_faults());
  EXPECT_FALSE(injector.deadline_missed());
  EXPECT_FALSE(injector.slips(100.0));
}

TEST(FaultInjector, ForceLatencyDelaysTheReading) {
  FaultConfig f;
  f.force_latency_ticks = 2;
  FaultInjector injector(f, 1);
  for (int k = 1; k <= 5; ++k) injector.sample(0.05 * k, {0.1 * k, 0.0}, 0.0, kTips);
  EXPECT_NEAR(injector.force().tool_force_n[0], 0.3, 1e-12);  // the sample of tick 3
  EXPECT_NEAR(injector.force().sample_t_s, 0.15, 1e-12);
}

TEST(FaultInjector, CertainDropoutFreezesTheReading) {
  FaultConfig f;
  f.force_dropout = 1.0;
  FaultInjector injector(f, 1);
  injector.sample(0.05, {0.2, 0.0}, 0.0, kTips);  // the first sample always arrives
  for (int k = 2; k <= 6; ++k) injector.sample(0.05 * k, {0.9, 0.0}, 0.0, kTips);
  EXPECT_DOUBLE_EQ(injector.force().tool_force_n[0], 0.2);
  EXPECT_DOUBLE_EQ(injector.force().sample_t_s, 0.05);
}

TEST(FaultInjector, NoiseHasTheConfiguredSpreadAndIsSeeded) {
  FaultConfig f;
  f.force_noise_n = 0.1;
  f.force_bias_n = 0.05;
  FaultInjector a(f, 42), b(f, 42), c(f, 43);
  double sum = 0, sum2 = 0;
  const int n = 4000;
  bool differs = false;
  for (int k = 1; k <= n; ++k) {
    a.sample(0.05 * k, {5.0, 5.0}, 5.0, kTips);
    b.sample(0.05 * k, {5.0, 5.0}, 5.0, kTips);
    c.sample(0.05 * k, {5.0, 5.0}, 5.0, kTips);
    EXPECT_EQ(a.force().tool_force_n[0], b.force().tool_force_n[0]);
    differs = differs || a.force().tool_force_n[0] != c.force().tool_force_n[0];
    const double e = a.force().tool_force_n[0] - 5.0;
    sum += e;
    sum2 += e * e;
  }
  EXPECT_TRUE(differs);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.05, 0.01);  // 4σ/√n ≈ 0.006
  EXPECT_NEAR(sd, 0.1, 0.01);
}

TEST(FaultInjector, FaultStreamsAreIndependent) {
  FaultConfig fe;
  fe.fe_nonconvergence = 0.3;
  FaultConfig both = fe;
  both.kinematics_noise_mm = 1.0;
  both.arm_fault = 0.2;
  FaultInjector a(fe, 5), b(both, 5);
  for (int k = 1; k <= 200; ++k) {
    a.sample(0.05 * k, {0.0, 0.0}, 0.0, kTips);
    b.sample(0.05 * k, {0.0, 0.0}, 0.0, kTips);
    (void)b.arm_faults();
    EXPECT_EQ(a.fe_fails(), b.fe_fails());
  }
}

TEST(FaultInjector, GraspSlipsAboveThePinchLimit) {
  FaultConfig f;
  f.grasp_slip_n = 0.4;
  const FaultInjector injector(f, 1);
  EXPECT_FALSE(injector.slips(0.39));
  EXPECT_TRUE(injector.slips(0.41));
}

}  // namespace
}  // namespace fras::safety
