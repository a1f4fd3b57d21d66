#pragma once
/// A robot-arm interface with the Collaborative Robotics Toolkit (CRTK) names used by the dVRK
/// (https://crtk-robotics.readthedocs.io): measured_* / setpoint_* for state, servo_* for
/// streamed setpoints tracked immediately, move_* for goals the arm interpolates to itself,
/// operating_state with enable/disable/pause/resume. The simulated PSM implements it; a bridge
/// to a real dVRK (ROS topics PSM1/measured_cp, PSM1/servo_cp, PSM1/jaw/move_jp, …) can implement
/// it later without touching the callers.
///
/// Units at this boundary follow fras (docs/architecture.md, "Frames and units"): Cartesian poses in the
/// tissue frame, mm; joint positions in rad for revolute joints and mm for the prismatic insertion.

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace fras::robot {

/// CRTK operating states.
enum class OperatingState { disabled, enabled, paused, fault };
/// "DISABLED", "ENABLED", "PAUSED", "FAULT" as CRTK spells them.
const char* to_string(OperatingState state);

/// Joint state (CRTK measured_js / setpoint_js): rad or mm, rad/s or mm/s.
struct JointState {
  std::vector<std::string> name;
  std::vector<double> position;
  std::vector<double> velocity;
};

/// Outcome of a command: accepted, or refused with a reason the supervisor can read.
struct CommandResult {
  bool accepted = true;
  std::string reason;
  explicit operator bool() const { return accepted; }
  static CommandResult ok() { return {}; }
  static CommandResult refused(std::string why) { return {false, std::move(why)}; }
};

/// The gripper jaw of a tool (CRTK sub-device "jaw"): one joint, angle in rad.
class CrtkJaw {
 public:
  virtual ~CrtkJaw() = default;
  virtual JointState measured_js() const = 0;
  virtual JointState setpoint_js() const = 0;
  /// Stream a jaw angle (rad), tracked at the jaw's velocity limit.
  virtual CommandResult servo_jp(double angle_rad) = 0;
  /// Move the jaw to an angle (rad) along the arm's own trajectory.
  virtual CommandResult move_jp(double angle_rad) = 0;
};

/// A CRTK arm: a patient-side manipulator with a tool.
class CrtkArm {
 public:
  virtual ~CrtkArm() = default;

  virtual const std::string& name() const = 0;

  virtual OperatingState operating_state() const = 0;
  virtual CommandResult enable() = 0;
  virtual CommandResult disable() = 0;
  virtual CommandResult pause() = 0;
  virtual CommandResult resume() = 0;
  /// True while a move_* trajectory runs or the measured state still lags the setpoint.
  virtual bool is_busy() const = 0;

  /// Tool-tip pose, tissue frame, mm (CRTK measured_cp).
  virtual Eigen::Isometry3d measured_cp() const = 0;
  /// Commanded tool-tip pose, tissue frame, mm (CRTK setpoint_cp).
  virtual Eigen::Isometry3d setpoint_cp() const = 0;
  virtual JointState measured_js() const = 0;
  virtual JointState setpoint_js() const = 0;

  /// Stream a tool-tip pose (tissue frame, mm); refused with a reason outside the workspace.
  virtual CommandResult servo_cp(const Eigen::Isometry3d& pose) = 0;
  /// Move to a tool-tip pose along the arm's own trajectory.
  virtual CommandResult move_cp(const Eigen::Isometry3d& pose) = 0;
  /// Stream joint positions (rad / mm).
  virtual CommandResult servo_jp(const std::vector<double>& position) = 0;
  /// Move to joint positions along the arm's own trajectory.
  virtual CommandResult move_jp(const std::vector<double>& position) = 0;
  /// Stop where the arm is now (CRTK hold).
  virtual CommandResult hold() = 0;

  virtual CrtkJaw& jaw() = 0;
  virtual const CrtkJaw& jaw() const = 0;
};

}  // namespace fras::robot
