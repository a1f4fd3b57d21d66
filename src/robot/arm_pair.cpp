#include "robot/arm_pair.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <limits>
#include <numbers>

namespace fras::robot {

Eigen::Isometry3d base_in_tissue(const ArmLinkConfig& link) {
  const auto& t = link.base_translation_mm;
  const auto& rpy = link.base_rotation_rpy_deg;
  const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(rpy[2] * kDeg, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(rpy[1] * kDeg, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(rpy[0] * kDeg, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  // An unrotated base keeps an exact identity (the AngleAxis product of zeros is one, but say so).
  if (rpy[0] != 0.0 || rpy[1] != 0.0 || rpy[2] != 0.0) base.linear() = rotation;
  base.translation() = Vec3(t[0], t[1], t[2]);
  return base;
}

std::array<ArmModel, 2> arm_models(const RobotConfig& robot) {
  std::array<ArmModel, 2> models;
  for (Arm arm : kArms) {
    ArmModel& m = models[static_cast<std::size_t>(arm_index(arm))];
    m.kinematics = PsmKinematics::large_needle_driver();
    m.base_in_tissue = base_in_tissue(robot.arms[static_cast<std::size_t>(arm_index(arm))]);
    m.tool_orientation = tool_down_orientation();
  }
  return models;
}

JointVector home_joints(const ArmModel& model, Arm arm, const std::array<double, 3>& tissue_size_mm,
                        const PsmPlacement& placement) {
  const double side = arm == Arm::psm1 ? 1.0 : -1.0;
  Eigen::Isometry3d home_pose = Eigen::Isometry3d::Identity();
  home_pose.linear() = model.tool_orientation;
  home_pose.translation() =
      Vec3(0.0, side * placement.home_lateral_mm, tissue_size_mm[2] + placement.home_height_mm);
  const IkSolution home =
      model.kinematics.inverse(model.base_in_tissue.inverse() * home_pose, JointVector::Zero());
  if (!home) {
    throw InputError(fmt::format("{}: the home tip ({:.1f}, {:.1f}, {:.1f}) mm is out of reach: {}",
                                 arm_name(arm), home_pose.translation().x(), home_pose.translation().y(),
                                 home_pose.translation().z(), home.reason));
  }
  return *home.joints;
}

std::optional<std::string> ArmPair::check_reach(Arm a, const Vec3& tip_mm) const {
  const ArmModel& m = model(a);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = m.tool_orientation;
  pose.translation() = tip_mm;
  const JointState setpoint = arm(a).setpoint_js();
  JointVector seed = JointVector::Zero();
  if (setpoint.position.size() == static_cast<std::size_t>(kPsmJoints)) {
    for (int i = 0; i < kPsmJoints; ++i) seed(i) = setpoint.position[static_cast<std::size_t>(i)];
  }
  const IkSolution ik = m.kinematics.inverse(m.base_in_tissue.inverse() * pose, seed);
  if (ik) return std::nullopt;
  return ik.reason;
}

CommandResult ArmPair::servo_tip(Arm a, const Vec3& tip_mm) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = model(a).tool_orientation;
  pose.translation() = tip_mm;
  return arm(a).servo_cp(pose);
}

JointVector ArmPair::measured_joints(Arm a) const {
  const JointState js = arm(a).measured_js();
  JointVector q = JointVector::Constant(std::numeric_limits<double>::quiet_NaN());
  if (js.position.size() == static_cast<std::size_t>(kPsmJoints)) {
    for (int i = 0; i < kPsmJoints; ++i) q(i) = js.position[static_cast<std::size_t>(i)];
  }
  return q;
}

SimulatedArmPair::SimulatedArmPair(const RobotConfig& robot, const std::array<double, 3>& tissue_size_mm)
    : models_(arm_models(robot)) {
  const double open_jaw_rad = 60.0 * std::numbers::pi / 180.0;
  for (Arm arm : kArms) {
    const ArmModel& m = models_[static_cast<std::size_t>(arm_index(arm))];
    psms_[static_cast<std::size_t>(arm_index(arm))] =
        std::make_unique<SimulatedPsm>(arm_name(arm), m.kinematics, m.base_in_tissue, m.tool_orientation,
                                       home_joints(m, arm, tissue_size_mm), open_jaw_rad);
  }
}

void SimulatedArmPair::advance(double tick_s) {
  for (auto& p : psms_) p->update(tick_s);
}

ReachCheck make_reach_check(const ArmPair& arms) {
  return [&arms](Arm arm, const Vec3& point_mm) { return arms.check_reach(arm, point_mm); };
}

std::array<double, 2> arm_base_y_mm(const ArmPair& arms) {
  return {arms.model(Arm::psm1).base_in_tissue.translation().y(),
          arms.model(Arm::psm2).base_in_tissue.translation().y()};
}

}  // namespace fras::robot
