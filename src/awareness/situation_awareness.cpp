#include "awareness/situation_awareness.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace fras::awareness {
namespace {

BlockGrid grid_from(const AwarenessConfig& config, const TissueObservation& observation) {
  return BlockGrid(config.grid, observation.x_min_mm, observation.x_max_mm, observation.y_min_mm,
                   observation.y_max_mm);
}

void validate(const AwarenessConfig& config, const ForceConfig& force) {
  if (!(config.visibility_threshold >= 0.0 && config.visibility_threshold <= 1.0)) {
    throw InputError(fmt::format("awareness.visibility_threshold: expected a share in [0, 1], got {}",
                                 config.visibility_threshold));
  }
  if (!(config.close_radius_mm > 0.0) || !std::isfinite(config.close_radius_mm)) {
    throw InputError(fmt::format("awareness.close_radius_mm: expected > 0, got {}", config.close_radius_mm));
  }
  if (!(config.at_radius_mm > 0.0) || !std::isfinite(config.at_radius_mm)) {
    throw InputError(fmt::format("awareness.at_radius_mm: expected > 0, got {}", config.at_radius_mm));
  }
  if (!std::isfinite(config.jaw_closed_deg)) {
    throw InputError(
        fmt::format("awareness.jaw_closed_deg: expected a finite angle, got {}", config.jaw_closed_deg));
  }
  if (!(force.limit_n >= 0.0)) {
    throw InputError(fmt::format("force.limit_n: expected >= 0 (0 disables), got {}", force.limit_n));
  }
}

void require_finite(const std::vector<Vec3>& points, const char* what) {
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!points[k].allFinite()) {
      throw SimulationError(fmt::format("observation: {} {} is not finite ({}, {}, {})", what, k,
                                        points[k].x(), points[k].y(), points[k].z()));
    }
  }
}

double xy_distance_sq(const Vec3& a, const Vec3& b) {
  return (a.head<2>() - b.head<2>()).squaredNorm();
}

// Whole mm, without a "-0".
std::string mm3(const Vec3& p) {
  return fmt::format("({}, {}, {}) mm", std::lround(p.x()), std::lround(p.y()), std::lround(p.z()));
}

/// The points P_close is drawn from and tracked in (awareness.close_points).
const std::vector<Vec3>& close_cloud(const AwarenessConfig& config, const TissueObservation& observation) {
  return config.close_points == ClosePoints::top ? observation.top_points_mm : observation.tissue_points_mm;
}

}  // namespace

SituationAwareness::SituationAwareness(const AwarenessConfig& awareness, const ForceConfig& force,
                                       const TissueObservation& initial, std::array<double, 2> arm_base_y_mm,
                                       ReachCheck reach_check)
    : config_(awareness),
      force_(force),
      grid_(grid_from(awareness, initial)),
      roi_mm_(initial.roi_mm),
      node_count_(close_cloud(awareness, initial).size()),
      arm_base_y_mm_(arm_base_y_mm),
      reach_check_(std::move(reach_check)) {
  validate(awareness, force);
  if (!initial.roi_mm.allFinite()) throw InputError("roi: p_ROI is not finite");
  if (!std::isfinite(arm_base_y_mm[0]) || !std::isfinite(arm_base_y_mm[1])) {
    throw InputError("awareness: arm base y positions must be finite");
  }
  const std::vector<Vec3>& cloud = close_cloud(awareness, initial);
  require_finite(cloud, "tissue node");
  // Alg. 1 line 3: P_close = {p ∈ P_t | ||p − p_ROI||₂ < 10 mm}.
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    if ((cloud[k] - initial.roi_mm).norm() < awareness.close_radius_mm) p_close_.push_back(k);
  }
  if (p_close_.empty()) {
    throw InputError(
        fmt::format("roi: no tissue point lies within {} mm of p_ROI = {} (P_close is empty): the ROI must "
                    "be under the tissue (for a tissue thicker than that, set awareness.close_points: all)",
                    awareness.close_radius_mm, mm3(initial.roi_mm)));
  }
  // Block points: the top node nearest each block centre at rest, followed from then on.
  if (initial.top_points_mm.empty()) throw InputError("observation: no top-surface points (P_t is empty)");
  const std::vector<Vec3>& rest = initial.rest_top_points_mm.size() == initial.top_points_mm.size()
                                      ? initial.rest_top_points_mm
                                      : initial.top_points_mm;
  require_finite(rest, "top-surface node at rest");
  top_count_ = rest.size();
  for (int j = 1; j <= grid_.n(); ++j) {
    for (int i = 1; i <= grid_.n(); ++i) {
      const Vec3 centre = grid_.centre({i, j});
      std::size_t nearest = 0;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < rest.size(); ++k) {
        const double d = xy_distance_sq(rest[k], centre);
        if (d < best) {
          best = d;
          nearest = k;
        }
      }
      block_nodes_.push_back(nearest);
    }
  }
}

std::pair<std::size_t, std::size_t> SituationAwareness::visible_count(
    const TissueObservation& observation) const {
  const std::vector<Vec3>& cloud = close_cloud(config_, observation);
  if (cloud.size() != node_count_) {
    throw InputError(fmt::format("observation: {} tissue points, but P_close was fixed on {} points",
                                 cloud.size(), node_count_));
  }
  std::size_t visible = 0;
  for (std::size_t k : p_close_) {
    const Vec3& p = cloud[k];
    if (!p.allFinite()) throw SimulationError(fmt::format("observation: tissue node {} is not finite", k));
    // Alg. 2 line 4: P_v = {p ∈ P_close | ||p − p_ROI||₂ > 10 mm}.
    if ((p - observation.roi_mm).norm() > config_.close_radius_mm) ++visible;
  }
  return {visible, p_close_.size()};
}

std::pair<double, bool> SituationAwareness::roi_visibility(const TissueObservation& observation) const {
  const auto [visible, close] = visible_count(observation);
  const double visibility = static_cast<double>(visible) / static_cast<double>(close);
  return {visibility, visibility > config_.visibility_threshold};
}

Context SituationAwareness::compute_fluents(const TissueObservation& observation,
                                            const RobotState& robot) const {
  if (observation.top_points_mm.size() != top_count_) {
    throw InputError(fmt::format("observation: {} top-surface points, but the block points were chosen on {}",
                                 observation.top_points_mm.size(), top_count_));
  }
  require_finite(observation.top_points_mm, "top-surface node");
  for (Arm arm : kArms) {
    if (!robot.tip_mm[arm_index(arm)].allFinite() || !std::isfinite(robot.jaw_deg[arm_index(arm)])) {
      throw SimulationError(fmt::format("robot state: {} tip or jaw is not finite", arm_name(arm)));
    }
  }
  Context context;
  context.grid = grid_.n();
  context.roi_mm = observation.roi_mm;

  // Lines 4–7: ROI visibility.
  std::tie(context.visibility, context.visible_roi) = roi_visibility(observation);

  // Lines 9–11: gripper state.
  for (Arm arm : kArms) {
    ArmFacts& facts = context.arms[arm_index(arm)];
    facts.tip_mm = robot.tip_mm[arm_index(arm)];
    facts.closed_gripper = robot.jaw_deg[arm_index(arm)] < config_.jaw_closed_deg;
  }

  add_block_fluents(observation, context);
  add_arm_fluents(context);
  context.ignore_aps = ignore_aps_;
  return context;
}

void SituationAwareness::add_block_fluents(const TissueObservation& observation, Context& context) const {
  // Line 13: blocks and their points; j indexes y, i indexes x, stored (j−1)·N + (i−1).
  const std::optional<BlockId> roi_block = grid_.locate(observation.roi_mm.x(), observation.roi_mm.y());
  std::vector<bool> fixed(static_cast<std::size_t>(grid_.n() * grid_.n()), false);
  for (const Vec3& ap : observation.attachment_points_mm) {
    if (const std::optional<BlockId> b = grid_.locate(ap.x(), ap.y())) {
      fixed[static_cast<std::size_t>((b->j - 1) * grid_.n() + (b->i - 1))] = true;
    }
  }
  context.blocks.reserve(fixed.size());
  for (int j = 1; j <= grid_.n(); ++j) {
    for (int i = 1; i <= grid_.n(); ++i) {
      BlockFacts block;
      block.id = {i, j};
      const std::size_t node = block_nodes_[context.blocks.size()];
      block.point_mm = observation.top_points_mm[node];
      // Lines 16–17.
      block.above_roi = roi_block == block.id;
      // Lines 19–20, with the kinematic check of the point now. The arm is the one on the block's
      // side of the tissue at rest (§III-A: PSM1 on the +y side, PSM2 on the −y side): a block on
      // the midline keeps its arm while the tissue sags by a hair to either side, so that a plan's
      // reach and grasp of it name the same admissible block.
      const double side_y = node < observation.rest_top_points_mm.size()
                                ? observation.rest_top_points_mm[node].y()
                                : block.point_mm.y();
      const Arm nearest =
          std::abs(arm_base_y_mm_[1] - side_y) < std::abs(arm_base_y_mm_[0] - side_y) ? Arm::psm2 : Arm::psm1;
      const std::optional<std::string> refusal =
          reach_check_ ? reach_check_(nearest, block.point_mm) : std::optional<std::string>{};
      if (refusal) {
        block.unreachable_reason = fmt::format("{}: {}", arm_name(nearest), *refusal);
      } else {
        block.reachable_by = nearest;
      }
      // Lines 22–23.
      block.fixed = fixed[static_cast<std::size_t>((j - 1) * grid_.n() + (i - 1))];
      block.failed =
          std::find(failed_blocks_.begin(), failed_blocks_.end(), block.id) != failed_blocks_.end();
      context.blocks.push_back(std::move(block));
    }
  }
}

void SituationAwareness::add_arm_fluents(Context& context) const {
  // Lines 24–30: arm location and tissue in hand.
  for (Arm arm : kArms) {
    ArmFacts& facts = context.arms[arm_index(arm)];
    double best = config_.at_radius_mm;
    for (const BlockFacts& block : context.blocks) {
      const double d = (facts.tip_mm - block.point_mm).norm();
      if (d < best) {
        best = d;
        facts.at = block.id;
      }
    }
    // Lines 29–30: the tissue in hand is the block grasped, as long as the jaw stays closed.
    if (facts.closed_gripper)
      facts.in_hand = grasped_block_[arm_index(arm)] ? grasped_block_[arm_index(arm)] : facts.at;
    facts.max_height = max_height_[arm_index(arm)];
    facts.moved = moved_[arm_index(arm)];
  }
}

double SituationAwareness::measured_force_n(const TissueObservation& observation, Arm arm) const {
  const double force = force_.measure == ForceMeasure::tool       ? observation.tool_force_n[arm_index(arm)]
                       : force_.measure == ForceMeasure::max_node ? observation.max_node_force_n
                                                                  : observation.ap_reaction_n;
  if (!std::isfinite(force)) {
    throw SimulationError(
        fmt::format("observation: {} force of {} is not finite", to_string(force_.measure), arm_name(arm)));
  }
  return force;
}

bool SituationAwareness::check_failure(const TissueObservation& observation, Arm arm) const {
  const double force = measured_force_n(observation, arm);
  if (force_.limit_n == 0.0) return false;  // ε = 0: no limit (Scenario nolimit)
  return force >= force_.limit_n;
}

std::optional<std::string> SituationAwareness::action_failure(const TissueObservation& observation,
                                                              const Action& action, double lift_mm) {
  const int arm = arm_index(action.arm);
  const double force = measured_force_n(observation, action.arm);
  if (action.kind == ActionKind::pull && check_failure(observation, action.arm)) {
    max_height_[arm] = true;
    return fmt::format("force limit: {:.3f} N ≥ ε = {:g} N at {:.1f} mm of lift", force, force_.limit_n,
                       lift_mm);
  }
  if (action.kind != ActionKind::move || force_.limit_n == 0.0 || !force_.guard_move) return std::nullopt;
  if (move_start_force_n_ < 0.0) move_start_force_n_ = force;
  const double start = std::max(force_.limit_n, move_start_force_n_);
  if (force < start + force_.move_guard_fraction * force_.limit_n) return std::nullopt;
  max_height_[arm] = true;
  return fmt::format("force limit during the lateral move: {:.3f} N, {:g}% of ε above its start at {:.3f} N",
                     force, 100.0 * force_.move_guard_fraction, start);
}

void SituationAwareness::note_action_start() {
  move_start_force_n_ = -1.0;
}

void SituationAwareness::note_grasp(Arm arm, BlockId block, bool captured) {
  ignore_aps_ = false;  // Scenario C ignores the APs for the first grasp only
  if (!captured) {
    note_failed(block);
    return;
  }
  grasped_block_[arm_index(arm)] = block;
}

void SituationAwareness::note_release(Arm arm, std::optional<BlockId> target) {
  // The tissue slips out as the jaws open; the block is not chosen again (Scenario C).
  const std::optional<BlockId> held =
      grasped_block_[arm_index(arm)] ? grasped_block_[arm_index(arm)] : target;
  if (held) note_failed(*held);
  grasped_block_[arm_index(arm)].reset();
  max_height_[arm_index(arm)] = false;
  moved_[arm_index(arm)] = false;
}

void SituationAwareness::note_completed_without_exposure(Arm arm) {
  max_height_[arm_index(arm)] = true;  // pulled to h (or moved) and still hidden: no higher
}

void SituationAwareness::note_moved(Arm arm) {
  moved_[arm_index(arm)] = true;
}

void SituationAwareness::note_failed(BlockId block) {
  if (std::find(failed_blocks_.begin(), failed_blocks_.end(), block) == failed_blocks_.end())
    failed_blocks_.push_back(block);
}

void SituationAwareness::set_ignore_aps_until_first_grasp(bool on) {
  ignore_aps_ = on;
}

Vec3 SituationAwareness::compute_target(const Action& action, const Context& context,
                                        const RobotState& robot) const {
  const Vec3& tip = robot.tip_mm[arm_index(action.arm)];
  if (action.kind != ActionKind::reach && action.kind != ActionKind::move) return tip;
  if (!action.block || action.block->i < 1 || action.block->j < 1 || action.block->i > context.grid ||
      action.block->j > context.grid ||
      context.blocks.size() != static_cast<std::size_t>(context.grid * context.grid)) {
    throw InputError(fmt::format("compute_target: {} needs a block of the {}×{} grid, got {}",
                                 action_atom(action), context.grid, context.grid,
                                 action.block ? block_label(*action.block) : "none"));
  }
  const Vec3& point = context.block(*action.block).point_mm;
  if (action.kind == ActionKind::reach) return point;
  const Vec3& xy = config_.move_target == MoveTarget::roi ? roi_mm_ : point;
  return Vec3(xy.x(), xy.y(), tip.z());
}

std::string SituationAwareness::to_asp(const Context& context, int clearance_cap_mm) {
  return context_to_asp(context, clearance_cap_mm);
}

std::vector<std::string> SituationAwareness::describe(const Context& context,
                                                      const TissueObservation& observation) const {
  std::vector<std::string> lines;
  const auto [visible, close] = visible_count(observation);
  const std::optional<BlockId> roi = fras::roi_block(context);
  lines.push_back(fmt::format(
      "ROI at ({}, {}) mm{}: {:.0f}% of the {} tissue points that covered it have moved more than {:.0f} mm "
      "away ({} of {}); it counts as visible above {:.0f}% → {}.",
      std::lround(context.roi_mm.x()), std::lround(context.roi_mm.y()),
      roi ? fmt::format(", under block {}", block_label(*roi)) : "", 100.0 * context.visibility, close,
      config_.close_radius_mm, visible, close, 100.0 * config_.visibility_threshold,
      context.visible_roi ? "VISIBLE" : "still covered"));
  for (Arm arm : kArms) {
    const ArmFacts& a = context.arms[arm_index(arm)];
    const std::string where =
        a.at ? fmt::format("at block {}", block_label(*a.at)) : std::string("not at any block");
    std::string line = fmt::format("{}: gripper {}, tip at {}, {}", arm_name(arm),
                                   a.closed_gripper ? "closed" : "open", mm3(a.tip_mm), where);
    if (a.in_hand) line += fmt::format(", holding the tissue at block {}", block_label(*a.in_hand));
    if (a.max_height) line += ", stopped pulling at the force limit";
    if (a.moved) line += ", lateral move already made with this grasp";
    line += '.';
    lines.push_back(std::move(line));
  }
  std::string fixed;
  std::string failed;
  std::array<std::string, 2> reach;
  std::vector<std::string> unreachable;
  for (const BlockFacts& b : context.blocks) {
    if (b.fixed) fixed += fmt::format(" {}", block_label(b.id));
    if (b.failed) failed += fmt::format(" {}", block_label(b.id));
    if (b.reachable_by) {
      reach[arm_index(*b.reachable_by)] += fmt::format(" {}", block_label(b.id));
    } else {
      unreachable.push_back(fmt::format("{} ({})", block_label(b.id), b.unreachable_reason));
    }
  }
  lines.push_back(fixed.empty() ? std::string("No block holds an attachment point.")
                                : fmt::format("Blocks fixed by attachment points:{}{}", fixed,
                                              context.ignore_aps ? " (ignored for this grasp)." : "."));
  if (!failed.empty())
    lines.push_back(fmt::format("Blocks where a grasp already failed (never chosen again):{}.", failed));
  for (Arm arm : kArms) {
    const std::string& r = reach[arm_index(arm)];
    lines.push_back(fmt::format("{} can reach:{}.", arm_name(arm), r.empty() ? " no block" : r));
  }
  for (const std::string& u : unreachable) lines.push_back(fmt::format("Out of reach: {}.", u));
  if (force_.limit_n == 0.0) {
    lines.push_back(fmt::format("Force: psm1 {:.3f} N, psm2 {:.3f} N, max nodal {:.3f} N; no force limit.",
                                observation.tool_force_n[0], observation.tool_force_n[1],
                                observation.max_node_force_n));
  } else {
    std::string status;
    for (Arm arm : kArms) {
      const double f = measured_force_n(observation, arm);
      status += fmt::format("{}{} {:.3f} N{}", status.empty() ? "" : ", ", arm_name(arm), f,
                            f >= force_.limit_n ? " (AT THE LIMIT)" : "");
    }
    lines.push_back(fmt::format("Force ({}): {}; limit {:.3f} N.",
                                force_.measure == ForceMeasure::tool ? "tool force per arm"
                                : force_.measure == ForceMeasure::max_node
                                    ? "max nodal force"
                                    : "reaction of the most loaded AP disc",
                                status, force_.limit_n));
  }
  return lines;
}

}  // namespace fras::awareness
