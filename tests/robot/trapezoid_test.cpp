#include "robot/trapezoid.hpp"

#include "core/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fras::robot {
namespace {

TEST(TrapezoidalProfile, LongMoveCruisesAtSpeedLimit) {
  const TrapezoidalProfile p(50.0, 10.0, 50.0);
  EXPECT_DOUBLE_EQ(p.peak_speed(), 10.0);
  // 0.2 s accelerating (1 mm), 4.8 s cruising (48 mm), 0.2 s braking (1 mm).
  EXPECT_NEAR(p.duration_s(), 5.2, 1e-12);
  EXPECT_NEAR(p.position(0.2), 1.0, 1e-12);
  EXPECT_NEAR(p.position(2.6), 25.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.position(10.0), 50.0);
  EXPECT_DOUBLE_EQ(p.speed(2.6), 10.0);
  EXPECT_DOUBLE_EQ(p.acceleration(0.1), 50.0);
  EXPECT_DOUBLE_EQ(p.acceleration(5.1), -50.0);
}

TEST(TrapezoidalProfile, ShortMoveIsTriangular) {
  const TrapezoidalProfile p(1.0, 10.0, 50.0);
  EXPECT_NEAR(p.peak_speed(), std::sqrt(50.0), 1e-12);
  EXPECT_NEAR(p.duration_s(), 2.0 * std::sqrt(1.0 / 50.0), 1e-12);
  EXPECT_NEAR(p.position(0.5 * p.duration_s()), 0.5, 1e-12);
}

TEST(TrapezoidalProfile, ZeroDistanceTakesNoTime) {
  const TrapezoidalProfile p(0.0, 10.0, 50.0);
  EXPECT_DOUBLE_EQ(p.duration_s(), 0.0);
  EXPECT_DOUBLE_EQ(p.position(1.0), 0.0);
}

TEST(TrapezoidalProfile, RejectsBadLimits) {
  EXPECT_THROW(TrapezoidalProfile(1.0, 0.0, 1.0), InputError);
  EXPECT_THROW(TrapezoidalProfile(1.0, 1.0, -1.0), InputError);
  EXPECT_THROW(TrapezoidalProfile(-1.0, 1.0, 1.0), InputError);
  EXPECT_THROW(TrapezoidalProfile(std::nan(""), 1.0, 1.0), InputError);
}

TEST(TrapezoidalProfile, PositionIsContinuousAndWithinLimits) {
  const TrapezoidalProfile p(7.3, 10.0, 50.0);
  const double dt = 1e-4;
  double previous_speed = 0.0;
  for (double t = dt; t <= p.duration_s() + dt; t += dt) {
    const double v = (p.position(t) - p.position(t - dt)) / dt;
    EXPECT_LE(v, 10.0 + 1e-9);
    EXPECT_LE(std::abs(v - previous_speed) / dt, 50.0 + 1e-6);
    previous_speed = v;
  }
}

}  // namespace
}  // namespace fras::robot
