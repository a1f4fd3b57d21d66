#include "core/context.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fras {

std::vector<Prediction> Context::predictions_best_first() const {
  std::vector<Prediction> best = predictions;
  std::stable_sort(best.begin(), best.end(), [](const Prediction& a, const Prediction& b) {
    return a.visible_pct != b.visible_pct ? a.visible_pct > b.visible_pct : a.force_centi_n < b.force_centi_n;
  });
  return best;
}

int visibility_pct(double visibility) {
  return static_cast<int>(std::floor(100.0 * visibility + 1e-9));
}

int block_distance_mm(const Context& context, BlockId a, BlockId b) {
  return static_cast<int>(std::lround((context.block(a).point_mm - context.block(b).point_mm).norm()));
}

int clearance_mm(const Context& context, BlockId block, int cap_mm) {
  int best = cap_mm;
  for (const BlockFacts& other : context.blocks) {
    if (other.fixed) best = std::min(best, block_distance_mm(context, block, other.id));
  }
  return best;
}

std::optional<BlockId> roi_block(const Context& context) {
  for (const BlockFacts& b : context.blocks) {
    if (b.above_roi) return b.id;
  }
  return std::nullopt;
}

std::string context_to_asp(const Context& context, int clearance_cap_mm) {
  std::string out;
  auto line = [&out](const std::string& atom) {
    out += atom;
    out += ".\n";
  };
  line(fmt::format("grid({})", context.grid));
  const std::optional<BlockId> roi = roi_block(context);
  for (const BlockFacts& b : context.blocks) {
    const std::string term = block_term(b.id);
    line(fmt::format("block({})", term));
    line(fmt::format("block_point({},{},{},{})", term, std::lround(b.point_mm.x()),
                     std::lround(b.point_mm.y()), std::lround(b.point_mm.z())));
    if (b.reachable_by) line(fmt::format("reachable({},{})", arm_name(*b.reachable_by), term));
    if (b.fixed) line(fmt::format("fixed({})", term));
    if (b.above_roi) line(fmt::format("above_roi({})", term));
    if (b.failed) line(fmt::format("failed({})", term));
    line(fmt::format("clearance({},{})", term, clearance_mm(context, b.id, clearance_cap_mm)));
    if (roi) line(fmt::format("roi_distance({},{})", term, block_distance_mm(context, b.id, *roi)));
  }
  for (Arm arm : kArms) {
    const ArmFacts& a = context.arms[arm_index(arm)];
    if (a.closed_gripper) line(fmt::format("closed_gripper({})", arm_name(arm)));
    if (a.at) line(fmt::format("at({},{})", arm_name(arm), block_term(*a.at)));
    if (a.in_hand) line(fmt::format("in_hand({},{})", arm_name(arm), block_term(*a.in_hand)));
    if (a.max_height) line(fmt::format("max_height({})", arm_name(arm)));
    if (a.moved) line(fmt::format("moved({})", arm_name(arm)));
  }
  if (context.visible_roi) line("visible_roi");
  if (context.ignore_aps) line("ignore_aps");
  for (const Prediction& p : context.predictions) {
    line(fmt::format("predicted({},{},{},{})", block_term(p.block), to_string(p.trajectory), p.visible_pct,
                     p.force_centi_n));
  }
  if (!context.predictions.empty()) {
    line(fmt::format("visibility_threshold_pct({})", context.visibility_threshold_pct));
    line(fmt::format("visible_pct({})", visibility_pct(context.visibility)));
    if (context.prefer_most_visible) line("prefer_most_visible");
  }
  return out;
}

}  // namespace fras
