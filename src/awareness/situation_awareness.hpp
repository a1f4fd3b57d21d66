#pragma once
/// Situation awareness, Alg. 1 and Alg. 2 of the paper (§III-B.2): turns the environment state
/// S_E = {P_t, P_f, p_ROI, Σ} and the robot state S_R = {j_1,2, p_1,2} into the context fluents
/// the task reasoner reads, checks the force limit during a pull, and computes motion targets.
///
/// Choices where the paper leaves room (docs/architecture.md, "Modelling choices"):
/// - P_close holds the points of P_t, the top-surface point cloud that also gives the blocks
///   (TissueObservation::top_points_mm; with awareness.close_points = all, every FE node), strictly
///   within close_radius of p_ROI at task start (Alg. 1 line 3), tracked by index.
/// - Blocks are the N × N cells of the rest x–y extent (x_min…x_max, y_min…y_max); a point on a
///   border belongs to the higher-index block (BlockGrid). The block point is a material point of
///   the tissue: the top-surface node nearest the block centre in x–y at rest (ties: lowest node
///   index), chosen once and followed as the tissue deforms, so that a grasped block stays the
///   tissue that was grasped through pulls and lateral moves. The cells themselves stay where they
///   are at rest: fixed(b) and above_roi(b) are read on them, since the APs and p_ROI lie on the
///   anatomy under the tissue and do not move with it.
/// - fixed(b): an AP disc centre (TissueObservation::attachment_points_mm, x–y) lies in b. The
///   scenario generator puts exactly one disc in each chosen block, its radius at most half a
///   block, so fixed blocks are exactly the f · N² chosen blocks; discs spilling over a border do
///   not mark the neighbour (it is penalised by the clearance objective instead).
/// - reachable(A_j, b): j = argmin_i |y_i − y_b| over the arms' base (RCM) y positions, ties to
///   PSM1; the block is then refused (no arm) if the reach check of A_j names a reason. There is
///   no fallback to the other arm (Alg. 2 line 19 assigns one arm per block).
/// - at(A_i, b): ||p_i − b||₂ < at_radius with b the 3-D block point; when several blocks
///   qualify, the nearest. in_hand(A_i, b): the block whose tissue A_i grasped (remembered from the
///   grasp) while the jaw stays below jaw_closed_deg, or at(A_i, b) with the jaw closed.
/// - What the loop must remember between contexts (Alg. 1 keeps it implicit): max_height(A) after
///   the force limit stopped A or a pull/move of A ended with the ROI still covered; moved(A) after
///   A's lateral move; failed(b) for a block released (wherever the tool then is), a grasp that
///   captured nothing, or a plan the supervisor vetoed; Scenario C's first-grasp flag. The
///   note_*() calls record these events, compute_fluents() puts them into the context.
/// - visible_ROI: |P_v| / |P_close| > δ strictly (Alg. 2 line 6), P_v = points of P_close now
///   strictly farther than close_radius from p_ROI (line 4).

#include "awareness/block_grid.hpp"
#include "core/config.hpp"
#include "core/context.hpp"
#include "core/observation.hpp"
#include "core/plan.hpp"

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fras::awareness {

/// Why `arm` cannot reach `point_mm` (tissue frame); nullopt when it can. Robot kinematics are
/// passed in this way because awareness does not depend on the robot module.
using ReachCheck = std::function<std::optional<std::string>(Arm arm, const Vec3& point_mm)>;

class SituationAwareness {
 public:
  /// Alg. 1 line 3: fixes P_close from the initial observation.
  /// @param arm_base_y_mm y_i of each arm's base (RCM), tissue frame, mm, by arm_index().
  /// @param reach_check kinematic reach check; an empty function accepts every point (the
  ///        paper's literal Alg. 2).
  /// @throws InputError when P_close is empty (the ROI is not under the tissue), for an invalid
  ///         config or extent, or an observation without tissue points.
  SituationAwareness(const AwarenessConfig& awareness, const ForceConfig& force,
                     const TissueObservation& initial, std::array<double, 2> arm_base_y_mm,
                     ReachCheck reach_check = {});

  /// Alg. 2: the context fluents for the current state, with the remembered ones (max_height,
  /// moved, failed, ignore_aps) from the note_*() events so far.
  /// @throws InputError when the node count differs from the initial observation;
  ///         SimulationError for a non-finite point.
  Context compute_fluents(const TissueObservation& observation, const RobotState& robot) const;

  /// Alg. 1 line 8, check_failure during pull(A, B): true when the measured force reaches the
  /// limit ε (the paper requires max Σ < ε). Measured as the tool force of `arm` (default) or the
  /// paper's max nodal force (force.measure = max_node). ε = 0 disables the check.
  /// @throws SimulationError for a non-finite force.
  bool check_failure(const TissueObservation& observation, Arm arm) const;

  /// The failure flag of Alg. 1 for the running action, checked every tick: during pull the force
  /// limit (check_failure); during move (fras's guard: the lateral move drags the lifted tissue and
  /// can load the APs more than the pull did) the force rising force.move_guard_fraction · ε
  /// (0.1 by default) above the larger of ε and the force at the move's start, which is at the limit since
  /// that is why the move was planned. Other actions are not guarded. Records max_height(A) when it trips.
  /// @returns why the action must stop, or nullopt.
  std::optional<std::string> action_failure(const TissueObservation& observation, const Action& action,
                                            double lift_mm);

  /// Events the context must remember (see the header comment). note_action_start: a new action
  /// starts (the lateral move's guard reads its start force afresh); note_grasp: the grasp of
  /// `block` closed on tissue (`captured`) or on nothing (the block is then failed/1).
  void note_action_start();
  void note_grasp(Arm arm, BlockId block, bool captured);
  void note_release(Arm arm, std::optional<BlockId> target);
  void note_completed_without_exposure(Arm arm);
  void note_moved(Arm arm);
  void note_failed(BlockId block);
  /// Scenario C: the first grasp ignores the APs (reasoner.ignore_aps_first_grasp).
  void set_ignore_aps_until_first_grasp(bool on);
  /// The force check_failure compares with ε, N.
  double measured_force_n(const TissueObservation& observation, Arm arm) const;

  /// Alg. 1 line 9, compute_target: reach(A, B) → the block point of B; move(A_i, B) →
  /// (x_B, y_B, z_i) with z_i the current tip height of A_i. grasp, release and pull have no
  /// target of their own: the arm's current tip is returned (the pull primitive adds h itself).
  /// @throws InputError when a reach or move names no block or one outside the grid.
  Vec3 compute_target(const Action& action, const Context& context, const RobotState& robot) const;

  /// The context as ASP facts (core's context_to_asp; one rendering for the whole project).
  static std::string to_asp(const Context& context, int clearance_cap_mm);

  /// The context in words for the supervising surgeon: ROI visibility, grippers, where each arm
  /// is, fixed blocks, what each arm can reach (and why not), force status.
  std::vector<std::string> describe(const Context& context, const TissueObservation& observation) const;

  /// |P_v| and |P_close| for an observation.
  std::pair<std::size_t, std::size_t> visible_count(const TissueObservation& observation) const;

  /// The ROI's visibility |P_v| / |P_close| and visible_ROI (> δ strictly, Alg. 2 line 6): the
  /// tissue alone, so that it can be read when a robot reading is not finite (a safe stop's end).
  std::pair<double, bool> roi_visibility(const TissueObservation& observation) const;

  const std::vector<std::size_t>& p_close() const { return p_close_; }
  const BlockGrid& grid() const { return grid_; }
  const Vec3& roi_mm() const { return roi_mm_; }

 private:
  /// Alg. 2 lines 13–23: the blocks with their points, the one above the ROI, who reaches each
  /// (and why not), the fixed and the failed ones.
  void add_block_fluents(const TissueObservation& observation, Context& context) const;
  /// Alg. 2 lines 24–30: where each arm is, the tissue in its hand and its remembered fluents;
  /// after add_block_fluents.
  void add_arm_fluents(Context& context) const;

  AwarenessConfig config_;
  ForceConfig force_;
  BlockGrid grid_;
  Vec3 roi_mm_;
  std::size_t node_count_;
  std::vector<std::size_t> p_close_;
  std::size_t top_count_ = 0;             ///< |P_t|
  std::vector<std::size_t> block_nodes_;  ///< per block, index into P_t of its material point
  std::array<double, 2> arm_base_y_mm_;
  ReachCheck reach_check_;

  // Remembered between contexts.
  std::array<bool, 2> max_height_{false, false};
  std::array<bool, 2> moved_{false, false};
  std::array<std::optional<BlockId>, 2> grasped_block_;
  std::vector<BlockId> failed_blocks_;
  bool ignore_aps_ = false;
  double move_start_force_n_ = -1.0;  ///< force at the running move's first tick; < 0 before it
};

}  // namespace fras::awareness
