#include "reasoner/program.hpp"

#include "core/data_dir.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace fras::reasoner {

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
  if (auto dir = find_data_dir("asp", "domain.lp")) return *dir;
  return std::filesystem::path(FRAS_ASP_INSTALL_DIR);
}

namespace detail {

std::mutex& clingo_mutex() {
  static std::mutex mutex;
  return mutex;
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

std::vector<std::filesystem::path> kb_files(const std::filesystem::path& dir, Encoding encoding) {
  if (encoding == Encoding::paper) return {dir / "baseline" / "paper.lp"};
  return {dir / "domain.lp", dir / "actions.lp", dir / "recovery.lp", dir / "goal.lp", dir / "predictive.lp"};
}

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

std::string observation_rules() {
  std::string rules;
  for (const auto& [name, arity] : kObserved) {
    rules += arity == 0   ? fmt::format("{} :- 1 = @{}().\n", name, name)
             : arity == 1 ? fmt::format("{}(X) :- X = @{}().\n", name, name)
             : arity == 2 ? fmt::format("{}(X,Y) :- (X,Y) = @{}().\n", name, name)
                          : fmt::format("{}(X,Y,V,F) :- (X,Y,V,F) = @{}().\n", name, name);
  }
  return rules;
}

std::vector<Clingo::Symbol>& Observation::of(std::string_view name) {
  for (std::size_t k = 0; k < kObserved.size(); ++k) {
    if (kObserved[k].first == name) return values[k];
  }
  throw std::logic_error(fmt::format("observation: no predicate {}", name));
}

void Observation::serve(const char* name, Clingo::SymbolSpanCallback& report) const {
  for (std::size_t k = 0; k < kObserved.size(); ++k) {
    if (kObserved[k].first == name) return report({values[k].data(), values[k].size()});
  }
  throw std::runtime_error(fmt::format("no external function @{}", name));
}

namespace {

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

/// The tuple (a, b), the value of an arity-2 function.
Clingo::Symbol symbol_pair(Clingo::Symbol a, Clingo::Symbol b) {
  const std::array<Clingo::Symbol, 2> args{a, b};
  return Clingo::Function("", {args.data(), args.size()});
}

}  // namespace

Observation observation_of(const ContextView& view, bool with_sums) {
  using Clingo::Number;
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
    if (b.reachable_by) reachable.push_back(symbol_pair(arm_symbol(*b.reachable_by), term));
    if (b.fixed) fixed.push_back(term);
    if (b.above_roi) above.push_back(term);
    if (b.failed) failed.push_back(term);
    if (b.clearance_mm >= 0) clearance.push_back(symbol_pair(term, Number(b.clearance_mm)));
    if (b.roi_distance_mm >= 0) roi.push_back(symbol_pair(term, Number(b.roi_distance_mm)));
    if (with_sums) sums.push_back(symbol_pair(term, Number(b.ap_distance_sum_mm)));
  }
  for (const PredictionView& p : view.predictions) {
    const std::array<Clingo::Symbol, 4> args{block_symbol(p.block), Clingo::Id(to_string(p.trajectory)),
                                             Number(p.visible_pct), Number(p.force_centi_n)};
    obs.of("predicted").push_back(Clingo::Function("", {args.data(), args.size()}));
  }
  if (!view.predictions.empty()) {
    obs.of("visibility_threshold_pct").push_back(Number(view.visibility_threshold_pct));
    obs.of("visible_pct").push_back(Number(view.visible_pct));
    if (view.prefer_most_visible) obs.of("prefer_most_visible").push_back(Number(1));
  }
  for (const Clingo::Symbol& atom : arm_atoms(view)) {
    const auto args = atom.arguments();
    obs.of(atom.name())
        .push_back(args.empty()       ? Number(1)
                   : args.size() == 1 ? args[0]
                                      : symbol_pair(args[0], args[1]));
  }
  return obs;
}

}  // namespace detail
}  // namespace fras::reasoner
