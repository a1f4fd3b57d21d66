#pragma once
/// One candidate of the look-ahead: a grasp block with a pull trajectory, simulated from the
/// tissue at rest on a copy of the FE simulation with the force limit active. What it predicts is
/// what the episode would see executing reach, grasp and pull on that block: the ROI visibility at
/// the end of the pull (or where ε stopped it, Alg. 1 line 8) and the measured force until then.

#include "core/config.hpp"
#include "core/context.hpp"
#include "core/plan.hpp"
#include "core/types.hpp"
#include "sim/mesh/mesh.hpp"
#include "sim/simulation.hpp"

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fras::prediction {

/// A grasp block (the arm situation awareness assigns it) and the pull's trajectory.
struct Candidate {
  Arm arm = Arm::psm1;
  BlockId block;
  PullTrajectory trajectory = PullTrajectory::vertical;
};

/// What simulating a candidate gave.
struct Outcome {
  Candidate candidate;
  /// Both arms together (the oracle's pairs): the other arm's grasp and pull, run tick by tick with
  /// `candidate`'s; the force is then the larger of the two arms' and ε stops both.
  std::optional<Candidate> partner;
  /// |P_v| / |P_close| where the force limit stopped the pull, or at its end when it did not.
  double visibility = 0.0;
  /// Largest measured force (force.measure) until then, N; ≥ ε when the limit stopped it.
  double force_n = 0.0;
  bool limit_reached = false;
  double lift_mm = 0.0;  ///< tool-tip path length travelled until then, mm
  /// With `any_force`: the pull run on past ε to its end, its final visibility and largest force
  /// (NaN otherwise).
  double visibility_any_force = 0.0;
  double force_any_n = 0.0;
  int ticks = 0;           ///< look-ahead ticks simulated
  double wall_ms = 0.0;    ///< wall time of this candidate
  std::string error;       ///< a failed FE solve ("" = none): the candidate predicts nothing
  bool cancelled = false;  ///< stopped by the caller's Cancel before its end: it predicts nothing
};

/// Polled by a simulation before each of its ticks (from the threads the candidates run on): true
/// stops it (Outcome::cancelled), so that a supervisor's stop does not wait for a look-ahead's end.
using Cancel = std::function<bool()>;
/// Told how many of a batch's candidates are simulated: (0, total) at the start, then after each
/// simulation (one call at a time, from the threads the candidates run on).
using Progress = std::function<void(int done, int total)>;

/// The tissue a candidate is simulated on: the episode's config (its mesh, or the look-ahead's
/// coarser one) with the APs and the ROI of the environment.
struct LookaheadWorld {
  Config config;  ///< tissue.element_mm and motion.tick_s already the look-ahead's
  sim::TetMesh mesh;
  std::vector<sim::AttachmentDisc> discs;
  Vec3 roi_mm = Vec3::Zero();
  std::array<double, 2> arm_base_y_mm{0.0, 0.0};  ///< the arms' base y (situation awareness)
};

/// The look-ahead world for an episode's config: its mesh coarsened to reasoner.lookahead_element_mm
/// and its tick lengthened to reasoner.lookahead_tick_s where those are set (> 0); a patient mesh
/// (tissue.mesh) is used as it is. The FE solve runs on one thread (the candidates run in parallel).
/// @throws InputError for a bad mesh.
LookaheadWorld make_lookahead_world(const Config& config, std::vector<sim::AttachmentDisc> discs,
                                    const Vec3& roi_mm, bool episode_mesh);

/// Simulates `candidate` from the tissue at rest: the tissue settles, the arm's tip closes at the
/// block point, the pull's primitive (motion/) runs tick by tick with the force limit ε of
/// world.config.force active. Thread-safe (everything it touches is its own).
/// @param any_force run on past ε to the end of the pull as well (the oracle's "at any force").
/// @throws InputError for a block outside the grid.
Outcome simulate_candidate(const LookaheadWorld& world, const Candidate& candidate, bool any_force);

/// The vertical pull and pull_move of one block from one simulation: pull_move is the vertical pull
/// to h and then a lateral move, with the same setpoints up to h, so the vertical pull's outcome is
/// that simulation's at h (on the tick that passes h, the tissue is solved with the tip at h before
/// pull_move's setpoint; where ε stops the pull before h both outcomes are the same). The cost of
/// one candidate for two. @returns {vertical, pull_move}.
std::pair<Outcome, Outcome> simulate_vertical_and_pull_move(const LookaheadWorld& world, Arm arm,
                                                            BlockId block, bool any_force);

/// Both arms together: `first` and `second` (one per arm) grasp their blocks at rest and pull at
/// once; the force limit stops both when either arm's measured force reaches ε. lift_mm is first's.
/// @throws InputError for two grasps of one arm or a block outside the grid.
Outcome simulate_pair(const LookaheadWorld& world, const Candidate& first, const Candidate& second,
                      bool any_force);

/// Every pair of `pairs` (simulate_pair) in parallel, as simulate_candidates runs candidates.
std::vector<Outcome> simulate_pairs(const LookaheadWorld& world,
                                    const std::vector<std::pair<Candidate, Candidate>>& pairs, bool any_force,
                                    int threads = 0);

/// Every candidate of `candidates` in parallel (TBB; at most `threads` at once, 0 = all cores),
/// in the given order; a vertical pull whose block's pull_move is also asked for comes from
/// simulate_vertical_and_pull_move.
std::vector<Outcome> simulate_candidates(const LookaheadWorld& world,
                                         const std::vector<Candidate>& candidates, bool any_force,
                                         int threads = 0, const Cancel& cancel = {},
                                         const Progress& progress = {});

/// The outcome as a predicted/4 fact's numbers: visibility in whole % rounded down, force in cN
/// rounded up; a failed candidate predicts 0 % at ε.
Prediction to_prediction(const Outcome& outcome, double force_limit_n);

}  // namespace fras::prediction
