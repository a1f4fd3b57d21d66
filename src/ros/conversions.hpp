#pragma once
/// CRTK messages ↔ fras values in the arm's base frame: metres and quaternions on the wire, mm
/// and rotation matrices in fras. A message from the arm is validated like a file (finite numbers,
/// a unit quaternion, the expected joint count), never trusted.

#include "ros/wire.hpp"

#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace fras::ros {

inline constexpr double kMetresPerMm = 1e-3;

/// A base-frame pose in mm as a wire pose in metres, stamped now.
wire::Pose to_wire(const Eigen::Isometry3d& pose_in_base_mm, const std::string& frame_id = "");

/// A wire pose (metres) as a base-frame pose in mm; nothing, with `why` set, for a non-finite
/// value or a quaternion whose norm is not within 1e-3 of 1 (a zero quaternion is no rotation).
std::optional<Eigen::Isometry3d> from_wire(const wire::Pose& pose, std::string& why);

/// The positions of a joint state; nothing, with `why` set, for a count other than `expected`
/// or a non-finite value.
std::optional<std::vector<double>> joint_positions(const wire::Joints& js, std::size_t expected,
                                                   std::string& why);

/// A PSM's joints between fras (rad, mm for the insertion, joint 3) and the wire (rad, metres for
/// the insertion, as the dVRK publishes them); velocities alike.
std::vector<double> psm_joints_from_wire(std::vector<double> q);
std::vector<double> psm_joints_to_wire(std::vector<double> q);

/// A joint state of these positions (and velocities), stamped now.
wire::Joints joints_to_wire(const std::vector<std::string>& name, const std::vector<double>& position,
                            const std::vector<double>& velocity = {});

}  // namespace fras::ros
