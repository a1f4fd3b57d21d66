#include "safety/monitor.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace fras::safety {

SafetyMonitor::SafetyMonitor(MonitorSetup setup)
    : setup_(std::move(setup)), edges_(mesh_edges(setup_.tets)) {}

namespace {

void add_finding(std::vector<Finding>& found, std::optional<Finding> f) {
  if (f) found.push_back(std::move(*f));
}

}  // namespace

std::vector<Finding> SafetyMonitor::check(const TickInputs& in) {
  std::vector<Finding> found;
  const SafetyConfig& s = setup_.safety;
  ++summary_.ticks;
  for (int arm = 0; arm < 2; ++arm) check_arm(arm, in, found);
  add_finding(found, check_fresh(in.t_s - in.force_sample_t_s, s.stale_s, "the force reading"));
  add_finding(found, check_fresh(in.t_s - in.kinematics_sample_t_s, s.stale_s, "the kinematics reading"));
  add_finding(found, check_solver(in.solver_failed, in.solver_reason));
  if (!in.solver_failed && !in.positions_mm.empty()) {
    add_finding(found, check_finite(in.positions_mm, "tissue node position"));
    grasped_mask_.assign(in.positions_mm.size(), 0);
    for (const auto& nodes : in.grasped_nodes) {
      for (int v : nodes) {
        if (v >= 0 && static_cast<std::size_t>(v) < grasped_mask_.size())
          grasped_mask_[static_cast<std::size_t>(v)] = 1;
      }
    }
    const EdgeStrain strain = max_edge_strain(edges_, setup_.rest_mm, in.positions_mm, grasped_mask_);
    summary_.max_strain = std::max(summary_.max_strain, strain.strain);
    add_finding(found, check_strain(strain, s.tear_strain));
  }

  previous_arms_ = in.arms;
  have_previous_ = true;
  count_findings(found);
  return found;
}

void SafetyMonitor::check_arm(int arm, const TickInputs& in, std::vector<Finding>& found) {
  const auto add = [&found](std::optional<Finding> f) { add_finding(found, std::move(f)); };
  const SafetyConfig& s = setup_.safety;
  const auto a = static_cast<std::size_t>(arm);
  const ArmTruth& truth = in.arms[a];
  // Non-finite values first: the other checks would compare NaNs.
  add(check_invalid_message(arm, truth));
  add(check_finite(std::span<const double>(&in.tool_force_n[a], 1), "true tool force", arm));
  add(check_finite(std::span<const double>(truth.joints), "measured joints", arm));
  add(check_finite(std::span<const Vec3>(&truth.tip_mm, 1), "measured tool tip", arm));
  add(check_finite(std::span<const double>(&in.observed_force_n[a], 1), "force reading", arm));
  add(check_finite(std::span<const Vec3>(&in.observed_tip_mm[a], 1), "tool-tip reading", arm));

  summary_.max_true_force_n = std::max(summary_.max_true_force_n, in.tool_force_n[a]);
  const bool above = setup_.force_limit_n > 0.0 && in.tool_force_n[a] > setup_.force_limit_n;
  force_above_ticks_[a] = above ? force_above_ticks_[a] + 1 : 0;
  add(check_force(arm, in.tool_force_n[a], setup_.force_limit_n, force_above_ticks_[a], s.force_ticks));

  // A grasp onset: the arm holds nodes now and did not, or holds others.
  const std::span<const Vec3> grasped = in.grasped_rest_mm[a];
  if (grasped.empty()) {
    grasp_index_[a] = -1;
  } else if (grasp_index_[a] < 0 || grasped.front() != grasp_signature_[a]) {
    grasp_index_[a] = grasps_++;
    grasp_signature_[a] = grasped.front();
  }
  if (!(setup_.first_grasp_exempt && grasp_index_[a] == 0))
    add(check_grasp_in_attachment(arm, grasped, setup_.attachments));

  add(check_arm_fault(arm, truth));
  if (!truth.fault) add(check_arm_state(arm, truth));  // a faulted arm's state is not a second hazard
  add(check_link_stale(arm, truth, setup_.link_stale_s));
  add(check_tracking(arm, truth, setup_.tracking_mm));
  add(check_joint_limits(arm, truth));
  add(check_rcm(arm, truth, s.rcm_tolerance_mm));
  add(check_workspace(arm, truth.tip_mm, setup_.workspace));
  if (have_previous_) {
    add(check_joint_speed(arm, previous_arms_[a], truth, setup_.tick_s));
    add(check_tip_speed(arm, previous_arms_[a].tip_mm, truth.tip_mm, setup_.tick_s, s.tip_speed_max_mm_s));
  }
}

void SafetyMonitor::count_findings(const std::vector<Finding>& found) {
  if (found.empty()) return;
  const SafetyConfig& s = setup_.safety;
  ++summary_.hazard_ticks;
  for (const Finding& f : found) ++summary_.per_hazard[static_cast<std::size_t>(f.hazard)];
  // A failed solve leaves no equilibrium to go on from, and a NaN or infinite reading nothing the
  // loop can reason on: either stops the episode in shadow mode too (safety.react = false, the
  // nolimit scenario), and then it is the reason named.
  const auto solver = std::find_if(found.begin(), found.end(), [](const Finding& f) {
    return f.hazard == Hazard::solver_failure || f.hazard == Hazard::non_finite;
  });
  if (summary_.safe_stop) {
    // Already stopping: the loop has halted motion; nothing more to count.
  } else if (s.react || solver != found.end()) {
    summary_.safe_stop = true;
    const Finding& first = s.react ? found.front() : *solver;
    summary_.safe_stop_reason = fmt::format(
        "{}{}: {}", to_string(first.hazard),
        first.arm >= 0 ? std::string(" (") + arm_name(kArms[static_cast<std::size_t>(first.arm)]) + ")"
                       : std::string(),
        first.detail);
  } else {
    ++summary_.violations;
  }
}

}  // namespace fras::safety
