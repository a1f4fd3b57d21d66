#include "framework/predictive.hpp"

namespace fras::framework {

std::vector<BlockId> ranked_grasp_points(reasoner::Reasoner& reasoner, Context context, int k) {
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

}  // namespace fras::framework
