#include "reasoner/reasoner.hpp"

#include "core/errors.hpp"
#include "reasoner/explanation.hpp"

#include <fmt/format.h>
#include <clingo.hh>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <thread>

namespace fras::reasoner {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kMaxHorizon = 64;

/// clingo 5.4 is not safe for Controls used at the same time in several threads: the ground
/// callback of one Control can be called for another (potassco/clingo#412) and the symbol table
/// can hand out wrong symbols under concurrent inserts (potassco/clingo#641); both were seen here
/// in campaigns on 2 threads. Every use of clingo in this process holds this lock; planning is a
/// small share of an episode, so campaign threads lose little by it.
std::mutex& clingo_mutex() {
  static std::mutex mutex;
  return mutex;
}

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// The knowledge-base files of each encoding, in load order; asp/incmode.lp only drives the CLI.
/// asp/prepared.lp (the externals that let the steps be ground before the observation) is loaded
/// on its own.
std::vector<std::filesystem::path> kb_files(const std::filesystem::path& dir, Encoding encoding) {
  if (encoding == Encoding::paper) return {dir / "baseline" / "paper.lp"};
  return {dir / "domain.lp", dir / "actions.lp", dir / "recovery.lp", dir / "goal.lp"};
}

/// Parses the knowledge-base files into statements, each file from `#program base.` on and without
/// `#include <incmode>.` (the driver runs the incremental loop itself). The caller holds
/// clingo_mutex(). @throws InputError naming the file, line and column of a syntax error.
std::vector<Clingo::AST::Statement> parse_kb(const std::vector<std::filesystem::path>& files) {
  std::vector<Clingo::AST::Statement> statements;
  for (const auto& file : files) {
    std::ifstream in(file);
    if (!in) throw InputError(fmt::format("{}: cannot read the knowledge base file", file.string()));
    // On the first line, so that clingo's line numbers are the file's.
    std::string text = "#program base. ";
    std::string line;
    while (std::getline(in, line)) {
      if (line.find("#include <incmode>") == std::string::npos) text += line;
      text += '\n';
    }
    std::vector<std::string> messages;
    try {
      Clingo::parse_program(
          text.c_str(), [&statements](const Clingo::AST::Statement& s) { statements.push_back(s); },
          [&messages](Clingo::WarningCode, char const* message) { messages.emplace_back(message); });
    } catch (const std::exception& e) {
      std::string message = messages.empty() ? e.what() : messages.front();
      if (message.starts_with("<string>:")) message = message.substr(9);  // clingo's name for the text
      if (const auto at = message.find(": error: "); at != std::string::npos) message.erase(at + 1, 7);
      std::replace(message.begin(), message.end(), '\n', ' ');
      while (!message.empty() && message.back() == ' ') message.pop_back();
      throw InputError(fmt::format("{}:{}", file.string(), message));
    }
  }
  return statements;
}

Clingo::Symbol arm_symbol(Arm arm) {
  return Clingo::Function(arm_name(arm), {});
}
Clingo::Symbol block_symbol(BlockId b) {
  return Clingo::Function("b", {Clingo::Number(b.i), Clingo::Number(b.j)});
}

std::optional<BlockId> block_of(Clingo::Symbol s) {
  if (s.type() != Clingo::SymbolType::Function || std::string_view(s.name()) != "b" ||
      s.arguments().size() != 2) {
    return std::nullopt;
  }
  const auto args = s.arguments();
  if (args[0].type() != Clingo::SymbolType::Number || args[1].type() != Clingo::SymbolType::Number)
    return std::nullopt;
  return BlockId{args[0].number(), args[1].number()};
}
std::optional<Arm> arm_of(Clingo::Symbol s) {
  if (s.type() != Clingo::SymbolType::Function || !s.arguments().empty()) return std::nullopt;
  const std::string_view name = s.name();
  if (name == "psm1") return Arm::psm1;
  if (name == "psm2") return Arm::psm2;
  return std::nullopt;
}

/// A ground, plain term: a symbol, a negated number or a function of such terms. Intervals,
/// pools, variables and arithmetic are refused: `grid(1..1000000000).` expands at grounding.
bool plain_term(const Clingo::AST::Term& term) {
  if (term.data.is<Clingo::Symbol>()) return true;
  if (term.data.is<Clingo::AST::Function>()) {
    const auto& f = term.data.get<Clingo::AST::Function>();
    return !f.external && std::all_of(f.arguments.begin(), f.arguments.end(), plain_term);
  }
  if (term.data.is<Clingo::AST::UnaryOperation>()) {
    const auto& u = term.data.get<Clingo::AST::UnaryOperation>();
    return u.unary_operator == Clingo::AST::UnaryOperator::Minus && u.argument.data.is<Clingo::Symbol>();
  }
  return false;
}

/// An exported context holds ground facts only (write_context_file). Anything else would run with
/// the knowledge base: a recursive rule such as `p(X+1) :- p(X).` grounds forever (found by
/// fuzz/fuzz_context.cpp). @throws InputError naming the line of the first other statement.
void require_ground_facts(const std::string& facts) {
  std::string problem;
  std::vector<std::string> messages;
  try {
    Clingo::parse_program(
        facts.c_str(),
        [&problem](const Clingo::AST::Statement& s) {
          if (!problem.empty() || s.data.is<Clingo::AST::Program>()) return;
          bool fact = false;
          if (s.data.is<Clingo::AST::Rule>()) {
            const auto& rule = s.data.get<Clingo::AST::Rule>();
            if (rule.body.empty() && rule.head.data.is<Clingo::AST::Literal>()) {
              const auto& literal = rule.head.data.get<Clingo::AST::Literal>();
              fact = literal.sign == Clingo::AST::Sign::None && literal.data.is<Clingo::AST::Term>() &&
                     plain_term(literal.data.get<Clingo::AST::Term>());
            }
          }
          if (!fact) {
            problem = fmt::format(
                "line {}: expected a ground fact such as grid(7). (no rules, variables, "
                "intervals, pools or directives)",
                s.location.begin_line());
          }
        },
        [&messages](Clingo::WarningCode, char const* message) { messages.emplace_back(message); });
  } catch (const std::exception& e) {
    std::string message = messages.empty() ? e.what() : messages.front();
    std::replace(message.begin(), message.end(), '\n', ' ');
    throw InputError(fmt::format("context facts do not parse: {}", message));
  }
  if (!problem.empty()) throw InputError("context facts: " + problem);
}

/// The exported facts read back into a view (for the explanation and the externals).
ContextView view_of_facts(const std::string& facts) {
  require_ground_facts(facts);
  std::vector<std::string> messages;
  Clingo::Control ctl({"--warn=none"},
                      [&messages](Clingo::WarningCode, char const* m) { messages.emplace_back(m); });
  try {
    ctl.add("base", {}, facts.c_str());
    ctl.ground({{"base", {}}});
  } catch (const std::exception& e) {
    throw InputError(
        fmt::format("context facts do not parse: {}", messages.empty() ? e.what() : messages.front()));
  }
  ContextView view;
  for (auto it = ctl.symbolic_atoms().begin(); it != ctl.symbolic_atoms().end(); ++it) {
    const Clingo::Symbol s = it->symbol();
    if (s.type() != Clingo::SymbolType::Function) continue;
    const std::string_view name = s.name();
    const auto args = s.arguments();
    if (name == "grid" && args.size() == 1)
      view.grid = args[0].type() == Clingo::SymbolType::Number ? args[0].number() : -1;
    if (name == "visible_roi" && args.empty()) view.visible_roi = true;
    if (name == "ignore_aps" && args.empty()) view.ignore_aps = true;
  }
  // At most awareness.grid's largest value: N² blocks are allocated below.
  if (view.grid < 1 || view.grid > 64) {
    throw InputError(fmt::format("context facts: expected grid(N) with N in 1..64, got {}", view.grid));
  }
  view.blocks.resize(static_cast<std::size_t>(view.grid * view.grid));
  std::vector<bool> present(view.blocks.size(), false);
  auto block_at = [&view, &present](Clingo::Symbol term) -> BlockView* {
    const std::optional<BlockId> id = block_of(term);
    if (!id || id->i < 1 || id->j < 1 || id->i > view.grid || id->j > view.grid) return nullptr;
    const std::size_t k = static_cast<std::size_t>((id->j - 1) * view.grid + (id->i - 1));
    present[k] = true;
    view.blocks[k].id = *id;
    return &view.blocks[k];
  };
  bool has_ap_sum = false;
  for (auto it = ctl.symbolic_atoms().begin(); it != ctl.symbolic_atoms().end(); ++it) {
    const Clingo::Symbol s = it->symbol();
    if (s.type() != Clingo::SymbolType::Function) continue;
    const std::string_view name = s.name();
    const auto args = s.arguments();
    auto number = [&args](std::size_t k) {
      return args[k].type() == Clingo::SymbolType::Number ? args[k].number() : -1;
    };
    if (name == "block" && args.size() == 1) {
      block_at(args[0]);
    } else if (name == "block_point" && args.size() == 4) {
      if (BlockView* b = block_at(args[0])) {
        b->x_mm = number(1), b->y_mm = number(2), b->z_mm = number(3);
      }
    } else if (name == "fixed" && args.size() == 1) {
      if (BlockView* b = block_at(args[0])) b->fixed = true;
    } else if (name == "above_roi" && args.size() == 1) {
      if (BlockView* b = block_at(args[0])) b->above_roi = true;
    } else if (name == "failed" && args.size() == 1) {
      if (BlockView* b = block_at(args[0])) b->failed = true;
    } else if (name == "reachable" && args.size() == 2) {
      if (BlockView* b = block_at(args[1])) b->reachable_by = arm_of(args[0]);
    } else if (name == "clearance" && args.size() == 2) {
      if (BlockView* b = block_at(args[0])) b->clearance_mm = number(1);
    } else if (name == "roi_distance" && args.size() == 2) {
      if (BlockView* b = block_at(args[0])) b->roi_distance_mm = number(1);
    } else if (name == "ap_distance_sum" && args.size() == 2) {
      if (BlockView* b = block_at(args[0])) b->ap_distance_sum_mm = number(1), has_ap_sum = true;
    } else if ((name == "at" || name == "in_hand") && args.size() == 2) {
      const std::optional<Arm> arm = arm_of(args[0]);
      const std::optional<BlockId> id = block_of(args[1]);
      if (arm && id) (name == "at" ? view.arms[arm_index(*arm)].at : view.arms[arm_index(*arm)].in_hand) = id;
    } else if ((name == "closed_gripper" || name == "max_height" || name == "moved") && args.size() == 1) {
      if (const std::optional<Arm> arm = arm_of(args[0])) {
        ArmView& a = view.arms[arm_index(*arm)];
        (name == "closed_gripper" ? a.closed_gripper : name == "max_height" ? a.max_height : a.moved) = true;
      }
    }
  }
  for (std::size_t k = 0; k < present.size(); ++k) {
    if (!present[k]) {
      throw InputError(fmt::format("context facts: grid({}) but block b({},{}) is missing", view.grid,
                                   k % static_cast<std::size_t>(view.grid) + 1,
                                   k / static_cast<std::size_t>(view.grid) + 1));
    }
  }
  bool any_fixed = false;
  for (const BlockView& b : view.blocks) any_fixed = any_fixed || b.fixed;
  for (BlockView& b : view.blocks) {
    if (!has_ap_sum) b.ap_distance_sum_mm = ap_distance_sum_mm(view, b);
    if (!any_fixed) continue;
    b.nearest_ap_mm = INT32_MAX;
    for (const BlockView& o : view.blocks) {
      if (o.fixed) b.nearest_ap_mm = std::min(b.nearest_ap_mm, rounded_distance_mm(b, o));
    }
  }
  return view;
}

/// ap_distance_sum/2 lines for a view.
std::string ap_sum_facts(const ContextView& view) {
  std::string out;
  for (const BlockView& b : view.blocks) {
    out += fmt::format("ap_distance_sum({},{}).\n", block_term(b.id), b.ap_distance_sum_mm);
  }
  return out;
}

/// Collects the models of one solve call; clingo calls on_model from its solving thread.
class ModelCollector : public Clingo::SolveEventHandler {
 public:
  /// `watched`: atoms whose truth in the last model is kept (watched_true()).
  explicit ModelCollector(std::vector<Clingo::Symbol> watched = {}) : watched_(std::move(watched)) {}

  bool on_model(Clingo::Model& model) override {
    std::lock_guard<std::mutex> lock(mutex_);
    symbols_ = model.symbols(Clingo::ShowType::Shown);
    cost_ = model.cost();
    watched_true_.clear();
    for (const Clingo::Symbol& atom : watched_) {
      if (model.contains(atom)) watched_true_.push_back(atom);
    }
    ++models_;
    return true;
  }
  std::vector<Clingo::Symbol> watched_true() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return watched_true_;
  }
  int models() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return models_;
  }
  std::vector<Clingo::Symbol> symbols() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return symbols_;
  }
  std::vector<int64_t> cost() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return cost_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Clingo::Symbol> symbols_;
  std::vector<int64_t> cost_;
  std::vector<Clingo::Symbol> watched_;
  std::vector<Clingo::Symbol> watched_true_;
  int models_ = 0;
};

/// The atoms admissible(A,B) of asp/domain.lp that the ground program holds (those that may be
/// true), for the model to say which are.
std::vector<Clingo::Symbol> admissible_candidates(const Clingo::Control& ctl) {
  std::vector<Clingo::Symbol> atoms;
  const Clingo::SymbolicAtoms symbolic = ctl.symbolic_atoms();
  for (auto it = symbolic.begin(Clingo::Signature("admissible", 2)); it != symbolic.end(); ++it) {
    atoms.push_back(it->symbol());
  }
  return atoms;
}

/// The blocks of the true admissible(A,B) atoms.
std::vector<BlockId> admissible_blocks(const std::vector<Clingo::Symbol>& atoms) {
  std::vector<BlockId> blocks;
  blocks.reserve(atoms.size());
  for (const Clingo::Symbol& atom : atoms) {
    if (const std::optional<BlockId> b = block_of(atom.arguments()[1])) blocks.push_back(*b);
  }
  return blocks;
}

/// The blocks that fras's actions on an arm's grasp point, on the grasp held since the observation
/// and on the ROI leave implicit (asp/actions.lp): reach_target(A,T) with target(A,B) is
/// reach(A,B,T), pull_held(A,T) pulls the block in_hand(A,B) of the observation, move_to_roi(A,T)
/// moves over the block above the ROI.
struct ImplicitBlocks {
  std::array<std::optional<BlockId>, 2> target;
  std::array<std::optional<BlockId>, 2> held;
  std::optional<BlockId> roi;
};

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

/// The observed arm facts and the two flags of a view as atoms: closed_gripper(A), max_height(A),
/// moved(A), at(A,B), in_hand(A,B), visible_roi, ignore_aps.
std::vector<Clingo::Symbol> arm_atoms(const ContextView& view) {
  using Clingo::Function;
  std::vector<Clingo::Symbol> atoms;
  for (Arm arm : kArms) {
    const ArmView& a = view.arms[arm_index(arm)];
    if (a.closed_gripper) atoms.push_back(Function("closed_gripper", {arm_symbol(arm)}));
    if (a.max_height) atoms.push_back(Function("max_height", {arm_symbol(arm)}));
    if (a.moved) atoms.push_back(Function("moved", {arm_symbol(arm)}));
    if (a.at) atoms.push_back(Function("at", {arm_symbol(arm), block_symbol(*a.at)}));
    if (a.in_hand) atoms.push_back(Function("in_hand", {arm_symbol(arm), block_symbol(*a.in_hand)}));
  }
  if (view.visible_roi) atoms.push_back(Function("visible_roi", {}));
  if (view.ignore_aps) atoms.push_back(Function("ignore_aps", {}));
  return atoms;
}

/// The observation for a fresh Control of the fras encoding, handed to the grounder as symbols
/// through clingo's external functions (`block(B) :- B = @block().`), one rule per observed
/// predicate. Text facts would cost clingo a parse and a rewrite per statement at every plan (a
/// quarter of a plan's time on a 10 × 10 grid); these rules are parsed once per Reasoner and are
/// part of the Control prepared ahead. The ground program is the same as for the context facts of
/// context_facts() (the agreement with the clingo CLI is tested).
constexpr std::array<std::pair<std::string_view, int>, 16> kObserved{{
    {"grid", 1},
    {"block", 1},
    {"fixed", 1},
    {"above_roi", 1},
    {"failed", 1},
    {"reachable", 2},
    {"clearance", 2},
    {"roi_distance", 2},
    {"ap_distance_sum", 2},
    {"closed_gripper", 1},
    {"max_height", 1},
    {"moved", 1},
    {"at", 2},
    {"in_hand", 2},
    {"visible_roi", 0},
    {"ignore_aps", 0},
}};

std::string observation_rules() {
  std::string rules;
  for (const auto& [name, arity] : kObserved) {
    rules += arity == 0   ? fmt::format("{} :- 1 = @{}().\n", name, name)
             : arity == 1 ? fmt::format("{}(X) :- X = @{}().\n", name, name)
                          : fmt::format("{}(X,Y) :- (X,Y) = @{}().\n", name, name);
  }
  return rules;
}

struct Observation {
  std::array<std::vector<Clingo::Symbol>, kObserved.size()> values;  ///< of @name(), as kObserved

  std::vector<Clingo::Symbol>& of(std::string_view name) {
    for (std::size_t k = 0; k < kObserved.size(); ++k) {
      if (kObserved[k].first == name) return values[k];
    }
    throw std::logic_error(fmt::format("observation: no predicate {}", name));
  }
  void serve(const char* name, Clingo::SymbolSpanCallback& report) const {
    for (std::size_t k = 0; k < kObserved.size(); ++k) {
      if (kObserved[k].first == name) return report({values[k].data(), values[k].size()});
    }
    throw std::runtime_error(fmt::format("no external function @{}", name));
  }
};

Observation observation_of(const ContextView& view, bool with_sums) {
  using Clingo::Function;
  using Clingo::Number;
  auto pair = [](Clingo::Symbol a, Clingo::Symbol b) {
    const std::array<Clingo::Symbol, 2> args{a, b};
    return Function("", {args.data(), args.size()});
  };
  Observation obs;
  obs.of("grid").push_back(Number(view.grid));
  auto& blocks = obs.of("block");
  auto& reachable = obs.of("reachable");
  auto& fixed = obs.of("fixed");
  auto& above = obs.of("above_roi");
  auto& failed = obs.of("failed");
  auto& clearance = obs.of("clearance");
  auto& roi = obs.of("roi_distance");
  auto& sums = obs.of("ap_distance_sum");
  for (const BlockView& b : view.blocks) {
    const Clingo::Symbol term = block_symbol(b.id);
    blocks.push_back(term);
    if (b.reachable_by) reachable.push_back(pair(arm_symbol(*b.reachable_by), term));
    if (b.fixed) fixed.push_back(term);
    if (b.above_roi) above.push_back(term);
    if (b.failed) failed.push_back(term);
    if (b.clearance_mm >= 0) clearance.push_back(pair(term, Number(b.clearance_mm)));
    if (b.roi_distance_mm >= 0) roi.push_back(pair(term, Number(b.roi_distance_mm)));
    if (with_sums) sums.push_back(pair(term, Number(b.ap_distance_sum_mm)));
  }
  for (const Clingo::Symbol& atom : arm_atoms(view)) {
    const auto args = atom.arguments();
    obs.of(atom.name())
        .push_back(args.empty()       ? Number(1)
                   : args.size() == 1 ? args[0]
                                      : pair(args[0], args[1]));
  }
  return obs;
}

}  // namespace

const char* to_string(Encoding encoding) {
  return encoding == Encoding::fras ? "fras" : "paper";
}

Encoding encoding_from_string(const std::string& name) {
  if (name == "fras") return Encoding::fras;
  if (name == "paper") return Encoding::paper;
  throw InputError(fmt::format("--encoding: expected fras or paper, got '{}'", name));
}
std::filesystem::path default_asp_dir() {
  if (const char* env = std::getenv("FRAS_ASP_DIR"); env && *env) return env;
  if (std::filesystem::exists(std::filesystem::path(FRAS_ASP_BUILD_DIR) / "domain.lp"))
    return FRAS_ASP_BUILD_DIR;
  return FRAS_ASP_INSTALL_DIR;
}

std::string context_facts(const Context& context, const ReasonerConfig& config) {
  const int cap = static_cast<int>(std::lround(config.clearance_cap_mm));
  return context_to_asp(context, cap) + ap_sum_facts(view_of(context, cap));
}

void write_context_file(const std::filesystem::path& path, const Context& context,
                        const ReasonerConfig& config) {
  std::ofstream out(path);
  if (!out) throw InputError(fmt::format("{}: cannot write the context file", path.string()));
  out << "% fras context (current step), for: fras plan --context " << path.filename().string()
      << "  or  clingo asp/*.lp " << path.filename().string() << "\n% clearance capped at "
      << std::lround(config.clearance_cap_mm) << " mm; distances in whole mm\n";
  for (const std::string& line :
       describe_context(view_of(context, static_cast<int>(std::lround(config.clearance_cap_mm))))) {
    out << "% " << line << '\n';
  }
  out << context_facts(context, config);
  if (!out) throw InputError(fmt::format("{}: writing the context file failed", path.string()));
}

/// Interrupts a solve at its deadline. One thread per Reasoner, asleep between plans: starting a
/// thread per plan cost 60 µs, 3% of a re-plan.
class Watchdog {
 public:
  Watchdog() : thread_([this] { watch(); }) {}
  ~Watchdog() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  /// Watches `ctl` until `deadline` while alive; once destroyed, `ctl` is never touched again.
  class Armed {
   public:
    Armed(Watchdog& dog, Clingo::Control& ctl, Clock::time_point deadline) : dog_(dog) {
      {
        const std::lock_guard<std::mutex> lock(dog_.mutex_);
        dog_.target_ = &ctl;
        dog_.deadline_ = deadline;
      }
      dog_.cv_.notify_all();
    }
    ~Armed() {
      const std::lock_guard<std::mutex> lock(dog_.mutex_);
      dog_.target_ = nullptr;
    }
    Armed(const Armed&) = delete;
    Armed& operator=(const Armed&) = delete;

   private:
    Watchdog& dog_;
  };

 private:
  void watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      if (target_ == nullptr) {
        cv_.wait(lock);
      } else if (Clock::now() >= deadline_) {
        target_->interrupt();  // thread-safe in clingo; the lock keeps the Control alive
        target_ = nullptr;
      } else {
        cv_.wait_until(lock, deadline_);
      }
    }
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  Clingo::Control* target_ = nullptr;
  Clock::time_point deadline_;
  bool stop_ = false;
  std::thread thread_;  // last: started once the members above exist
};

/// Builds the fresh Control of the next plan in its own thread, after each plan (while the arms
/// move): a Control with the knowledge base added and its steps ground, ready for the observation
/// (Impl::prepared_control). The build takes clingo_mutex() like every use of clingo, so it never
/// runs during a plan; a plan that finds none ready builds its own.
class Prepared {
 public:
  explicit Prepared(std::function<std::unique_ptr<Clingo::Control>()> build)
      : build_(std::move(build)), thread_([this] { work(); }) {}
  ~Prepared() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
    const std::lock_guard<std::mutex> lock(clingo_mutex());
    ready_.reset();
    retired_.clear();
  }
  Prepared(const Prepared&) = delete;
  Prepared& operator=(const Prepared&) = delete;

  /// The prepared Control, or null when none is ready. The caller holds clingo_mutex().
  std::unique_ptr<Clingo::Control> take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return std::move(ready_);
  }
  /// Asks for the next one; `used`, the Control of the plan just made, is destroyed by the thread
  /// too (a quarter of a millisecond that the caller no longer waits for). The caller holds
  /// clingo_mutex().
  void request(std::unique_ptr<Clingo::Control> used) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (used) retired_.push_back(std::move(used));
      wanted_ = true;
    }
    cv_.notify_all();
  }
  /// Returns once no Control is being or waiting to be built. The caller holds no clingo lock.
  void await() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return !wanted_ && !building_; });
  }
  double last_build_ms() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return build_ms_;
  }

 private:
  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      cv_.wait(lock, [this] { return stop_ || wanted_; });
      if (stop_) return;
      wanted_ = false;
      building_ = true;
      lock.unlock();
      std::unique_ptr<Clingo::Control> ctl;
      double ms = 0.0;
      {
        const std::lock_guard<std::mutex> clingo(clingo_mutex());
        std::vector<std::unique_ptr<Clingo::Control>> used;
        {
          const std::lock_guard<std::mutex> relock(mutex_);
          used.swap(retired_);
        }
        used.clear();
        const auto start = Clock::now();
        ctl = build_();
        ms = ms_since(start);
        if (ctl && ready_) ready_.reset();  // not taken: replaced (under the clingo lock)
      }
      lock.lock();
      ready_ = std::move(ctl);
      build_ms_ = ms;
      building_ = false;
      cv_.notify_all();
    }
  }

  std::function<std::unique_ptr<Clingo::Control>()> build_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::unique_ptr<Clingo::Control> ready_;
  std::vector<std::unique_ptr<Clingo::Control>> retired_;  ///< used ones, to destroy
  bool wanted_ = false;
  bool building_ = false;
  bool stop_ = false;
  double build_ms_ = 0.0;
  std::thread thread_;  // last: started once the members above exist
};

struct Reasoner::Impl {
  ReasonerConfig config;
  Encoding encoding;
  std::unique_ptr<Watchdog> watchdog = std::make_unique<Watchdog>();
  /// The knowledge base, parsed once: adding the statements to a Control costs a third of adding
  /// the text (0.18 against 0.54 ms at every plan, measured), since clingo's parser runs only once.
  std::vector<Clingo::AST::Statement> kb;

  /// The rules of observation_rules(), parsed once too (fras's encoding).
  std::vector<Clingo::AST::Statement> observation;
  /// asp/prepared.lp, parsed once: the externals through which the steps are ground first.
  std::vector<Clingo::AST::Statement> interface;
  /// The Control of the next plan from an observation (fras's encoding, prepare_ahead).
  std::unique_ptr<Prepared> prepared;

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
  /// A fresh Control for an observation, built in the plan's call: the knowledge base and the
  /// observation rules added and rewritten (a ground call without parts); the plan grounds base,
  /// check(0) and its steps in one call. The caller holds clingo_mutex().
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
  /// Control that grounds everything in the call (BENCHMARKS.md). The caller holds clingo_mutex().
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
  std::vector<std::string> control_args;

  int grounded_horizon = -1;  ///< the steps the Control of the running plan holds

  std::unique_ptr<Clingo::Control> make_control() const {
    std::vector<const char*> args;
    for (const std::string& a : control_args) args.push_back(a.c_str());
    return std::make_unique<Clingo::Control>(Clingo::StringSpan{args.data(), args.size()},
                                             [](Clingo::WarningCode, char const*) {});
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
    static const std::array<Clingo::Symbol, kMaxHorizon + 1> numbers = [] {
      std::array<Clingo::Symbol, kMaxHorizon + 1> n;
      for (int k = 0; k <= kMaxHorizon; ++k) n[static_cast<std::size_t>(k)] = Clingo::Number(k);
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

  /// One solve; the watchdog of run() interrupts it at the deadline. Returns whether it ended by
  /// itself (not interrupted).
  bool solve(Clingo::Control& ctl, ModelCollector& collector, Plan& plan, bool& exhausted) {
    const auto start = Clock::now();
    auto handle = ctl.solve(Clingo::SymbolicLiteralSpan{}, &collector, false, false);
    const Clingo::SolveResult result = handle.get();
    exhausted = !result.is_interrupted() && result.is_exhausted();
    plan.solve_ms += ms_since(start);
    return !result.is_interrupted();
  }

  /// `facts`: the observation as text (a context file, or the paper's encoding); `obs`: as symbols.
  Plan run(const ContextView& view, const std::string* facts, const Observation* obs = nullptr) {
    const auto start = Clock::now();
    check_view(view);
    Plan plan;
    std::unique_ptr<Clingo::Control> fresh;
    const auto g0 = Clock::now();
    bool ahead = false;  // a Control prepared ahead: check(0) and the steps are ground
    if (obs) {
      if (prepared) fresh = prepared->take();
      ahead = fresh != nullptr;
      if (!fresh) fresh = observation_control();
    } else {
      fresh = make_control();
      add_kb(*fresh, false);
      fresh->add("base", {}, facts ? facts->c_str() : "");
    }
    Clingo::Control* ctl = fresh.get();
    if (facts && encoding == Encoding::fras && config.objective == Objective::paper &&
        facts->find("ap_distance_sum(") == std::string::npos) {
      ctl->add("base", {}, ap_sum_facts(view).c_str());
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
      ctl->ground(parts, [obs](Clingo::Location, char const* name, Clingo::SymbolSpan,
                               Clingo::SymbolSpanCallback report) { obs->serve(name, report); });
    } else {
      ctl->ground(parts);
    }
    plan.ground_ms += ms_since(g0);

    // The deadline: the watchdog interrupts the solve running at that moment (or the next one at
    // its start); grounding is not interruptible.
    const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double, std::milli>(config.deadline_ms));
    const Watchdog::Armed armed(*watchdog, *ctl, deadline);

    // admissible/2 of fras's encoding, for the explanation's runner-up (the paper's has none).
    ModelCollector collector(encoding == Encoding::fras ? admissible_candidates(*ctl)
                                                        : std::vector<Clingo::Symbol>{});
    bool exhausted = false;
    bool timed_out = false;
    int horizon = 0;
    for (horizon = 0; horizon <= config.max_horizon; ++horizon) {
      if (horizon > grounded_horizon) {
        const auto step_start = Clock::now();
        std::vector<Clingo::Part> step_parts;
        add_steps(step_parts, horizon, horizon);
        ctl->ground(step_parts);
        plan.ground_ms += ms_since(step_start);
        grounded_horizon = horizon;
      }
      assign_horizon(*ctl, horizon, grounded_horizon);
      const bool finished = Clock::now() < deadline && solve(*ctl, collector, plan, exhausted);
      if (collector.models() > 0) {
        timed_out = !finished;
        break;
      }
      if (!finished) {
        timed_out = true;
        break;
      }
    }
    plan.horizon = std::min(horizon, config.max_horizon);
    if (collector.models() == 0) {
      plan.status = PlanStatus::no_plan;
      plan.reason =
          timed_out ? fmt::format("deadline of {} ms reached before any plan was found", config.deadline_ms)
                    : fmt::format("no plan reaches a visible ROI within {} steps", config.max_horizon);
    } else {
      const auto symbols = collector.symbols();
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
      const bool fras_encoding = encoding == Encoding::fras;
      for (const Clingo::Symbol& s : symbols) {
        const std::optional<Action> a = action_of(s, blocks, fras_encoding);
        if (a) plan.actions.push_back(*a);
        // The answer set in the paper's actions: pull_held(A,T) as pull(A,B,T), move_to_roi(A,T)
        // as move(A,R,T) (whether or not the Control could also show those).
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
          plan.reason =
              "no admissible grasp point: every reachable block is fixed (close to an AP), failed or "
              "just released, and the current grasp can neither be pulled nor moved";
        }
      }
      std::sort(plan.atoms.begin(), plan.atoms.end());
      std::sort(plan.actions.begin(), plan.actions.end(),
                [](const Action& a, const Action& b) { return a.step < b.step; });
      for (int64_t c : collector.cost()) plan.objective.push_back(c);
      // A plan without a preference to weigh (e.g. a lateral move) is optimal as soon as found.
      plan.optimal = exhausted || (!timed_out && plan.objective.empty());
      if (plan.reason.empty())
        plan.status = plan.actions.empty() ? PlanStatus::goal_reached : PlanStatus::found;
    }
    plan.total_ms = ms_since(start);
    std::optional<std::vector<BlockId>> admissible;
    if (encoding == Encoding::fras) admissible = admissible_blocks(collector.watched_true());
    explain(view, config.objective, plan, admissible);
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
  if (config.max_horizon < 1 || config.max_horizon > kMaxHorizon) {
    throw InputError(
        fmt::format("reasoner.max_horizon: expected 1..{}, got {}", kMaxHorizon, config.max_horizon));
  }
  impl_->config = config;
  impl_->encoding = encoding;
  const bool ahead = config.prepare_ahead && encoding == Encoding::fras;
  {
    const std::lock_guard<std::mutex> lock(clingo_mutex());
    impl_->kb = parse_kb(kb_files(asp_dir, encoding));
    if (ahead) impl_->interface = parse_kb({asp_dir / "prepared.lp"});
    if (encoding == Encoding::fras) {
      const std::string rules = observation_rules();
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
    impl_->prepared = std::make_unique<Prepared>([impl = impl_.get()] { return impl->prepared_control(); });
  }
}

Reasoner::~Reasoner() {
  if (impl_) impl_->prepared.reset();  // joins its thread, which takes clingo_mutex() itself
  const std::lock_guard<std::mutex> lock(clingo_mutex());
  impl_.reset();
}
Reasoner::Reasoner(Reasoner&&) noexcept = default;
Reasoner& Reasoner::operator=(Reasoner&& other) noexcept {
  if (impl_) impl_->prepared.reset();
  const std::lock_guard<std::mutex> lock(clingo_mutex());  // the old Control is destroyed here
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
  const std::lock_guard<std::mutex> lock(clingo_mutex());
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
  const Observation obs = observation_of(view, sums);
  return impl_->run(view, nullptr, &obs);
}

int check_context_facts(const std::string& facts) {
  const std::lock_guard<std::mutex> lock(clingo_mutex());
  return view_of_facts(facts).grid;
}

Plan Reasoner::plan_asp(const std::string& facts) {
  const std::lock_guard<std::mutex> lock(clingo_mutex());
  const ContextView view = view_of_facts(facts);
  return impl_->run(view, &facts);
}

}  // namespace fras::reasoner
