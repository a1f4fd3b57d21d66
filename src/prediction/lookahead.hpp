#pragma once
/// The predictive strategy's look-ahead (asp/predictive.lp): the outcome of the ASP objective's
/// k best grasp points, each with every pull trajectory, simulated before a grasp is committed, as
/// predicted/4 facts of the context.

#include "prediction/candidate.hpp"

#include <map>
#include <tuple>
#include <vector>

namespace fras::prediction {

/// The predictions of one decision, with its cost.
struct LookaheadResult {
  std::vector<Outcome> outcomes;  ///< per candidate, in the order blocks × trajectories
  int simulated = 0;              ///< candidates simulated by this call (the others were known)
  bool cancelled = false;         ///< the Cancel stopped it: the outcomes are incomplete
  double wall_ms = 0.0;
};

class Lookahead {
 public:
  /// @param world the tissue the candidates are simulated on (make_lookahead_world).
  explicit Lookahead(LookaheadWorld world) : world_(std::move(world)) {}

  /// Simulates each of `blocks` (with the arm the context assigns it) × every trajectory, from the
  /// tissue at rest: a grasp is committed with nothing held, and after a failure the held tissue
  /// is released before the new grasp, so that the quasi-static elastic tissue is back at its rest
  /// equilibrium (the prediction's error against what then happens is measured, EXPERIMENTS.md).
  /// A candidate is simulated once per look-ahead world: from the same rest state the simulation
  /// (deterministic, one thread) gives the same outcome, so a later decision reuses it.
  /// A cancelled candidate is not kept (the next call simulates it again).
  /// `progress` counts the candidates this call simulates (the known ones are not counted).
  LookaheadResult predict(const Context& context, const std::vector<BlockId>& blocks, int threads = 0,
                          const Cancel& cancel = {}, const Progress& progress = {});

  const LookaheadWorld& world() const { return world_; }

 private:
  LookaheadWorld world_;
  /// Outcomes simulated so far, by (arm, block i, block j, trajectory).
  std::map<std::tuple<int, int, int, int>, Outcome> known_;
};

}  // namespace fras::prediction
