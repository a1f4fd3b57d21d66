#pragma once
/// Situation awareness, Alg. 1 and Alg. 2 of the paper (§III-B.2): turns the environment state
/// S_E = {P_t, P_f, p_ROI, Σ} and the robot state S_R = {j_1,2, p_1,2} into the context fluents
/// the task reasoner reads, checks the force limit during a pull, and computes motion targets.
///
/// Choices where the paper leaves room (DESIGN.md "Domain model"):
/// - P_close holds the points of P_t, the top-surface point cloud that also gives the blocks
///   (TissueObservation::top_points_mm; with awareness.close_points = all, every FE node), strictly
///   within close_radius of p_ROI at task start (Alg. 1 line 3), tracked by index.
/// - Blocks are the N × N cells of the rest x–y extent (x_min…x_max, y_min…y_max); a point on a
///   border belongs to the higher-index block (BlockGrid). The block point is the current
///   top-surface node nearest the block centre in x–y (ties: lowest node index).
/// - fixed(b): an AP disc centre (TissueObservation::attachment_points_mm, x–y) lies in b. The
///   scenario generator puts exactly one disc in each chosen block, its radius at most half a
///   block, so fixed blocks are exactly the f · N² chosen blocks; discs spilling over a border do
///   not mark the neighbour (it is penalised by the clearance objective instead).
/// - reachable(A_j, b): j = argmin_i |y_i − y_b| over the arms' base (RCM) y positions, ties to
///   PSM1; the block is then refused (no arm) if the reach check of A_j names a reason. There is
///   no fallback to the other arm (Alg. 2 line 19 assigns one arm per block).
/// - at(A_i, b): ||p_i − b||₂ < at_radius with b the 3-D block point; when several blocks
///   qualify, the nearest. in_hand(A_i, b): at(A_i, b) and the jaw below jaw_closed_deg.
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

  /// Alg. 2: the context fluents for the current state. Leaves ArmFacts::max_height,
  /// BlockFacts::failed and Context::ignore_aps false (the episode loop sets them).
  /// @throws InputError when the node count differs from the initial observation;
  ///         SimulationError for a non-finite point.
  Context compute_fluents(const TissueObservation& observation, const RobotState& robot) const;

  /// Alg. 1 line 8, check_failure during pull(A, B): true when the measured force reaches the
  /// limit ε (the paper requires max Σ < ε). Measured as the tool force of `arm` (default) or the
  /// paper's max nodal force (force.measure = max_node). ε = 0 disables the check.
  /// @throws SimulationError for a non-finite force.
  bool check_failure(const TissueObservation& observation, Arm arm) const;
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

  const std::vector<std::size_t>& p_close() const { return p_close_; }
  const BlockGrid& grid() const { return grid_; }
  const Vec3& roi_mm() const { return roi_mm_; }

 private:
  AwarenessConfig config_;
  ForceConfig force_;
  BlockGrid grid_;
  Vec3 roi_mm_;
  std::size_t node_count_;
  std::vector<std::size_t> p_close_;
  std::array<double, 2> arm_base_y_mm_;
  ReachCheck reach_check_;
};

}  // namespace fras::awareness
