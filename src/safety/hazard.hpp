#pragma once
/// The hazards of the independent safety monitor (README "Safety": hazard → check → reaction, as
/// an ISO 14971 hazard table lists them) and the checks themselves, each a small function over
/// plain data: the ground truth of the simulation and the arms, and the readings the loop saw.
/// Nothing here reads the reasoner's plan or motion control's setpoints (docs/architecture.md, "Safety":
/// safety trusts neither).

#include "core/types.hpp"

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace fras::safety {

enum class Hazard {
  force_over_limit,     ///< true tool force above ε for more than safety.force_ticks ticks
  grasp_in_attachment,  ///< grasped tissue inside an attachment-point disc (outside Scenario C)
  joint_limit,          ///< a measured PSM joint outside its limits
  rcm,                  ///< the tool shaft no longer passes through the port (RCM)
  workspace,            ///< the tool tip outside the workspace box
  joint_speed,          ///< a joint moved faster than the PSM's velocity limit
  tip_speed,            ///< the tool tip moved faster than safety.tip_speed_max_mm_s
  non_finite,           ///< a NaN or infinity in the ground truth or in a reading the loop uses
  stale_observation,    ///< no fresh force or kinematics reading for more than safety.stale_s
  solver_failure,       ///< the FE solve failed (no equilibrium)
  tissue_strain,        ///< some mesh edge stretched beyond safety.tear_strain
  arm_fault,            ///< a PSM reports the CRTK operating state FAULT
  link_stale,           ///< a remote arm's measured_cp older than robot.stale_s
  arm_state,            ///< a remote arm left ENABLED and homed (DISABLED, PAUSED, not homed)
  tracking_error,       ///< a remote arm's measured tip farther than robot.tracking_mm from its command
};
inline constexpr int kHazardCount = 15;

/// One row of the hazard table: what the hazard is, how it is checked, how the monitor reacts.
struct HazardInfo {
  Hazard hazard;
  const char* name;   ///< snake_case, as in JSON output and the README table
  const char* check;  ///< the check in words
};
/// The table, in enum order.
const std::array<HazardInfo, kHazardCount>& hazard_table();
const char* to_string(Hazard hazard);

/// A hazard found on a tick, with what was measured against what was allowed.
struct Finding {
  Hazard hazard;
  int arm = -1;  ///< arm_index() of the arm concerned, −1 for the tissue or the solver
  std::string detail;
};

/// An attachment-point disc, tissue frame, mm (z ignored).
struct Disc {
  Vec3 centre_mm = Vec3::Zero();
  double radius_mm = 0.0;
};

/// One arm as measured by the arm itself (CRTK measured_js / measured_cp), with its limits.
struct ArmTruth {
  std::array<double, 6> joints{};     ///< rad, or mm for the insertion
  std::array<double, 6> joint_min{};  ///< joint limits, same units
  std::array<double, 6> joint_max{};
  std::array<double, 6> joint_speed_max{};  ///< velocity limits, rad/s or mm/s
  Vec3 tip_mm = Vec3::Zero();               ///< tool tip, tissue frame
  Vec3 port_mm = Vec3::Zero();              ///< the incision point the shaft must pass through (RCM)
  Vec3 shaft_a_mm = Vec3::Zero();           ///< two points on the tool shaft axis, tissue frame
  Vec3 shaft_b_mm = Vec3::Zero();
  bool fault = false;  ///< CRTK operating state FAULT
  std::string fault_reason;
  /// An arm behind a link (ROS): what the link reports. An in-process arm has no link (remote false).
  bool remote = false;
  double reading_age_s = 0.0;  ///< wall time since its last measured_cp arrived
  std::string state;           ///< its operating state as it reported it ("ENABLED", …)
  bool homed = true;
  double tracking_mm = 0.0;  ///< |measured tip − commanded tip|, mm
  std::string invalid;       ///< why its last message was rejected ("" = none): a non_finite finding
};

// ---- the checks: each returns the finding, or nothing when the hazard does not hold ----

/// @param limit_n the force hazard limit, N: safety.force_limit_factor × ε (framework::monitor_setup); 0 = no
/// limit.
/// @param above_ticks consecutive ticks (this one included) with force > limit_n.
std::optional<Finding> check_force(int arm, double tool_force_n, double limit_n, int above_ticks,
                                   int allowed_ticks);
/// Grasped tissue inside an AP disc: any grasped node whose rest x–y lies within a disc.
/// @param grasped_rest_mm rest positions of the arm's grasped nodes.
std::optional<Finding> check_grasp_in_attachment(int arm, std::span<const Vec3> grasped_rest_mm,
                                                 std::span<const Disc> discs);
std::optional<Finding> check_joint_limits(int arm, const ArmTruth& truth);
std::optional<Finding> check_rcm(int arm, const ArmTruth& truth, double tolerance_mm);
/// The workspace box: x–y within [x_min − m, x_max + m] × [y_min − m, y_max + m], z within
/// [−floor_mm, ceiling_mm].
struct Workspace {
  double x_min_mm = -50, x_max_mm = 50, y_min_mm = -60, y_max_mm = 60;
  double margin_mm = 30, floor_mm = 1, ceiling_mm = 150;
};
std::optional<Finding> check_workspace(int arm, const Vec3& tip_mm, const Workspace& workspace);
/// Joint speeds from two successive measured joint vectors dt_s apart (the monitor's own finite
/// difference, not the arm's reported velocity), against the limits with 1 % tolerance.
std::optional<Finding> check_joint_speed(int arm, const ArmTruth& before, const ArmTruth& now, double dt_s);
std::optional<Finding> check_tip_speed(int arm, const Vec3& before_mm, const Vec3& now_mm, double dt_s,
                                       double limit_mm_s);
/// `what` names the quantity in the finding ("true tool force"; the arm's name is appended).
std::optional<Finding> check_finite(std::span<const double> values, const char* what, int arm = -1);
std::optional<Finding> check_finite(std::span<const Vec3> points, const char* what, int arm = -1);
/// @param age_s now minus the time the reading was taken.
std::optional<Finding> check_fresh(double age_s, double stale_s, const char* what);
std::optional<Finding> check_solver(bool failed, const std::string& reason);
std::optional<Finding> check_arm_fault(int arm, const ArmTruth& truth);
/// The link checks of a remote arm (nothing for an in-process one): an invalid message
/// (non_finite), a stale reading, an arm that left ENABLED and homed, a tracking error.
/// @param stale_s, tracking_mm robot.stale_s and robot.tracking_mm.
std::optional<Finding> check_invalid_message(int arm, const ArmTruth& truth);
std::optional<Finding> check_link_stale(int arm, const ArmTruth& truth, double stale_s);
std::optional<Finding> check_arm_state(int arm, const ArmTruth& truth);
std::optional<Finding> check_tracking(int arm, const ArmTruth& truth, double tracking_mm);

/// The mesh edges (unique node pairs of the tets), for the strain check.
std::vector<std::array<int, 2>> mesh_edges(std::span<const std::array<int, 4>> tets);
/// Largest engineering strain |x_a − x_b| / |X_a − X_b| − 1 over the edges, and its edge. Edges
/// with a node flagged in `excluded` (indexed by node; empty = none) are skipped: the monitor
/// skips the grasped nodes, which the rigid grasp model moves as one block, concentrating strain
/// on the jaws' contact patch rather than where the tissue would tear.
struct EdgeStrain {
  double strain = 0.0;
  int edge = -1;
};
EdgeStrain max_edge_strain(std::span<const std::array<int, 2>> edges, std::span<const Vec3> rest_mm,
                           std::span<const Vec3> current_mm, std::span<const char> excluded = {});
std::optional<Finding> check_strain(const EdgeStrain& strain, double tear_strain);

}  // namespace fras::safety
