// fras.RetractionEnv (see python/fras/__init__.py for the Python-side documentation): one
// framework::Episode driven step by step. reset() builds the episode of a seed; step(action) runs
// one high-level action to completion with Episode::step (motion control, the force check of
// Alg. 1 and situation awareness exactly as in `fras run`); plan() calls Episode::plan. A Python
// loop "plan, then step through the plan until an action fails" therefore replays run()'s episode
// tick for tick (tests/python/test_env.py checks it).

#include "retraction_env.hpp"

#include "convert.hpp"
#include "core/context.hpp"
#include "core/errors.hpp"
#include "framework/episode.hpp"
#include "observation.hpp"
#include "sim/mesh/mesh.hpp"
#include "sim/mesh/mesh_io.hpp"

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <string>

namespace fras::python {

namespace {

/// "reach(psm2,b(2,3))": the atom as a user writes it (action_atom adds the plan step).
std::string user_atom(const Action& action) {
  if (action.block)
    return fmt::format("{}({},{})", to_string(action.kind), arm_name(action.arm), block_term(*action.block));
  return fmt::format("{}({})", to_string(action.kind), arm_name(action.arm));
}

class RetractionEnv {
 public:
  RetractionEnv(const py::object& config, const py::object& overrides, const std::string& scenario,
                py::object reward, double force_penalty, double step_cost, int max_steps,
                double max_episode_s)
      : config_(load_config(config, overrides)),
        config_label_(config.is_none()
                          ? std::string()
                          : py::str(py::module_::import("os").attr("fspath")(config)).cast<std::string>()),
        scenario_(framework::parse_scenario(scenario, "scenario")),
        reward_(std::move(reward)),
        force_penalty_(force_penalty),
        step_cost_(step_cost),
        max_steps_(max_steps),
        max_episode_s_(max_episode_s) {
    // The observation's point count is the mesh's top surface, the same for every seed.
    const sim::TetMesh mesh = config_.tissue.mesh.empty() ? sim::make_box_mesh(config_.tissue)
                                                          : sim::read_mesh(config_.tissue.mesh);
    tissue_points_ = static_cast<int>(mesh.top_nodes.size());
    if (!reward_.is_none() && !PyCallable_Check(reward_.ptr()))
      throw InputError(
          fmt::format("reward: expected None or a callable (obs_before, action, obs, info) -> float, got {}",
                      py::repr(reward_).cast<std::string>()));
    if (!(force_penalty >= 0.0))
      throw InputError(fmt::format("force_penalty: expected a number >= 0, got {}", force_penalty));
    if (!(step_cost >= 0.0))
      throw InputError(fmt::format("step_cost: expected a number >= 0, got {}", step_cost));
    if (max_steps < 1)
      throw InputError(fmt::format("max_steps: expected an integer >= 1, got {}", max_steps));
    if (!(max_episode_s > 0.0))
      throw InputError(fmt::format("max_episode_s: expected a number > 0 (s), got {}", max_episode_s));
    next_seed_ = config_.seed;
  }

  py::tuple reset(const py::object& seed, const py::object& options) {
    framework::ScenarioKind scenario = scenario_;
    const Busy busy(*this, "reset");
    if (!options.is_none()) {
      if (!py::isinstance<py::dict>(options))
        throw InputError(fmt::format("reset options: expected None or a dict, got {}",
                                     py::repr(options).cast<std::string>()));
      const py::dict o = options.cast<py::dict>();
      for (const auto& [key, value] : o) {
        const std::string name = py::str(key).cast<std::string>();
        if (name != "scenario")
          throw InputError(fmt::format("reset options: unknown key '{}'; expected scenario", name));
        scenario = framework::parse_scenario(py::str(value).cast<std::string>(), "options[\"scenario\"]");
      }
    }
    const std::uint64_t episode_seed = seed.is_none() ? next_seed_ : to_seed(seed, "seed");
    framework::EpisodeOptions episode_options;
    episode_options.scenario = scenario;
    episode_options.seed = episode_seed;
    episode_options.max_episode_s = max_episode_s_;
    {
      const py::gil_scoped_release release;
      episode_.reset();
      episode_ = std::make_unique<framework::Episode>(config_, episode_options);
    }
    scenario_ = scenario;
    seed_ = episode_seed;
    next_seed_ = episode_seed + 1;
    steps_ = 0;
    end_.reset();
    result_ = py::none();
    trigger_ = "initial plan";
    const Context context = episode_->sense();
    visibility_ = context.visibility;
    last_obs_ = observation(*episode_, context);
    refresh_executable();
    py::dict info = context_info(context);
    info["seed"] = seed_;
    info["success"] = false;
    info["end_reason"] = py::none();
    info["failure"] = py::none();
    return py::make_tuple(last_obs_, info);
  }

  py::tuple step(const py::handle& action_object) {
    const Busy busy(*this, "step");
    framework::Episode& episode = running("step");
    const Action action = check_action(episode, episode.sense(), to_action(action_object));
    framework::StepOutcome outcome;
    {
      const py::gil_scoped_release release;
      outcome = episode.step(action);
    }
    ++steps_;
    trigger_ = outcome.failure.value_or("plan completed");
    const Context after = episode.sense();
    py::dict obs = observation(episode, after);
    end_ = framework::agent_step_end(
        outcome, after.visible_roi,
        [this] {
          refresh_executable();
          return !executable_.empty();
        },
        steps_, max_steps_);
    const bool success = end_ && end_->success();
    py::dict info = context_info(after);
    info["action"] = user_atom(action);
    info["outcome"] = outcome.outcome;
    // A failure is what keeps the task from its goal: a pull that the force limit stopped with the
    // ROI exposed is a success, not a failure.
    info["failure"] =
        !success && outcome.failure ? py::object(py::str(*outcome.failure)) : py::object(py::none());
    info["success"] = success;
    info["end_reason"] = end_ ? py::object(py::str(end_->reason)) : py::object(py::none());
    info["step_ticks"] = outcome.ticks;
    info["step_max_force_N"] = outcome.max_force_n;
    info["caused_force_limit"] = outcome.caused_force_limit;
    info["force_limit_N"] = episode.config().force.limit_n;
    double reward = 0.0;
    if (reward_.is_none()) {
      reward =
          after.visibility - visibility_ - (outcome.caused_force_limit ? force_penalty_ : 0.0) - step_cost_;
    } else {
      reward = reward_(last_obs_, action_dict(action), obs, info).cast<double>();
    }
    visibility_ = after.visibility;
    last_obs_ = obs;
    const bool truncated = end_ && end_->truncated();
    const bool terminated = end_ && end_->terminated();
    return py::make_tuple(obs, reward, terminated, truncated, info);
  }

  /// The executable actions as atoms ("reach(psm1,b(2,3))"), sorted.
  py::list legal_actions() {
    const Busy busy(*this, "legal_actions");
    running("legal_actions");
    py::list atoms;
    for (const Action& a : executable_) atoms.append(user_atom(a));
    return atoms;
  }

  py::dict plan() {
    const Busy busy(*this, "plan");
    framework::Episode& episode = running("plan");
    Plan plan;
    {
      const py::gil_scoped_release release;
      plan = episode.plan(trigger_);
    }
    py::list actions;
    for (const Action& a : plan.actions) actions.append(action_dict(a));
    py::dict d;
    d["actions"] = actions;
    d["status"] = plan.status == PlanStatus::found          ? "found"
                  : plan.status == PlanStatus::goal_reached ? "goal_reached"
                                                            : "no_plan";
    d["reason"] = plan.reason;
    d["explanation"] = plan.explanation;
    d["optimal"] = plan.optimal;
    d["objective"] = plan.objective;
    d["horizon"] = plan.horizon;
    d["plan_ms"] = plan.total_ms;
    d["trigger"] = trigger_;
    return d;
  }

  /// The look-ahead's prediction for grasping block (i, j) and pulling it along `trajectory`
  /// (vertical, tilt20, tilt40, pull_move), from rest on the look-ahead mesh (Episode::predict).
  py::dict predict(std::pair<int, int> block, const std::string& trajectory) {
    const Busy busy(*this, "predict");
    framework::Episode& episode = running("predict");
    const PullTrajectory shape = pull_trajectory_from_string(trajectory);
    prediction::Outcome o;
    {
      const py::gil_scoped_release release;
      o = episode.predict(BlockId{block.first, block.second}, shape);
    }
    py::dict d;
    d["block"] = py::make_tuple(block.first, block.second);
    d["arm"] = arm_name(o.candidate.arm);
    d["trajectory"] = trajectory;
    d["visibility"] = o.visibility;
    d["force_N"] = o.force_n;
    d["limit_reached"] = o.limit_reached;
    d["lift_mm"] = o.lift_mm;
    d["exposes"] = o.error.empty() && o.visibility > episode.config().awareness.visibility_threshold;
    d["error"] = o.error;
    d["wall_ms"] = o.wall_ms;
    return d;
  }

  /// The episode's result as run_episode gives it; ends the episode (later calls return it again).
  py::object result(const std::string& end_reason) {
    if (!result_.is_none()) return result_;
    const Busy busy(*this, "result");
    framework::Episode& episode = running("result");
    const std::string reason = !end_reason.empty() ? end_reason : end_ ? end_->reason : "";
    std::string json;
    {
      const py::gil_scoped_release release;
      json = framework::to_json(episode.finish(framework::ended_by_caller(reason).reason), false);
    }
    result_ = from_json(json);
    if (!end_) end_ = framework::ended_by_caller(reason);
    return result_;
  }

  void close() {
    const Busy busy(*this, "close");
    const py::gil_scoped_release release;
    episode_.reset();
  }

  std::string repr() const {
    const std::string config = config_label_.empty() ? "None" : "'" + config_label_ + "'";
    if (!episode_)
      return fmt::format("RetractionEnv(config={}, scenario='{}', not reset)", config,
                         framework::to_string(scenario_));
    return fmt::format("RetractionEnv(config={}, scenario='{}', seed={}, grid={}x{}, steps={}, t_s={:.2f}{})",
                       config, framework::to_string(scenario_), seed_, config_.awareness.grid,
                       config_.awareness.grid, steps_, episode_->t_s(),
                       end_ ? ", ended: " + end_->reason : "");
  }

  int grid() const { return config_.awareness.grid; }
  int attachments() const { return attachment_count(config_); }
  int tissue_points() const { return tissue_points_; }
  int max_steps() const { return max_steps_; }
  double max_episode_s() const { return max_episode_s_; }
  const char* scenario() const { return framework::to_string(scenario_); }
  py::object seed() const { return episode_ ? py::object(py::int_(seed_)) : py::object(py::none()); }
  int steps() const { return steps_; }
  double t_s() const { return episode_ ? episode_->t_s() : 0.0; }
  int ticks() const { return episode_ ? episode_->ticks() : 0; }
  double force_limit_n() const { return config_.force.limit_n; }
  double visibility_threshold() const { return config_.awareness.visibility_threshold; }
  std::string config_yaml() const { return dump_config(config_); }

 private:
  /// Marks the env in use while a call runs with the GIL released: a second Python thread calling
  /// into the same env meanwhile gets an error instead of a data race (checked and set under the GIL).
  class Busy {
   public:
    Busy(RetractionEnv& env, const char* what) : env_(env) {
      if (env_.busy_)
        throw Error(fmt::format(
            "RetractionEnv.{}: the environment is busy in another thread (it is not thread-safe)", what));
      env_.busy_ = true;
    }
    ~Busy() { env_.busy_ = false; }
    Busy(const Busy&) = delete;
    Busy& operator=(const Busy&) = delete;

   private:
    RetractionEnv& env_;
  };

  framework::Episode& running(const char* what) {
    if (!episode_) throw Error(fmt::format("RetractionEnv.{}: no episode: call reset() first", what));
    if (!result_.is_none() || (end_ && std::string(what) != "result"))
      throw Error(fmt::format("RetractionEnv.{}: the episode has ended ({}): call reset()", what,
                              end_ ? end_->reason : "result() was called"));
    return *episode_;
  }

  /// Refuses, before anything moves, what cannot be executed now: a block outside the grid, a reach
  /// the arm's kinematics refuse (the reach check of situation awareness), then anything the
  /// knowledge base does not allow in this state (Reasoner::executable_actions). @returns the
  /// action with the effects the knowledge base expects of it.
  Action check_action(const framework::Episode& episode, const Context& context, const Action& action) const {
    const std::string atom = user_atom(action);
    if (action.block && (action.block->i > context.grid || action.block->j > context.grid))
      throw InputError(fmt::format("action {}: block {} lies outside the {}x{} grid (i and j in 1..{})", atom,
                                   block_term(*action.block), context.grid, context.grid, context.grid));
    if (action.kind == ActionKind::reach) {
      if (const auto refused =
              episode.world().reach_check()(action.arm, context.block(*action.block).point_mm))
        throw InputError(fmt::format("action {}: {} cannot reach block {}: {}", atom, arm_name(action.arm),
                                     block_label(*action.block), *refused));
    }
    if (!executable_error_.empty())
      throw InputError(fmt::format("action {}: not executable now: {}", atom, executable_error_));
    for (const Action& legal : executable_) {
      if (legal.kind == action.kind && legal.arm == action.arm &&
          (action.kind == ActionKind::release || legal.block == action.block)) {
        Action checked = action;
        checked.expected = legal.expected;
        return checked;
      }
    }
    throw InputError(fmt::format("action {}: not executable now ({}); legal_actions() = [{}]", atom,
                                 why_not(context, action), legal_list()));
  }

  /// The facts of the context that bear on `action`, for the error of check_action.
  static std::string why_not(const Context& context, const Action& action) {
    const ArmFacts& arm = context.arms[static_cast<std::size_t>(arm_index(action.arm))];
    std::vector<std::string> facts;
    if (action.block) {
      const BlockFacts& b = context.block(*action.block);
      if (b.fixed && !context.ignore_aps)
        facts.push_back(fmt::format("block {} is close to an AP", block_label(b.id)));
      if (b.failed) facts.push_back(fmt::format("a grasp at block {} failed before", block_label(b.id)));
      if (b.reachable_by && *b.reachable_by != action.arm)
        facts.push_back(fmt::format("block {} is {}'s", block_label(b.id), arm_name(*b.reachable_by)));
    }
    facts.push_back(
        fmt::format("{}: gripper {}", arm_name(action.arm), arm.closed_gripper ? "closed" : "open"));
    if (arm.at) facts.push_back(fmt::format("at block {}", block_label(*arm.at)));
    if (arm.in_hand) facts.push_back(fmt::format("holding block {}", block_label(*arm.in_hand)));
    if (arm.max_height) facts.push_back("stopped by the force limit");
    std::string text;
    for (const std::string& f : facts) text += (text.empty() ? "" : ", ") + f;
    return text;
  }

  std::string legal_list() const {
    std::string text;
    for (const Action& a : executable_) text += (text.empty() ? "" : ", ") + user_atom(a);
    return text;
  }

  /// The executable actions now; a context the knowledge base cannot read (a tissue whose
  /// distances exceed its number ranges) has none, and says why when an action is tried.
  void refresh_executable() {
    executable_error_.clear();
    const py::gil_scoped_release release;
    try {
      executable_ = episode_->executable_actions();
    } catch (const InputError& e) {
      executable_.clear();
      executable_error_ = fmt::format("the knowledge base cannot read this context ({})", e.what());
    }
  }

  py::dict context_info(const Context& context) const {
    py::dict info;
    info["context"] = context_dict(context);
    info["context_lp"] = context_to_asp(context, config_.reasoner.clearance_cap_mm);
    info["t_s"] = episode_->t_s();
    info["ticks"] = episode_->ticks();
    return info;
  }

  Config config_;
  std::string config_label_;
  framework::ScenarioKind scenario_;
  py::object reward_;
  double force_penalty_;
  double step_cost_;
  int tissue_points_ = 0;
  int max_steps_;
  double max_episode_s_;
  std::unique_ptr<framework::Episode> episode_;
  std::uint64_t seed_ = 0, next_seed_ = 0;
  int steps_ = 0;
  std::optional<framework::EpisodeEnd> end_;  ///< how the episode ended; step() raises once set
  std::vector<Action> executable_;            ///< the knowledge base's executable actions now
  std::string executable_error_;              ///< why there are none, when the context is unreadable
  bool busy_ = false;
  double visibility_ = 0.0;
  py::object last_obs_ = py::none();
  py::object result_ = py::none();
  std::string trigger_;
};

}  // namespace

void bind_retraction_env(py::module_& m) {
  py::class_<RetractionEnv>(m, "_RetractionEnv", "The C++ side of fras.RetractionEnv (documented there).")
      .def(py::init<const py::object&, const py::object&, const std::string&, py::object, double, double, int,
                    double>(),
           py::arg("config") = py::none(), py::arg("overrides") = py::none(),
           py::arg("scenario") = "standard", py::arg("reward") = py::none(), py::arg("force_penalty") = 0.5,
           py::arg("step_cost") = 0.01, py::arg("max_steps") = 100, py::arg("max_episode_s") = 600.0)
      .def("reset", &RetractionEnv::reset, py::arg("seed") = py::none(), py::arg("options") = py::none(),
           "reset(seed=None, options=None) -> (obs, info): a new episode on the random environment of `seed` "
           "(None: the config's seed first, then the previous seed + 1); options={\"scenario\": name} "
           "switches the scenario.")
      .def("step", &RetractionEnv::step, py::arg("action"),
           "step(action) -> (obs, reward, terminated, truncated, info): runs one high-level action to "
           "completion (simulated time advances by info[\"step_ticks\"] control ticks of motion.tick_s). "
           "Raises InputError (a ValueError) for an action motion control cannot start.")
      .def("_plan", &RetractionEnv::plan)
      .def("predict", &RetractionEnv::predict, py::arg("block"), py::arg("trajectory") = "vertical",
           "The look-ahead's prediction for grasping block (i, j) and pulling it along trajectory "
           "(vertical, tilt20, tilt40, pull_move): visibility, force_N, limit_reached, exposes, ...")
      .def(
          "legal_actions", &RetractionEnv::legal_actions,
          "legal_actions() -> [atom, ...]: the actions executable now, as the knowledge base's executability "
          "rules allow them in the current context (asp/agent/executable.lp), e.g. [\"reach(psm1,b(2,3))\", "
          "...]. "
          "step() raises ValueError for any other action.")
      .def("result", &RetractionEnv::result, py::arg("end_reason") = "",
           "result(end_reason=\"\") -> dict: ends the episode and returns its result as run_episode does "
           "(end_reason: by default the reason the episode ended, or \"ended by the caller\").")
      .def("close", &RetractionEnv::close, "Frees the episode (the FE model, the reasoner).")
      .def("__repr__", &RetractionEnv::repr)
      .def_property_readonly("grid", &RetractionEnv::grid,
                             "N of the N x N block grid; blocks (i, j), 1 <= i, j <= N.")
      .def_property_readonly("scenario", &RetractionEnv::scenario, "standard, ignore_aps or nolimit.")
      .def_property_readonly("attachment_count", &RetractionEnv::attachments,
                             "AP discs of every environment of this config (round(f N^2)).")
      .def_property_readonly("tissue_point_count", &RetractionEnv::tissue_points,
                             "Top-surface points of the mesh (rows of obs[\"tissue_points_mm\"]).")
      .def_property_readonly("max_steps", &RetractionEnv::max_steps, "The step limit (truncation).")
      .def_property_readonly("max_episode_s", &RetractionEnv::max_episode_s,
                             "The simulated-time limit, s (truncation).")
      .def_property_readonly("seed", &RetractionEnv::seed, "Seed of the current episode (None before reset).")
      .def_property_readonly("steps", &RetractionEnv::steps, "Steps taken in this episode.")
      .def_property_readonly("t_s", &RetractionEnv::t_s, "Simulated time of this episode, s.")
      .def_property_readonly("ticks", &RetractionEnv::ticks, "Control ticks of this episode.")
      .def_property_readonly("force_limit_N", &RetractionEnv::force_limit_n, "ε, N (0: no limit).")
      .def_property_readonly("visibility_threshold", &RetractionEnv::visibility_threshold,
                             "δ: the ROI is visible when visibility > δ.")
      .def_property_readonly("config_yaml", &RetractionEnv::config_yaml,
                             "The effective config as YAML (as fras config --dump prints it).");
}

}  // namespace fras::python
