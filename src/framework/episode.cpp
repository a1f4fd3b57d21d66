// The FRAS loop (the paper's Fig. 2), one episode:
//
//   sense()    situation awareness: FE state + robot kinematics → context fluents (Alg. 1–2),
//              with what the context must remember (max_height, moved, failed blocks)
//   plan()     task reasoner: context → plan, with its explanation (ASP, clingo); the supervisor
//              may approve or veto it
//   step()     motion control → simulated PSMs → FE simulation, tick by tick, with the failure
//              check of Alg. 1 (the force limit during pulls and, for safety, lateral moves)
//
// The reasoner is called for the initial plan and again whenever an action fails (force limit,
// a grasp that captured nothing, a refused target) or its expected effect does not hold after
// it completes. Recovery decisions (lateral move, re-grasp) are rules in asp/, not branches
// here: this loop only reports what happened through the context.

#include "framework/episode.hpp"

#include "core/errors.hpp"
#include "framework/predictive.hpp"
#include "motion/primitive.hpp"
#include "sim/vtk_series.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <tuple>

namespace fras::framework {
namespace {

/// The block a plan grasps first (or reaches, when it grasps none).
std::optional<BlockId> chosen_block(const Plan& plan) {
  for (ActionKind kind : {ActionKind::grasp, ActionKind::reach}) {
    for (const Action& a : plan.actions) {
      if (a.kind == kind && a.block) return a.block;
    }
  }
  return std::nullopt;
}

}  // namespace

Episode::Episode(const Config& config, const EpisodeOptions& options)
    : config_(scenario_config(config, options.scenario)),
      options_(options),
      environment_(make_environment(config_, options.seed)),
      world_(config_, environment_, options.make_arms ? options.make_arms(config_) : nullptr),
      awareness_(config_.awareness, config_.force, world_.observe(), world_.arm_base_y_mm(),
                 world_.reach_check()),
      reasoner_(config_.reasoner),
      faults_(config_.faults, options.seed),
      safety_monitor_(std::make_unique<safety::SafetyMonitor>(monitor_setup(config_, world_, environment_))),
      start_(std::chrono::steady_clock::now()) {
  result_.seed = options.seed;
  result_.scenario = options.scenario;
  awareness_.set_ignore_aps_until_first_grasp(config_.reasoner.ignore_aps_first_grasp);
  if (!options.vtk_dir.empty()) vtk_ = std::make_unique<sim::VtkSeriesWriter>(options.vtk_dir);
  if (options.observer) observer_ = options.observer;
  if (options.control) control_ = options.control;
  if (config_.reasoner.strategy == Strategy::predictive) make_lookahead();
  observer_->on_start(config_, options_.scenario, environment_, world_.tissue().mesh().node_count(),
                      world_.tissue().mesh().tet_count());
}

Episode::~Episode() = default;

EpisodeResult Episode::run() {
  std::string end_reason;
  try {
    std::string trigger = "initial plan";
    if (!control_->before_tick(ticks_, t_s_)) return finish(aborted_end().reason);
    for (int replans = 0;; ++replans) {
      const Plan plan = this->plan(trigger);
      if (aborted_) return finish(aborted_end().reason);  // stopped during the look-ahead
      if (plan.status == PlanStatus::goal_reached) return finish(roi_exposed().reason);
      if (plan.status == PlanStatus::no_plan && deadline_missed_ && replans < config_.reasoner.max_replans) {
        trigger = "the reasoner missed its deadline";  // the arms hold meanwhile: ask again
        continue;
      }
      if (plan.status == PlanStatus::no_plan) return finish(no_plan(plan.reason).reason);
      if (replans > 0) result_.replans.push_back({plan.replan_kind, t_s_, trigger});
      if (replans > config_.reasoner.max_replans) {
        return finish(replan_limit(config_.reasoner.max_replans).reason);
      }
      if (control_->review_plan(last_context_, plan) == PlanVerdict::reject) {
        const std::optional<BlockId> vetoed = chosen_block(plan);
        if (vetoed) awareness_.note_failed(*vetoed);
        trigger =
            vetoed ? fmt::format("the supervisor vetoed the plan (grasp at block {})", block_label(*vetoed))
                   : std::string("the supervisor vetoed the plan");
        continue;
      }
      StepOutcome outcome;
      for (const Action& action : plan.actions) {
        outcome = step(action);
        if (outcome.failure || outcome.end) break;
      }
      if (outcome.end) return finish(outcome.end->reason);
      trigger = outcome.failure.value_or("plan completed");
    }
  } catch (const SimulationError& e) {
    end_reason = safe_stop_end(e.what()).reason;
  }
  return finish(end_reason);
}

Context Episode::sense() const {
  return awareness_.compute_fluents(observed(), observed_robot());
}

TissueObservation Episode::observed() const {
  TissueObservation observation = world_.observe();
  if (faults_.active() && faults_.sampled()) {
    observation.tool_force_n = faults_.force().tool_force_n;
    observation.max_node_force_n = faults_.force().max_node_force_n;
  }
  return observation;
}

RobotState Episode::observed_robot() const {
  RobotState robot = world_.robot_state();
  if (faults_.active() && faults_.sampled()) robot.tip_mm = faults_.kinematics().tip_mm;
  return robot;
}

void Episode::make_lookahead() {
  std::vector<sim::AttachmentDisc> discs;
  for (const AttachmentPatch& p : environment_.attachments) discs.push_back({p.centre_mm, p.radius_mm});
  lookahead_ = std::make_unique<prediction::Lookahead>(
      prediction::make_lookahead_world(config_, std::move(discs), environment_.roi_mm, false));
}

prediction::Outcome Episode::predict(BlockId block, PullTrajectory trajectory) {
  const Context context = sense();
  if (block.i < 1 || block.j < 1 || block.i > context.grid || block.j > context.grid)
    throw InputError(fmt::format("predict: block {} outside the {} × {} grid", block_label(block),
                                 context.grid, context.grid));
  const BlockFacts& facts = context.block(block);
  if (!facts.reachable_by)
    throw InputError(
        fmt::format("predict: no arm reaches block {}: {}", block_label(block), facts.unreachable_reason));
  if (!lookahead_) make_lookahead();
  return prediction::simulate_candidate(lookahead_->world(), {*facts.reachable_by, block, trajectory}, false);
}

void Episode::add_predictions(Context& context) {
  const auto start = std::chrono::steady_clock::now();
  const int k = config_.reasoner.lookahead_k;
  context.visibility_threshold_pct =
      static_cast<int>(std::lround(100.0 * config_.awareness.visibility_threshold));
  context.prefer_most_visible = config_.reasoner.prediction_choice == PredictionChoice::most_visible;
  std::vector<BlockId> ranked;
  // The objective's k best; with reasoner.lookahead_widen, k more while none of those predicted so
  // far is predicted to expose the ROI and the objective has more to give.
  for (bool widen = true; widen;) {
    const std::vector<BlockId> next = ranked_grasp_points(reasoner_, context, k, ranked);
    ranked.insert(ranked.end(), next.begin(), next.end());
    const prediction::LookaheadResult looked = lookahead_->predict(
        context, ranked, 0, [this] { return control_->stop_requested(); },
        [this](int done, int total) { observer_->on_lookahead(t_s_, done, total); });
    if (looked.cancelled) {
      aborted_ = true;
      return;
    }
    context.predictions.clear();
    for (const prediction::Outcome& o : looked.outcomes)
      context.predictions.push_back(prediction::to_prediction(o, config_.force.limit_n));
    widen = config_.reasoner.lookahead_widen && static_cast<int>(next.size()) == k &&
            std::none_of(context.predictions.begin(), context.predictions.end(),
                         [&context](const Prediction& p) { return context.predicted_to_expose(p); });
  }
  result_.lookahead_ms.push_back(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
}

void Episode::check_prediction(const Action& pull, const Context& after) {
  for (const Prediction& p : last_context_.predictions) {
    if (p.block != *pull.block || p.trajectory != pull.trajectory) continue;
    result_.prediction_checks.push_back(
        {p.visible_pct / 100.0, after.visibility, p.force_centi_n / 100.0, action_force_max_n_});
    return;
  }
}

Plan Episode::plan(const std::string& trigger) {
  last_context_ = sense();
  if (config_.reasoner.strategy == Strategy::predictive && needs_lookahead(last_context_)) {
    add_predictions(last_context_);
    if (aborted_) {
      Plan stopped;
      stopped.reason = "the supervisor stopped the look-ahead";
      return stopped;
    }
  }
  deadline_missed_ = faults_.deadline_missed();
  Plan plan;
  if (deadline_missed_) {
    plan.reason = fmt::format("the reasoner missed its deadline of {:g} ms (injected fault)",
                              config_.reasoner.deadline_ms);
    plan.total_ms = config_.reasoner.deadline_ms;
  } else {
    plan = reasoner_.plan(last_context_);
  }
  result_.plan_ms.push_back(plan.total_ms);
  std::string words;
  for (const std::string& line : awareness_.describe(last_context_, observed())) words += line + '\n';
  if (!last_context_.predictions.empty())
    words += describe_predictions(last_context_, result_.lookahead_ms.back()) + '\n';
  observer_->on_plan(t_s_, trigger, last_context_, words, plan);
  ++plans_;
  return plan;
}

std::vector<Action> Episode::executable_actions() {
  return reasoner_.executable_actions(sense());
}

StepOutcome Episode::step(const Action& action) {
  try {
    return run_action(action);
  } catch (const SimulationError& e) {
    // As run() ends on one: the action's motion stopped, the episode ends in a safe stop.
    StepOutcome outcome;
    outcome.end = safe_stop_end(e.what());
    outcome.failure = outcome.end->reason;
    outcome.outcome = outcome.end->reason;
    return outcome;
  }
}

StepOutcome Episode::run_action(const Action& action) {
  const Context before = sense();
  const RobotState robot = observed_robot();
  const auto arm = static_cast<std::size_t>(arm_index(action.arm));
  Vec3 target = awareness_.compute_target(action, before, robot);
  if (action.kind == ActionKind::pull && action.trajectory != PullTrajectory::vertical) {
    const std::optional<BlockId> roi = roi_block(before);
    target = motion::pull_reference_mm(action.trajectory, robot.tip_mm[arm], observed().attachment_points_mm,
                                       roi ? before.block(*roi).point_mm : environment_.roi_mm);
  }
  const int ticks_before = ticks_;
  const double start_force_n = awareness_.measured_force_n(observed(), action.arm);
  action_force_max_n_ = 0.0;
  auto primitive = motion::make_primitive(action, robot.tip_mm[arm], target, robot.jaw_deg[arm],
                                          config_.motion, world_.tissue_top_z_mm());
  const double start_z = robot.tip_mm[arm].z();
  observer_->on_action_start(t_s_, action, primitive->final_tip_mm());
  awareness_.note_action_start();
  if (action.kind == ActionKind::release) {
    awareness_.note_release(action.arm, action.block);
    world_.release(action.arm);
  }
  std::optional<std::string> failure;
  std::string outcome = "done";
  while (!primitive->done()) {
    ActionTick tick = action_tick(action, *primitive, start_z);
    if (!tick.stopped) continue;
    failure = std::move(tick.failure);
    if (tick.outcome) outcome = std::move(*tick.outcome);
    break;
  }
  if (action.kind == ActionKind::move) awareness_.note_moved(action.arm);
  if (!failure && action.kind == ActionKind::grasp) {
    const bool captured = world_.grasp(action.arm) > 0;
    awareness_.note_grasp(action.arm, *action.block, captured);  // a grasp names its block (core/plan.hpp)
    if (!captured) failure = "grasp captured no tissue";
  }
  if (action.kind == ActionKind::pull && action.block && !last_context_.predictions.empty())
    check_prediction(action, sense());
  if (!failure) failure = missing_effect(action, sense());
  observer_->on_action_end(t_s_, action, failure.value_or(outcome));
  StepOutcome result;
  result.outcome = failure.value_or(outcome);
  result.failure = std::move(failure);
  result.ticks = ticks_ - ticks_before;
  result.max_force_n = action_force_max_n_;
  const double limit_n = config_.force.limit_n;
  result.caused_force_limit =
      limit_n > 0.0 && action_force_max_n_ >= limit_n && action_force_max_n_ > start_force_n;
  if (!safe_stop_.empty()) {
    result.end = safe_stop_end(safe_stop_);
  } else if (aborted_) {
    result.end = aborted_end();
  } else if (t_s_ > options_.max_episode_s) {
    result.end = time_limit(options_.max_episode_s);
  }
  return result;
}

Episode::ActionTick Episode::action_tick(const Action& action, motion::Primitive& primitive, double start_z) {
  const auto arm = static_cast<std::size_t>(arm_index(action.arm));
  if (!control_->before_tick(ticks_, t_s_)) {
    aborted_ = true;
    primitive.interrupt();
    return ActionTick::stop(aborted_end().reason);
  }
  if (t_s_ > options_.max_episode_s) {
    primitive.interrupt();
    return ActionTick::stop("episode time limit reached");
  }
  const motion::Setpoint setpoint = primitive.tick(config_.motion.tick_s);
  // Injected faults of this tick, before the world steps (src/safety/fault_injector.hpp).
  if (const std::optional<Arm> faulty = faults_.arm_faults())
    world_.arms().fault(*faulty, fmt::format("injected arm fault at t = {:.2f} s", t_s_));
  if (faults_.fe_fails()) world_.fail_next_solve();
  std::optional<std::string> refused;
  std::string solver_error;
  try {
    refused = world_.tick(action.arm, setpoint.tip_mm, setpoint.jaw_deg);
  } catch (const SimulationError& e) {
    solver_error = e.what();
  }
  if (refused) {
    // Nothing moved; the monitor still looks (an arm in FAULT refuses every command).
    primitive.interrupt();
    if (const auto stop = after_tick(t_s_, "")) return ActionTick::stop("safe stop: " + *stop);
    return ActionTick::stop(
        fmt::format("{} refused by {}: {}", action_atom(action), arm_name(action.arm), *refused));
  }
  // A failed solve always starts a safe stop (SafetyMonitor::check), in shadow mode too.
  const std::optional<std::string> stop = after_tick(t_s_ + config_.motion.tick_s, solver_error);
  if (!solver_error.empty() && !stop) throw SimulationError(solver_error);  // not reached
  const TissueObservation observation = observed();
  const double lift = observed_robot().tip_mm[arm].z() - start_z;
  if (stop) {
    // The safe stop is acted on before situation awareness reads this tick's observation, which
    // may be what started it (a NaN reading, non_finite). A record line cannot hold a NaN
    // reading: such a tick only advances the clock, and the end reason names the reading.
    primitive.interrupt();
    if (readings_finite(observation, lift)) {
      report_tick(action, primitive.progress(), observation, lift);
    } else {
      advance_clock();
    }
    return ActionTick::stop("safe stop: " + *stop);
  }
  const double visibility = report_tick(action, primitive.progress(), observation, lift);
  if (slipped_) {
    primitive.interrupt();
    ActionTick end =
        ActionTick::stop(fmt::format("the tissue slipped out of {}'s jaws", arm_name(*slipped_)));
    slipped_.reset();
    return end;
  }
  // The paper pulls on to h (unless the force limit stops it), which exposes the ROI widely;
  // with motion.stop_at_exposure the pull or move ends as soon as it has its expected effect.
  if (config_.motion.stop_at_exposure &&
      (action.kind == ActionKind::pull || action.kind == ActionKind::move) &&
      visibility > config_.awareness.visibility_threshold) {
    primitive.interrupt();
    return ActionTick::done_early(fmt::format(
        "done: ROI exposed ({:.0f}% > δ) at {:.1f} mm of lift, stopped there", 100 * visibility, lift));
  }
  if (std::optional<std::string> failure = awareness_.action_failure(observation, action, lift)) {
    primitive.interrupt();
    return ActionTick::stop(std::move(*failure));
  }
  return {};
}

std::optional<std::string> Episode::after_tick(double t_end_s, const std::string& solver_error) {
  const bool solved = solver_error.empty();
  const sim::TickResult& tick = world_.last_tick();
  if (solved) {
    // Grasp slip (injected): the tissue slips out of the jaws once the true tool force passes
    // the pinch limit; the loop learns it from the grasp it no longer holds.
    for (Arm arm : kArms) {
      if (world_.tissue().grasping(arm) &&
          faults_.slips(tick.tool_force_n[static_cast<std::size_t>(arm_index(arm))])) {
        world_.release(arm);
        awareness_.note_release(arm, std::nullopt);
        slipped_ = arm;
      }
    }
  }
  const auto safety_start = std::chrono::steady_clock::now();
  const RobotState robot = world_.robot_state();
  if (faults_.active()) faults_.sample(t_end_s, tick.tool_force_n, tick.max_node_force_n, robot.tip_mm);
  safety::TickInputs in = tick_truth(world_, t_end_s, !solved, solver_error, truth_);
  if (faults_.active()) {
    in.observed_force_n = faults_.force().tool_force_n;
    in.observed_tip_mm = faults_.kinematics().tip_mm;
    in.force_sample_t_s = faults_.force().sample_t_s;
    in.kinematics_sample_t_s = faults_.kinematics().sample_t_s;
  } else {
    in.observed_force_n = tick.tool_force_n;
    in.observed_tip_mm = robot.tip_mm;
    in.force_sample_t_s = in.kinematics_sample_t_s = t_end_s;
  }
  const bool was_stopping = safety_monitor_->stop_requested();
  safety_monitor_->check(in);
  safety_ms_ +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - safety_start).count();
  ++safety_ticks_;
  if (was_stopping || !safety_monitor_->stop_requested()) return std::nullopt;
  safe_stop(safety_monitor_->summary().safe_stop_reason);
  return safe_stop_;
}

void Episode::safe_stop(const std::string& reason) {
  safe_stop_ = reason;
  for (Arm arm : kArms) world_.arms().fault(arm, "safe stop: " + reason);
}

/// The effects the knowledge base expects of the action (Action::expected, expected/2 of
/// asp/actions.lp), each checked on the context sensed after it.
std::optional<std::string> Episode::missing_effect(const Action& action, const Context& after) {
  const ArmFacts& arm = after.arms[static_cast<std::size_t>(arm_index(action.arm))];
  for (const ExpectedEffect effect : action.expected) {
    if (effect == ExpectedEffect::at_block && arm.at != action.block)
      return fmt::format("expected effect at({},{}) does not hold", arm_name(action.arm),
                         action.block ? block_term(*action.block) : std::string("?"));
    if (effect == ExpectedEffect::in_hand_block && arm.in_hand != action.block)
      return fmt::format("expected effect in_hand({},{}) does not hold", arm_name(action.arm),
                         action.block ? block_term(*action.block) : std::string("?"));
    if (effect == ExpectedEffect::jaw_open && arm.closed_gripper)
      return "expected effect: gripper open, but it is closed";
    if (effect == ExpectedEffect::visible_roi && !after.visible_roi) {
      awareness_.note_completed_without_exposure(action.arm);
      return fmt::format("{} completed but the ROI is not visible ({:.0f}% ≤ δ)", to_string(action.kind),
                         100 * after.visibility);
    }
  }
  return std::nullopt;
}

void Episode::advance_clock() {
  ++ticks_;
  t_s_ += config_.motion.tick_s;
}

bool Episode::readings_finite(const TissueObservation& observation, double lift_mm) {
  return std::isfinite(observation.tool_force_n[0]) && std::isfinite(observation.tool_force_n[1]) &&
         std::isfinite(observation.max_node_force_n) && std::isfinite(observation.ap_reaction_n) &&
         std::isfinite(lift_mm);
}

double Episode::report_tick(const Action& action, double progress, const TissueObservation& observation,
                            double lift_mm) {
  const double force = awareness_.measured_force_n(observation, action.arm);
  result_.max_tool_force_n = std::max(result_.max_tool_force_n, force);
  action_force_max_n_ = std::max(action_force_max_n_, force);
  if (action.kind == ActionKind::pull) result_.force_curve.push_back({lift_mm, force});
  advance_clock();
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
  // Alg. 2 lines 4–6: |P_v| / |P_close|.
  record.visibility = awareness_.roi_visibility(observation).first;
  record.action = action_atom(action);
  record.action_progress = progress;
  record.lift_mm = lift_mm;
  record.newton_iterations = tick.newton_iterations;
  record.sim_ms = tick.wall_ms;
  record.context_id = plans_ - 1;
  observer_->on_tick(record);
  return record.visibility;
}

EpisodeResult Episode::finish(const std::string& end_reason) {
  // Success is what situation awareness says (visible above δ, Alg. 1), not a second reading of δ.
  // It reads the tissue alone: after a safe stop on a non-finite arm reading the robot state
  // cannot be sensed, but the ROI's visibility still can.
  std::tie(result_.visibility, result_.visible) = awareness_.roi_visibility(observed());
  result_.end_reason = end_reason;
  const safety::MonitorSummary& safety = safety_monitor_->summary();
  result_.safety_violations = safety.violations;
  result_.safe_stop = !safe_stop_.empty();
  result_.max_true_force_n = safety.max_true_force_n;
  result_.max_strain = safety.max_strain;
  result_.safety_ms_per_tick = safety_ticks_ > 0 ? safety_ms_ / safety_ticks_ : 0.0;
  for (int k = 0; k < safety::kHazardCount; ++k) {
    if (const int n = safety.per_hazard[static_cast<std::size_t>(k)]; n > 0)
      result_.hazard_ticks[safety::hazard_table()[static_cast<std::size_t>(k)].name] = n;
  }
  if (result_.safe_stop) result_.safety_hazard = safe_stop_.substr(0, safe_stop_.find_first_of(" :"));
  result_.ticks = ticks_;
  result_.episode_s = t_s_;
  result_.sim_ms_per_tick = solved_ticks_ > 0 ? sim_ms_ / solved_ticks_ : 0.0;
  result_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  observer_->on_end(result_);
  return result_;
}

EpisodeResult run_episode(const Config& config, const EpisodeOptions& options) {
  Episode episode(config, options);
  return episode.run();
}

}  // namespace fras::framework
