#pragma once
/// The two arms of the task as the loop drives them: each a CrtkArm, the model the loop keeps of
/// it (kinematics, registration, tool orientation), and how a control tick reaches them. In
/// process (SimulatedArmPair: two SimulatedPsm advanced by the tick) or over a middleware (the
/// ros module's RosArmPair); the loop sees only this class.

#include "core/config.hpp"
#include "core/types.hpp"
#include "robot/crtk_arm.hpp"
#include "robot/psm_kinematics.hpp"
#include "robot/psm_setup.hpp"
#include "robot/simulated_psm.hpp"

#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace fras::robot {

/// What the loop knows of an arm beyond CRTK: its kinematics and where its base frame is.
struct ArmModel {
  PsmKinematics kinematics;
  Eigen::Isometry3d base_in_tissue = Eigen::Isometry3d::Identity();  ///< base (RCM) frame, tissue frame, mm
  Eigen::Matrix3d tool_orientation =
      Eigen::Matrix3d::Identity();  ///< the task's tool orientation, tissue frame
};

/// The registration of robot.arms.<arm>.base_in_tissue as an isometry (mm; R = Rz(yaw)·Ry(pitch)·Rx(roll)).
Eigen::Isometry3d base_in_tissue(const ArmLinkConfig& link);

/// The model of each arm of `robot` (LND kinematics, the registration, tool_down_orientation()).
std::array<ArmModel, 2> arm_models(const RobotConfig& robot);

/// The joints of `arm`'s start pose: the tool tip home_lateral_mm to its side of the tissue's
/// x-axis and home_height_mm above the tissue top, tool down. @throws InputError when out of reach.
JointVector home_joints(const ArmModel& model, Arm arm, const std::array<double, 3>& tissue_size_mm,
                        const PsmPlacement& placement = {});

/// What the link to a remote arm reports beyond CRTK, read by the safety monitor.
struct LinkHealth {
  double reading_age_s = 0.0;  ///< wall time since the last measured_cp arrived
  std::string state;           ///< the arm's operating state as it last reported it
  bool homed = true;
  double tracking_mm = 0.0;  ///< |measured tip − last commanded tip|, tissue frame
  std::string invalid;       ///< why the last message from the arm was rejected ("" = none)
};

class ArmPair {
 public:
  virtual ~ArmPair() = default;
  virtual CrtkArm& arm(Arm a) = 0;
  virtual const CrtkArm& arm(Arm a) const = 0;
  virtual const ArmModel& model(Arm a) const = 0;
  /// One control tick of tick_s: the commands sent since the last call take effect, and the
  /// measured state is that at the end of the tick.
  virtual void advance(double tick_s) = 0;
  /// A safe stop or an injected arm fault: the arm holds where it is, reports FAULT and refuses
  /// every motion command from then on.
  virtual void fault(Arm a, const std::string& reason) = 0;
  /// Why the arm is in FAULT ("" otherwise).
  virtual const std::string& fault_reason(Arm a) const = 0;
  /// The link's health; nothing for an in-process arm (no link between the loop and it).
  virtual std::optional<LinkHealth> link_health(Arm /*a*/) const { return std::nullopt; }
  /// Why `arm` cannot reach `tip_mm` (tissue frame) with the tool orientation; nothing if it can.
  /// IK of the arm's model seeded with its setpoint joints, as the arm's own IK.
  virtual std::optional<std::string> check_reach(Arm a, const Vec3& tip_mm) const;

  /// servo_cp at `tip_mm` (tissue frame) with the model's tool orientation.
  CommandResult servo_tip(Arm a, const Vec3& tip_mm);
  /// Measured tool-tip position, tissue frame, mm.
  Vec3 tip_mm(Arm a) const { return arm(a).measured_cp().translation(); }
  /// Measured joints (rad, mm for the insertion); NaN when the arm reports a wrong count.
  JointVector measured_joints(Arm a) const;
};

/// The in-process arms: two SimulatedPsm, each advanced by the control tick.
class SimulatedArmPair final : public ArmPair {
 public:
  /// Two PSMs at the registration of `robot` (the default is make_psm_pair's placement), at
  /// home_joints() for a tissue of `tissue_size_mm`.
  SimulatedArmPair(const RobotConfig& robot, const std::array<double, 3>& tissue_size_mm);

  CrtkArm& arm(Arm a) override { return psm(a); }
  const CrtkArm& arm(Arm a) const override { return psm(a); }
  const ArmModel& model(Arm a) const override { return models_[static_cast<std::size_t>(arm_index(a))]; }
  void advance(double tick_s) override;
  void fault(Arm a, const std::string& reason) override { psm(a).fault(reason); }
  const std::string& fault_reason(Arm a) const override { return psm(a).fault_reason(); }
  std::optional<std::string> check_reach(Arm a, const Vec3& tip_mm) const override {
    return psm(a).check_reach(tip_mm);
  }

  SimulatedPsm& psm(Arm a) { return *psms_[static_cast<std::size_t>(arm_index(a))]; }
  const SimulatedPsm& psm(Arm a) const { return *psms_[static_cast<std::size_t>(arm_index(a))]; }

 private:
  std::array<ArmModel, 2> models_;
  std::array<std::unique_ptr<SimulatedPsm>, 2> psms_;
};

/// A reach check backed by the pair's check_reach (the pair must outlive the returned function).
ReachCheck make_reach_check(const ArmPair& arms);
/// y of each arm's base (tissue frame, mm), indexed by arm_index(): the y_i of Alg. 2 line 19.
std::array<double, 2> arm_base_y_mm(const ArmPair& arms);

}  // namespace fras::robot
