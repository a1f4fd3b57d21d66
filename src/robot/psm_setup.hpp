#pragma once
/// The two PSMs of the task placed around the tissue (§III-A): PSM1 on the +y side, PSM2 on the
/// −y side of the tissue's x-axis of symmetry, RCMs above the tissue, a fixed tool orientation
/// with the jaws pointing down (−z of the tissue frame).

#include "core/observation.hpp"
#include "core/types.hpp"
#include "robot/simulated_psm.hpp"

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace fras::robot {

/// Where the RCMs sit, tissue frame, mm. The defaults were chosen so that, for the paper's
/// 100 × 120 × 5 mm tissue, each arm reaches every point of its half of the top surface (and
/// 15 mm across the x-axis) from z = 0 to 70 mm with joint margins left: outer pitch ≤ 45° of
/// 53°, wrist angles ≤ 45° of 80°, insertion 72–167 mm of 0–240 mm (tests/robot sample it).
struct PsmPlacement {
  double rcm_lateral_mm = 40.0;   ///< |y| of each RCM
  double rcm_height_mm = 140.0;   ///< z of the RCMs (135 mm above the top of a 5 mm tissue)
  double home_lateral_mm = 30.0;  ///< |y| of the tool tip at start
  double home_height_mm = 40.0;   ///< tool tip this far above the tissue top at start
};

/// Fixed tool-tip orientation of the task in the tissue frame: z_tip (along the jaws) = −z,
/// x_tip = +y (the wrist-yaw axis along −y), so the roll stays at 0 over the whole workspace.
Eigen::Matrix3d tool_down_orientation();

/// Two simulated PSMs with the LND kinematics, indexed by arm_index(): [0] = PSM1 at
/// (0, +rcm_lateral, rcm_height), [1] = PSM2 at (0, −rcm_lateral, rcm_height); RCM frames
/// aligned with the tissue frame. @param tissue_size_mm x × y × z extent (the top is at z).
/// @throws InputError when the home tip is out of reach.
std::array<std::unique_ptr<SimulatedPsm>, 2> make_psm_pair(const std::array<double, 3>& tissue_size_mm,
                                                           const PsmPlacement& placement = {});

/// Why `arm` cannot reach a point (tissue frame, mm) with the fixed orientation; nullopt if it
/// can. The signature situation awareness takes as its reach check.
using ReachCheck = std::function<std::optional<std::string>(Arm, const Vec3&)>;

/// A reach check backed by the two arms' IK (the arms must outlive the returned function).
ReachCheck make_reach_check(const SimulatedPsm& psm1, const SimulatedPsm& psm2);

/// y of each arm's RCM (tissue frame, mm), indexed by arm_index(): the y_i of Alg. 2 line 19.
std::array<double, 2> arm_base_y_mm(const SimulatedPsm& psm1, const SimulatedPsm& psm2);

/// S_R of Alg. 1 from two CRTK arms: measured tip positions (mm) and jaw angles (degrees).
RobotState robot_state(const CrtkArm& psm1, const CrtkArm& psm2);

}  // namespace fras::robot
