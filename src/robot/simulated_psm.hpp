#pragma once
/// A simulated dVRK PSM behind the CRTK interface: the published kinematics (psm_kinematics.hpp),
/// joint limits, and joint velocity limits on the motion between setpoint and measured state.

#include "core/types.hpp"
#include "robot/crtk_arm.hpp"
#include "robot/psm_kinematics.hpp"
#include "robot/trapezoid.hpp"

#include <optional>
#include <string>

namespace fras::robot {

class SimulatedPsm final : public CrtkArm {
 public:
  /// @param rcm_in_tissue pose of the RCM (the kinematic base frame) in the tissue frame, mm.
  /// @param tool_orientation fixed tool-tip orientation in the tissue frame used by the tip-only
  ///        helpers (servo_tip, check_reach).
  /// @param home joints at start (within limits). @throws InputError for joints outside limits.
  SimulatedPsm(std::string name, PsmKinematics kinematics, const Eigen::Isometry3d& rcm_in_tissue,
               const Eigen::Matrix3d& tool_orientation, const JointVector& home, double jaw_rad = 1.0472);
  // The jaw refers back to its arm: not copyable or movable.
  SimulatedPsm(const SimulatedPsm&) = delete;
  SimulatedPsm& operator=(const SimulatedPsm&) = delete;

  // CrtkArm
  const std::string& name() const override { return name_; }
  OperatingState operating_state() const override { return state_; }
  CommandResult enable() override;
  CommandResult disable() override;
  CommandResult pause() override;
  CommandResult resume() override;
  bool is_busy() const override;
  Eigen::Isometry3d measured_cp() const override;
  Eigen::Isometry3d setpoint_cp() const override;
  JointState measured_js() const override;
  JointState setpoint_js() const override;
  CommandResult servo_cp(const Eigen::Isometry3d& pose) override;
  CommandResult move_cp(const Eigen::Isometry3d& pose) override;
  CommandResult servo_jp(const std::vector<double>& position) override;
  CommandResult move_jp(const std::vector<double>& position) override;
  CommandResult hold() override;
  CrtkJaw& jaw() override { return jaw_; }
  const CrtkJaw& jaw() const override { return jaw_; }

  /// Advance the simulated joints by dt_s toward the setpoint: move_* trajectories are evaluated
  /// at the new time, then every joint moves toward its setpoint by at most speed_max · dt, all
  /// joints scaled by the same factor so the joint-space direction is kept. Nothing moves unless
  /// the arm is ENABLED. @throws InputError for dt_s ≤ 0 or non-finite.
  void update(double dt_s);

  /// Enters the CRTK operating state FAULT with a reason (a safe stop, or an injected arm fault):
  /// the arm holds where it is and refuses every motion command until enable() is called.
  void fault(std::string reason);
  /// Why the arm is in FAULT ("" otherwise).
  const std::string& fault_reason() const { return fault_reason_; }

  /// servo_cp at `tip_mm` (tissue frame) with the fixed tool orientation.
  CommandResult servo_tip(const Vec3& tip_mm);
  /// Tool-tip position (tissue frame, mm) of the measured joints.
  Vec3 tip_mm() const { return measured_cp().translation(); }
  /// Jaw opening of the measured jaw, degrees.
  double jaw_deg() const;
  /// Why the tip cannot reach `tip_mm` (tissue frame) with the fixed orientation; empty if it can.
  std::optional<std::string> check_reach(const Vec3& tip_mm) const;
  /// IK for a tissue-frame pose, seeded with the current setpoint.
  IkSolution inverse(const Eigen::Isometry3d& pose_in_tissue) const;

  const PsmKinematics& kinematics() const { return kinematics_; }
  const Eigen::Isometry3d& rcm_in_tissue() const { return rcm_in_tissue_; }
  const Eigen::Matrix3d& tool_orientation() const { return tool_orientation_; }
  const JointVector& measured_joints() const { return q_measured_; }
  const JointVector& setpoint_joints() const { return q_setpoint_; }

 private:
  class Jaw final : public CrtkJaw {
   public:
    Jaw(SimulatedPsm& arm, double angle_rad) : arm_(arm), measured_(angle_rad), setpoint_(angle_rad) {}
    JointState measured_js() const override;
    JointState setpoint_js() const override;
    CommandResult servo_jp(double angle_rad) override;
    CommandResult move_jp(double angle_rad) override;
    void update(double dt_s);
    bool busy() const;
    double measured() const { return measured_; }
    void hold();

   private:
    CommandResult check(double angle_rad) const;
    SimulatedPsm& arm_;
    double measured_;
    double setpoint_;
    double velocity_ = 0.0;
    std::optional<TrapezoidalProfile> move_;
    double move_start_ = 0.0;
    double move_goal_ = 0.0;
    double move_t_s_ = 0.0;
  };

  CommandResult check_enabled() const;
  CommandResult start_move(const JointVector& goal);
  JointState joint_state(const JointVector& q, const JointVector& qd) const;

  std::string name_;
  PsmKinematics kinematics_;
  Eigen::Isometry3d rcm_in_tissue_;
  Eigen::Matrix3d tool_orientation_;
  OperatingState state_ = OperatingState::enabled;
  std::string fault_reason_;
  JointVector q_measured_;
  JointVector q_setpoint_;
  JointVector qd_measured_ = JointVector::Zero();
  // Active move_* trajectory: q = start + (goal − start) · s(t), s ∈ [0, 1].
  std::optional<TrapezoidalProfile> move_;
  JointVector move_start_ = JointVector::Zero();
  JointVector move_goal_ = JointVector::Zero();
  double move_t_s_ = 0.0;
  Jaw jaw_;
};

}  // namespace fras::robot
