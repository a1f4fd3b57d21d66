// The clingo driver: a Control per plan with the knowledge base and the observation, ground on a
// schedule of steps, solved at growing horizons under a deadline, and the plan read from the last
// model (model.cpp) and explained (explanation.cpp). The program it runs is program.cpp's, the
// context facts are context_facts.cpp's, the watchdog and the builder of the next Control are
// control_threads.hpp's.
#include "reasoner/reasoner.hpp"

#include "core/errors.hpp"
#include "reasoner/context_facts.hpp"
#include "reasoner/control_threads.hpp"
#include "reasoner/explanation.hpp"
#include "reasoner/model.hpp"
#include "reasoner/program.hpp"

#include <fmt/format.h>
#include <clingo.hh>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <mutex>
#include <tuple>

namespace fras::reasoner {

struct Reasoner::Impl {
  ReasonerConfig config;
  Encoding encoding;
  std::unique_ptr<detail::Watchdog> watchdog = std::make_unique<detail::Watchdog>();
  /// The knowledge base, parsed once: adding the statements to a Control is cheaper than adding
  /// the text at every plan, since clingo's parser runs only once (BENCHMARKS.md, "Figures behind
  /// code choices").
  std::vector<Clingo::AST::Statement> kb;

  /// The rules of observation_rules(), parsed once too (fras's encoding).
  std::vector<Clingo::AST::Statement> observation;
  /// asp/prepared.lp, parsed once: the externals through which the steps are ground first.
  std::vector<Clingo::AST::Statement> interface;
  /// The Control of the next plan from an observation (fras's encoding, prepare_ahead).
  std::unique_ptr<detail::Prepared> prepared;

  std::vector<std::string> control_args;
  std::filesystem::path asp_dir;
  /// asp/agent/executable.lp, parsed at the first executable_actions() call.
  std::vector<Clingo::AST::Statement> executable;

  int grounded_horizon = -1;  ///< the steps the Control of the running plan holds

  void add_kb(Clingo::Control& ctl, bool with_observation, bool with_interface = false) const {
    ctl.with_builder([&](Clingo::ProgramBuilder& builder) {
      for (const Clingo::AST::Statement& statement : kb) builder.add(statement);
      if (with_observation) {
        for (const Clingo::AST::Statement& statement : observation) builder.add(statement);
      }
      if (with_interface) {
        for (const Clingo::AST::Statement& statement : interface) builder.add(statement);
      }
    });
  }

  std::unique_ptr<Clingo::Control> make_control() const {
    std::vector<const char*> args;
    for (const std::string& a : control_args) args.push_back(a.c_str());
    return std::make_unique<Clingo::Control>(Clingo::StringSpan{args.data(), args.size()},
                                             [](Clingo::WarningCode, char const*) {});
  }

  /// A fresh Control for an observation, built in the plan's call: the knowledge base and the
  /// observation rules added and rewritten (a ground call without parts); the plan grounds base,
  /// check(0) and its steps in one call. The caller holds detail::clingo_mutex().
  std::unique_ptr<Clingo::Control> observation_control() const {
    std::unique_ptr<Clingo::Control> ctl = make_control();
    add_kb(*ctl, true);
    ctl->ground({});
    return ctl;
  }

  /// The steps of the longest recovery (release, reach, grasp, pull) within max_horizon: what a
  /// plan grounds at once, and what the prepared Control holds.
  int recovery_horizon() const { return std::min(4, config.max_horizon); }

  /// The goal at `horizon` only (query/1) and the fras steps beyond it switched off (blocked/1),
  /// over the steps ground; horizon −1 leaves every goal off and every step blocked.
  void assign_horizon(Clingo::Control& ctl, int horizon, int grounded) const {
    for (int t = 0; t <= grounded; ++t) {
      ctl.assign_external(Clingo::Function("query", {Clingo::Number(t)}),
                          t == horizon ? Clingo::TruthValue::True : Clingo::TruthValue::False);
      if (t >= 1 && encoding == Encoding::fras) {
        ctl.assign_external(Clingo::Function("blocked", {Clingo::Number(t)}),
                            t > horizon ? Clingo::TruthValue::True : Clingo::TruthValue::False);
      }
    }
  }

  /// The Control prepared ahead (in the background, while the arms move): on top of
  /// observation_control(), check(0) and the steps 1..recovery_horizon() ground through the
  /// externals of asp/prepared.lp (no step names a block, so none needs the observation), and one
  /// solve with every step blocked, so that clasp has taken in that part of the program. The plan
  /// then grounds base alone with the observation: a fifth fewer instructions per re-plan than a
  /// Control that grounds everything in the call (BENCHMARKS.md). The caller holds detail::clingo_mutex().
  std::unique_ptr<Clingo::Control> prepared_control() const {
    std::unique_ptr<Clingo::Control> ctl = make_control();
    add_kb(*ctl, true, true);
    const int steps = recovery_horizon();
    std::vector<Clingo::Part> parts{{"interface", {}}, {"check", {&step_number(0), 1}}};
    add_steps(parts, 1, steps);
    ctl->ground(parts);
    assign_horizon(*ctl, -1, steps);
    ctl->solve(Clingo::SymbolicLiteralSpan{}, nullptr, false, false).get();
    return ctl;
  }

  /// The steps ground with base and check(0) when no Control was prepared ahead: those of the
  /// longest recovery for fras's encoding, whatever the observed state, as the prepared Control
  /// holds them (each ground call has a fixed cost, so one call grounds all that a plan may need;
  /// which recovery the state calls for is the knowledge base's to say, asp/recovery.lp). Only a
  /// grounding schedule: the horizon still grows one step at a time from 0, the steps beyond it
  /// switched off by blocked(t), and one more step is ground whenever the horizon passes them.
  /// The paper's encoding grows one step at a time from 0 as clingo's incremental mode does.
  int first_horizon() const { return encoding == Encoding::paper ? 0 : recovery_horizon(); }
  static void add_steps(std::vector<Clingo::Part>& parts, int from, int to) {
    for (int t = from; t <= to; ++t) {
      parts.emplace_back("step", Clingo::SymbolSpan{&step_number(t), 1});
      parts.emplace_back("check", Clingo::SymbolSpan{&step_number(t), 1});
    }
  }
  /// Clingo::Part keeps a pointer to its parameters: they live here.
  static const Clingo::Symbol& step_number(int t) {
    static const std::array<Clingo::Symbol, detail::kMaxHorizon + 1> numbers = [] {
      std::array<Clingo::Symbol, detail::kMaxHorizon + 1> n;
      for (int k = 0; k <= detail::kMaxHorizon; ++k) n[static_cast<std::size_t>(k)] = Clingo::Number(k);
      return n;
    }();
    return numbers.at(static_cast<std::size_t>(t));
  }

  void check_view(const ContextView& view) const {
    const BlockView* roi = nullptr;
    for (const BlockView& b : view.blocks) {
      if (!b.above_roi) continue;
      if (roi) {
        throw InputError(
            fmt::format("context: blocks {} and {} are both above_roi; expected one block above the ROI",
                        block_label(roi->id), block_label(b.id)));
      }
      roi = &b;
    }
    for (const BlockView& b : view.blocks) {
      if (b.roi_distance_mm > 511 || b.ap_distance_sum_mm > 65535 || b.clearance_mm > 255) {
        throw InputError(
            fmt::format("context: block {} has distances beyond the knowledge base's range "
                        "(roi_distance <= 511 mm, ap_distance_sum <= 65535 mm, clearance <= 255 mm)",
                        block_label(b.id)));
      }
    }
  }

  /// The Control of a plan: for an observation as symbols (`obs`), the one prepared ahead if it is
  /// ready (`ahead`: check(0) and the steps are ground) or a fresh one; for text facts, a Control
  /// with the knowledge base and the facts added to base.
  std::unique_ptr<Clingo::Control> plan_control(const std::string* facts, const detail::Observation* obs,
                                                bool& ahead) {
    ahead = false;
    std::unique_ptr<Clingo::Control> fresh;
    if (obs) {
      if (prepared) fresh = prepared->take();
      ahead = fresh != nullptr;
      if (!fresh) fresh = observation_control();
    } else {
      fresh = make_control();
      add_kb(*fresh, false);
      fresh->add("base", {}, facts ? facts->c_str() : "");
    }
    return fresh;
  }

  /// Grounds base with the observation, and check(0) and the first steps unless the Control was
  /// prepared ahead with them. Text facts without ap_distance_sum/2 get the view's, which fras's
  /// encoding weighs under objective: paper.
  void ground_observation(Clingo::Control& ctl, const ContextView& view, const std::string* facts,
                          const detail::Observation* obs, bool ahead) {
    if (facts && encoding == Encoding::fras && config.objective == Objective::paper &&
        facts->find("ap_distance_sum(") == std::string::npos) {
      ctl.add("base", {}, detail::ap_sum_facts(view).c_str());
    }
    std::vector<Clingo::Part> parts{{"base", {}}};
    if (ahead) {
      grounded_horizon = recovery_horizon();
    } else {
      grounded_horizon = first_horizon();
      parts.emplace_back("check", Clingo::SymbolSpan{&step_number(0), 1});
      add_steps(parts, 1, grounded_horizon);
    }
    if (obs) {
      ctl.ground(parts, [obs](Clingo::Location, char const* name, Clingo::SymbolSpan,
                              Clingo::SymbolSpanCallback report) { obs->serve(name, report); });
    } else {
      ctl.ground(parts);
    }
  }

  /// One solve; the watchdog of run() interrupts it at the deadline. Returns whether it ended by
  /// itself (not interrupted).
  bool solve(Clingo::Control& ctl, detail::ModelCollector& collector, Plan& plan, bool& exhausted) {
    const auto start = detail::Clock::now();
    auto handle = ctl.solve(Clingo::SymbolicLiteralSpan{}, &collector, false, false);
    const Clingo::SolveResult result = handle.get();
    exhausted = !result.is_interrupted() && result.is_exhausted();
    plan.solve_ms += detail::ms_since(start);
    return !result.is_interrupted();
  }

  /// Solves at horizons 0, 1, ... max_horizon, grounding each step the schedule has not, until a
  /// horizon has a model or the deadline passes; sets plan.horizon and adds to its timings.
  detail::SearchOutcome search(Clingo::Control& ctl, detail::ModelCollector& collector,
                               detail::Clock::time_point deadline, Plan& plan) {
    detail::SearchOutcome outcome;
    int horizon = 0;
    for (horizon = 0; horizon <= config.max_horizon; ++horizon) {
      if (horizon > grounded_horizon) {
        const auto step_start = detail::Clock::now();
        std::vector<Clingo::Part> step_parts;
        add_steps(step_parts, horizon, horizon);
        ctl.ground(step_parts);
        plan.ground_ms += detail::ms_since(step_start);
        grounded_horizon = horizon;
      }
      assign_horizon(ctl, horizon, grounded_horizon);
      const bool finished = detail::Clock::now() < deadline && solve(ctl, collector, plan, outcome.exhausted);
      if (collector.models() > 0) {
        outcome.timed_out = !finished;
        break;
      }
      if (!finished) {
        outcome.timed_out = true;
        break;
      }
    }
    plan.horizon = std::min(horizon, config.max_horizon);
    return outcome;
  }

  /// `facts`: the observation as text (a context file, or the paper's encoding); `obs`: as symbols.
  Plan run(const ContextView& view, const std::string* facts, const detail::Observation* obs = nullptr) {
    const auto start = detail::Clock::now();
    check_view(view);
    Plan plan;
    const auto g0 = detail::Clock::now();
    bool ahead = false;
    std::unique_ptr<Clingo::Control> fresh = plan_control(facts, obs, ahead);
    Clingo::Control* ctl = fresh.get();
    ground_observation(*ctl, view, facts, obs, ahead);
    plan.ground_ms += detail::ms_since(g0);

    // The deadline: the watchdog interrupts the solve running at that moment (or the next one at
    // its start); grounding is not interruptible.
    const auto deadline = start + std::chrono::duration_cast<detail::Clock::duration>(
                                      std::chrono::duration<double, std::milli>(config.deadline_ms));
    const detail::Watchdog::Armed armed(*watchdog, *ctl, deadline);

    detail::ModelCollector collector;
    const detail::SearchOutcome outcome = search(*ctl, collector, deadline, plan);
    if (collector.models() == 0) {
      plan.status = PlanStatus::no_plan;
      plan.reason =
          outcome.timed_out
              ? fmt::format("deadline of {} ms reached before any plan was found", config.deadline_ms)
              : fmt::format("no plan reaches a visible ROI within {} steps", config.max_horizon);
    } else {
      detail::read_model(collector, view, encoding == Encoding::fras, outcome, plan);
    }
    plan.total_ms = detail::ms_since(start);
    explain(view, config.objective, plan, detail::shown_reasons(collector.symbols()));
    if (prepared && obs) prepared->request(std::move(fresh));
    return plan;
  }
};

Reasoner::Reasoner(const ReasonerConfig& config, Encoding encoding, std::filesystem::path asp_dir)
    : impl_(std::make_unique<Impl>()) {
  if (!(config.clearance_cap_mm >= 0.0 && config.clearance_cap_mm <= 255.0)) {
    throw InputError(
        fmt::format("reasoner.clearance_cap_mm: expected 0..255, got {}", config.clearance_cap_mm));
  }
  if (!(config.deadline_ms > 0.0)) {
    throw InputError(fmt::format("reasoner.deadline_ms: expected > 0, got {}", config.deadline_ms));
  }
  if (config.max_horizon < 1 || config.max_horizon > detail::kMaxHorizon) {
    throw InputError(
        fmt::format("reasoner.max_horizon: expected 1..{}, got {}", detail::kMaxHorizon, config.max_horizon));
  }
  impl_->config = config;
  impl_->encoding = encoding;
  impl_->asp_dir = asp_dir;
  const bool ahead = config.prepare_ahead && encoding == Encoding::fras;
  {
    const std::lock_guard<std::mutex> lock(detail::clingo_mutex());
    impl_->kb = detail::parse_kb(detail::kb_files(asp_dir, encoding));
    if (ahead) impl_->interface = detail::parse_kb({asp_dir / "prepared.lp"});
    if (encoding == Encoding::fras) {
      const std::string rules = detail::observation_rules();
      Clingo::parse_program(rules.c_str(), [this](const Clingo::AST::Statement& statement) {
        impl_->observation.push_back(statement);
      });
    }
  }
  // One solver thread: the same context always gives the same plan. --opt-mode=opt: optimise,
  // reporting every better model, so an interrupted solve still has the best plan found.
  impl_->control_args = {"--warn=none", "--opt-mode=opt", "-c",
                         fmt::format("objective={}", to_string(config.objective))};
  if (ahead) {
    impl_->prepared =
        std::make_unique<detail::Prepared>([impl = impl_.get()] { return impl->prepared_control(); });
  }
}

Reasoner::~Reasoner() {
  if (impl_) impl_->prepared.reset();  // joins its thread, which takes detail::clingo_mutex() itself
  const std::lock_guard<std::mutex> lock(detail::clingo_mutex());
  impl_.reset();
}
Reasoner::Reasoner(Reasoner&&) noexcept = default;
Reasoner& Reasoner::operator=(Reasoner&& other) noexcept {
  if (impl_) impl_->prepared.reset();
  const std::lock_guard<std::mutex> lock(detail::clingo_mutex());  // the old Control is destroyed here
  impl_ = std::move(other.impl_);
  return *this;
}

void Reasoner::await_prepared() {
  if (impl_->prepared) impl_->prepared->await();
}
double Reasoner::last_prepare_ms() const {
  return impl_->prepared ? impl_->prepared->last_build_ms() : 0.0;
}

Encoding Reasoner::encoding() const {
  return impl_->encoding;
}

Plan Reasoner::plan(const Context& context) {
  const std::lock_guard<std::mutex> lock(detail::clingo_mutex());
  if (context.grid < 1 || context.blocks.size() != static_cast<std::size_t>(context.grid * context.grid)) {
    throw InputError(fmt::format("context: expected {}×{} blocks, got {}", context.grid, context.grid,
                                 context.blocks.size()));
  }
  const int cap = static_cast<int>(std::lround(impl_->config.clearance_cap_mm));
  // The paper's distance sums are only weighed by objective: paper (fras's encoding reads them
  // from ap_distance_sum/2; the paper's encoding computes them itself).
  const bool sums = impl_->config.objective == Objective::paper && impl_->encoding == Encoding::fras;
  const ContextView view = view_of(context, cap, sums);
  // The paper's encoding reads the block points (block_point/4): it gets the full rendering.
  if (impl_->encoding == Encoding::paper) {
    const std::string facts = context_to_asp(context, cap);
    return impl_->run(view, &facts);
  }
  const detail::Observation obs = detail::observation_of(view, sums);
  return impl_->run(view, nullptr, &obs);
}

std::vector<Action> Reasoner::executable_actions(const Context& context) {
  if (impl_->encoding != Encoding::fras)
    throw InputError("executable actions: only fras's encoding names them (asp/agent/executable.lp)");
  const std::lock_guard<std::mutex> lock(detail::clingo_mutex());
  if (context.grid < 1 || context.blocks.size() != static_cast<std::size_t>(context.grid * context.grid)) {
    throw InputError(fmt::format("context: expected {}×{} blocks, got {}", context.grid, context.grid,
                                 context.blocks.size()));
  }
  const int cap = static_cast<int>(std::lround(impl_->config.clearance_cap_mm));
  const ContextView view = view_of(context, cap, false);
  impl_->check_view(view);
  const detail::Observation obs = detail::observation_of(view, false);
  if (impl_->executable.empty())
    impl_->executable = detail::parse_kb({impl_->asp_dir / "agent" / "executable.lp"});
  std::vector<const char*> args{"--warn=none", "--enum-mode=brave", "--opt-mode=ignore"};
  Clingo::Control ctl(Clingo::StringSpan{args.data(), args.size()}, [](Clingo::WarningCode, char const*) {});
  impl_->add_kb(ctl, true);
  ctl.with_builder([&](Clingo::ProgramBuilder& builder) {
    for (const Clingo::AST::Statement& statement : impl_->executable) builder.add(statement);
  });
  const std::vector<Clingo::Part> parts{{"base", {}},
                                        {"check", {&Impl::step_number(0), 1}},
                                        {"step", {&Impl::step_number(1), 1}},
                                        {"check", {&Impl::step_number(1), 1}}};
  ctl.ground(parts, [&obs](Clingo::Location, char const* name, Clingo::SymbolSpan,
                           Clingo::SymbolSpanCallback report) { obs.serve(name, report); });
  impl_->assign_horizon(ctl, -1, 0);  // no goal at t = 0
  ctl.assign_external(Clingo::Function("query", {Clingo::Number(1)}), Clingo::TruthValue::False);
  ctl.assign_external(Clingo::Function("blocked", {Clingo::Number(1)}), Clingo::TruthValue::False);
  std::vector<Clingo::Symbol> brave;
  for (const Clingo::Model& model : ctl.solve()) brave = model.symbols(Clingo::ShowType::Shown);
  std::vector<Action> actions;
  for (const Clingo::Symbol& atom : brave) {
    if (atom.type() != Clingo::SymbolType::Function || std::string_view(atom.name()) != "executable" ||
        atom.arguments().size() != 1)
      continue;
    const Clingo::Symbol term = atom.arguments()[0];
    Action action;
    action.kind = action_kind_from_string(term.name());
    const auto args_of = term.arguments();
    const std::optional<Arm> arm = args_of.size() >= 1 ? detail::arm_of(args_of[0]) : std::nullopt;
    if (!arm) continue;
    action.arm = *arm;
    if (args_of.size() == 2) action.block = detail::block_of(args_of[1]);
    actions.push_back(action);
  }
  detail::read_executable_expected(brave, actions);
  std::sort(actions.begin(), actions.end(), [](const Action& a, const Action& b) {
    const auto key = [](const Action& x) {
      return std::tuple(arm_index(x.arm), static_cast<int>(x.kind), x.block ? x.block->i : 0,
                        x.block ? x.block->j : 0);
    };
    return key(a) < key(b);
  });
  return actions;
}

Plan Reasoner::plan_asp(const std::string& facts) {
  const std::lock_guard<std::mutex> lock(detail::clingo_mutex());
  const ContextView view = detail::view_of_facts(facts);
  return impl_->run(view, &facts);
}

}  // namespace fras::reasoner
