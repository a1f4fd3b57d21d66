#pragma once
/// `fras psm`: a simulated PSM node serving the CRTK topics of a dVRK 2.x PSM in its kinematic
/// simulation mode, backed by fras's PSM kinematics (robot::SimulatedPsm: the dVRK's LND
/// kinematics, joint limits and joint velocity limits). Poses on the wire are in the arm's base
/// frame (its RCM), metres. The arm starts DISABLED and not homed; "enable" makes it ENABLED,
/// "home" moves it to its home joints and sets is_homed; is_busy holds while a move_* runs or the
/// joints lag their setpoint; a refused command (unreachable goal, joint limit, wrong joint count,
/// arm not ENABLED and homed, invalid message) is reported on `error` (std_msgs/String) and moves
/// nothing.

#include <atomic>
#include <string>

namespace fras::ros {

struct PsmNodeOptions {
  std::string ros_namespace = "/PSM1";  ///< topics under this namespace
  double rate_hz = 100.0;               ///< kinematics update and publish rate
  double connect_timeout_s = 3.0;       ///< the ROS master must answer within this
};

/// Serves the arm until `stop` is set or ROS shuts down.
/// @throws InputError for a bad rate or namespace, or no ROS master (naming ROS_MASTER_URI).
void run_psm_node(const PsmNodeOptions& options, const std::atomic<bool>& stop);

}  // namespace fras::ros
