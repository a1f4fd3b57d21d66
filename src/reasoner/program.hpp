#pragma once
/// Internals of the reasoner (reasoner.hpp): the program clingo runs. The knowledge-base files of
/// each encoding parsed into statements, the rules and symbols through which fras's encoding reads
/// the observation, the conversion between fras's and clingo's terms, and the lock every use of
/// clingo takes.

#include "reasoner/explanation.hpp"
#include "reasoner/reasoner.hpp"

#include <clingo.hh>

#include <array>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fras::reasoner::detail {

using Clock = std::chrono::steady_clock;
/// The largest reasoner.max_horizon.
constexpr int kMaxHorizon = 64;

inline double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// clingo 5.4 is not safe for Controls used at the same time in several threads: the ground
/// callback of one Control can be called for another (potassco/clingo#412) and the symbol table
/// can hand out wrong symbols under concurrent inserts (potassco/clingo#641); both were seen here
/// in campaigns on 2 threads. Every use of clingo in this process holds this lock; planning is a
/// small share of an episode, so campaign threads lose little by it.
std::mutex& clingo_mutex();

Clingo::Symbol arm_symbol(Arm arm);
Clingo::Symbol block_symbol(BlockId b);
/// b(I,J) with numbers I and J, else nullopt.
std::optional<BlockId> block_of(Clingo::Symbol s);
/// psm1 or psm2, else nullopt.
std::optional<Arm> arm_of(Clingo::Symbol s);

/// The knowledge-base files of each encoding, in load order; asp/incmode.lp only drives the CLI.
/// asp/prepared.lp (the externals that let the steps be ground before the observation) is loaded
/// on its own.
std::vector<std::filesystem::path> kb_files(const std::filesystem::path& dir, Encoding encoding);

/// Parses the knowledge-base files into statements, each file from `#program base.` on and without
/// `#include <incmode>.` (the driver runs the incremental loop itself). The caller holds
/// clingo_mutex(). @throws InputError naming the file, line and column of a syntax error.
std::vector<Clingo::AST::Statement> parse_kb(const std::vector<std::filesystem::path>& files);

/// The observation for a fresh Control of the fras encoding, handed to the grounder as symbols
/// through clingo's external functions (`block(B) :- B = @block().`), one rule per observed
/// predicate. Text facts would cost clingo a parse and a rewrite per statement at every plan (a
/// quarter of a plan's time on a 10 × 10 grid); these rules are parsed once per Reasoner and are
/// part of the Control prepared ahead. The ground program is the same as for the context facts of
/// context_facts() (the agreement with the clingo CLI is tested).
constexpr std::array<std::pair<std::string_view, int>, 20> kObserved{{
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
    {"predicted", 4},
    {"visibility_threshold_pct", 1},
    {"visible_pct", 1},
    {"prefer_most_visible", 0},
}};

/// The rules of kObserved: `name(X) :- X = @name().` and their arity-0 and arity-2 forms.
std::string observation_rules();

/// The values of the external functions @name() of observation_rules() for one observation.
struct Observation {
  std::array<std::vector<Clingo::Symbol>, kObserved.size()> values;  ///< of @name(), as kObserved

  /// @throws std::logic_error for a name not in kObserved.
  std::vector<Clingo::Symbol>& of(std::string_view name);
  /// Reports the values of @name() to the grounder. @throws std::runtime_error for another name.
  void serve(const char* name, Clingo::SymbolSpanCallback& report) const;
};

/// The observation of `view` as the values of kObserved's functions; ap_distance_sum/2 only
/// `with_sums` (the paper's objective).
Observation observation_of(const ContextView& view, bool with_sums);

}  // namespace fras::reasoner::detail
