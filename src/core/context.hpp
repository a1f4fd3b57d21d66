#pragma once
/// The context: the fluents situation awareness derives (Alg. 2) and the task reasoner reads.
/// It is what the supervising surgeon sees as "what the system believes".

#include "core/plan.hpp"
#include "core/types.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace fras {

struct BlockFacts {
  BlockId id;
  Vec3 point_mm = Vec3::Zero();     ///< block point: top-surface node nearest the centre
  bool fixed = false;               ///< an AP lies in the block
  bool above_roi = false;           ///< p_ROI lies in the block (x–y)
  std::optional<Arm> reachable_by;  ///< arm nearest in |y| that can reach the point
  std::string unreachable_reason;   ///< why no arm can reach it (when reachable_by is empty)
  bool failed = false;              ///< a grasp here failed before; never chosen again
};

struct ArmFacts {
  bool closed_gripper = false;
  std::optional<BlockId> at;       ///< tool tip within at_radius of this block's point
  std::optional<BlockId> in_hand;  ///< at and closed
  bool max_height = false;         ///< the force limit stopped pulling with this arm
  bool moved = false;              ///< this arm made its lateral move with the current grasp
  Vec3 tip_mm = Vec3::Zero();
};

/// The look-ahead's predicted outcome of one candidate grasp and pull (the predictive strategy,
/// src/prediction): rendered as predicted(B, Trajectory, VisiblePct, ForceCentiN) for asp/predictive.lp.
struct Prediction {
  BlockId block;
  PullTrajectory trajectory = PullTrajectory::vertical;
  int visible_pct =
      0;  ///< predicted |P_v| / |P_close| at the end of the pull (or where ε stopped it), %, rounded down
  int force_centi_n = 0;  ///< predicted largest measured force until then, cN, rounded up
};

struct Context {
  int grid = 0;                    ///< N
  std::vector<BlockFacts> blocks;  ///< N×N, index (j-1)*N + (i-1)
  std::array<ArmFacts, 2> arms;
  bool visible_roi = false;
  double visibility = 0.0;  ///< |P_v| / |P_close|
  Vec3 roi_mm = Vec3::Zero();
  bool ignore_aps = false;  ///< Scenario C: ignore APs in this grasp selection
  /// The predictive strategy's look-ahead (empty otherwise), and δ in % for its rules.
  std::vector<Prediction> predictions;
  int visibility_threshold_pct = 70;
  /// reasoner.prediction_choice most_visible: asp/predictive.lp prefers the most visible prediction.
  bool prefer_most_visible = false;

  /// The predictions best first: highest predicted visibility, then least force (ties keep their
  /// order).
  std::vector<Prediction> predictions_best_first() const;
  /// Predicted to expose the ROI: visibility above δ (asp/predictive.lp's predicted_exposes).
  bool predicted_to_expose(const Prediction& p) const { return p.visible_pct > visibility_threshold_pct; }

  const BlockFacts& block(BlockId id) const { return blocks.at(index(id)); }
  BlockFacts& block(BlockId id) { return blocks.at(index(id)); }
  std::size_t index(BlockId id) const { return static_cast<std::size_t>((id.j - 1) * grid + (id.i - 1)); }
};

/// A visibility |P_v| / |P_close| in whole %, rounded down: visible_pct/1 and the predictions'
/// visibilities alike, so that asp/predictive.lp compares the two on the same scale.
int visibility_pct(double visibility);

/// distance(B1,B2) (docs/architecture.md, "Blocks"): Euclidean distance between block points in whole mm
/// (rounded).
int block_distance_mm(const Context& context, BlockId a, BlockId b);
/// Distance from a block point to the nearest fixed block point, in whole mm; `cap_mm` when
/// there is no fixed block.
int clearance_mm(const Context& context, BlockId block, int cap_mm);
/// The block above the ROI, if the ROI lies under the grid.
std::optional<BlockId> roi_block(const Context& context);

/// The context as clingo facts over the current-step vocabulary read by asp/ (one atom per
/// line, each ending in '.'): grid/1, block/1, block_point/4 (whole mm), reachable/2, fixed/1,
/// above_roi/1, closed_gripper/1, at/2, in_hand/2, max_height/1, moved/1, visible_roi/0, failed/1,
/// ignore_aps/0, and the derived clearance/2 and roi_distance/2 (whole mm); with predictions,
/// predicted/4, visibility_threshold_pct/1, visible_pct/1 (the visibility now, %, rounded down) and
/// prefer_most_visible/0.
std::string context_to_asp(const Context& context, int clearance_cap_mm);

}  // namespace fras
