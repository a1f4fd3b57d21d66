#pragma once
/// The FRAS loop of the paper's Fig. 2 as one episode: situation awareness → task reasoner →
/// motion control → simulated PSMs → FE tissue simulation → situation awareness.

#include "awareness/situation_awareness.hpp"
#include "core/config.hpp"
#include "framework/episode_result.hpp"
#include "framework/safety_bridge.hpp"
#include "framework/scenario.hpp"
#include "framework/step.hpp"
#include "framework/trace.hpp"
#include "framework/world.hpp"
#include "prediction/lookahead.hpp"
#include "reasoner/reasoner.hpp"
#include "safety/fault_injector.hpp"
#include "safety/monitor.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace fras::sim {
class VtkSeriesWriter;
}
namespace fras::motion {
class Primitive;
}

namespace fras::framework {

enum class PlanVerdict { approve, reject };

/// The supervisor's hold on the loop (Fig. 2's expert supervisor: the console, a test, a script).
/// The default never interferes.
class EpisodeControl {
 public:
  virtual ~EpisodeControl() = default;
  /// Called before every control tick; may block (pause, pacing).
  /// @returns false to abort the episode now: motion stops, the episode ends "aborted by the
  ///          supervisor", observers get on_end as usual.
  virtual bool before_tick(int /*tick*/, double /*t_s*/) { return true; }
  /// Called with each new plan before it runs. reject: the plan's grasp block is marked failed and
  /// the reasoner re-plans (a re-plan whose trigger says the supervisor vetoed the plan).
  virtual PlanVerdict review_plan(const Context& /*context*/, const Plan& /*plan*/) {
    return PlanVerdict::approve;
  }
  /// Polled, without blocking, by work that runs between two ticks and takes long (the predictive
  /// strategy's look-ahead, from its threads): true stops that work and the episode ends "aborted by
  /// the supervisor", as before_tick's false would at the next tick.
  virtual bool stop_requested() { return false; }
};

struct EpisodeOptions {
  ScenarioKind scenario = ScenarioKind::standard;
  std::uint64_t seed = 1;
  std::string vtk_dir;                  ///< "" = no VTU/PVD output
  EpisodeObserver* observer = nullptr;  ///< trace, recorder; may be null
  EpisodeControl* control = nullptr;    ///< supervisor; may be null
  double max_episode_s = 600.0;         ///< simulated-time safety stop
  /// The arms (e.g. ros::connect_arms: arms behind ROS); null = fras's simulated PSMs in process.
  std::function<std::unique_ptr<robot::ArmPair>(const Config&)> make_arms;
};

/// One episode as an object. run() is the Fig. 2 loop; sense(), plan() and step() are its
/// steps, public so that a caller (the Python environment, a test) can drive the loop itself.
/// The result is a function of (config, scenario, seed) and the actions executed.
class Episode {
 public:
  /// Builds the environment of `options.seed`, the world, awareness and the reasoner for
  /// scenario_config(config, options.scenario).
  /// @throws InputError for a bad config, mesh or environment.
  Episode(const Config& config, const EpisodeOptions& options);
  ~Episode();
  Episode(const Episode&) = delete;
  Episode& operator=(const Episode&) = delete;

  /// Sense → plan → act until the reasoner finds the goal reached or gives up, then finish().
  EpisodeResult run();

  /// Situation awareness (Alg. 1–2) on the current state, with the remembered fluents.
  Context sense() const;
  /// The task reasoner on the current context; reported to the observers with `trigger`.
  Plan plan(const std::string& trigger);
  /// One action: motion control runs the action's primitive tick by tick on the PSMs and the
  /// tissue, with the failure check of Alg. 1, then checks the action's expected effect. Returns
  /// what a caller that chooses the actions needs: the failure (why a re-plan is needed: force
  /// limit, refused target, missing expected effect, abort; none when the action had its expected
  /// effect), the outcome, the force the action caused, and the episode's end when the step ended
  /// it (a safe stop, an abort, the time limit). The loop (run()), the console (through run()) and
  /// the Python environment run this one step.
  /// A simulation error inside the step ends the episode with a safe stop (StepOutcome::end).
  StepOutcome step(const Action& action);
  /// The actions the knowledge base allows now (Reasoner::executable_actions on sense()).
  std::vector<Action> executable_actions();
  /// Ends the episode: final visibility, timings, observers' on_end. Call once.
  EpisodeResult finish(const std::string& end_reason);

  /// The look-ahead's prediction for grasping `block` and pulling it along `trajectory` from rest
  /// (prediction/candidate.hpp), on the predictive strategy's look-ahead mesh and tick (those of
  /// reasoner.lookahead_*, the episode's own where unset), with the arm situation awareness
  /// assigns the block. For comparing a policy with the predictive strategy and the oracle.
  /// @throws InputError for a block outside the grid or one no arm can reach.
  prediction::Outcome predict(BlockId block, PullTrajectory trajectory);

  bool aborted() const { return aborted_; }
  /// Why the safety monitor stopped the episode ("" while it has not).
  const std::string& safe_stop_reason() const { return safe_stop_; }
  const safety::SafetyMonitor& safety_monitor() const { return *safety_monitor_; }
  int ticks() const { return ticks_; }
  double t_s() const { return t_s_; }
  const Config& config() const { return config_; }
  const Environment& environment() const { return environment_; }
  const World& world() const { return world_; }
  const awareness::SituationAwareness& awareness() const { return awareness_; }

 private:
  std::optional<std::string> missing_effect(const Action& action, const Context& after);
  /// step() without its guard: a SimulationError propagates.
  StepOutcome run_action(const Action& action);
  /// The predictive strategy: the look-ahead's predictions of the k best grasp points join the
  /// context (framework/predictive.hpp), when the decision commits a new grasp.
  void add_predictions(Context& context);
  void make_lookahead();
  /// After a pull the look-ahead predicted: what it predicted against what happened.
  void check_prediction(const Action& pull, const Context& after);
  /// The world's observation and robot state as the loop sees them: the fault injector's readings.
  TissueObservation observed() const;
  RobotState observed_robot() const;
  /// After each world tick (or its failure): grasp slip, the readings of the tick, the safety
  /// monitor on the ground truth. @returns the safe-stop reason when the monitor stops the episode.
  std::optional<std::string> after_tick(double t_end_s, const std::string& solver_error);
  /// The safe stop: motion halts (the caller breaks out of the tick loop), both arms hold their
  /// pose in the CRTK operating state FAULT with the reason.
  void safe_stop(const std::string& reason);
  /// One tick the loop has read: the clock advanced (advance_clock), the measured force kept (the
  /// episode's and the action's max force, the pull's force curve) and the tick reported to the
  /// observers (the record line, the VTU frame). @returns the tick's visibility.
  double report_tick(const Action& action, double progress, const TissueObservation& observation,
                     double lift_mm);
  /// The episode's clock alone: one control tick more, for a tick whose readings cannot be
  /// reported (a non-finite reading that starts a safe stop).
  void advance_clock();
  /// Whether every reading the loop could act on is a number (a record line holds no NaN).
  static bool readings_finite(const TissueObservation& observation, double lift_mm);
  /// How one tick of an action's motion ended: on (not stopped), or stopped with the primitive
  /// interrupted and the action's failure, or without one and the outcome of an early end.
  struct ActionTick {
    bool stopped = false;
    std::optional<std::string> failure;
    std::optional<std::string> outcome;
    static ActionTick stop(std::string why) { return {true, std::move(why), std::nullopt}; }
    static ActionTick done_early(std::string outcome) { return {true, std::nullopt, std::move(outcome)}; }
  };
  /// One tick of step(): the supervisor's and the episode's limits, the injected faults, the
  /// world's tick, the monitor, the readings, and the checks that end the motion early.
  ActionTick action_tick(const Action& action, motion::Primitive& primitive, double start_z);

  Config config_;
  EpisodeOptions options_;
  Environment environment_;
  World world_;
  awareness::SituationAwareness awareness_;
  reasoner::Reasoner reasoner_;
  std::unique_ptr<sim::VtkSeriesWriter> vtk_;
  EpisodeObserver silent_;
  EpisodeObserver* observer_ = &silent_;
  EpisodeControl no_control_;
  EpisodeControl* control_ = &no_control_;
  safety::FaultInjector faults_;
  std::unique_ptr<safety::SafetyMonitor> safety_monitor_;
  TruthBuffers truth_;
  std::string safe_stop_;
  bool deadline_missed_ = false;  ///< the last plan() call missed its deadline (injected)
  std::optional<Arm> slipped_;    ///< the arm whose grasp slipped on this tick (injected)
  double safety_ms_ = 0.0;        ///< wall time of the monitor and its ground-truth read-out
  int safety_ticks_ = 0;
  EpisodeResult result_;
  Context last_context_;                              ///< the context of the last plan() call
  std::unique_ptr<prediction::Lookahead> lookahead_;  ///< reasoner.strategy: predictive
  double action_force_max_n_ = 0.0;                   ///< largest measured force of the running action
  std::chrono::steady_clock::time_point start_;
  bool aborted_ = false;
  int ticks_ = 0, solved_ticks_ = 0, plans_ = 0;
  double t_s_ = 0.0, sim_ms_ = 0.0;
};

/// Runs one episode of `options.scenario` on the environment of `options.seed`.
/// @throws InputError for a bad config, mesh or environment; a simulation failure inside the
///         episode ends it with a "safe stop" reason instead.
EpisodeResult run_episode(const Config& config, const EpisodeOptions& options);

}  // namespace fras::framework
