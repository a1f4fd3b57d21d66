#include "robot/psm_setup.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <numbers>

namespace fras::robot {

Eigen::Matrix3d tool_down_orientation() {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d::UnitY();
  r.col(1) = Eigen::Vector3d::UnitX();
  r.col(2) = -Eigen::Vector3d::UnitZ();
  return r;
}

std::array<std::unique_ptr<SimulatedPsm>, 2> make_psm_pair(const std::array<double, 3>& tissue_size_mm,
                                                           const PsmPlacement& placement) {
  const PsmKinematics kinematics = PsmKinematics::large_needle_driver();
  const Eigen::Matrix3d orientation = tool_down_orientation();
  std::array<std::unique_ptr<SimulatedPsm>, 2> arms;
  for (Arm arm : kArms) {
    const double side = arm == Arm::psm1 ? 1.0 : -1.0;
    Eigen::Isometry3d rcm = Eigen::Isometry3d::Identity();
    rcm.translation() = Vec3(0.0, side * placement.rcm_lateral_mm, placement.rcm_height_mm);
    Eigen::Isometry3d home_pose = Eigen::Isometry3d::Identity();
    home_pose.linear() = orientation;
    home_pose.translation() =
        Vec3(0.0, side * placement.home_lateral_mm, tissue_size_mm[2] + placement.home_height_mm);
    const IkSolution home = kinematics.inverse(rcm.inverse() * home_pose, JointVector::Zero());
    if (!home) {
      throw InputError(fmt::format("{}: the home tip ({:.1f}, {:.1f}, {:.1f}) mm is out of reach: {}",
                                   arm_name(arm), home_pose.translation().x(), home_pose.translation().y(),
                                   home_pose.translation().z(), home.reason));
    }
    const double open_jaw_rad = 60.0 * std::numbers::pi / 180.0;
    arms[arm_index(arm)] = std::make_unique<SimulatedPsm>(arm_name(arm), kinematics, rcm, orientation,
                                                          *home.joints, open_jaw_rad);
  }
  return arms;
}

ReachCheck make_reach_check(const SimulatedPsm& psm1, const SimulatedPsm& psm2) {
  return [&psm1, &psm2](Arm arm, const Vec3& point_mm) {
    return (arm == Arm::psm1 ? psm1 : psm2).check_reach(point_mm);
  };
}

std::array<double, 2> arm_base_y_mm(const SimulatedPsm& psm1, const SimulatedPsm& psm2) {
  return {psm1.rcm_in_tissue().translation().y(), psm2.rcm_in_tissue().translation().y()};
}

RobotState robot_state(const CrtkArm& psm1, const CrtkArm& psm2) {
  RobotState state;
  const double rad_to_deg = 180.0 / std::numbers::pi;
  const std::array<const CrtkArm*, 2> arms{&psm1, &psm2};
  for (std::size_t i = 0; i < arms.size(); ++i) {
    state.tip_mm[i] = arms[i]->measured_cp().translation();
    state.jaw_deg[i] = arms[i]->jaw().measured_js().position.at(0) * rad_to_deg;
  }
  return state;
}

}  // namespace fras::robot
