#include "reasoner/explanation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <set>

namespace fras::reasoner {
namespace {

std::string list_blocks(const std::vector<BlockId>& ids) {
  constexpr std::size_t kShown = 12;
  std::string out;
  for (std::size_t k = 0; k < ids.size() && k < kShown; ++k) {
    if (k > 0) out += ' ';
    out += block_label(ids[k]);
  }
  if (ids.size() > kShown) out += fmt::format(" … (+{})", ids.size() - kShown);
  return out;
}

std::string ap_words(const BlockView& b) {
  if (b.nearest_ap_mm < 0) return "no attachment point on the tissue";
  return fmt::format("{} mm from the nearest attachment point", b.nearest_ap_mm);
}

std::string reach_reason(const ContextView& view, const BlockView& chosen, Objective objective, Arm arm,
                         const ShownReasons& shown) {
  // The runner-up: the admissible candidate other than the grasp point with the least cost vector.
  const CandidateCost* best = nullptr;
  for (const CandidateCost& c : shown.candidates) {
    if (c.block == chosen.id || !view.find(c.block)) continue;
    if (!best || c.cost < best->cost) best = &c;
  }
  const BlockView* runner_up = best ? view.find(best->block) : nullptr;
  auto numbers = [&](const BlockView& b, bool short_form) {
    std::string roi = b.roi_distance_mm >= 0 ? fmt::format("{} mm", b.roi_distance_mm) : "?";
    if (view.ignore_aps) return short_form ? roi : fmt::format("{} from the ROI", roi);
    std::string ap = objective == Objective::paper
                         ? fmt::format("sum of distances to the APs {} mm", b.ap_distance_sum_mm)
                         : (short_form ? (b.nearest_ap_mm < 0 ? std::string("no AP")
                                                              : fmt::format("{} mm", b.nearest_ap_mm))
                                       : ap_words(b));
    return short_form ? fmt::format("{}, {}", ap, roi) : fmt::format("{}, {} from the ROI", ap, roi);
  };
  std::string out = fmt::format("{} reach block {}: ", arm_name(arm), block_label(chosen.id));
  if (view.ignore_aps) out += "attachment points ignored for this grasp (Scenario C); ";
  out += numbers(chosen, false);
  if (runner_up) {
    out += fmt::format(" (runner-up {}: {})", block_label(runner_up->id), numbers(*runner_up, true));
  } else if (!shown.candidates.empty()) {
    out += " (the only admissible block)";
  }
  return out;
}

}  // namespace

int rounded_distance_mm(const BlockView& a, const BlockView& b) {
  const double dx = a.x_mm - b.x_mm, dy = a.y_mm - b.y_mm, dz = a.z_mm - b.z_mm;
  return static_cast<int>(std::lround(std::sqrt(dx * dx + dy * dy + dz * dz)));
}

const BlockView* ContextView::find(BlockId id) const {
  if (id.i < 1 || id.j < 1 || id.i > grid || id.j > grid) return nullptr;
  const std::size_t k = static_cast<std::size_t>((id.j - 1) * grid + (id.i - 1));
  return k < blocks.size() && blocks[k].id == id ? &blocks[k] : nullptr;
}

std::optional<BlockId> ContextView::roi_block() const {
  for (const BlockView& b : blocks) {
    if (b.above_roi) return b.id;
  }
  return std::nullopt;
}

int ap_distance_sum_mm(const ContextView& view, const BlockView& block) {
  std::set<int> distinct;
  for (const BlockView& other : view.blocks) {
    if (other.fixed) distinct.insert(rounded_distance_mm(block, other));
  }
  int sum = 0;
  for (int d : distinct) sum += d;
  return sum;
}

ContextView view_of(const Context& context, int clearance_cap_mm, bool with_ap_distance_sums) {
  ContextView view;
  view.grid = context.grid;
  view.visible_roi = context.visible_roi;
  view.ignore_aps = context.ignore_aps;
  const std::optional<BlockId> roi = fras::roi_block(context);
  view.blocks.reserve(context.blocks.size());
  for (const BlockFacts& b : context.blocks) {
    BlockView v;
    v.id = b.id;
    v.x_mm = static_cast<int>(std::lround(b.point_mm.x()));
    v.y_mm = static_cast<int>(std::lround(b.point_mm.y()));
    v.z_mm = static_cast<int>(std::lround(b.point_mm.z()));
    v.fixed = b.fixed;
    v.above_roi = b.above_roi;
    v.failed = b.failed;
    v.reachable_by = b.reachable_by;
    // The clearance/2 that context_to_asp renders, and the same distance uncapped for the words.
    const int nearest_mm = clearance_mm(context, b.id, INT_MAX);
    v.nearest_ap_mm = nearest_mm == INT_MAX ? -1 : nearest_mm;
    v.clearance_mm = std::min(clearance_cap_mm, nearest_mm);
    v.roi_distance_mm = roi ? block_distance_mm(context, b.id, *roi) : -1;
    view.blocks.push_back(v);
  }
  if (with_ap_distance_sums) {
    for (BlockView& v : view.blocks) v.ap_distance_sum_mm = ap_distance_sum_mm(view, v);
  }
  for (const Prediction& p : context.predictions)
    view.predictions.push_back({p.block, p.trajectory, p.visible_pct, p.force_centi_n});
  view.visibility_threshold_pct = context.visibility_threshold_pct;
  view.visible_pct = visibility_pct(context.visibility);
  view.prefer_most_visible = context.prefer_most_visible;
  for (Arm arm : kArms) {
    const ArmFacts& a = context.arms[arm_index(arm)];
    ArmView& v = view.arms[arm_index(arm)];
    v.closed_gripper = a.closed_gripper;
    v.max_height = a.max_height;
    v.moved = a.moved;
    v.at = a.at;
    v.in_hand = a.in_hand;
  }
  return view;
}

std::vector<std::string> describe_context(const ContextView& view) {
  std::vector<std::string> lines;
  std::vector<BlockId> fixed, failed;
  int reachable = 0;
  for (const BlockView& b : view.blocks) {
    if (b.fixed) fixed.push_back(b.id);
    if (b.failed) failed.push_back(b.id);
    if (b.reachable_by) ++reachable;
  }
  const std::optional<BlockId> roi = view.roi_block();
  lines.push_back(fmt::format("Context: grid {}×{} ({} blocks, {} reachable); ROI {} — {}", view.grid,
                              view.grid, view.blocks.size(), reachable,
                              roi ? fmt::format("under block {}", block_label(*roi)) : "not under the grid",
                              view.visible_roi ? "visible" : "hidden"));
  lines.push_back(fixed.empty() ? std::string("Attachment points: none")
                                : fmt::format("Attachment points: {} blocks close to APs: {}", fixed.size(),
                                              list_blocks(fixed)));
  if (!failed.empty())
    lines.push_back(fmt::format("Failed grasps, never chosen again: {}", list_blocks(failed)));
  for (Arm arm : kArms) {
    const ArmView& a = view.arms[arm_index(arm)];
    std::string line = fmt::format("{}: jaw {}", arm_name(arm), a.closed_gripper ? "closed" : "open");
    line += a.at ? fmt::format(", tool at block {}", block_label(*a.at))
                 : std::string(", tool off the grid points");
    if (a.in_hand) line += fmt::format(", holding the tissue at {}", block_label(*a.in_hand));
    if (a.max_height) line += ", stopped by the force limit (max height)";
    lines.push_back(line);
  }
  if (view.ignore_aps) lines.emplace_back("Scenario C: this grasp selection ignores the attachment points");
  return lines;
}

namespace {

/// "(3,4), pull tilted 20° away from the AP at (4,4): predicted 92 % visible at 0.41 N; runner-up
/// (2,3): 61 %": why the predictive strategy chose the pull's block and trajectory.
std::string prediction_reason(const ContextView& view, const Action& pull) {
  const PredictionView* chosen = nullptr;
  const PredictionView* runner_up = nullptr;
  for (const PredictionView& p : view.predictions) {
    if (p.block == *pull.block && p.trajectory == pull.trajectory) chosen = &p;
  }
  if (!chosen) return {};
  for (const PredictionView& p : view.predictions) {
    if (p.block == chosen->block) continue;
    if (!runner_up || p.visible_pct > runner_up->visible_pct ||
        (p.visible_pct == runner_up->visible_pct && p.force_centi_n < runner_up->force_centi_n))
      runner_up = &p;
  }
  std::string trajectory = describe(pull.trajectory);
  if (tilt_deg(pull.trajectory) > 0.0) {
    const BlockView* block = view.find(*pull.block);
    const BlockView* nearest = nullptr;
    for (const BlockView& b : view.blocks) {
      if (b.fixed && block &&
          (!nearest || rounded_distance_mm(*block, b) < rounded_distance_mm(*block, *nearest)))
        nearest = &b;
    }
    if (nearest) trajectory += fmt::format(" at {}", block_label(nearest->id));
  }
  std::string words = fmt::format("{}, {}: predicted {} % visible at {:.2f} N", block_label(chosen->block),
                                  trajectory, chosen->visible_pct, chosen->force_centi_n / 100.0);
  if (runner_up)
    words += fmt::format("; runner-up {}: {} % ({})", block_label(runner_up->block), runner_up->visible_pct,
                         describe(runner_up->trajectory));
  return words;
}

}  // namespace

namespace {

/// Why `arm` lets go of `held`, in the words of the case the program shows.
std::string release_words(Arm arm, const BlockView* held, std::optional<ReleaseReason> reason) {
  const std::string where = held ? block_label(held->id) : std::string("its grasp point");
  switch (reason.value_or(ReleaseReason::empty_jaw)) {
    case ReleaseReason::near_ap:
      return fmt::format(
          "{} release: the force limit tripped with the grasp at {} close to an attachment point "
          "(recovery C); let go and grasp a new point chosen with the full objective",
          arm_name(arm), where);
    case ReleaseReason::predicted_regrasp:
      return fmt::format(
          "{} release: the force limit stopped the arm at {} and a new grasp is predicted to expose the "
          "ROI (predictive strategy); let go and grasp there",
          arm_name(arm), where);
    case ReleaseReason::no_lateral_left:
      return fmt::format(
          "{} release: the force limit stopped the arm at {} and no lateral move is left (it was made, "
          "or the tool is already over the ROI); let go and grasp elsewhere",
          arm_name(arm), where);
    case ReleaseReason::empty_jaw: break;
  }
  return fmt::format("{} release: open the jaw before grasping", arm_name(arm));
}

}  // namespace

void explain(const ContextView& view, Objective objective, Plan& plan, const ShownReasons& shown) {
  plan.explanation = describe_context(view);
  switch (plan.status) {
    case PlanStatus::goal_reached:
      plan.explanation.emplace_back("Plan: none needed, the ROI is already visible");
      return;
    case PlanStatus::no_plan:
      plan.explanation.emplace_back(fmt::format("Plan: none — {}", plan.reason));
      return;
    case PlanStatus::found: break;
  }
  plan.explanation.emplace_back(
      fmt::format("Plan: {} action{}, objective {} ({}){}", plan.actions.size(),
                  plan.actions.size() == 1 ? "" : "s", to_string(objective), fmt::join(plan.objective, ", "),
                  plan.optimal ? ", proven optimal" : ", best found by the deadline"));
  for (Action& action : plan.actions) {
    const ArmView& arm = view.arms[arm_index(action.arm)];
    const BlockView* block = action.block ? view.find(*action.block) : nullptr;
    const BlockView* held = arm.in_hand ? view.find(*arm.in_hand) : nullptr;
    const std::string label = action.block ? block_label(*action.block) : std::string();
    switch (action.kind) {
      case ActionKind::reach:
        action.reason = block ? reach_reason(view, *block, objective, action.arm, shown)
                              : fmt::format("{} reach block {}", arm_name(action.arm), label);
        break;
      case ActionKind::grasp:
        action.reason = fmt::format(
            "{} grasp block {}: close the jaw on the tissue there (expected: jaw closed, "
            "tissue in hand)",
            arm_name(action.arm), label);
        break;
      case ActionKind::pull:
        action.reason =
            fmt::format("{} pull block {}: lift the tissue to expose the ROI (expected: ROI visible)",
                        arm_name(action.arm), label);
        if (const std::string predicted = action.block ? prediction_reason(view, action) : std::string();
            !predicted.empty())
          action.reason = fmt::format("{} pull block {} — {}", arm_name(action.arm), label, predicted);
        break;
      case ActionKind::move:
        action.reason = fmt::format(
            "{} move to block {} at the current height: the force limit stopped the pull with the grasp {} "
            "(away from the APs), so a lateral move over the ROI exposes it (recovery B; expected: ROI "
            "visible)",
            arm_name(action.arm), label,
            held ? fmt::format("at {}, {}", block_label(held->id), ap_words(*held))
                 : std::string("away from the APs"));
        break;
      case ActionKind::release:
        action.reason = release_words(action.arm, held, shown.release[arm_index(action.arm)]);
        break;
    }
    plan.explanation.push_back(fmt::format("  {}. {}", action.step, action.reason));
  }
}

}  // namespace fras::reasoner
