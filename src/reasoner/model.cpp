#include "reasoner/model.hpp"

#include "reasoner/program.hpp"

#include <algorithm>
#include <array>
#include <iterator>
#include <optional>
#include <string_view>

namespace fras::reasoner::detail {

bool ModelCollector::on_model(Clingo::Model& model) {
  std::lock_guard<std::mutex> lock(mutex_);
  symbols_ = model.symbols(Clingo::ShowType::Shown);
  cost_ = model.cost();
  ++models_;
  return true;
}
int ModelCollector::models() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return models_;
}
std::vector<Clingo::Symbol> ModelCollector::symbols() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return symbols_;
}
std::vector<int64_t> ModelCollector::cost() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cost_;
}

namespace {

bool is_function(Clingo::Symbol s, std::string_view name, std::size_t arity) {
  return s.type() == Clingo::SymbolType::Function && std::string_view(s.name()) == name &&
         s.arguments().size() == arity;
}

}  // namespace

ShownReasons shown_reasons(const std::vector<Clingo::Symbol>& symbols) {
  ShownReasons shown;
  for (const Clingo::Symbol& s : symbols) {
    if (is_function(s, "grasp_cost", 4)) {
      const auto args = s.arguments();
      const std::optional<Arm> arm = arm_of(args[0]);
      const std::optional<BlockId> block = block_of(args[1]);
      if (!arm || !block || args[2].type() != Clingo::SymbolType::Number ||
          args[3].type() != Clingo::SymbolType::Number || args[2].number() < 0 || args[2].number() > 2)
        continue;
      auto it = std::find_if(shown.candidates.begin(), shown.candidates.end(),
                             [&](const CandidateCost& c) { return c.arm == *arm && c.block == *block; });
      if (it == shown.candidates.end()) {
        shown.candidates.push_back(CandidateCost{*arm, *block, {}});
        it = std::prev(shown.candidates.end());
      }
      it->cost[static_cast<std::size_t>(2 - args[2].number())] = args[3].number();
    } else if (is_function(s, "release_reason", 3) &&
               s.arguments()[2].type() == Clingo::SymbolType::Function) {
      const std::optional<Arm> arm = arm_of(s.arguments()[0]);
      const std::string_view name = s.arguments()[2].name();
      std::optional<ReleaseReason> reason;
      if (name == "near_ap") reason = ReleaseReason::near_ap;
      if (name == "predicted_regrasp") reason = ReleaseReason::predicted_regrasp;
      if (name == "no_lateral_left") reason = ReleaseReason::no_lateral_left;
      if (name == "empty_jaw") reason = ReleaseReason::empty_jaw;
      if (arm && reason) shown.release[arm_index(*arm)] = reason;
    }
  }
  return shown;
}

std::optional<ExpectedEffect> expected_effect_of(Clingo::Symbol fluent) {
  if (fluent.type() != Clingo::SymbolType::Function) return std::nullopt;
  const std::string_view name = fluent.name();
  if (name == "at_target" || name == "at") return ExpectedEffect::at_block;
  if (name == "in_hand_target" || name == "in_hand") return ExpectedEffect::in_hand_block;
  if (name == "jaw_open") return ExpectedEffect::jaw_open;
  if (name == "visible_roi") return ExpectedEffect::visible_roi;
  return std::nullopt;
}

void read_executable_expected(const std::vector<Clingo::Symbol>& brave, std::vector<Action>& actions) {
  for (const Clingo::Symbol& s : brave) {
    if (!is_function(s, "executable_expected", 2) || s.arguments()[0].type() != Clingo::SymbolType::Function)
      continue;
    const Clingo::Symbol term = s.arguments()[0];
    const auto args = term.arguments();
    const std::optional<Arm> arm = args.empty() ? std::nullopt : arm_of(args[0]);
    const std::optional<BlockId> block = args.size() == 2 ? block_of(args[1]) : std::nullopt;
    const std::optional<ExpectedEffect> effect = expected_effect_of(s.arguments()[1]);
    for (Action& a : actions) {
      if (arm && effect && a.arm == *arm && std::string_view(to_string(a.kind)) == term.name() &&
          a.block == block)
        a.expected.push_back(*effect);
    }
  }
}

namespace {

/// The blocks that fras's actions on an arm's grasp point, on the grasp held since the observation
/// and on the ROI leave implicit (asp/actions.lp): reach_target(A,T) with target(A,B) is
/// reach(A,B,T), pull_held(A,T) pulls the block in_hand(A,B) of the observation, move_to_roi(A,T)
/// moves over the block above the ROI.
struct ImplicitBlocks {
  std::array<std::optional<BlockId>, 2> target;
  std::array<std::optional<BlockId>, 2> held;
  std::optional<BlockId> roi;
};

ImplicitBlocks implicit_blocks(const std::vector<Clingo::Symbol>& symbols, const ContextView& view) {
  ImplicitBlocks blocks;
  for (const Clingo::Symbol& s : symbols) {
    if (s.type() == Clingo::SymbolType::Function && std::string_view(s.name()) == "target" &&
        s.arguments().size() == 2) {
      if (const std::optional<Arm> arm = arm_of(s.arguments()[0]))
        blocks.target[arm_index(*arm)] = block_of(s.arguments()[1]);
    }
  }
  for (Arm arm : kArms) blocks.held[arm_index(arm)] = view.arms[arm_index(arm)].in_hand;
  blocks.roi = view.roi_block();
  return blocks;
}

/// An action atom of the answer set. fras's encoding shows the CLI reader pull/3 and move/3 beside
/// pull_held/2 and move_to_roi/2 where it can: the driver reads the latter only (`fras_encoding`).
std::optional<Action> action_of(Clingo::Symbol s, const ImplicitBlocks& blocks, bool fras_encoding) {
  if (s.type() != Clingo::SymbolType::Function) return std::nullopt;
  const std::string_view name = s.name();
  const auto args = s.arguments();
  Action a;
  if (name == "release" && args.size() == 2) {
    a.kind = ActionKind::release;
  } else if (args.size() == 2 && (name == "pull_held" || name == "move_to_roi")) {
    const std::optional<Arm> arm = arm_of(args[0]);
    if (!arm) return std::nullopt;
    a.kind = name == "pull_held" ? ActionKind::pull : ActionKind::move;
    a.block = name == "pull_held" ? blocks.held[arm_index(*arm)] : blocks.roi;
    if (!a.block) return std::nullopt;
  } else if (args.size() == 3 && (name == "reach" || name == "grasp" || name == "pull" || name == "move")) {
    if (fras_encoding) return std::nullopt;
    a.kind = name == "reach"   ? ActionKind::reach
             : name == "grasp" ? ActionKind::grasp
             : name == "pull"  ? ActionKind::pull
                               : ActionKind::move;
    a.block = block_of(args[1]);
  } else if (args.size() == 2 &&
             (name == "reach_target" || name == "grasp_target" || name == "pull_target")) {
    a.kind = name == "reach_target"   ? ActionKind::reach
             : name == "grasp_target" ? ActionKind::grasp
                                      : ActionKind::pull;
    if (const std::optional<Arm> arm = arm_of(args[0])) a.block = blocks.target[arm_index(*arm)];
    if (!a.block) return std::nullopt;
  } else {
    return std::nullopt;
  }
  const std::optional<Arm> arm = arm_of(args[0]);
  if (!arm || args.back().type() != Clingo::SymbolType::Number) return std::nullopt;
  a.arm = *arm;
  a.step = args.back().number();
  return a;
}

/// One shown atom into the plan: its action, its text (in the paper's actions: pull_held(A,T) as
/// pull(A,B,T), move_to_roi(A,T) as move(A,R,T), whether or not the Control could also show
/// those), the re-plan kind of replan_kind/1 and the status of no_plan/0.
void read_atom(Clingo::Symbol s, const ImplicitBlocks& blocks, bool fras_encoding, Plan& plan) {
  const std::optional<Action> a = action_of(s, blocks, fras_encoding);
  if (a) plan.actions.push_back(*a);
  const std::string_view name = s.type() == Clingo::SymbolType::Function ? s.name() : "";
  const bool implicit = fras_encoding && (name == "pull_held" || name == "move_to_roi");
  const bool shown_explicit =
      fras_encoding && (name == "pull" || name == "move") && s.arguments().size() == 3;
  if (implicit && a) {
    plan.atoms.push_back(action_atom(*a));
  } else if (!shown_explicit) {
    plan.atoms.push_back(s.to_string());
  }
  if (name == "replan_kind" && s.arguments().size() == 1 &&
      s.arguments()[0].type() == Clingo::SymbolType::Function) {
    const std::string_view kind = s.arguments()[0].name();
    if (kind == "lateral") plan.replan_kind = ReplanKind::lateral;
    if (kind == "regrasp") plan.replan_kind = ReplanKind::regrasp;
  }
  if (name == "no_plan") {
    plan.status = PlanStatus::no_plan;
    const bool held = s.arguments().size() == 1 && s.arguments()[0].type() == Clingo::SymbolType::Function &&
                      std::string_view(s.arguments()[0].name()) == "best_predicted_held";
    plan.reason =
        held ? "the best predicted grasp is held: its pull ended (at the force limit or at h) and "
               "no admissible grasp point is predicted to uncover more of the ROI (asp/predictive.lp)"
             : "no admissible grasp point: every reachable block is fixed (close to an AP), failed "
               "or just released, and the current grasp can neither be pulled nor moved";
  }
}

}  // namespace

void read_model(const ModelCollector& collector, const ContextView& view, bool fras_encoding,
                const SearchOutcome& outcome, Plan& plan) {
  const auto symbols = collector.symbols();
  const ImplicitBlocks blocks = implicit_blocks(symbols, view);
  for (const Clingo::Symbol& s : symbols) read_atom(s, blocks, fras_encoding, plan);
  // pull_trajectory(B,T) of asp/predictive.lp: the shape of the pull of block B.
  for (const Clingo::Symbol& s : symbols) {
    if (s.type() != Clingo::SymbolType::Function || std::string_view(s.name()) != "pull_trajectory" ||
        s.arguments().size() != 2 || s.arguments()[1].type() != Clingo::SymbolType::Function)
      continue;
    const std::optional<BlockId> block = block_of(s.arguments()[0]);
    for (Action& a : plan.actions) {
      if (a.kind == ActionKind::pull && a.block == block)
        a.trajectory = pull_trajectory_from_string(s.arguments()[1].name());
    }
  }
  // expected(T,F) of asp/actions.lp: what the action at step T is expected to make hold.
  for (const Clingo::Symbol& s : symbols) {
    if (!is_function(s, "expected", 2) || s.arguments()[0].type() != Clingo::SymbolType::Number) continue;
    const std::optional<ExpectedEffect> effect = expected_effect_of(s.arguments()[1]);
    for (Action& a : plan.actions) {
      if (effect && a.step == s.arguments()[0].number()) a.expected.push_back(*effect);
    }
  }
  std::sort(plan.atoms.begin(), plan.atoms.end());
  std::sort(plan.actions.begin(), plan.actions.end(),
            [](const Action& a, const Action& b) { return a.step < b.step; });
  for (int64_t c : collector.cost()) plan.objective.push_back(c);
  // A plan without a preference to weigh (e.g. a lateral move) is optimal as soon as found.
  plan.optimal = outcome.exhausted || (!outcome.timed_out && plan.objective.empty());
  if (plan.reason.empty()) plan.status = plan.actions.empty() ? PlanStatus::goal_reached : PlanStatus::found;
}

}  // namespace fras::reasoner::detail
