#pragma once
/// Actions and plans: what the task reasoner decides and the supervisor reads.

#include "core/types.hpp"

#include <optional>
#include <string>
#include <vector>

namespace fras {

enum class ActionKind { reach, grasp, release, pull, move };

/// How a pull moves the grasped tissue: the paper's vertical pull to h (§III-B.3), or a variant
/// of the predictive strategy's candidate family, each the same path length h: tilted by 20° or
/// 40° from the vertical, leaning away from the nearest attachment point (the tissue between the
/// grasp and that AP is stretched less), or the vertical pull followed by the lateral move at h
/// toward the block above the ROI (Scenario B's recovery planned in advance).
enum class PullTrajectory { vertical, tilt20, tilt40, pull_move };
inline constexpr PullTrajectory kPullTrajectories[] = {PullTrajectory::vertical, PullTrajectory::tilt20,
                                                       PullTrajectory::tilt40, PullTrajectory::pull_move};
/// "vertical", "tilt20", "tilt40", "pull_move" (the ASP constants of asp/predictive.lp).
const char* to_string(PullTrajectory trajectory);
/// @throws InputError for another name.
PullTrajectory pull_trajectory_from_string(const std::string& name);
/// Tilt from the vertical, deg (0 for vertical and pull_move).
double tilt_deg(PullTrajectory trajectory);
/// In words: "vertical pull", "pull tilted 20° away from the AP", "pull then lateral move toward the ROI".
std::string describe(PullTrajectory trajectory);

/// An observable fluent the knowledge base expects an action to make hold, of the action's arm and
/// block (expected/2 of asp/actions.lp: at_target or at, in_hand_target or in_hand, jaw_open,
/// visible_roi); the episode checks each one on the context sensed after the action.
enum class ExpectedEffect { at_block, in_hand_block, jaw_open, visible_roi };

struct Action {
  ActionKind kind = ActionKind::reach;
  Arm arm = Arm::psm1;
  std::optional<BlockId> block;  ///< reach, grasp, pull and move name a block; release none
  int step = 0;                  ///< time step t in the plan
  std::string reason;            ///< why, in surgical terms
  PullTrajectory trajectory = PullTrajectory::vertical;  ///< pull only: its shape
  std::vector<ExpectedEffect> expected{};  ///< what the knowledge base expects it to achieve (expected/2)

  friend bool operator==(const Action& a, const Action& b) {
    return a.kind == b.kind && a.arm == b.arm && a.block == b.block && a.step == b.step;
  }
};

const char* to_string(ActionKind kind);
/// "reach(psm1,b(3,5),0)"-style ASP atom of an action.
std::string action_atom(const Action& action);
/// @throws InputError for a name other than reach, grasp, release, pull or move.
ActionKind action_kind_from_string(const std::string& name);
/// @throws InputError for a name other than psm1 or psm2.
Arm arm_from_string(const std::string& name);
/// Reads an action atom as action_atom writes it or as a user types it: "reach(psm2,b(2,3))",
/// "reach(psm2,b(2,3),4)" (with its step), "release(psm1)"; spaces and a final '.' are ignored.
/// reach, grasp, pull and move name a block b(i,j) with i, j ≥ 1; release may name one. Whether
/// the block lies in the grid is the caller's check (the grid is the context's).
/// @throws InputError naming the atom and what was expected.
Action parse_action(const std::string& atom);

/// The recovery a plan carries out (Scenarios B and C of §IV-A), as the knowledge base shows it
/// (replan_kind/1 of asp/actions.lp): a lateral move, a new grasp after a release, or neither.
enum class ReplanKind { lateral, regrasp, other };
const char* to_string(ReplanKind kind);

enum class PlanStatus {
  found,         ///< a plan to the goal
  goal_reached,  ///< the ROI is already visible: empty plan
  no_plan,       ///< no admissible plan; `reason` says why
};

struct Plan {
  PlanStatus status = PlanStatus::no_plan;
  std::vector<Action> actions;                 ///< ordered by step
  std::vector<long long> objective;            ///< clingo cost vector, highest priority first
  bool optimal = false;                        ///< proven optimal before the deadline
  std::string reason;                          ///< for no_plan: why; otherwise empty
  std::vector<std::string> explanation;        ///< context in words, then one line per action
  std::vector<std::string> atoms;              ///< the answer set's shown atoms
  ReplanKind replan_kind = ReplanKind::other;  ///< from replan_kind/1 (fras's encoding only)
  double ground_ms = 0.0;
  double solve_ms = 0.0;
  double total_ms = 0.0;
  int horizon = 0;
};

}  // namespace fras
