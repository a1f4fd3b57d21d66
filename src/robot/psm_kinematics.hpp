#pragma once
/// Kinematics of a da Vinci Research Kit patient-side manipulator (PSM) carrying a Large Needle
/// Driver (LND 400006), with the dVRK's published modified Denavit–Hartenberg parameters and
/// joint limits (jhu-dvrk/sawIntuitiveResearchKit: share/kinematic/psm.json,
/// share/tool/LARGE_NEEDLE_DRIVER_400006.json; limits from the dVRK user guide as listed in
/// psm-large-needle-driver.json "tool-joint-limit"; velocity/acceleration maxima from
/// mtsIntuitiveResearchKitPSM's joint trajectory defaults).
///
/// Base frame = the remote centre of motion (RCM). At q = 0 the tool shaft points along −z of the
/// base frame. Lengths are in mm; joint vector q = (outer_yaw rad, outer_pitch rad,
/// outer_insertion mm, outer_roll rad, outer_wrist_pitch rad, outer_wrist_yaw rad). The jaw is a
/// separate joint (rad) that does not move the tool tip.

#include "core/types.hpp"

#include <Eigen/Geometry>

#include <array>
#include <numbers>
#include <optional>
#include <string>

namespace fras::robot {

inline constexpr int kPsmJoints = 6;
/// Radians per degree: the dVRK documents its joint limits in degrees.
inline constexpr double kDeg = std::numbers::pi / 180.0;
using JointVector = Eigen::Matrix<double, kPsmJoints, 1>;

enum class JointType { revolute, prismatic };

/// One link in the modified (Craig) DH convention: T_{i-1,i} = Rx(alpha) Tx(a) Rz(theta) Tz(d),
/// with the joint value q added to theta (revolute) or d (prismatic) together with `offset`.
struct DhLink {
  std::string name;
  JointType type = JointType::revolute;
  double alpha_rad = 0.0;
  double a_mm = 0.0;
  double theta_rad = 0.0;
  double d_mm = 0.0;
  double offset = 0.0;  ///< rad (revolute) or mm (prismatic)
  double q_min = 0.0;   ///< joint limit, rad or mm
  double q_max = 0.0;
  double speed_max = 0.0;  ///< joint velocity limit, rad/s or mm/s
  double accel_max = 0.0;  ///< joint acceleration limit, rad/s² or mm/s²
};

/// Limits of the jaw (rad, rad/s).
struct JawLimits {
  double q_min = 0.0;
  double q_max = 0.0;
  double speed_max = 0.0;
};

/// Result of inverse kinematics: joints, or the reason the target is refused.
struct IkSolution {
  std::optional<JointVector> joints;
  std::string reason;  ///< empty when `joints` holds a solution
  explicit operator bool() const { return joints.has_value(); }
};

class PsmKinematics {
 public:
  /// The dVRK PSM with a Large Needle Driver (published parameters, see the file comment).
  static PsmKinematics large_needle_driver();

  const std::array<DhLink, kPsmJoints>& links() const { return links_; }
  const JawLimits& jaw_limits() const { return jaw_; }

  /// Tool-tip pose in the RCM (base) frame, mm, including the dVRK tool-tip rotation that maps
  /// the last DH frame to the ISI convention (z_tip along the jaws).
  Eigen::Isometry3d forward(const JointVector& q) const;
  /// Frames 0…6 of the DH chain (frame 0 = RCM), without the tool-tip rotation. For tests/display.
  std::array<Eigen::Isometry3d, kPsmJoints + 1> link_frames(const JointVector& q) const;

  /// Closed-form inverse kinematics for a full tip pose in the base frame (position + fixed
  /// orientation). The shaft must pass through the RCM, which fixes yaw, pitch and insertion once
  /// the wrist-pitch point is known; that point lies 9.1 mm (the LND's pitch–yaw link) behind the
  /// tip in the plane through the RCM normal to the wrist-yaw axis. Of the two branches the one
  /// within joint limits is returned; the roll is chosen among q4 + 2πk nearest `reference(3)`.
  /// @return joints, or a refusal naming the first violated limit.
  IkSolution inverse(const Eigen::Isometry3d& tip_in_base, const JointVector& reference) const;

  /// Empty when q is within the joint limits, otherwise which joint and by how much.
  std::string limit_violation(const JointVector& q) const;

 private:
  std::array<DhLink, kPsmJoints> links_;
  Eigen::Matrix3d tooltip_rotation_ = Eigen::Matrix3d::Identity();
  JawLimits jaw_;
};

/// Joint value in display units: degrees for revolute joints, mm for prismatic.
double joint_display_value(const DhLink& link, double q);

}  // namespace fras::robot
