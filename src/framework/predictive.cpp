#include "framework/predictive.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace fras::framework {

std::vector<BlockId> ranked_grasp_points(reasoner::Reasoner& reasoner, Context context, int k,
                                         const std::vector<BlockId>& ranked_before) {
  for (BlockId block : ranked_before) context.block(block).failed = true;
  for (ArmFacts& arm : context.arms) {
    if (arm.in_hand) context.block(*arm.in_hand).failed = true;
    const Vec3 tip = arm.tip_mm;
    arm = ArmFacts{};
    arm.tip_mm = tip;
  }
  context.visible_roi = false;
  context.predictions.clear();
  std::vector<BlockId> ranked;
  for (int n = 0; n < k; ++n) {
    const Plan plan = reasoner.plan(context);
    std::optional<BlockId> chosen;
    for (const Action& a : plan.actions) {
      if (a.kind == ActionKind::grasp && a.block) chosen = a.block;
    }
    if (plan.status != PlanStatus::found || !chosen) break;
    ranked.push_back(*chosen);
    context.block(*chosen).failed = true;
  }
  return ranked;
}

bool needs_lookahead(const Context& context) {
  if (context.visible_roi) return false;
  for (const ArmFacts& arm : context.arms) {
    if (arm.in_hand && !arm.max_height) return false;
  }
  return true;
}

std::string describe_predictions(const Context& context, double lookahead_ms) {
  const std::vector<Prediction> best = context.predictions_best_first();
  constexpr std::size_t kShown = 4;
  std::string words = fmt::format(
      "look-ahead: {} candidates in {:.0f} ms; predicted:", context.predictions.size(), lookahead_ms);
  for (std::size_t k = 0; k < std::min(kShown, best.size()); ++k) {
    words += fmt::format("{} {} {} {} % at {:.2f} N", k == 0 ? "" : ",", block_label(best[k].block),
                         describe(best[k].trajectory), best[k].visible_pct, best[k].force_centi_n / 100.0);
  }
  const bool any = std::any_of(best.begin(), best.end(),
                               [&context](const Prediction& p) { return context.predicted_to_expose(p); });
  if (!any)
    words += context.prefer_most_visible
                 ? "; none is predicted to expose the ROI: the most visible one is grasped, and kept"
                 : "; none is predicted to expose the ROI: the paper's rules choose";
  return words;
}

}  // namespace fras::framework
