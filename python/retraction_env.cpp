// fras.RetractionEnv (see python/fras/__init__.py for the Python-side documentation): one
// framework::Episode driven step by step. reset() builds the episode of a seed; step(action) runs
// one high-level action to completion with Episode::execute (motion control, the force check of
// Alg. 1 and situation awareness exactly as in `fras run`); plan() calls Episode::plan. A Python
// loop "plan, then step through the plan until an action fails" therefore replays run()'s episode
// tick for tick (tests/python/test_env.py checks it).

#include "retraction_env.hpp"

#include "convert.hpp"
#include "core/context.hpp"
#include "core/errors.hpp"
#include "framework/fras_loop.hpp"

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

/// What one step did, seen tick by tick: the largest force the force limit compares with ε.
class StepObserver final : public framework::EpisodeObserver {
 public:
  explicit StepObserver(ForceMeasure measure) : measure_(measure) {}
  void begin_step() { max_force_n_ = 0.0; }
  double max_force_n() const { return max_force_n_; }
  void on_tick(const framework::TickRecord& tick) override {
    const double force = measure_ == ForceMeasure::max_node
                             ? tick.max_node_force_n
                             : std::max(tick.tool_force_n[0], tick.tool_force_n[1]);
    max_force_n_ = std::max(max_force_n_, force);
  }

 private:
  ForceMeasure measure_;
  double max_force_n_ = 0.0;
};

class RetractionEnv {
 public:
  RetractionEnv(const py::object& config, const py::object& overrides, const std::string& scenario,
                py::object reward, double force_penalty, int max_steps, double max_episode_s)
      : config_(load_config(config, overrides)),
        config_label_(config.is_none()
                          ? std::string()
                          : py::str(py::module_::import("os").attr("fspath")(config)).cast<std::string>()),
        scenario_(framework::parse_scenario(scenario)),
        observer_(config_.force.measure),
        reward_(std::move(reward)),
        force_penalty_(force_penalty),
        max_steps_(max_steps),
        max_episode_s_(max_episode_s) {
    if (!reward_.is_none() && !PyCallable_Check(reward_.ptr()))
      throw InputError(
          fmt::format("reward: expected None or a callable (obs_before, action, obs, info) -> float, got {}",
                      py::repr(reward_).cast<std::string>()));
    if (!(force_penalty >= 0.0))
      throw InputError(fmt::format("force_penalty: expected a number >= 0, got {}", force_penalty));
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
        scenario = framework::parse_scenario(py::str(value).cast<std::string>());
      }
    }
    const std::uint64_t episode_seed = seed.is_none() ? next_seed_ : to_seed(seed, "seed");
    framework::EpisodeOptions episode_options;
    episode_options.scenario = scenario;
    episode_options.seed = episode_seed;
    episode_options.observer = &observer_;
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
    safe_stopped_ = false;
    end_reason_.clear();
    result_ = py::none();
    trigger_ = "initial plan";
    const Context context = episode_->sense();
    visibility_ = context.visibility;
    last_obs_ = observation(context);
    py::dict info = context_info(context);
    info["seed"] = seed_;
    return py::make_tuple(last_obs_, info);
  }

  py::tuple step(const py::handle& action_object) {
    const Busy busy(*this, "step");
    framework::Episode& episode = running("step");
    const Action action = to_action(action_object);
    const Context before = episode.sense();
    check_action(episode, before, action);
    observer_.begin_step();
    const int ticks_before = episode.ticks();
    std::optional<std::string> failure;
    std::string safe_stop;
    {
      const py::gil_scoped_release release;
      try {
        failure = episode.execute(action);
      } catch (const SimulationError& e) {
        safe_stop = fmt::format("safe stop: {}", e.what());
      }
    }
    ++steps_;
    // The safety monitor's safe stop (a hazard, or a failed FE solve in any scenario) ends the
    // episode as one thrown out of the loop does: the arms hold in FAULT, nothing more can run.
    if (safe_stop.empty() && !episode.safe_stop_reason().empty())
      safe_stop = "safe stop: " + episode.safe_stop_reason();
    if (!safe_stop.empty()) failure = safe_stop;
    trigger_ = failure.value_or("plan completed");
    const Context after = episode.sense();
    py::dict obs = observation(after);
    const bool terminated = after.visible_roi && safe_stop.empty();
    end_reason_.clear();
    if (!safe_stop.empty()) {
      end_reason_ = safe_stop;
      safe_stopped_ = true;
    } else if (terminated) {
      end_reason_ = "ROI exposed";
    } else if (episode.t_s() > max_episode_s_) {
      end_reason_ = "safe stop: episode time limit reached";
    } else if (steps_ >= max_steps_) {
      end_reason_ = fmt::format("step limit ({}) reached", max_steps_);
    }
    const bool truncated = !terminated && !end_reason_.empty();
    py::dict info = context_info(after);
    info["action"] = user_atom(action);
    info["failure"] = failure ? py::object(py::str(*failure)) : py::object(py::none());
    info["step_ticks"] = episode.ticks() - ticks_before;
    info["step_max_force_N"] = observer_.max_force_n();
    info["force_limit_N"] = episode.config().force.limit_n;
    if (!end_reason_.empty()) info["end_reason"] = end_reason_;
    double reward = 0.0;
    if (reward_.is_none()) {
      const double limit_n = episode.config().force.limit_n;
      const bool tripped = limit_n > 0.0 && observer_.max_force_n() >= limit_n;
      reward = after.visibility - visibility_ - (tripped ? force_penalty_ : 0.0);
    } else {
      reward = reward_(last_obs_, action_dict(action), obs, info).cast<double>();
    }
    visibility_ = after.visibility;
    last_obs_ = obs;
    return py::make_tuple(obs, reward, terminated, truncated, info);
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

  /// The episode's result as run_episode gives it; ends the episode (later calls return it again).
  py::object result(const std::string& end_reason) {
    if (!result_.is_none()) return result_;
    const Busy busy(*this, "result");
    framework::Episode& episode = running("result");
    const std::string reason = !end_reason.empty()    ? end_reason
                               : !end_reason_.empty() ? end_reason_
                                                      : "ended by the caller";
    std::string json;
    {
      const py::gil_scoped_release release;
      json = framework::to_json(episode.finish(reason), false);
    }
    result_ = from_json(json);
    end_reason_ = reason;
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
                       end_reason_.empty() ? "" : ", ended: " + end_reason_);
  }

  int grid() const { return config_.awareness.grid; }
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
    if (!result_.is_none() || (safe_stopped_ && std::string(what) != "result"))
      throw Error(
          fmt::format("RetractionEnv.{}: the episode has ended ({}): call reset()", what, end_reason_));
    return *episode_;
  }

  /// Refuses what motion control cannot start: a block outside the grid, a reach the arm's
  /// kinematics refuse (the reach check of situation awareness, robot/psm_setup), a grasp with
  /// the jaw already closed.
  static void check_action(const framework::Episode& episode, const Context& context, const Action& action) {
    const std::string atom = user_atom(action);
    if (action.block && (action.block->i > context.grid || action.block->j > context.grid))
      throw InputError(fmt::format("{}: block {} lies outside the {}x{} grid (i and j in 1..{})", atom,
                                   block_term(*action.block), context.grid, context.grid, context.grid));
    const ArmFacts& arm = context.arms[static_cast<std::size_t>(arm_index(action.arm))];
    if (action.kind == ActionKind::reach) {
      if (const auto refused =
              episode.world().reach_check()(action.arm, context.block(*action.block).point_mm))
        throw InputError(fmt::format("{}: {} cannot reach block {}: {}", atom, arm_name(action.arm),
                                     block_label(*action.block), *refused));
    }
    if (action.kind == ActionKind::grasp && arm.closed_gripper)
      throw InputError(
          fmt::format("{}: the gripper of {} is already closed (release first)", atom, arm_name(action.arm)));
  }

  py::dict observation(const Context& context) const {
    const TissueObservation tissue = episode_->world().observe();
    const RobotState robot = episode_->world().robot_state();
    py::array_t<double> points({static_cast<py::ssize_t>(tissue.top_points_mm.size()), py::ssize_t{3}});
    auto p = points.mutable_unchecked<2>();
    for (py::ssize_t k = 0; k < p.shape(0); ++k) {
      for (py::ssize_t c = 0; c < 3; ++c) p(k, c) = tissue.top_points_mm[static_cast<std::size_t>(k)][c];
    }
    py::array_t<double> tips({py::ssize_t{2}, py::ssize_t{3}});
    py::array_t<double> jaw(2), force(2);
    auto t = tips.mutable_unchecked<2>();
    auto j = jaw.mutable_unchecked<1>();
    auto f = force.mutable_unchecked<1>();
    for (py::ssize_t a = 0; a < 2; ++a) {
      for (py::ssize_t c = 0; c < 3; ++c) t(a, c) = robot.tip_mm[static_cast<std::size_t>(a)][c];
      j(a) = robot.jaw_deg[static_cast<std::size_t>(a)];
      f(a) = tissue.tool_force_n[static_cast<std::size_t>(a)];
    }
    py::dict obs;
    obs["tissue_points_mm"] = points;
    obs["tool_tips_mm"] = tips;
    obs["jaw_deg"] = jaw;
    obs["tool_force_N"] = force;
    obs["visibility"] = context.visibility;
    return obs;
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
  StepObserver observer_;
  py::object reward_;
  double force_penalty_;
  int max_steps_;
  double max_episode_s_;
  std::unique_ptr<framework::Episode> episode_;
  std::uint64_t seed_ = 0, next_seed_ = 0;
  int steps_ = 0;
  bool safe_stopped_ = false;
  bool busy_ = false;  ///< a SimulationError ended the episode: the world is not valid
  double visibility_ = 0.0;
  py::object last_obs_ = py::none();
  py::object result_ = py::none();
  std::string end_reason_;
  std::string trigger_;
};

}  // namespace

void bind_retraction_env(py::module_& m) {
  py::class_<RetractionEnv>(m, "_RetractionEnv", "The C++ side of fras.RetractionEnv (documented there).")
      .def(py::init<const py::object&, const py::object&, const std::string&, py::object, double, int,
                    double>(),
           py::arg("config") = py::none(), py::arg("overrides") = py::none(),
           py::arg("scenario") = "standard", py::arg("reward") = py::none(), py::arg("force_penalty") = 0.5,
           py::arg("max_steps") = 100, py::arg("max_episode_s") = 600.0)
      .def("reset", &RetractionEnv::reset, py::arg("seed") = py::none(), py::arg("options") = py::none(),
           "reset(seed=None, options=None) -> (obs, info): a new episode on the random environment of `seed` "
           "(None: the config's seed first, then the previous seed + 1); options={\"scenario\": name} "
           "switches the scenario.")
      .def("step", &RetractionEnv::step, py::arg("action"),
           "step(action) -> (obs, reward, terminated, truncated, info): runs one high-level action to "
           "completion (simulated time advances by info[\"step_ticks\"] control ticks of motion.tick_s). "
           "Raises InputError (a ValueError) for an action motion control cannot start.")
      .def("_plan", &RetractionEnv::plan)
      .def("result", &RetractionEnv::result, py::arg("end_reason") = "",
           "result(end_reason=\"\") -> dict: ends the episode and returns its result as run_episode does "
           "(end_reason: by default the reason the episode ended, or \"ended by the caller\").")
      .def("close", &RetractionEnv::close, "Frees the episode (the FE model, the reasoner).")
      .def("__repr__", &RetractionEnv::repr)
      .def_property_readonly("grid", &RetractionEnv::grid,
                             "N of the N x N block grid; blocks (i, j), 1 <= i, j <= N.")
      .def_property_readonly("scenario", &RetractionEnv::scenario, "standard, ignore_aps or nolimit.")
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
