#pragma once
/// What the reasoner read, in a form that both a fras::Context and an exported context file give,
/// and the words that make a plan readable for the supervising surgeon.

#include "core/config.hpp"
#include "core/context.hpp"
#include "core/plan.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace fras::reasoner {

/// One block as the knowledge base sees it; distances in whole mm.
struct BlockView {
  BlockId id;
  int x_mm = 0, y_mm = 0, z_mm = 0;  ///< block point, whole mm (block_point/4)
  bool fixed = false;
  bool above_roi = false;
  bool failed = false;
  std::optional<Arm> reachable_by;
  int clearance_mm = -1;       ///< clearance/2, capped; -1 when absent
  int roi_distance_mm = -1;    ///< roi_distance/2; -1 when absent
  int ap_distance_sum_mm = 0;  ///< ap_distance_sum/2: the paper's objective value
  int nearest_ap_mm = -1;      ///< uncapped distance to the nearest fixed block; -1 without APs
};

struct ArmView {
  bool closed_gripper = false;
  bool max_height = false;
  bool moved = false;
  std::optional<BlockId> at;
  std::optional<BlockId> in_hand;
};

/// One predicted/4 fact: the look-ahead's outcome of a candidate (asp/predictive.lp).
struct PredictionView {
  BlockId block;
  PullTrajectory trajectory = PullTrajectory::vertical;
  int visible_pct = 0;
  int force_centi_n = 0;
};

/// The observation (current step) of one planning call.
struct ContextView {
  int grid = 0;
  std::vector<BlockView> blocks;  ///< index (j-1)*N + (i-1)
  std::array<ArmView, 2> arms;
  bool visible_roi = false;
  bool ignore_aps = false;
  std::vector<PredictionView> predictions;  ///< predicted/4 (the predictive strategy)
  int visibility_threshold_pct = 70;        ///< visibility_threshold_pct/1
  int visible_pct = 0;                      ///< visible_pct/1: the visibility now, %, rounded down
  bool prefer_most_visible = false;         ///< prefer_most_visible/0

  const BlockView* find(BlockId id) const;
  std::optional<BlockId> roi_block() const;
};

/// One grasp_cost/4 atom of asp/goal.lp: the cost vector of grasping `block` with `arm`, highest
/// priority first (priorities 2, 1, 0; 0 where the program shows no cost at that priority).
struct CandidateCost {
  Arm arm = Arm::psm1;
  BlockId block;
  std::array<long long, 3> cost{};
};

/// Why a grasp is released: release_reason/3 of asp/recovery.lp.
enum class ReleaseReason { near_ap, predicted_regrasp, no_lateral_left, empty_jaw };

/// What the knowledge base shows to explain its plan: every admissible candidate's cost (the
/// runner-up is the cheapest candidate other than the grasp point) and each arm's release reason.
/// The paper's encoding shows neither.
struct ShownReasons {
  std::vector<CandidateCost> candidates;
  std::array<std::optional<ReleaseReason>, 2> release;
};

/// The view of a Context, with the same numbers context_to_asp renders (clearance capped at
/// `clearance_cap_mm`); ap_distance_sum from the whole-mm block points, as the paper's encoding
/// computes it (O(N² · fixed blocks) with a set per block: skipped unless `with_ap_distance_sums`).
ContextView view_of(const Context& context, int clearance_cap_mm, bool with_ap_distance_sums = true);

/// Distance between the whole-mm block points of two blocks, rounded to whole mm.
int rounded_distance_mm(const BlockView& a, const BlockView& b);

/// Sum of the distinct rounded distances from `block` to the fixed blocks over the whole-mm block
/// points: the value of the paper's #maximize{X : reach(A,B1,t), distance(B1,B2,X,t), fixed(B2,t)}.
int ap_distance_sum_mm(const ContextView& view, const BlockView& block);

/// Fills `plan.explanation` (context in words, then one line per action) and each action's
/// `reason`, e.g. "psm1 reach block (3,5): 42 mm from the nearest attachment point, 11 mm from the
/// ROI (runner-up (4,5): 38 mm, 9 mm)". The runner-up and the release reasons are the ones the
/// program shows (`shown`); the numbers in words are the context's.
void explain(const ContextView& view, Objective objective, Plan& plan, const ShownReasons& shown = {});

/// The context alone in words (the first lines of an explanation).
std::vector<std::string> describe_context(const ContextView& view);

}  // namespace fras::reasoner
