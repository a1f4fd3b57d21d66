#pragma once
/// The ROS 1 wire: publishers, subscribers and the message types of a dVRK 2.x arm namespace,
/// behind plain standard-library types. Its implementation (wire.cpp) is the only C++17 file of
/// fras: Debian's ROS 1 message headers use std::allocator<void>::rebind, which C++20 removed.
/// Nothing else in fras sees a ROS type; values here are as on the wire (metres, quaternions,
/// the arm's base frame).

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace fras::ros::wire {

struct Header {
  double stamp_s = 0.0;  ///< ros::Time, seconds
  std::string frame_id;
};
/// geometry_msgs/PoseStamped.
struct Pose {
  Header header;
  std::array<double, 3> position_m{};
  std::array<double, 4> orientation_xyzw{0.0, 0.0, 0.0, 1.0};
};
/// sensor_msgs/JointState (rad, or m for a prismatic joint in ROS; see RosArm for fras's units).
struct Joints {
  Header header;
  std::vector<std::string> name;
  std::vector<double> position;
  std::vector<double> velocity;
};
/// crtk_msgs/OperatingState.
struct OperatingState {
  Header header;
  std::string state;
  bool is_homed = false;
  bool is_busy = false;
};

/// ros::Time::now() in seconds.
double now_s();

/// A callback queue polled by its owner's thread (ros::CallbackQueue): callbacks run only in poll().
class Queue {
 public:
  Queue();
  ~Queue();
  Queue(const Queue&) = delete;
  Queue& operator=(const Queue&) = delete;
  /// Runs the callbacks that are ready, waiting up to `timeout_s` for the first.
  void poll(double timeout_s);
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// What a client of an arm receives (each optional).
struct ArmReadings {
  std::function<void(const OperatingState&)> operating_state;
  std::function<void(const Pose&)> measured_cp, setpoint_cp;
  std::function<void(const Joints&)> measured_js, setpoint_js, jaw_measured_js, jaw_setpoint_js;
  std::function<void(const std::string&)> error;
};

/// The client side of one arm namespace: subscribes to its readings, publishes its commands.
class ArmClient {
 public:
  ArmClient(const std::string& ros_namespace, Queue& queue, ArmReadings readings);
  ~ArmClient();
  ArmClient(const ArmClient&) = delete;
  ArmClient& operator=(const ArmClient&) = delete;
  void state_command(const std::string& command);
  void servo_cp(const Pose& pose);
  void move_cp(const Pose& pose);
  void servo_jp(const Joints& joints);
  void move_jp(const Joints& joints);
  void jaw_servo_jp(const Joints& joints);
  void jaw_move_jp(const Joints& joints);
  void hold();
  /// The command topics nobody subscribes to yet, comma-separated ("" when all have a peer).
  std::string topics_without_subscriber() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What an arm receives (each optional).
struct ArmCommands {
  std::function<void(const std::string&)> state_command;
  std::function<void(const Pose&)> servo_cp, move_cp;
  std::function<void(const Joints&)> servo_jp, move_jp, jaw_servo_jp, jaw_move_jp;
  std::function<void()> hold;
};

/// The arm side of one namespace (the simulated PSM node): serves readings, receives commands.
class ArmServer {
 public:
  ArmServer(const std::string& ros_namespace, Queue& queue, ArmCommands commands);
  ~ArmServer();
  ArmServer(const ArmServer&) = delete;
  ArmServer& operator=(const ArmServer&) = delete;
  /// One update's readings, published setpoints first (a client that sees its command echoed in
  /// a setpoint knows the measured values of the same stamp follow).
  struct Update {
    OperatingState state;
    Pose setpoint_cp, measured_cp;
    Joints setpoint_js, measured_js, jaw_setpoint_js, jaw_measured_js;
  };
  void publish(const Update& update);
  void error(const std::string& message);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- the process's node (ROS 1: one per process) ----
bool initialized();
bool started();
/// ros::init with an anonymous name, no SIGINT handler, no rosout.
void init(const std::string& name);
/// One getPid call to the master (ros::master::check), with `timeout_s` for an unreachable host.
bool master_answers(double timeout_s);
void start();
bool ok();
void shutdown();

/// The MD5 sum and full definition that the generated crtk_msgs headers carry (ROS 1 compares the
/// MD5 when a subscriber connects). @param type "crtk_msgs/OperatingState" or "crtk_msgs/StringStamped".
std::string generated_md5(const std::string& type);
std::string generated_definition(const std::string& type);

}  // namespace fras::ros::wire
