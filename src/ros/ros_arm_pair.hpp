#pragma once
/// The task's two arms behind ROS 1 (`fras run --robot ros`): one dVRK 2.x namespace per arm
/// (robot.arms.psm1.namespace, …), each registered in the tissue frame by
/// robot.arms.<arm>.base_in_tissue. This header shows no ROS type: a ROS 2 transport would be
/// another ArmPair beside this one, and the loop would not change.

#include "core/config.hpp"
#include "robot/arm_pair.hpp"

#include <memory>
#include <optional>
#include <vector>

namespace fras::ros {

/// Connects to the arms of config.robot and makes them ready: waits for each arm's
/// operating_state and topics, sends "enable" and "home" and waits for ENABLED and homed, then
/// moves each arm to its start pose (robot::home_joints for this tissue, jaw open at 60°) with
/// move_jp and waits until it is no longer busy and there. Each control tick (advance) keeps
/// wall-clock time at the tick, then waits for each arm's readings of the tick's commands.
/// @throws InputError when no ROS master answers (naming ROS_MASTER_URI) within
///         robot.connect_timeout_s, or an arm is absent or not ENABLED, homed and at its start
///         pose within robot.ready_timeout_s (naming the arm and its last state); fras has then
///         commanded no motion.
std::unique_ptr<robot::ArmPair> connect_arms(const Config& config);

/// What the link measured over an episode (bench/ros): per control tick, the wall time from the
/// arms' readings being in (the last measured_cp the tick waited for) to the next servo_cp
/// leaving, FE tick and the loop's work included; per measured_cp, the one-way latency from the
/// arm's stamp to its arrival.
struct LinkTimings {
  std::vector<double> reading_to_command_ms;
  std::vector<double> link_ms;
};
/// The timings of a pair made by connect_arms (nothing for another ArmPair).
std::optional<LinkTimings> link_timings(const robot::ArmPair& arms);

}  // namespace fras::ros
