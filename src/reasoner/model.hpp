#pragma once
/// Internals of the reasoner (reasoner.hpp): the models of a solve call and the plan read from
/// the last one.

#include "reasoner/explanation.hpp"

#include <clingo.hh>

#include <cstdint>
#include <mutex>
#include <vector>

namespace fras::reasoner::detail {

/// Collects the models of one solve call; clingo calls on_model from its solving thread.
class ModelCollector : public Clingo::SolveEventHandler {
 public:
  /// `watched`: atoms whose truth in the last model is kept (watched_true()).
  explicit ModelCollector(std::vector<Clingo::Symbol> watched = {}) : watched_(std::move(watched)) {}

  bool on_model(Clingo::Model& model) override;
  std::vector<Clingo::Symbol> watched_true() const;
  int models() const;
  std::vector<Clingo::Symbol> symbols() const;
  std::vector<int64_t> cost() const;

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
std::vector<Clingo::Symbol> admissible_candidates(const Clingo::Control& ctl);

/// The blocks of the true admissible(A,B) atoms.
std::vector<BlockId> admissible_blocks(const std::vector<Clingo::Symbol>& atoms);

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
