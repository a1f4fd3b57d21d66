#include "ros/psm_node.hpp"

#include "core/errors.hpp"
#include "robot/psm_setup.hpp"
#include "robot/simulated_psm.hpp"
#include "ros/conversions.hpp"
#include "ros/ros_link.hpp"
#include "ros/wire.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <thread>

namespace fras::ros {
namespace {

/// Home joints: the tool tip 100 mm below the RCM with the task's tool-down orientation, in the
/// base frame (a pose inside every limit with room to move).
robot::JointVector node_home(const robot::PsmKinematics& kinematics) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = robot::tool_down_orientation();
  pose.translation() = Eigen::Vector3d(0.0, 0.0, -100.0);
  const robot::IkSolution ik = kinematics.inverse(pose, robot::JointVector::Zero());
  if (!ik) throw InputError("fras psm: no home pose: " + ik.reason);  // not reached: a fixed pose
  return *ik.joints;
}

class PsmNode {
 public:
  PsmNode(const PsmNodeOptions& options, wire::Queue& queue);
  void step(double dt_s);

 private:
  wire::ArmCommands commands();
  void on_state_command(const std::string& command);
  void on_pose(const wire::Pose& msg, bool servo);
  void on_joints(const wire::Joints& msg, bool servo);
  void on_jaw(const wire::Joints& msg, bool servo);
  /// Motion needs an ENABLED, homed arm (as the dVRK's).
  bool may_move(const char* command);
  void report(const robot::CommandResult& result);
  void error(const std::string& what);
  wire::Joints joints(const robot::JointState& js, double stamp_s, bool psm) const;

  std::string frame_;
  robot::PsmKinematics kinematics_ = robot::PsmKinematics::large_needle_driver();
  robot::JointVector home_;
  robot::SimulatedPsm psm_;
  bool homed_ = false;
  bool homing_ = false;
  wire::ArmServer server_;  ///< last: its callbacks reach the members above
};

PsmNode::PsmNode(const PsmNodeOptions& options, wire::Queue& queue)
    : frame_(options.ros_namespace.substr(1) + "_base"),
      home_(node_home(kinematics_)),
      psm_(options.ros_namespace.substr(1), kinematics_, Eigen::Isometry3d::Identity(),
           robot::tool_down_orientation(), home_, 60.0 * robot::kDeg),
      server_(options.ros_namespace, queue, commands()) {
  psm_.disable();
}

wire::ArmCommands PsmNode::commands() {
  wire::ArmCommands c;
  c.state_command = [this](const std::string& command) { on_state_command(command); };
  c.servo_cp = [this](const wire::Pose& m) { on_pose(m, true); };
  c.move_cp = [this](const wire::Pose& m) { on_pose(m, false); };
  c.servo_jp = [this](const wire::Joints& m) { on_joints(m, true); };
  c.move_jp = [this](const wire::Joints& m) { on_joints(m, false); };
  c.jaw_servo_jp = [this](const wire::Joints& m) { on_jaw(m, true); };
  c.jaw_move_jp = [this](const wire::Joints& m) { on_jaw(m, false); };
  c.hold = [this] { psm_.hold(); };
  return c;
}

void PsmNode::error(const std::string& what) {
  server_.error(fmt::format("{}: {}", psm_.name(), what));
}

void PsmNode::report(const robot::CommandResult& result) {
  if (!result) error(result.reason);
}

bool PsmNode::may_move(const char* command) {
  if (psm_.operating_state() == robot::OperatingState::enabled && homed_) return true;
  error(fmt::format("{} refused: the arm is {}{}", command, robot::to_string(psm_.operating_state()),
                    homed_ ? "" : ", not homed"));
  return false;
}

void PsmNode::on_state_command(const std::string& command) {
  if (command == "enable") {
    report(psm_.enable());
  } else if (command == "disable") {
    report(psm_.disable());
    homing_ = false;
  } else if (command == "pause") {
    report(psm_.pause());
  } else if (command == "resume") {
    report(psm_.resume());
  } else if (command == "home") {
    if (psm_.operating_state() != robot::OperatingState::enabled) {
      error(fmt::format("home refused: the arm is {}", robot::to_string(psm_.operating_state())));
      return;
    }
    const std::vector<double> q(home_.data(), home_.data() + robot::kPsmJoints);
    const robot::CommandResult moving = psm_.move_jp(q);
    report(moving);
    homing_ = static_cast<bool>(moving);
  } else {
    error(
        fmt::format("unknown state_command '{}' (expected enable, disable, home, pause or resume)", command));
  }
}

void PsmNode::on_pose(const wire::Pose& msg, bool servo) {
  const char* command = servo ? "servo_cp" : "move_cp";
  if (!may_move(command)) return;
  std::string why;
  const std::optional<Eigen::Isometry3d> pose = from_wire(msg, why);
  if (!pose) return error(fmt::format("{} refused: {}", command, why));
  report(servo ? psm_.servo_cp(*pose) : psm_.move_cp(*pose));
}

void PsmNode::on_joints(const wire::Joints& msg, bool servo) {
  const char* command = servo ? "servo_jp" : "move_jp";
  if (!may_move(command)) return;
  std::string why;
  const auto q = joint_positions(msg, robot::kPsmJoints, why);
  if (!q) return error(fmt::format("{} refused: {}", command, why));
  const std::vector<double> position = psm_joints_from_wire(*q);
  report(servo ? psm_.servo_jp(position) : psm_.move_jp(position));
}

void PsmNode::on_jaw(const wire::Joints& msg, bool servo) {
  const char* command = servo ? "jaw/servo_jp" : "jaw/move_jp";
  if (!may_move(command)) return;
  std::string why;
  const auto q = joint_positions(msg, 1, why);
  if (!q) return error(fmt::format("{} refused: {}", command, why));
  report(servo ? psm_.jaw().servo_jp(q->front()) : psm_.jaw().move_jp(q->front()));
}

wire::Joints PsmNode::joints(const robot::JointState& js, double stamp_s, bool psm) const {
  wire::Joints out = joints_to_wire(js.name, psm ? psm_joints_to_wire(js.position) : js.position,
                                    psm ? psm_joints_to_wire(js.velocity) : js.velocity);
  out.header.stamp_s = stamp_s;
  return out;
}

void PsmNode::step(double dt_s) {
  psm_.update(dt_s);
  if (homing_ && !psm_.is_busy()) {
    homing_ = false;
    homed_ = true;
  }
  const double stamp = wire::now_s();
  wire::ArmServer::Update u;
  u.state = {{stamp, ""}, robot::to_string(psm_.operating_state()), homed_, psm_.is_busy()};
  u.setpoint_cp = to_wire(psm_.setpoint_cp(), frame_);
  u.measured_cp = to_wire(psm_.measured_cp(), frame_);
  u.setpoint_cp.header.stamp_s = u.measured_cp.header.stamp_s = stamp;
  u.setpoint_js = joints(psm_.setpoint_js(), stamp, true);
  u.measured_js = joints(psm_.measured_js(), stamp, true);
  u.jaw_setpoint_js = joints(psm_.jaw().setpoint_js(), stamp, false);
  u.jaw_measured_js = joints(psm_.jaw().measured_js(), stamp, false);
  server_.publish(u);
}

}  // namespace

void run_psm_node(const PsmNodeOptions& options, const std::atomic<bool>& stop) {
  if (!(options.rate_hz >= 1.0 && options.rate_hz <= 10000.0))
    throw InputError(fmt::format("--rate {}: expected a number in [1, 10000] Hz", options.rate_hz));
  const std::string& ns = options.ros_namespace;
  const char* allowed = "/_ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  if (ns.size() < 2 || ns[0] != '/' || ns.find_first_not_of(allowed) != std::string::npos)
    throw InputError(fmt::format("--namespace '{}': expected a ROS namespace such as /PSM1", ns));
  start_node("fras_psm", options.connect_timeout_s);
  wire::Queue queue;
  PsmNode node(options, queue);
  // The kinematics advance by the nominal period each cycle, as the dVRK's simulation mode does.
  const double period_s = 1.0 / options.rate_hz;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(period_s));
  auto next = std::chrono::steady_clock::now();
  while (!stop.load() && wire::ok()) {
    queue.poll(0.0);
    node.step(period_s);
    next += period;
    std::this_thread::sleep_until(next);
  }
  shutdown_node();
}

}  // namespace fras::ros
