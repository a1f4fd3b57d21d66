// The safety monitor and fault injection inside the loop: each injected fault class that must
// end in a safe stop does, with the arms in CRTK FAULT and the record complete; shadow mode
// counts the violations the monitor would have prevented. Faults that strike at the first tick
// keep these episodes short (a settle, one plan, one tick).

#include "framework/episode.hpp"
#include "framework/record.hpp"
#include "framework/trace.hpp"
#include "test_temp.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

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

}  // namespace
}  // namespace fras::framework
