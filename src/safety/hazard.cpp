#include "safety/hazard.hpp"

#include <fmt/format.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fras::safety {

const std::array<HazardInfo, kHazardCount>& hazard_table() {
  static const std::array<HazardInfo, kHazardCount> kTable{{
      {Hazard::force_over_limit, "force_over_limit",
       "true tool force (Σ reactions over the grasped nodes) > safety.force_limit_factor × "
       "force.limit_n (1.2: the loop's own lateral-move allowance with margin) for more than "
       "safety.force_ticks consecutive ticks"},
      {Hazard::grasp_in_attachment, "grasp_in_attachment",
       "a grasped node's rest x–y lies inside an attachment-point disc (the first grasp of Scenario C "
       "exempt)"},
      {Hazard::joint_limit, "joint_limit", "a measured PSM joint outside the dVRK's joint limits"},
      {Hazard::rcm, "rcm", "the tool shaft axis passes farther than safety.rcm_tolerance_mm from the port"},
      {Hazard::workspace, "workspace",
       "tool tip outside the tissue's x–y extent + safety.workspace_margin_mm, below "
       "−safety.workspace_floor_mm or above safety.workspace_ceiling_mm"},
      {Hazard::joint_speed, "joint_speed",
       "a joint's speed between two ticks (the monitor's own difference) above the PSM's velocity limit "
       "+ 1 %"},
      {Hazard::tip_speed, "tip_speed", "tool-tip speed between two ticks above safety.tip_speed_max_mm_s"},
      {Hazard::non_finite, "non_finite",
       "a NaN or infinity in the ground truth or in a reading the loop uses"},
      {Hazard::stale_observation, "stale_observation",
       "the loop's force or kinematics reading older than safety.stale_s"},
      {Hazard::solver_failure, "solver_failure", "the FE solve found no equilibrium for the tick"},
      {Hazard::tissue_strain, "tissue_strain", "largest mesh-edge engineering strain > safety.tear_strain"},
      {Hazard::arm_fault, "arm_fault", "a PSM reports the CRTK operating state FAULT"},
      {Hazard::link_stale, "link_stale",
       "a remote arm's last measured_cp measured (header stamp) or arrived more than robot.stale_s ago"},
      {Hazard::arm_state, "arm_state", "a remote arm reports a state other than ENABLED, or not homed"},
      {Hazard::tracking_error, "tracking_error",
       "a remote arm's measured tool tip farther than robot.tracking_mm from the tip last commanded"},
  }};
  return kTable;
}

namespace {
std::string owner(int arm) {
  return arm < 0 ? std::string() : std::string(" of ") + arm_name(kArms[static_cast<std::size_t>(arm)]);
}
}  // namespace

const char* to_string(Hazard hazard) {
  return hazard_table()[static_cast<std::size_t>(hazard)].name;
}

std::optional<Finding> check_force(int arm, double tool_force_n, double limit_n, int above_ticks,
                                   int allowed_ticks) {
  if (limit_n <= 0.0 || above_ticks <= allowed_ticks) return std::nullopt;
  return Finding{Hazard::force_over_limit, arm,
                 fmt::format("true tool force {:.3f} N > {:g} N (safety.force_limit_factor × ε) for {} ticks",
                             tool_force_n, limit_n, above_ticks)};
}

std::optional<Finding> check_grasp_in_attachment(int arm, std::span<const Vec3> grasped_rest_mm,
                                                 std::span<const Disc> discs) {
  for (const Vec3& p : grasped_rest_mm) {
    for (const Disc& d : discs) {
      const double r = std::hypot(p.x() - d.centre_mm.x(), p.y() - d.centre_mm.y());
      if (r <= d.radius_mm) {
        return Finding{
            Hazard::grasp_in_attachment, arm,
            fmt::format("grasped tissue at ({:.1f}, {:.1f}) mm is {:.1f} mm from the AP at ({:.1f}, "
                        "{:.1f}) mm (radius {:g} mm)",
                        p.x(), p.y(), r, d.centre_mm.x(), d.centre_mm.y(), d.radius_mm)};
      }
    }
  }
  return std::nullopt;
}

std::optional<Finding> check_joint_limits(int arm, const ArmTruth& truth) {
  for (std::size_t i = 0; i < truth.joints.size(); ++i) {
    const double q = truth.joints[i];
    if (q < truth.joint_min[i] || q > truth.joint_max[i]) {
      return Finding{Hazard::joint_limit, arm,
                     fmt::format("joint {} at {:.4f} outside [{:.4f}, {:.4f}]", i + 1, q, truth.joint_min[i],
                                 truth.joint_max[i])};
    }
  }
  return std::nullopt;
}

std::optional<Finding> check_rcm(int arm, const ArmTruth& truth, double tolerance_mm) {
  const Vec3 axis = truth.shaft_b_mm - truth.shaft_a_mm;
  const double length = axis.norm();
  if (!(length > 0.0)) {
    return Finding{Hazard::rcm, arm, "the tool shaft axis is undefined (both shaft points coincide)"};
  }
  const double off = (truth.port_mm - truth.shaft_a_mm).cross(axis / length).norm();
  if (off > tolerance_mm) {
    return Finding{
        Hazard::rcm, arm,
        fmt::format("the shaft passes {:.2f} mm from the port (tolerance {:g} mm)", off, tolerance_mm)};
  }
  return std::nullopt;
}

std::optional<Finding> check_workspace(int arm, const Vec3& tip_mm, const Workspace& w) {
  const bool inside = tip_mm.x() >= w.x_min_mm - w.margin_mm && tip_mm.x() <= w.x_max_mm + w.margin_mm &&
                      tip_mm.y() >= w.y_min_mm - w.margin_mm && tip_mm.y() <= w.y_max_mm + w.margin_mm &&
                      tip_mm.z() >= -w.floor_mm && tip_mm.z() <= w.ceiling_mm;
  if (inside) return std::nullopt;
  return Finding{
      Hazard::workspace, arm,
      fmt::format("tool tip at ({:.1f}, {:.1f}, {:.1f}) mm outside x [{:g}, {:g}], y [{:g}, {:g}], "
                  "z [{:g}, {:g}] mm",
                  tip_mm.x(), tip_mm.y(), tip_mm.z(), w.x_min_mm - w.margin_mm, w.x_max_mm + w.margin_mm,
                  w.y_min_mm - w.margin_mm, w.y_max_mm + w.margin_mm, -w.floor_mm, w.ceiling_mm)};
}

std::optional<Finding> check_joint_speed(int arm, const ArmTruth& before, const ArmTruth& now, double dt_s) {
  for (std::size_t i = 0; i < now.joints.size(); ++i) {
    const double speed = std::abs(now.joints[i] - before.joints[i]) / dt_s;
    if (speed > 1.01 * now.joint_speed_max[i]) {
      return Finding{
          Hazard::joint_speed, arm,
          fmt::format("joint {} moved at {:.4f}/s, limit {:.4f}/s", i + 1, speed, now.joint_speed_max[i])};
    }
  }
  return std::nullopt;
}

std::optional<Finding> check_tip_speed(int arm, const Vec3& before_mm, const Vec3& now_mm, double dt_s,
                                       double limit_mm_s) {
  const double speed = (now_mm - before_mm).norm() / dt_s;
  if (speed <= limit_mm_s) return std::nullopt;
  return Finding{Hazard::tip_speed, arm,
                 fmt::format("tool tip moved at {:.1f} mm/s, limit {:g} mm/s", speed, limit_mm_s)};
}

std::optional<Finding> check_finite(std::span<const double> values, const char* what, int arm) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return Finding{Hazard::non_finite, arm, fmt::format("{}{} [{}] is {}", what, owner(arm), i, values[i])};
    }
  }
  return std::nullopt;
}

std::optional<Finding> check_finite(std::span<const Vec3> points, const char* what, int arm) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      return Finding{Hazard::non_finite, arm,
                     fmt::format("{}{} [{}] is ({}, {}, {})", what, owner(arm), i, points[i].x(),
                                 points[i].y(), points[i].z())};
    }
  }
  return std::nullopt;
}

std::optional<Finding> check_fresh(double age_s, double stale_s, const char* what) {
  if (age_s <= stale_s + 1e-9) return std::nullopt;
  return Finding{Hazard::stale_observation, -1,
                 fmt::format("{} is {:.3f} s old (limit {:g} s)", what, age_s, stale_s)};
}

std::optional<Finding> check_solver(bool failed, const std::string& reason) {
  if (!failed) return std::nullopt;
  return Finding{Hazard::solver_failure, -1, reason};
}

std::optional<Finding> check_arm_fault(int arm, const ArmTruth& truth) {
  if (!truth.fault) return std::nullopt;
  return Finding{Hazard::arm_fault, arm,
                 truth.fault_reason.empty() ? std::string("operating state FAULT")
                                            : "operating state FAULT: " + truth.fault_reason};
}

std::optional<Finding> check_invalid_message(int arm, const ArmTruth& truth) {
  if (!truth.remote || truth.invalid.empty()) return std::nullopt;
  return Finding{Hazard::non_finite, arm, "invalid message from the arm: " + truth.invalid};
}

std::optional<Finding> check_link_stale(int arm, const ArmTruth& truth, double stale_s) {
  if (!truth.remote || !(truth.reading_age_s > stale_s)) return std::nullopt;
  return Finding{Hazard::link_stale, arm,
                 fmt::format("measured_cp{} is {:.3f} s old (robot.stale_s = {:g} s)", owner(arm),
                             truth.reading_age_s, stale_s)};
}

std::optional<Finding> check_arm_state(int arm, const ArmTruth& truth) {
  if (!truth.remote || (truth.state == "ENABLED" && truth.homed)) return std::nullopt;
  return Finding{
      Hazard::arm_state, arm,
      fmt::format("the arm{} reports {}{}", owner(arm), truth.state.empty() ? "no state" : truth.state,
                  truth.homed ? "" : ", not homed")};
}

std::optional<Finding> check_tracking(int arm, const ArmTruth& truth, double tracking_mm) {
  if (!truth.remote || !(truth.tracking_mm > tracking_mm)) return std::nullopt;
  return Finding{Hazard::tracking_error, arm,
                 fmt::format("measured tip{} {:.2f} mm from its command (robot.tracking_mm = {:g} mm)",
                             owner(arm), truth.tracking_mm, tracking_mm)};
}

std::vector<std::array<int, 2>> mesh_edges(std::span<const std::array<int, 4>> tets) {
  std::vector<std::array<int, 2>> edges;
  edges.reserve(tets.size() * 6);
  for (const auto& t : tets) {
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) {
        edges.push_back({std::min(t[static_cast<std::size_t>(a)], t[static_cast<std::size_t>(b)]),
                         std::max(t[static_cast<std::size_t>(a)], t[static_cast<std::size_t>(b)])});
      }
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

EdgeStrain max_edge_strain(std::span<const std::array<int, 2>> edges, std::span<const Vec3> rest_mm,
                           std::span<const Vec3> current_mm, std::span<const char> excluded) {
  // Compared as squared lengths (one square root at the end): λ² = |x|² / |X|².
  double worst_ratio2 = 1.0;
  int worst = -1;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto a = static_cast<std::size_t>(edges[e][0]), b = static_cast<std::size_t>(edges[e][1]);
    if (!excluded.empty() && (excluded[a] || excluded[b])) continue;
    const double rest2 = (rest_mm[a] - rest_mm[b]).squaredNorm();
    const double now2 = (current_mm[a] - current_mm[b]).squaredNorm();
    // NaN positions compare false here; the non-finite check reports them.
    if (now2 > worst_ratio2 * rest2) {
      worst_ratio2 = now2 / rest2;
      worst = static_cast<int>(e);
    }
  }
  return {std::sqrt(worst_ratio2) - 1.0, worst};
}

std::optional<Finding> check_strain(const EdgeStrain& strain, double tear_strain) {
  if (tear_strain <= 0.0 || strain.strain <= tear_strain) return std::nullopt;
  return Finding{Hazard::tissue_strain, -1,
                 fmt::format("edge {} stretched by {:.1f} % (tear threshold {:.1f} %)", strain.edge,
                             100 * strain.strain, 100 * tear_strain)};
}

}  // namespace fras::safety
