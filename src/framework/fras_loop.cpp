// The FRAS loop (the paper's Fig. 2), one episode:
//
//   sense()    situation awareness: FE state + robot kinematics → context fluents (Alg. 1–2)
//   plan()     task reasoner: context → plan, with its explanation (ASP, clingo)
//   execute()  motion control → simulated PSMs → FE simulation, tick by tick, with the
//              force check of Alg. 1 during pulls (and, for safety, lateral moves)
//
// The reasoner is called for the initial plan and again whenever an action fails (force limit,
// a grasp that captured nothing, a refused target) or its expected effect does not hold after
// it completes. Recovery decisions (lateral move, re-grasp) are rules in asp/, not branches
// here: this loop only reports what happened through the context.

#include "framework/fras_loop.hpp"

#include "awareness/situation_awareness.hpp"
#include "core/errors.hpp"
#include "framework/world.hpp"
#include "motion/primitive.hpp"
#include "reasoner/reasoner.hpp"
#include "sim/vtk_series.hpp"

#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <optional>
#include <set>

namespace fras::framework {
namespace {

/// How a re-plan recovers, read off the new plan (Scenarios B and C of §IV-A).
ReplanKind classify(const Plan& plan) {
  if (!plan.actions.empty() && plan.actions.front().kind == ActionKind::move) return ReplanKind::lateral;
  bool released = false;
  for (const Action& a : plan.actions) {
    released = released || a.kind == ActionKind::release;
    if (released && a.kind == ActionKind::grasp) return ReplanKind::regrasp;
  }
  return ReplanKind::other;
}

class Episode {
 public:
  Episode(const Config& config, const EpisodeOptions& options)
      : config_(config),
        options_(options),
        environment_(make_environment(config, options.seed)),
        world_(config, environment_),
        awareness_(config.awareness, config.force, world_.observe(), world_.arm_base_y_mm(),
                   world_.reach_check()),
        reasoner_(config.reasoner) {
    result_.seed = options.seed;
    result_.scenario = options.scenario;
    if (!options.vtk_dir.empty()) vtk_ = std::make_unique<sim::VtkSeriesWriter>(options.vtk_dir);
    if (options.observer) observer_ = options.observer;
  }

  EpisodeResult run() {
    const auto start = std::chrono::steady_clock::now();
    observer_->on_start(config_, options_.scenario, environment_, world_.tissue().mesh().node_count(),
                        world_.tissue().mesh().tet_count());
    try {
      loop();
    } catch (const SimulationError& e) {
      end_reason_ = fmt::format("safe stop: {}", e.what());
    }
    const Context final_context = sense();
    result_.visibility = final_context.visibility;
    result_.visible = final_context.visibility >= config_.awareness.visibility_threshold;
    result_.end_reason = end_reason_;
    result_.ticks = ticks_;
    result_.episode_s = t_s_;
    result_.sim_ms_per_tick = solved_ticks_ > 0 ? sim_ms_ / solved_ticks_ : 0.0;
    result_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    observer_->on_end(result_);
    return result_;
  }

 private:
  /// Sense → plan → act until the reasoner finds the goal reached or gives up.
  void loop() {
    std::string trigger = "initial plan";
    for (int replans = 0;; ++replans) {
      const Plan plan = this->plan(sense(), trigger);
      if (plan.status == PlanStatus::goal_reached) return finish("ROI exposed");
      if (plan.status == PlanStatus::no_plan) return finish("no plan: " + plan.reason);
      if (replans > 0) result_.replans.push_back({classify(plan), t_s_, trigger});
      if (replans > config_.reasoner.max_replans) {
        return finish(fmt::format("re-plan limit ({}) reached", config_.reasoner.max_replans));
      }
      std::optional<std::string> failure;
      for (const Action& action : plan.actions) {
        if ((failure = execute(action))) break;
      }
      trigger = failure.value_or("plan completed");
      if (t_s_ > options_.max_episode_s) return finish("safe stop: episode time limit reached");
    }
  }

  /// Situation awareness (Alg. 2) plus what only the loop remembers: arms that may not pull
  /// higher (max_height), blocks whose grasp failed, and Scenario C's first-grasp flag.
  Context sense() const {
    Context context = awareness_.compute_fluents(world_.observe(), world_.robot_state());
    for (Arm arm : kArms) {
      context.arms[arm_index(arm)].max_height = max_height_[arm_index(arm)];
      context.arms[arm_index(arm)].moved = moved_[arm_index(arm)];
    }
    for (const BlockId& block : failed_blocks_) context.block(block).failed = true;
    context.ignore_aps = config_.reasoner.ignore_aps_first_grasp && !grasped_once_;
    return context;
  }

  Plan plan(const Context& context, const std::string& trigger) {
    Plan plan = reasoner_.plan(context);
    result_.plan_ms.push_back(plan.total_ms);
    std::string words;
    for (const std::string& line : awareness_.describe(context, world_.observe())) words += line + '\n';
    observer_->on_plan(t_s_, trigger, context, words, plan);
    ++plans_;
    return plan;
  }

  /// Motion control runs the action's primitive tick by tick on the simulated PSM and tissue.
  /// @returns why a re-plan is needed, or nothing when the action had its expected effect.
  std::optional<std::string> execute(const Action& action) {
    const Context before = sense();
    const RobotState robot = world_.robot_state();
    const int arm = arm_index(action.arm);
    const Vec3 target = awareness_.compute_target(action, before, robot);
    auto primitive = motion::make_primitive(action, robot.tip_mm[static_cast<std::size_t>(arm)], target,
                                            robot.jaw_deg[static_cast<std::size_t>(arm)], config_.motion,
                                            world_.tissue_top_z_mm());
    const double start_z = robot.tip_mm[static_cast<std::size_t>(arm)].z();
    observer_->on_action_start(t_s_, action, primitive->final_tip_mm());
    if (action.kind == ActionKind::release) {
      // The tissue slips out as the jaws open; the block is not chosen again (Scenario C).
      if (before.arms[static_cast<std::size_t>(arm)].in_hand)
        failed_blocks_.insert(*before.arms[static_cast<std::size_t>(arm)].in_hand);
      else if (action.block)
        failed_blocks_.insert(*action.block);
      world_.release(action.arm);
      max_height_[arm] = false;
      moved_[arm] = false;
    }
    std::optional<std::string> failure;
    std::string outcome = "done";
    double move_start_force_n = -1.0;
    while (!primitive->done()) {
      const motion::Setpoint setpoint = primitive->tick(config_.motion.tick_s);
      if (auto refused = world_.tick(action.arm, setpoint.tip_mm, setpoint.jaw_deg)) {
        primitive->interrupt();
        failure = fmt::format("{} refused by {}: {}", action_atom(action), arm_name(action.arm), *refused);
        break;
      }
      const TissueObservation observation = world_.observe();
      const double force = awareness_.measured_force_n(observation, action.arm);
      result_.max_tool_force_n = std::max(result_.max_tool_force_n, force);
      const double lift = world_.psm(action.arm).tip_mm().z() - start_z;
      if (action.kind == ActionKind::pull) result_.force_curve.push_back({lift, force});
      const double visibility = report_tick(action, *primitive, observation, lift);
      // The paper pulls on to h (unless the force limit stops it), which exposes the ROI widely;
      // with motion.stop_at_exposure the pull or move ends as soon as it has its expected effect.
      if (config_.motion.stop_at_exposure &&
          (action.kind == ActionKind::pull || action.kind == ActionKind::move) &&
          visibility > config_.awareness.visibility_threshold) {
        primitive->interrupt();
        outcome = fmt::format("done: ROI exposed ({:.0f}% > δ) at {:.1f} mm of lift, stopped there",
                              100 * visibility, lift);
        break;
      }
      // Alg. 1 line 8: check_failure during pull. fras also guards the lateral move, which drags the
      // lifted tissue and can load the attachment points more than the pull did. The move starts at
      // the limit (that is why it was planned), so it is stopped only when it loads the tissue
      // further: 10% of ε above the larger of ε and the force at its start.
      if (action.kind == ActionKind::move && move_start_force_n < 0) move_start_force_n = force;
      const bool overloaded = action.kind == ActionKind::pull
                                  ? awareness_.check_failure(observation, action.arm)
                                  : action.kind == ActionKind::move && config_.force.limit_n > 0 &&
                                        force >= std::max(config_.force.limit_n, move_start_force_n) +
                                                     0.1 * config_.force.limit_n;
      if (overloaded) {
        primitive->interrupt();
        max_height_[arm] = true;
        failure =
            action.kind == ActionKind::pull
                ? fmt::format("force limit: {:.3f} N ≥ ε = {:g} N at {:.1f} mm of lift", force,
                              config_.force.limit_n, lift)
                : fmt::format(
                      "force limit during the lateral move: {:.3f} N, 10% of ε above its start at {:.3f} N",
                      force, std::max(config_.force.limit_n, move_start_force_n));
      }
    }
    if (action.kind == ActionKind::move) moved_[arm] = true;
    if (!failure && action.kind == ActionKind::grasp) {
      grasped_once_ = true;
      if (world_.grasp(action.arm) == 0) {
        failure = "grasp captured no tissue";
        if (action.block) failed_blocks_.insert(*action.block);
      }
    }
    const Context after = sense();
    if (!failure) failure = missing_effect(action, after);
    observer_->on_action_end(t_s_, action, failure.value_or(outcome));
    return failure;
  }

  /// The causal laws of asp/ the plan relied on, checked on the real outcome.
  std::optional<std::string> missing_effect(const Action& action, const Context& after) {
    const ArmFacts& arm = after.arms[static_cast<std::size_t>(arm_index(action.arm))];
    switch (action.kind) {
      case ActionKind::reach:
        if (arm.at != action.block)
          return fmt::format("expected effect at({},{}) does not hold", arm_name(action.arm),
                             block_term(*action.block));
        break;
      case ActionKind::grasp:
        if (!arm.in_hand)
          return fmt::format("expected effect in_hand({},{}) does not hold", arm_name(action.arm),
                             block_term(*action.block));
        break;
      case ActionKind::release:
        if (arm.closed_gripper) return "expected effect: gripper open, but it is closed";
        break;
      case ActionKind::pull:
      case ActionKind::move:
        if (!after.visible_roi) {
          max_height_[arm_index(action.arm)] = true;  // pulled to h (or moved) and still hidden
          return fmt::format("{} completed but the ROI is not visible ({:.0f}% ≤ δ)", to_string(action.kind),
                             100 * after.visibility);
        }
        break;
    }
    return std::nullopt;
  }

  /// Records one tick for the observers. @returns the ROI visibility (Alg. 2 lines 4–6).
  double report_tick(const Action& action, const motion::Primitive& primitive,
                     const TissueObservation& observation, double lift_mm) {
    ++ticks_;
    t_s_ += config_.motion.tick_s;
    const sim::TickResult& tick = world_.last_tick();
    if (tick.solved) {
      ++solved_ticks_;
      sim_ms_ += tick.wall_ms;
      if (vtk_) vtk_->write(world_.tissue(), t_s_);
    }
    TickRecord record;
    record.tick = ticks_;
    record.t_s = t_s_;
    const RobotState robot = world_.robot_state();
    record.tip_mm = robot.tip_mm;
    record.jaw_deg = robot.jaw_deg;
    record.tool_force_n = observation.tool_force_n;
    record.max_node_force_n = observation.max_node_force_n;
    const auto [visible, close] = awareness_.visible_count(observation);
    record.visibility = close > 0 ? static_cast<double>(visible) / static_cast<double>(close) : 0.0;
    record.action = action_atom(action);
    record.action_progress = primitive.progress();
    record.lift_mm = lift_mm;
    record.newton_iterations = tick.newton_iterations;
    record.sim_ms = tick.wall_ms;
    record.context_id = plans_ - 1;
    observer_->on_tick(record);
    return record.visibility;
  }

  void finish(const std::string& reason) { end_reason_ = reason; }

  Config config_;
  EpisodeOptions options_;
  Environment environment_;
  World world_;
  awareness::SituationAwareness awareness_;
  reasoner::Reasoner reasoner_;
  std::unique_ptr<sim::VtkSeriesWriter> vtk_;
  EpisodeObserver silent_;
  EpisodeObserver* observer_ = &silent_;
  EpisodeResult result_;
  std::string end_reason_;
  std::array<bool, 2> max_height_{false, false};
  std::array<bool, 2> moved_{false, false};
  std::set<BlockId> failed_blocks_;
  bool grasped_once_ = false;
  int ticks_ = 0, solved_ticks_ = 0, plans_ = 0;
  double t_s_ = 0.0, sim_ms_ = 0.0;
};

}  // namespace

EpisodeResult run_episode(const Config& config, const EpisodeOptions& options) {
  Episode episode(scenario_config(config, options.scenario), options);
  return episode.run();
}

}  // namespace fras::framework
