#include "ros/ros_arm.hpp"

#include "ros/conversions.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fras::ros {
namespace {

/// A setpoint echoes a command within these: the arm's FK of its IK, through metres and back.
constexpr double kEchoMm = 1e-6;
constexpr double kEchoRad = 1e-9;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Isometry3d nan_pose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation().setConstant(kNaN);
  return pose;
}

}  // namespace

RosArm::RosArm(std::string name, std::string ros_namespace, robot::ArmModel model, wire::Queue& queue,
               const FaultConfig& link_faults, std::uint64_t seed)
    : name_(std::move(name)),
      namespace_(std::move(ros_namespace)),
      model_(std::move(model)),
      measured_cp_(nan_pose()),
      setpoint_cp_(nan_pose()),
      measured_js_{{}, std::vector<double>(robot::kPsmJoints, kNaN), {}},
      jaw_measured_{{"jaw"}, {kNaN}, {0.0}},
      jaw_setpoint_{{"jaw"}, {kNaN}, {0.0}},
      link_faults_(link_faults),
      rng_(seed),
      client_(namespace_, queue, readings()) {}

wire::ArmReadings RosArm::readings() {
  wire::ArmReadings r;
  r.operating_state = [this](const wire::OperatingState& m) { on_state(m); };
  r.measured_cp = [this](const wire::Pose& m) {
    if (measure_link_) link_ms_.push_back(1e3 * (wire::now_s() - m.header.stamp_s));
    deliver([this, m] { on_measured_cp(m); });
  };
  r.setpoint_cp = [this](const wire::Pose& m) { on_setpoint_cp(m); };
  r.measured_js = [this](const wire::Joints& m) {
    on_joints(m, measured_js_, robot::kPsmJoints, "measured_js");
  };
  r.setpoint_js = [this](const wire::Joints& m) {
    on_joints(m, setpoint_js_, robot::kPsmJoints, "setpoint_js");
  };
  r.jaw_measured_js = [this](const wire::Joints& m) {
    deliver([this, m] {
      if (!on_joints(m, jaw_measured_, 1, "jaw/measured_js")) return;
      jaw_measured_stamp_ = m.header.stamp_s;
      fresh_jaw_ = true;
    });
  };
  r.jaw_setpoint_js = [this](const wire::Joints& m) {
    if (!on_joints(m, jaw_setpoint_, 1, "jaw/setpoint_js")) return;
    if (jaw_echo_pending_ && commanded_jaw_rad_ &&
        std::abs(jaw_setpoint_.position[0] - *commanded_jaw_rad_) < kEchoRad) {
      jaw_echo_pending_ = false;
      jaw_echo_stamp_ = m.header.stamp_s;
    }
  };
  r.error = [this](const std::string& m) { last_error_ = m; };
  return r;
}

void RosArm::deliver(std::function<void()> apply) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  if (link_faults_.link_drop > 0.0 && uniform(rng_) < link_faults_.link_drop) return;
  if (link_faults_.link_delay_s > 0.0) {
    delayed_.emplace_back(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(link_faults_.link_delay_s)),
                          std::move(apply));
    return;
  }
  apply();
}

void RosArm::pump() {
  while (!delayed_.empty() && delayed_.front().first <= Clock::now()) {
    std::function<void()> apply = std::move(delayed_.front().second);
    delayed_.pop_front();
    apply();
  }
}

robot::OperatingState RosArm::operating_state() const {
  if (!fault_reason_.empty() || state_ == "FAULT") return robot::OperatingState::fault;
  if (state_ == "ENABLED") return robot::OperatingState::enabled;
  if (state_ == "PAUSED") return robot::OperatingState::paused;
  return robot::OperatingState::disabled;
}

std::string RosArm::missing_topics() const {
  std::string missing = client_.topics_without_subscriber();
  const auto need = [&missing](bool ok, const std::string& topic) {
    if (!ok) missing += (missing.empty() ? "" : ", ") + topic;
  };
  need(measured_cp_at_.has_value(), namespace_ + "/measured_cp");
  need(setpoint_js_.position.size() == static_cast<std::size_t>(robot::kPsmJoints),
       namespace_ + "/setpoint_js");
  need(std::isfinite(jaw_measured_.position[0]), namespace_ + "/jaw/measured_js");
  return missing;
}

std::string RosArm::describe_state() const {
  if (!heard_state_) return "no operating_state received";
  return fmt::format("{}, {}{}", state_, homed_ ? "homed" : "not homed", busy_ ? ", busy" : "");
}

robot::CommandResult RosArm::state_command(const std::string& command) {
  client_.state_command(command);
  return robot::CommandResult::ok();
}

robot::CommandResult RosArm::check_motion() const {
  if (!fault_reason_.empty())
    return robot::CommandResult::refused(fmt::format("{} is in FAULT: {}", name_, fault_reason_));
  if (state_ != "ENABLED")
    return robot::CommandResult::refused(
        fmt::format("{} ({}) is {}", name_, namespace_, state_.empty() ? "silent" : state_));
  return robot::CommandResult::ok();
}

robot::CommandResult RosArm::pose_command(const Eigen::Isometry3d& pose, bool servo) {
  if (robot::CommandResult ok = check_motion(); !ok) return ok;
  const Eigen::Isometry3d in_base = model_.base_in_tissue.inverse() * pose;
  // The arm's own IK decides in the end; the same kinematics here refuses an unreachable goal
  // with its reason before anything is sent (the arm would only report it on its error topic).
  robot::JointVector seed = robot::JointVector::Zero();
  if (setpoint_js_.position.size() == static_cast<std::size_t>(robot::kPsmJoints))
    for (int i = 0; i < robot::kPsmJoints; ++i) seed(i) = setpoint_js_.position[static_cast<std::size_t>(i)];
  if (const robot::IkSolution ik = model_.kinematics.inverse(in_base, seed); !ik) {
    const Eigen::Vector3d p = pose.translation();
    return robot::CommandResult::refused(fmt::format("{} cannot reach ({:.1f}, {:.1f}, {:.1f}) mm: {}", name_,
                                                     p.x(), p.y(), p.z(), ik.reason));
  }
  if (servo) {
    client_.servo_cp(to_wire(in_base));
    servo_sent_at_ = Clock::now();
    commanded_tip_base_mm_ = in_base.translation();
    commanded_tip_mm_ = pose.translation();
    cp_echo_pending_ = true;
  } else {
    client_.move_cp(to_wire(in_base));
    commanded_tip_mm_.reset();
  }
  return robot::CommandResult::ok();
}

robot::CommandResult RosArm::joint_command(const std::vector<double>& position, bool servo) {
  if (robot::CommandResult ok = check_motion(); !ok) return ok;
  if (position.size() != static_cast<std::size_t>(robot::kPsmJoints))
    return robot::CommandResult::refused(
        fmt::format("{}: expected {} joint positions, got {}", name_, robot::kPsmJoints, position.size()));
  const wire::Joints msg = joints_to_wire({}, psm_joints_to_wire(position));
  if (servo) {
    client_.servo_jp(msg);
  } else {
    client_.move_jp(msg);
  }
  commanded_tip_mm_.reset();
  return robot::CommandResult::ok();
}

robot::CommandResult RosArm::jaw_command(double angle_rad, bool servo) {
  if (robot::CommandResult ok = check_motion(); !ok) return ok;
  const robot::JawLimits& limits = model_.kinematics.jaw_limits();
  if (!std::isfinite(angle_rad) || angle_rad < limits.q_min || angle_rad > limits.q_max)
    return robot::CommandResult::refused(fmt::format("{}: jaw angle {:.1f}° outside [{:.1f}°, {:.1f}°]",
                                                     name_, angle_rad / robot::kDeg,
                                                     limits.q_min / robot::kDeg, limits.q_max / robot::kDeg));
  const wire::Joints msg = joints_to_wire({"jaw"}, {angle_rad});
  if (servo) {
    client_.jaw_servo_jp(msg);
    commanded_jaw_rad_ = angle_rad;
    jaw_echo_pending_ = true;
  } else {
    client_.jaw_move_jp(msg);
  }
  return robot::CommandResult::ok();
}

robot::CommandResult RosArm::hold() {
  client_.hold();
  cp_echo_pending_ = jaw_echo_pending_ = false;
  commanded_tip_mm_.reset();
  return robot::CommandResult::ok();
}

void RosArm::fault(const std::string& reason) {
  hold();
  fault_reason_ = reason;
}

void RosArm::reject(const std::string& topic, const std::string& why) {
  if (invalid_.empty()) invalid_ = fmt::format("{}/{}: {}", namespace_, topic, why);
}

void RosArm::on_state(const wire::OperatingState& msg) {
  heard_state_ = true;
  state_ = msg.state;
  homed_ = msg.is_homed;
  busy_ = msg.is_busy;
}

void RosArm::on_measured_cp(const wire::Pose& msg) {
  std::string why;
  const std::optional<Eigen::Isometry3d> pose = from_wire(msg, why);
  if (!pose) {
    // The loop's tool tip becomes NaN: the tissue does not follow it, the monitor stops safely.
    reject("measured_cp", why);
    measured_cp_ = nan_pose();
    return;
  }
  // A frozen link (faults.link_freeze) keeps delivering, but the pose stops changing.
  if (!frozen_) measured_cp_ = model_.base_in_tissue * *pose;
  measured_cp_at_ = Clock::now();
  measured_cp_stamp_ = msg.header.stamp_s;
  fresh_cp_ = true;
}

void RosArm::on_setpoint_cp(const wire::Pose& msg) {
  std::string why;
  const std::optional<Eigen::Isometry3d> pose = from_wire(msg, why);
  if (!pose) {
    reject("setpoint_cp", why);
    return;
  }
  setpoint_cp_ = model_.base_in_tissue * *pose;
  if (cp_echo_pending_ && commanded_tip_base_mm_ &&
      (pose->translation() - *commanded_tip_base_mm_).norm() < kEchoMm) {
    cp_echo_pending_ = false;
    cp_echo_stamp_ = msg.header.stamp_s;
  }
}

bool RosArm::on_joints(const wire::Joints& msg, robot::JointState& into, std::size_t count,
                       const char* topic) {
  std::string why;
  const std::optional<std::vector<double>> position = joint_positions(msg, count, why);
  if (!position) {
    reject(topic, why);
    // A reading the loop would use becomes NaN (a safe stop), never a vector of the wrong size.
    into.position.assign(count, kNaN);
    return false;
  }
  const bool psm = count == static_cast<std::size_t>(robot::kPsmJoints);
  into.name = msg.name;
  into.position = psm ? psm_joints_from_wire(*position) : *position;
  into.velocity = psm ? psm_joints_from_wire(msg.velocity) : msg.velocity;
  return true;
}

void RosArm::mark_tick() {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  if (link_faults_.link_freeze > 0.0 && !frozen_ && uniform(rng_) < link_faults_.link_freeze) frozen_ = true;
  // A reading is as old as the moment the arm measured it (its header stamp, ROS time: machines
  // of one ROS system keep their clocks in sync) or its arrival, whichever is earlier, so that a
  // link delivering every reading late is stale even while readings keep arriving.
  if (measured_cp_at_) {
    const double since_arrival_s = std::chrono::duration<double>(Clock::now() - *measured_cp_at_).count();
    const double since_stamp_s = measured_cp_stamp_ > 0.0 ? wire::now_s() - measured_cp_stamp_ : 0.0;
    reading_age_s_ = std::max(since_arrival_s, since_stamp_s);
  }
  fresh_cp_ = fresh_jaw_ = false;
}

bool RosArm::tick_complete() const {
  if (!fault_reason_.empty()) return true;  // holding: nothing to wait for
  return fresh_cp_ && fresh_jaw_ && !cp_echo_pending_ && !jaw_echo_pending_ &&
         measured_cp_stamp_ >= cp_echo_stamp_ && jaw_measured_stamp_ >= jaw_echo_stamp_;
}

robot::LinkHealth RosArm::health() const {
  robot::LinkHealth health;
  health.reading_age_s = reading_age_s_;
  health.state = state_;
  health.homed = homed_;
  if (commanded_tip_mm_) health.tracking_mm = (measured_cp_.translation() - *commanded_tip_mm_).norm();
  health.invalid = invalid_;
  return health;
}

}  // namespace fras::ros
