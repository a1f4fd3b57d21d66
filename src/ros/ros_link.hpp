#pragma once
/// This process's ROS 1 node. ROS 1 allows one node per process; the arm link and the simulated
/// PSM node share it. The master is checked before the node registers, so that a missing master
/// is one error line instead of roscpp's endless retries.

#include <string>

namespace fras::ros {

/// Starts the process's node `name` (made unique with a suffix) if it is not started yet.
/// @throws InputError naming ROS_MASTER_URI when no master answers within `timeout_s`.
void start_node(const std::string& name, double timeout_s);

/// The master's URI this process uses (ROS_MASTER_URI).
std::string master_uri();

/// Shuts the node down (at the end of `fras run --robot ros` or `fras psm`).
void shutdown_node();

}  // namespace fras::ros
