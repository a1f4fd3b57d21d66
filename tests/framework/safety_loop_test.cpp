// The safety monitor and fault injection inside the loop: each injected fault class that must
// end in a safe stop does, with the arms in CRTK FAULT and the record complete; shadow mode
// counts the violations the monitor would have prevented. Faults that strike at the first tick
// keep these episodes short (a settle, one plan, one tick).

#include "framework/episode.hpp"
#include "framework/record.hpp"
#include "framework/trace.hpp"
#include "robot/arm_pair.hpp"
#include "test_temp.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fras::framework {
namespace {

/// Counts what the observers get: the record must be complete after a safe stop.
class Counts final : public EpisodeObserver {
 public:
  void on_tick(const TickRecord&) override { ++ticks; }
  void on_action_end(double, const Action&, const std::string& outcome) override { last_outcome = outcome; }
  void on_end(const EpisodeResult&) override { ++ends; }
  int ticks = 0, ends = 0;
  std::string last_outcome;
};

EpisodeOptions seeded(std::uint64_t seed, EpisodeObserver* observer = nullptr) {
  EpisodeOptions options;
  options.seed = seed;
  options.observer = observer;
  return options;
}

Config base_config() {
  Config config;
  config.solver.threads = 1;
  return config;
}

TEST(SafetyLoop, InjectedArmFaultEndsInASafeStop) {
  Config config = base_config();
  config.faults.arm_fault = 1.0;  // at the first tick
  Counts counts;
  Episode episode(config, seeded(3, &counts));
  const EpisodeResult r = episode.run();
  EXPECT_TRUE(r.safe_stop) << r.end_reason;
  EXPECT_EQ(r.end_reason.rfind("safe stop: arm_fault", 0), 0u) << r.end_reason;
  EXPECT_EQ(r.safety_hazard, "arm_fault");
  EXPECT_EQ(r.safety_violations, 0);
  EXPECT_EQ(counts.ends, 1);
  EXPECT_EQ(counts.last_outcome.rfind("safe stop: ", 0), 0u) << counts.last_outcome;
  for (Arm arm : kArms) {
    EXPECT_EQ(episode.world().psm(arm).operating_state(), robot::OperatingState::fault);
    EXPECT_NE(episode.world().arms().fault_reason(arm).find("arm_fault"), std::string::npos);
  }
}

TEST(SafetyLoop, InjectedSolverFailureEndsInASafeStopWithTheArmsHeld) {
  Config config = base_config();
  config.faults.fe_nonconvergence = 1.0;
  Counts counts;
  Episode episode(config, seeded(3, &counts));
  const EpisodeResult r = episode.run();
  EXPECT_EQ(r.safety_hazard, "solver_failure") << r.end_reason;
  EXPECT_NE(r.end_reason.find("injected FE non-convergence"), std::string::npos) << r.end_reason;
  EXPECT_EQ(counts.ticks, 1);  // the tick that failed is recorded
  for (Arm arm : kArms) {
    EXPECT_EQ(episode.world().psm(arm).operating_state(), robot::OperatingState::fault);
    EXPECT_FALSE(episode.world().psm(arm).is_busy());  // holding its pose
  }
}

TEST(SafetyLoop, FailedSolveIsASafeStopInTheNolimitScenarioToo) {
  // nolimit runs the monitor in shadow mode (it counts, never stops), but without an equilibrium
  // the episode cannot go on: it ends as a safe stop naming the solve, the arms held, the failed
  // tick and the action's end recorded before the end.
  Config config = base_config();
  config.faults.fe_nonconvergence = 1.0;
  Counts counts;
  EpisodeOptions options = seeded(3, &counts);
  options.scenario = ScenarioKind::nolimit;
  Episode episode(config, options);
  ASSERT_FALSE(episode.config().safety.react);
  const EpisodeResult r = episode.run();
  EXPECT_TRUE(r.safe_stop) << r.end_reason;
  EXPECT_EQ(r.safety_hazard, "solver_failure") << r.end_reason;
  EXPECT_EQ(r.end_reason.rfind("safe stop: solver_failure: ", 0), 0u) << r.end_reason;
  EXPECT_NE(r.end_reason.find("injected FE non-convergence"), std::string::npos) << r.end_reason;
  EXPECT_EQ(r.safety_violations, 0);
  EXPECT_EQ(counts.ticks, 1);
  EXPECT_EQ(counts.ends, 1);
  EXPECT_EQ(counts.last_outcome, r.end_reason);
  for (Arm arm : kArms) {
    EXPECT_EQ(episode.world().psm(arm).operating_state(), robot::OperatingState::fault);
    EXPECT_NE(episode.world().arms().fault_reason(arm).find("solver_failure"), std::string::npos);
  }
}

// An invalid (NaN) force sample: the monitor's non_finite check starts the safe stop, and the
// loop acts on it before situation awareness reads the reading (which would otherwise end the
// episode in an error with no safe stop and no end line), in shadow mode (nolimit) too. The NaN
// tick is counted but not written, so the record reads back complete.
TEST(SafetyLoop, InvalidForceSampleIsASafeStopBeforeTheLoopReadsIt) {
  for (ScenarioKind scenario : {ScenarioKind::standard, ScenarioKind::nolimit}) {
    SCOPED_TRACE(to_string(scenario));
    Config config = base_config();
    config.faults.force_invalid = 0.05;
    const std::filesystem::path path =
        fras::test::temp_path(fmt::format("fras_invalid_force_{}.jsonl", to_string(scenario)));
    Counts counts;
    JsonlRecorder recorder(path);
    ObserverList observers;
    observers.add(&counts);
    observers.add(&recorder);
    EpisodeOptions options = seeded(3, &observers);
    options.scenario = scenario;
    Episode episode(config, options);
    recorder.record_surface(episode.world().tissue());
    const EpisodeResult r = episode.run();
    recorder.commit();
    EXPECT_TRUE(r.safe_stop) << r.end_reason;
    EXPECT_EQ(r.safety_hazard, "non_finite") << r.end_reason;
    EXPECT_NE(r.end_reason.find("force reading of psm"), std::string::npos) << r.end_reason;
    EXPECT_NE(r.end_reason.find("is nan"), std::string::npos) << r.end_reason;
    EXPECT_EQ(r.safety_violations, 0);
    EXPECT_GT(counts.ticks, 1);            // it struck after some ticks,
    EXPECT_EQ(counts.ticks, r.ticks - 1);  // and only the NaN tick is not in the record
    EXPECT_EQ(counts.ends, 1);
    EXPECT_EQ(counts.last_outcome, r.end_reason);
    EXPECT_TRUE(std::isfinite(r.max_tool_force_n));
    EXPECT_NO_THROW(read_record(path));
    for (Arm arm : kArms) EXPECT_EQ(episode.world().psm(arm).operating_state(), robot::OperatingState::fault);
    std::filesystem::remove(path);
  }
}

TEST(SafetyLoop, InjectedDeadlineMissesAreRetriedThenGiveUp) {
  Config config = base_config();
  config.faults.deadline_miss = 1.0;  // every call misses: the loop asks max_replans + 1 times
  const EpisodeResult r = run_episode(config, seeded(3));
  EXPECT_FALSE(r.safe_stop);
  EXPECT_EQ(r.ticks, 0);
  EXPECT_EQ(static_cast<int>(r.plan_ms.size()), config.reasoner.max_replans + 1);
  EXPECT_NE(r.end_reason.find("missed its deadline"), std::string::npos) << r.end_reason;
}

TEST(SafetyLoop, SameSeedSameFaultedEpisode) {
  Config config = base_config();
  config.faults.force_noise_n = 0.05;
  config.faults.kinematics_noise_mm = 0.5;
  config.faults.arm_fault = 0.02;  // ends the episode within ~50 ticks
  const EpisodeResult a = run_episode(config, seeded(5));
  const EpisodeResult b = run_episode(config, seeded(5));
  EXPECT_EQ(a.ticks, b.ticks);
  EXPECT_EQ(a.end_reason, b.end_reason);
  EXPECT_EQ(a.max_true_force_n, b.max_true_force_n);
}

TEST(SafetyLoop, MonitorSeesNoHazardInANominalEpisodeStart) {
  // A fault-free episode's first action (the reach) raises no hazard: the monitor does not stop
  // the loop on its own.
  Config config = base_config();
  Episode episode(config, seeded(1));
  const Plan plan = episode.plan("initial plan");
  ASSERT_FALSE(plan.actions.empty());
  EXPECT_FALSE(episode.step(plan.actions.front()).failure);
  EXPECT_GT(episode.safety_monitor().summary().ticks, 0);
  EXPECT_EQ(episode.safety_monitor().summary().hazard_ticks, 0);
  EXPECT_TRUE(episode.safe_stop_reason().empty());
}

/// psm1 as a remote arm whose readings turn non-finite from `corrupt_from` ticks on and stay so
/// (a robot that sends NaN): the rest is the in-process arm.
class NanReadingArm final : public robot::CrtkArm {
 public:
  explicit NanReadingArm(robot::CrtkArm& inner) : inner_(inner) {}
  const std::string& name() const override { return inner_.name(); }
  robot::OperatingState operating_state() const override { return inner_.operating_state(); }
  robot::CommandResult enable() override { return inner_.enable(); }
  robot::CommandResult disable() override { return inner_.disable(); }
  robot::CommandResult pause() override { return inner_.pause(); }
  robot::CommandResult resume() override { return inner_.resume(); }
  bool is_busy() const override { return inner_.is_busy(); }
  Eigen::Isometry3d measured_cp() const override {
    Eigen::Isometry3d pose = inner_.measured_cp();
    if (corrupt) pose.translation().x() = std::nan("");
    return pose;
  }
  Eigen::Isometry3d setpoint_cp() const override { return inner_.setpoint_cp(); }
  robot::JointState measured_js() const override { return inner_.measured_js(); }
  robot::JointState setpoint_js() const override { return inner_.setpoint_js(); }
  robot::CommandResult servo_cp(const Eigen::Isometry3d& pose) override { return inner_.servo_cp(pose); }
  robot::CommandResult move_cp(const Eigen::Isometry3d& pose) override { return inner_.move_cp(pose); }
  robot::CommandResult servo_jp(const std::vector<double>& q) override { return inner_.servo_jp(q); }
  robot::CommandResult move_jp(const std::vector<double>& q) override { return inner_.move_jp(q); }
  robot::CommandResult hold() override { return inner_.hold(); }
  robot::CrtkJaw& jaw() override { return inner_.jaw(); }
  const robot::CrtkJaw& jaw() const override { return inner_.jaw(); }
  bool corrupt = false;

 private:
  robot::CrtkArm& inner_;
};

class NanReadingPair final : public robot::ArmPair {
 public:
  NanReadingPair(const Config& config, int corrupt_from)
      : inner_(config.robot, config.tissue.size_mm),
        psm1_(inner_.arm(Arm::psm1)),
        corrupt_from_(corrupt_from) {}
  robot::CrtkArm& arm(Arm a) override { return a == Arm::psm1 ? psm1_ : inner_.arm(a); }
  const robot::CrtkArm& arm(Arm a) const override {
    return a == Arm::psm1 ? static_cast<const robot::CrtkArm&>(psm1_) : inner_.arm(a);
  }
  const robot::ArmModel& model(Arm a) const override { return inner_.model(a); }
  void advance(double tick_s) override {
    inner_.advance(tick_s);
    if (++ticks_ >= corrupt_from_) psm1_.corrupt = true;
  }
  void fault(Arm a, const std::string& reason) override { inner_.fault(a, reason); }
  const std::string& fault_reason(Arm a) const override { return inner_.fault_reason(a); }
  std::optional<std::string> check_reach(Arm a, const Vec3& tip_mm) const override {
    return inner_.check_reach(a, tip_mm);
  }

 private:
  robot::SimulatedArmPair inner_;
  NanReadingArm psm1_;
  int corrupt_from_;
  int ticks_ = 0;
};

TEST(SafetyLoop, ArmReadingThatStaysNonFiniteIsASafeStopAndTheEpisodeStillEnds) {
  // The stop's end reads the ROI's visibility from the tissue alone: the robot state it would
  // otherwise sense holds the NaN.
  Config config = base_config();
  Counts counts;
  EpisodeOptions options = seeded(3, &counts);
  options.make_arms = [](const Config& c) { return std::make_unique<NanReadingPair>(c, 40); };
  Episode episode(config, options);
  const EpisodeResult r = episode.run();
  EXPECT_TRUE(r.safe_stop) << r.end_reason;
  EXPECT_EQ(r.safety_hazard, "non_finite") << r.end_reason;
  EXPECT_EQ(r.safety_violations, 0);
  EXPECT_TRUE(std::isfinite(r.visibility));
  EXPECT_EQ(counts.ends, 1);
  EXPECT_GE(r.ticks, 40);
}

}  // namespace
}  // namespace fras::framework
