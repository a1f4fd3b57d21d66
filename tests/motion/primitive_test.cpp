#include "motion/primitive.hpp"

#include "core/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fras::motion {
namespace {

Action action(ActionKind kind, Arm arm = Arm::psm1) {
  return Action{kind, arm, BlockId{3, 4}, 0, ""};
}

MotionConfig paper_motion() {
  return MotionConfig{};
}  // 10 mm/s, 50 mm/s², h = 50, safe 10 mm

struct Trace {
  std::vector<Setpoint> points;
  std::vector<double> progress;
};

// Runs a primitive at a fixed tick until done (and a few ticks beyond).
Trace run(Primitive& p, double dt, int extra = 3) {
  Trace trace;
  trace.points.push_back(p.current());
  trace.progress.push_back(p.progress());
  int guard = 0;
  while (!p.done() && guard++ < 1000000) {
    trace.points.push_back(p.tick(dt));
    trace.progress.push_back(p.progress());
  }
  for (int k = 0; k < extra; ++k) trace.points.push_back(p.tick(dt));
  return trace;
}

// Finite-difference speed and acceleration stay within the limits; progress is monotone.
void expect_within_limits(const Trace& trace, double dt, const MotionConfig& config) {
  Vec3 previous_velocity = Vec3::Zero();
  for (std::size_t k = 1; k < trace.points.size(); ++k) {
    const Vec3 velocity = (trace.points[k].tip_mm - trace.points[k - 1].tip_mm) / dt;
    EXPECT_LE(velocity.norm(), config.speed_mm_s * (1.0 + 1e-9)) << "tick " << k;
    EXPECT_LE((velocity - previous_velocity).norm() / dt, config.accel_mm_s2 * (1.0 + 1e-6)) << "tick " << k;
    previous_velocity = velocity;
  }
  for (std::size_t k = 1; k < trace.progress.size(); ++k) EXPECT_GE(trace.progress[k], trace.progress[k - 1]);
}

TEST(Reach, RisesTravelsAboveAndDescends) {
  const MotionConfig config = paper_motion();
  const Vec3 start(0.0, 30.0, 12.0);
  const Vec3 target(-20.0, 24.0, 5.0);
  auto reach = make_primitive(action(ActionKind::reach), start, target, 60.0, config, 8.0);
  // Safe height: max(z_start, max(z_target, z_top) + 10 mm) = 18 mm.
  ASSERT_EQ(reach->segments().size(), 3u);
  EXPECT_TRUE(reach->segments()[0].to_mm.isApprox(Vec3(0.0, 30.0, 18.0)));
  EXPECT_TRUE(reach->segments()[1].to_mm.isApprox(Vec3(-20.0, 24.0, 18.0)));
  EXPECT_TRUE(reach->segments()[2].to_mm.isApprox(target));
  const double dt = 0.001;
  const Trace trace = run(*reach, dt);
  expect_within_limits(trace, dt, config);
  EXPECT_TRUE(trace.points.back().tip_mm.isApprox(target, 1e-12));
  EXPECT_DOUBLE_EQ(reach->progress(), 1.0);
  // On the way: never below the start until above the target, x–y fixed while rising.
  for (const Setpoint& s : trace.points) {
    EXPECT_DOUBLE_EQ(s.jaw_deg, 60.0);
    const double xy_to_target = (s.tip_mm.head<2>() - target.head<2>()).norm();
    if (xy_to_target > 1e-9) {
      EXPECT_GE(s.tip_mm.z(), start.z() - 1e-12);
    }
    EXPECT_LE(s.tip_mm.z(), 18.0 + 1e-12);
  }
}

TEST(Reach, FromAboveTheSafeHeightTravelsFirst) {
  const MotionConfig config = paper_motion();
  auto reach =
      make_primitive(action(ActionKind::reach), Vec3(0.0, 30.0, 45.0), Vec3(10.0, 10.0, 5.0), 60.0, config);
  ASSERT_EQ(reach->segments().size(), 2u);  // no rise: 45 mm is above 5 + 10 mm
  EXPECT_TRUE(reach->segments()[0].to_mm.isApprox(Vec3(10.0, 10.0, 45.0)));
}

TEST(Pull, GoesStraightUpByTheConfiguredHeight) {
  const MotionConfig config = paper_motion();
  const Vec3 start(10.0, -20.0, 5.0);
  auto pull =
      make_primitive(action(ActionKind::pull, Arm::psm2), start, Vec3::Constant(std::nan("")), 0.0, config);
  EXPECT_TRUE(pull->final_tip_mm().isApprox(start + Vec3(0.0, 0.0, 50.0)));
  // 50 mm at 10 mm/s with 0.2 s ramps: 5.2 s.
  EXPECT_NEAR(pull->duration_s(), 5.2, 1e-12);
  const double dt = config.tick_s;
  const Trace trace = run(*pull, dt);
  expect_within_limits(trace, dt, config);
  for (const Setpoint& s : trace.points) {
    EXPECT_DOUBLE_EQ(s.tip_mm.x(), 10.0);
    EXPECT_DOUBLE_EQ(s.tip_mm.y(), -20.0);
    EXPECT_DOUBLE_EQ(s.jaw_deg, 0.0);  // the grasp stays closed
  }
  EXPECT_TRUE(trace.points.back().tip_mm.isApprox(Vec3(10.0, -20.0, 55.0), 1e-12));
}

TEST(Pull, InterruptedMidwayHoldsWhereItStopped) {
  const MotionConfig config = paper_motion();
  const Vec3 start(0.0, 0.0, 5.0);
  auto pull = make_primitive(action(ActionKind::pull), start, start, 0.0, config);
  Setpoint last;
  for (int k = 0; k < 52; ++k) last = pull->tick(config.tick_s);  // 2.6 s: half of 5.2 s
  EXPECT_FALSE(pull->done());
  EXPECT_NEAR(pull->progress(), 0.5, 1e-9);
  EXPECT_NEAR(last.tip_mm.z(), 5.0 + 25.0, 1e-9);  // symmetric profile: half way at half time
  pull->interrupt();
  EXPECT_TRUE(pull->done());
  EXPECT_TRUE(pull->interrupted());
  for (int k = 0; k < 10; ++k) {
    const Setpoint held = pull->tick(config.tick_s);
    EXPECT_TRUE(held.tip_mm.isApprox(last.tip_mm, 1e-15));
  }
  EXPECT_NEAR(pull->progress(), 0.5, 1e-9);
  EXPECT_LT(pull->current().tip_mm.z(), pull->final_tip_mm().z());
}

Action pull_of(PullTrajectory trajectory) {
  Action pull = action(ActionKind::pull);
  pull.trajectory = trajectory;
  return pull;
}

TEST(TiltedPull, LeansAwayFromTheApByItsAngleOverTheSameLength) {
  const MotionConfig config = paper_motion();
  const Vec3 start(10.0, 20.0, 5.0);
  const Vec3 ap(10.0 - 6.0, 20.0 - 8.0, 0.0);  // û = (0.6, 0.8) from the AP to the grasp
  for (PullTrajectory trajectory : {PullTrajectory::tilt20, PullTrajectory::tilt40}) {
    auto pull = make_primitive(pull_of(trajectory), start, ap, 0.0, config);
    const double theta = tilt_deg(trajectory) * M_PI / 180.0;
    const Vec3 expected = start + 50.0 * Vec3(0.6 * std::sin(theta), 0.8 * std::sin(theta), std::cos(theta));
    EXPECT_TRUE(pull->final_tip_mm().isApprox(expected, 1e-12)) << to_string(trajectory);
    EXPECT_NEAR((pull->final_tip_mm() - start).norm(), 50.0, 1e-9);  // the vertical pull's length h
    EXPECT_NEAR(pull->duration_s(), 5.2, 1e-12);
    const double dt = config.tick_s;
    const Trace trace = run(*pull, dt);
    expect_within_limits(trace, dt, config);
    for (const Setpoint& s : trace.points) {
      // On the straight line from the start, moving away from the AP.
      const Vec3 d = s.tip_mm - start;
      EXPECT_NEAR(d.cross(expected - start).norm(), 0.0, 1e-9);
      EXPECT_GE((s.tip_mm - ap).head<2>().norm(), (start - ap).head<2>().norm() - 1e-12);
    }
  }
}

TEST(TiltedPull, OverTheApItselfPullsVertically) {
  const MotionConfig config = paper_motion();
  const Vec3 start(0.0, 0.0, 5.0);
  auto pull = make_primitive(pull_of(PullTrajectory::tilt40), start, Vec3(0.0, 0.0, 0.0), 0.0, config);
  EXPECT_TRUE(pull->final_tip_mm().isApprox(start + Vec3(0.0, 0.0, 50.0), 1e-12));
}

TEST(TiltedPull, NeedsAFinitePointToLeanAwayFrom) {
  const MotionConfig config = paper_motion();
  EXPECT_THROW(make_primitive(pull_of(PullTrajectory::tilt20), Vec3(0.0, 0.0, 5.0),
                              Vec3::Constant(std::nan("")), 0.0, config),
               InputError);
}

TEST(PullMove, PullsToTheHeightThenMovesOverTheRoiAtIt) {
  const MotionConfig config = paper_motion();
  const Vec3 start(10.0, 20.0, 5.0);
  const Vec3 roi_block(-20.0, 30.0, 3.0);
  auto pull = make_primitive(pull_of(PullTrajectory::pull_move), start, roi_block, 0.0, config);
  ASSERT_EQ(pull->segments().size(), 2u);
  EXPECT_TRUE(pull->segments()[0].to_mm.isApprox(Vec3(10.0, 20.0, 55.0)));
  EXPECT_TRUE(pull->final_tip_mm().isApprox(Vec3(-20.0, 30.0, 55.0)));
  const double dt = config.tick_s;
  const Trace trace = run(*pull, dt);
  expect_within_limits(trace, dt, config);
  EXPECT_TRUE(trace.points.back().tip_mm.isApprox(Vec3(-20.0, 30.0, 55.0), 1e-12));
}

TEST(TiltedPull, LeansAwayFromTheNearestApCentre) {
  const Vec3 tip(10.0, 0.0, 5.0);
  const std::vector<Vec3> aps{Vec3(40.0, 0.0, 0.0), Vec3(0.0, 0.0, 0.0), Vec3(10.0, 30.0, 0.0)};
  EXPECT_TRUE(pull_reference_mm(PullTrajectory::tilt20, tip, aps, Vec3::Zero()).isApprox(Vec3::Zero()));
  EXPECT_TRUE(
      pull_reference_mm(PullTrajectory::tilt40, tip, {}, Vec3::Zero()).isApprox(tip));  // no AP: vertical
  EXPECT_TRUE(pull_reference_mm(PullTrajectory::pull_move, tip, aps, Vec3(1.0, 2.0, 3.0))
                  .isApprox(Vec3(1.0, 2.0, 3.0)));
  EXPECT_FALSE(pull_reference_mm(PullTrajectory::vertical, tip, aps, Vec3::Zero()).allFinite());
}

TEST(PullTrajectory, NamesRoundTrip) {
  for (PullTrajectory trajectory : kPullTrajectories)
    EXPECT_EQ(pull_trajectory_from_string(to_string(trajectory)), trajectory);
  EXPECT_THROW(pull_trajectory_from_string("sideways"), InputError);
}

TEST(Move, StaysAtTheCurrentHeight) {
  const MotionConfig config = paper_motion();
  const Vec3 start(0.0, 20.0, 33.0);
  auto move = make_primitive(action(ActionKind::move), start, Vec3(12.0, -20.0, 5.0), 0.0, config);
  EXPECT_TRUE(move->final_tip_mm().isApprox(Vec3(12.0, -20.0, 33.0)));
  const double dt = 0.01;
  const Trace trace = run(*move, dt);
  expect_within_limits(trace, dt, config);
  for (const Setpoint& s : trace.points) {
    EXPECT_DOUBLE_EQ(s.tip_mm.z(), 33.0);
    // On the straight line from start to goal.
    const Vec3 d = (Vec3(12.0, -20.0, 33.0) - start).normalized();
    const Vec3 off = (s.tip_mm - start) - (s.tip_mm - start).dot(d) * d;
    EXPECT_LT(off.norm(), 1e-9);
  }
}

TEST(GraspRelease, JawRampsOverTheJawTimeWithTheTipStill) {
  MotionConfig config = paper_motion();
  config.jaw_time_s = 0.5;
  const Vec3 tip(-20.0, 24.0, 5.0);
  auto grasp = make_primitive(action(ActionKind::grasp), tip, tip, 60.0, config);
  EXPECT_DOUBLE_EQ(grasp->duration_s(), 0.5);
  Setpoint s = grasp->tick(0.25);
  EXPECT_NEAR(s.jaw_deg, 30.0, 1e-12);
  EXPECT_TRUE(s.tip_mm.isApprox(tip));
  s = grasp->tick(0.25);
  EXPECT_TRUE(grasp->done());
  EXPECT_DOUBLE_EQ(s.jaw_deg, kJawClosedDeg);
  auto release = make_primitive(Action{ActionKind::release, Arm::psm1, std::nullopt, 0, ""}, tip, tip,
                                kJawClosedDeg, config);
  const Trace trace = run(*release, 0.05);
  for (std::size_t k = 1; k < trace.points.size(); ++k) {
    EXPECT_GE(trace.points[k].jaw_deg, trace.points[k - 1].jaw_deg);
    EXPECT_TRUE(trace.points[k].tip_mm.isApprox(tip));
  }
  EXPECT_DOUBLE_EQ(trace.points.back().jaw_deg, kJawOpenDeg);
}

TEST(Primitive, SetpointsAreContinuousAtTheControlTick) {
  const MotionConfig config = paper_motion();
  auto reach =
      make_primitive(action(ActionKind::reach), Vec3(40.0, 50.0, 45.0), Vec3(-40.0, 10.0, 5.0), 60.0, config);
  const Trace trace = run(*reach, config.tick_s);
  for (std::size_t k = 1; k < trace.points.size(); ++k) {
    EXPECT_LE((trace.points[k].tip_mm - trace.points[k - 1].tip_mm).norm(),
              config.speed_mm_s * config.tick_s + 1e-9);
  }
  EXPECT_TRUE(trace.points.front().tip_mm.isApprox(Vec3(40.0, 50.0, 45.0)));
}

TEST(Primitive, NothingToDoIsDoneAtOnce) {
  const Vec3 tip(1.0, 2.0, 3.0);
  auto move = make_primitive(action(ActionKind::move), tip, tip, 0.0, paper_motion());
  EXPECT_TRUE(move->done());
  EXPECT_DOUBLE_EQ(move->progress(), 1.0);
  EXPECT_TRUE(move->tick(0.05).tip_mm.isApprox(tip));
}

TEST(Primitive, RejectsBadInput) {
  MotionConfig config = paper_motion();
  const Vec3 tip(0.0, 0.0, 5.0);
  auto pull = make_primitive(action(ActionKind::pull), tip, tip, 0.0, config);
  EXPECT_THROW(pull->tick(0.0), InputError);
  EXPECT_THROW(pull->tick(-1.0), InputError);
  EXPECT_THROW(make_primitive(action(ActionKind::reach), tip, Vec3::Constant(std::nan("")), 0.0, config),
               InputError);
  config.speed_mm_s = 0.0;
  EXPECT_THROW(make_primitive(action(ActionKind::pull), tip, tip, 0.0, config), InputError);
}

TEST(Primitive, DescribesItsPath) {
  auto pull =
      make_primitive(action(ActionKind::pull), Vec3(0.0, 0.0, 5.0), Vec3::Zero(), 0.0, paper_motion());
  EXPECT_EQ(pull->describe(), "pull psm1: up 50 mm to z = 55 mm; 5.2 s");
}

}  // namespace
}  // namespace fras::motion
