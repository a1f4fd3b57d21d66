#include "reasoner/context_facts.hpp"

#include "core/errors.hpp"
#include "reasoner/program.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>

namespace fras::reasoner {
namespace detail {
namespace {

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

/// A statement of the form `p(t1, ..., tn).` with plain terms (or a #program directive).
bool ground_fact(const Clingo::AST::Statement& s) {
  if (!s.data.is<Clingo::AST::Rule>()) return false;
  const auto& rule = s.data.get<Clingo::AST::Rule>();
  if (!rule.body.empty() || !rule.head.data.is<Clingo::AST::Literal>()) return false;
  const auto& literal = rule.head.data.get<Clingo::AST::Literal>();
  return literal.sign == Clingo::AST::Sign::None && literal.data.is<Clingo::AST::Term>() &&
         plain_term(literal.data.get<Clingo::AST::Term>());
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
          if (!ground_fact(s)) {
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

/// grid/1, visible_roi and ignore_aps of the ground facts, and the grid's blocks allocated.
ContextView sized_view(const Clingo::Control& ctl) {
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
    if (name == "prefer_most_visible" && args.empty()) view.prefer_most_visible = true;
  }
  // At most awareness.grid's largest value: N² blocks are allocated below.
  if (view.grid < 1 || view.grid > 64) {
    throw InputError(fmt::format("context facts: expected grid(N) with N in 1..64, got {}", view.grid));
  }
  view.blocks.resize(static_cast<std::size_t>(view.grid * view.grid));
  return view;
}

/// Reads the block and arm atoms of the ground facts into a sized view.
class FactReader {
 public:
  explicit FactReader(ContextView& view) : view_(view), present_(view.blocks.size(), false) {}

  void read(Clingo::Symbol s) {
    if (s.type() != Clingo::SymbolType::Function) return;
    const std::string_view name = s.name();
    const auto args = s.arguments();
    if (args.size() == 2 && (name == "at" || name == "in_hand")) {
      read_arm_block(name, args);
    } else if (args.size() == 1 && (name == "closed_gripper" || name == "max_height" || name == "moved")) {
      read_arm_flag(name, args[0]);
    } else {
      read_block(name, args);
    }
  }
  bool has_ap_sum() const { return has_ap_sum_; }
  /// @throws InputError naming the first block of the grid that no block/1 or other atom named.
  void require_every_block() const {
    for (std::size_t k = 0; k < present_.size(); ++k) {
      if (!present_[k]) {
        throw InputError(fmt::format("context facts: grid({}) but block b({},{}) is missing", view_.grid,
                                     k % static_cast<std::size_t>(view_.grid) + 1,
                                     k / static_cast<std::size_t>(view_.grid) + 1));
      }
    }
  }

 private:
  /// The view's block of term b(I,J) inside the grid (marked present), else null.
  BlockView* block_at(Clingo::Symbol term) {
    const std::optional<BlockId> id = block_of(term);
    if (!id || id->i < 1 || id->j < 1 || id->i > view_.grid || id->j > view_.grid) return nullptr;
    const std::size_t k = static_cast<std::size_t>((id->j - 1) * view_.grid + (id->i - 1));
    present_[k] = true;
    view_.blocks[k].id = *id;
    return &view_.blocks[k];
  }

  void read_block(std::string_view name, Clingo::SymbolSpan args) {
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
    } else if (name == "predicted" && args.size() == 4 && args[1].type() == Clingo::SymbolType::Function) {
      const std::optional<BlockId> id = block_of(args[0]);
      if (id && block_at(args[0])) {
        view_.predictions.push_back({*id, pull_trajectory_from_string(args[1].name()),
                                     static_cast<int>(number(2)), static_cast<int>(number(3))});
      }
    } else if (name == "visibility_threshold_pct" && args.size() == 1) {
      view_.visibility_threshold_pct = number(0);
    } else if (name == "visible_pct" && args.size() == 1) {
      view_.visible_pct = number(0);
    } else if (name == "ap_distance_sum" && args.size() == 2) {
      if (BlockView* b = block_at(args[0])) b->ap_distance_sum_mm = number(1), has_ap_sum_ = true;
    }
  }

  /// at(A,B) or in_hand(A,B).
  void read_arm_block(std::string_view name, Clingo::SymbolSpan args) {
    const std::optional<Arm> arm = arm_of(args[0]);
    const std::optional<BlockId> id = block_of(args[1]);
    if (arm && id) (name == "at" ? view_.arms[arm_index(*arm)].at : view_.arms[arm_index(*arm)].in_hand) = id;
  }

  /// closed_gripper(A), max_height(A) or moved(A).
  void read_arm_flag(std::string_view name, Clingo::Symbol arm_term) {
    if (const std::optional<Arm> arm = arm_of(arm_term)) {
      ArmView& a = view_.arms[arm_index(*arm)];
      (name == "closed_gripper" ? a.closed_gripper : name == "max_height" ? a.max_height : a.moved) = true;
    }
  }

  ContextView& view_;
  std::vector<bool> present_;
  bool has_ap_sum_ = false;
};

/// The distances the facts may leave out: the AP distance sums (when no ap_distance_sum/2 is
/// given) and, when there are APs, each block's distance to the nearest.
void complete_distances(ContextView& view, bool has_ap_sum) {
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
}

}  // namespace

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
  ContextView view = sized_view(ctl);
  FactReader reader(view);
  for (auto it = ctl.symbolic_atoms().begin(); it != ctl.symbolic_atoms().end(); ++it)
    reader.read(it->symbol());
  reader.require_every_block();
  complete_distances(view, reader.has_ap_sum());
  return view;
}

std::string ap_sum_facts(const ContextView& view) {
  std::string out;
  for (const BlockView& b : view.blocks) {
    out += fmt::format("ap_distance_sum({},{}).\n", block_term(b.id), b.ap_distance_sum_mm);
  }
  return out;
}

}  // namespace detail

std::string context_facts(const Context& context, const ReasonerConfig& config) {
  const int cap = static_cast<int>(std::lround(config.clearance_cap_mm));
  return context_to_asp(context, cap) + detail::ap_sum_facts(view_of(context, cap));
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

int check_context_facts(const std::string& facts) {
  const std::lock_guard<std::mutex> lock(detail::clingo_mutex());
  return detail::view_of_facts(facts).grid;
}

}  // namespace fras::reasoner
