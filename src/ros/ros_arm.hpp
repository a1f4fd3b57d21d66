#pragma once
/// One dVRK 2.x arm behind ROS 1 as a robot::CrtkArm: the CRTK topics of its namespace (/PSM1),
/// converted between the arm's base frame in metres and the tissue frame in mm by the arm's
/// registration (robot.arms.<arm>.base_in_tissue), and nowhere else. Callbacks run on the
/// caller's thread, from the pair's callback queue (wire::Queue::poll), so no state is shared
/// with roscpp's threads.

#include "core/config.hpp"
#include "robot/arm_pair.hpp"
#include "ros/wire.hpp"

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>

namespace fras::ros {

using Clock = std::chrono::steady_clock;

class RosArm final : public robot::CrtkArm {
 public:
  /// @param name the arm's fras name ("psm1"); @param ros_namespace its dVRK namespace ("/PSM1").
  /// @param link_faults faults.link_* (dropped, delayed, frozen readings), drawn from `seed`.
  RosArm(std::string name, std::string ros_namespace, robot::ArmModel model, wire::Queue& queue,
         const FaultConfig& link_faults = {}, std::uint64_t seed = 1);
  RosArm(const RosArm&) = delete;
  RosArm& operator=(const RosArm&) = delete;

  // CrtkArm
  const std::string& name() const override { return name_; }
  robot::OperatingState operating_state() const override;
  robot::CommandResult enable() override { return state_command("enable"); }
  robot::CommandResult disable() override { return state_command("disable"); }
  robot::CommandResult pause() override { return state_command("pause"); }
  robot::CommandResult resume() override { return state_command("resume"); }
  /// CRTK "home" on state_command (not part of CrtkArm: the in-process arm starts homed).
  robot::CommandResult home() { return state_command("home"); }
  bool is_busy() const override { return busy_; }
  Eigen::Isometry3d measured_cp() const override { return measured_cp_; }
  Eigen::Isometry3d setpoint_cp() const override { return setpoint_cp_; }
  robot::JointState measured_js() const override { return measured_js_; }
  robot::JointState setpoint_js() const override { return setpoint_js_; }
  robot::CommandResult servo_cp(const Eigen::Isometry3d& pose) override { return pose_command(pose, true); }
  robot::CommandResult move_cp(const Eigen::Isometry3d& pose) override { return pose_command(pose, false); }
  robot::CommandResult servo_jp(const std::vector<double>& position) override {
    return joint_command(position, true);
  }
  robot::CommandResult move_jp(const std::vector<double>& position) override {
    return joint_command(position, false);
  }
  robot::CommandResult hold() override;
  robot::CrtkJaw& jaw() override { return jaw_; }
  const robot::CrtkJaw& jaw() const override { return jaw_; }

  const std::string& ros_namespace() const { return namespace_; }
  /// The state the arm reported last ("" before its first operating_state).
  const std::string& reported_state() const { return state_; }
  bool homed() const { return homed_; }
  bool heard() const { return heard_state_; }
  /// The topics still without a peer ("" once every command topic has a subscriber and every
  /// reading has arrived once).
  std::string missing_topics() const;
  /// "DISABLED, not homed" or "no operating_state received": what an error names.
  std::string describe_state() const;

  /// Whether the arm's readings answer the commands sent since mark_tick(): its setpoints echo
  /// them, and a measured_cp and jaw/measured_js of the same or a later update have arrived.
  bool tick_complete() const;
  /// The tick's readings are taken: their age is kept for health(), and readings that arrived
  /// before now no longer count for tick_complete().
  void mark_tick();
  /// Applies the delayed readings that are due (faults.link_delay_s).
  void pump();
  /// The safe stop's hold: hold sent, FAULT reported from now on, every motion refused.
  void fault(const std::string& reason);
  const std::string& fault_reason() const { return fault_reason_; }
  robot::LinkHealth health() const;
  /// When the last servo_cp left (nothing before the first).
  const std::optional<Clock::time_point>& servo_sent_at() const { return servo_sent_at_; }
  /// One-way link latency of each measured_cp, arm stamp to arrival, ms (the benchmark's).
  const std::vector<double>& link_ms() const { return link_ms_; }
  /// Whether arriving readings count for link_ms() (only while the pair is listening).
  void measure_link(bool on) { measure_link_ = on; }
  /// The last message on the arm's error topic ("" if none).
  const std::string& last_error() const { return last_error_; }

 private:
  class Jaw final : public robot::CrtkJaw {
   public:
    explicit Jaw(RosArm& arm) : arm_(arm) {}
    robot::JointState measured_js() const override { return arm_.jaw_measured_; }
    robot::JointState setpoint_js() const override { return arm_.jaw_setpoint_; }
    robot::CommandResult servo_jp(double angle_rad) override { return arm_.jaw_command(angle_rad, true); }
    robot::CommandResult move_jp(double angle_rad) override { return arm_.jaw_command(angle_rad, false); }

   private:
    RosArm& arm_;
  };

  wire::ArmReadings readings();
  /// A reading through the injected link faults: dropped, or applied now or when due.
  void deliver(std::function<void()> apply);
  robot::CommandResult state_command(const std::string& command);
  robot::CommandResult check_motion() const;
  robot::CommandResult pose_command(const Eigen::Isometry3d& pose, bool servo);
  robot::CommandResult joint_command(const std::vector<double>& position, bool servo);
  robot::CommandResult jaw_command(double angle_rad, bool servo);
  void on_state(const wire::OperatingState& msg);
  void on_measured_cp(const wire::Pose& msg);
  void on_setpoint_cp(const wire::Pose& msg);
  /// A joint reading into `into`; NaN positions (and the reason kept) for an invalid one.
  bool on_joints(const wire::Joints& msg, robot::JointState& into, std::size_t count, const char* topic);
  void reject(const std::string& topic, const std::string& why);

  std::string name_;
  std::string namespace_;
  robot::ArmModel model_;

  std::string state_;
  bool homed_ = false;
  bool busy_ = false;
  bool heard_state_ = false;
  Eigen::Isometry3d measured_cp_, setpoint_cp_;
  robot::JointState measured_js_, setpoint_js_, jaw_measured_, jaw_setpoint_;
  std::optional<Clock::time_point> measured_cp_at_;  ///< when the last valid measured_cp arrived
  double measured_cp_stamp_ = 0.0, jaw_measured_stamp_ = 0.0;
  /// Age of the measured_cp the loop took at the last mark_tick(), s (infinite before one arrived).
  double reading_age_s_ = std::numeric_limits<double>::infinity();
  std::string invalid_;
  std::string last_error_;
  std::string fault_reason_;

  // The tick's commands and their echo (tick_complete()).
  std::optional<Eigen::Vector3d> commanded_tip_base_mm_;  ///< last servo_cp, base frame
  std::optional<Eigen::Vector3d> commanded_tip_mm_;       ///< the same, tissue frame
  std::optional<double> commanded_jaw_rad_;
  bool cp_echo_pending_ = false, jaw_echo_pending_ = false;
  double cp_echo_stamp_ = 0.0, jaw_echo_stamp_ = 0.0;
  bool fresh_cp_ = false, fresh_jaw_ = false;
  std::optional<Clock::time_point> servo_sent_at_;
  std::vector<double> link_ms_;
  bool measure_link_ = false;
  FaultConfig link_faults_;
  std::mt19937_64 rng_;
  bool frozen_ = false;
  std::deque<std::pair<Clock::time_point, std::function<void()>>> delayed_;
  Jaw jaw_{*this};
  wire::ArmClient client_;  ///< last: its callbacks reach the members above
};

}  // namespace fras::ros
