#pragma once
/// Internals of the reasoner (reasoner.hpp): the models of a solve call and the plan read from
/// the last one.

#include "reasoner/explanation.hpp"

#include <clingo.hh>

#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

namespace fras::reasoner::detail {

/// Collects the models of one solve call; clingo calls on_model from its solving thread.
class ModelCollector : public Clingo::SolveEventHandler {
 public:
  bool on_model(Clingo::Model& model) override;
  int models() const;
  std::vector<Clingo::Symbol> symbols() const;
  std::vector<int64_t> cost() const;

 private:
  mutable std::mutex mutex_;
  std::vector<Clingo::Symbol> symbols_;
  std::vector<int64_t> cost_;
  int models_ = 0;
};

/// The runner-up's costs and the release reasons the program shows (grasp_cost/4 of asp/goal.lp,
/// release_reason/3 of asp/recovery.lp).
ShownReasons shown_reasons(const std::vector<Clingo::Symbol>& symbols);

/// The effect a shown fluent of expected/2 names: at_target(A) or at(A,B), in_hand_target(A) or
/// in_hand(A,B), jaw_open(A), visible_roi; nothing for another term.
std::optional<ExpectedEffect> expected_effect_of(Clingo::Symbol fluent);

/// executable_expected(X,F) of asp/agent/executable.lp into the expected effects of `actions`
/// (those read from executable(X)).
void read_executable_expected(const std::vector<Clingo::Symbol>& brave, std::vector<Action>& actions);

/// How the search for a model at growing horizons ended.
struct SearchOutcome {
  bool exhausted = false;  ///< the last solve proved its model optimal
  bool timed_out = false;  ///< the deadline interrupted the search
};

/// The plan of the collector's last model: its actions (fras's encoding's implicit blocks named
/// from `view`), the shown atoms in the paper's actions, the re-plan kind, the cost vector and
/// the status (no_plan/0 shown: no admissible grasp point). `plan` keeps its timings and horizon.
void read_model(const ModelCollector& collector, const ContextView& view, bool fras_encoding,
                const SearchOutcome& outcome, Plan& plan);

}  // namespace fras::reasoner::detail
