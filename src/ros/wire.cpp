// The only C++17 file of fras (src/ros/CMakeLists.txt): Debian's ROS 1 message headers need
// std::allocator<void>::rebind, which C++20 removed.

#include "ros/wire.hpp"

#include "crtk_msgs/OperatingState.h"
#include "crtk_msgs/StringStamped.h"

#include <geometry_msgs/PoseStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Empty.h>
#include <std_msgs/String.h>

#include <boost/function.hpp>

namespace fras::ros::wire {
namespace {

constexpr std::uint32_t kQueue = 10;

Header from(const std_msgs::Header& h) {
  return {h.stamp.toSec(), h.frame_id};
}
std_msgs::Header to(const Header& h) {
  std_msgs::Header out;
  out.stamp = h.stamp_s > 0.0 ? ::ros::Time(h.stamp_s) : ::ros::Time::now();
  out.frame_id = h.frame_id;
  return out;
}
Pose from(const geometry_msgs::PoseStamped& m) {
  Pose p;
  p.header = from(m.header);
  p.position_m = {m.pose.position.x, m.pose.position.y, m.pose.position.z};
  p.orientation_xyzw = {m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
                        m.pose.orientation.w};
  return p;
}
geometry_msgs::PoseStamped to(const Pose& p) {
  geometry_msgs::PoseStamped m;
  m.header = to(p.header);
  m.pose.position.x = p.position_m[0];
  m.pose.position.y = p.position_m[1];
  m.pose.position.z = p.position_m[2];
  m.pose.orientation.x = p.orientation_xyzw[0];
  m.pose.orientation.y = p.orientation_xyzw[1];
  m.pose.orientation.z = p.orientation_xyzw[2];
  m.pose.orientation.w = p.orientation_xyzw[3];
  return m;
}
Joints from(const sensor_msgs::JointState& m) {
  return {from(m.header), m.name, m.position, m.velocity};
}
sensor_msgs::JointState to(const Joints& j) {
  sensor_msgs::JointState m;
  m.header = to(j.header);
  m.name = j.name;
  m.position = j.position;
  m.velocity = j.velocity;
  return m;
}

template <typename Msg, typename Value, typename Convert>
::ros::Subscriber subscribe(::ros::NodeHandle& node, const std::string& topic,
                            const std::function<void(const Value&)>& callback, Convert convert) {
  if (!callback) return {};
  return node.subscribe<Msg>(
      topic, kQueue,
      boost::function<void(const typename Msg::ConstPtr&)>(
          [callback, convert](const typename Msg::ConstPtr& m) { callback(convert(*m)); }));
}

}  // namespace

double now_s() {
  if (!::ros::Time::isValid()) ::ros::Time::init();  // before the node starts (a test, a stamp)
  return ::ros::Time::now().toSec();
}

struct Queue::Impl {
  ::ros::CallbackQueue queue;
};
Queue::Queue() : impl_(std::make_unique<Impl>()) {}
Queue::~Queue() = default;
void Queue::poll(double timeout_s) {
  impl_->queue.callAvailable(::ros::WallDuration(timeout_s > 0.0 ? timeout_s : 0.0));
}

struct ArmClient::Impl {
  ::ros::NodeHandle node;
  ::ros::Publisher state_command, servo_cp, move_cp, servo_jp, move_jp, jaw_servo_jp, jaw_move_jp, hold;
  std::vector<::ros::Subscriber> subscribers;
};

ArmClient::ArmClient(const std::string& ros_namespace, Queue& queue, ArmReadings r)
    : impl_(std::make_unique<Impl>()) {
  Impl& i = *impl_;
  i.node = ::ros::NodeHandle(ros_namespace);
  i.node.setCallbackQueue(&queue.impl().queue);
  i.state_command = i.node.advertise<crtk_msgs::StringStamped>("state_command", kQueue);
  i.servo_cp = i.node.advertise<geometry_msgs::PoseStamped>("servo_cp", kQueue);
  i.move_cp = i.node.advertise<geometry_msgs::PoseStamped>("move_cp", kQueue);
  i.servo_jp = i.node.advertise<sensor_msgs::JointState>("servo_jp", kQueue);
  i.move_jp = i.node.advertise<sensor_msgs::JointState>("move_jp", kQueue);
  i.jaw_servo_jp = i.node.advertise<sensor_msgs::JointState>("jaw/servo_jp", kQueue);
  i.jaw_move_jp = i.node.advertise<sensor_msgs::JointState>("jaw/move_jp", kQueue);
  i.hold = i.node.advertise<std_msgs::Empty>("hold", kQueue);
  const auto state = [](const crtk_msgs::OperatingState& m) {
    return OperatingState{from(m.header), m.state, m.is_homed != 0, m.is_busy != 0};
  };
  const auto pose = [](const geometry_msgs::PoseStamped& m) { return from(m); };
  const auto joints = [](const sensor_msgs::JointState& m) { return from(m); };
  const auto text = [](const std_msgs::String& m) { return m.data; };
  i.subscribers = {subscribe<crtk_msgs::OperatingState>(i.node, "operating_state", r.operating_state, state),
                   subscribe<geometry_msgs::PoseStamped>(i.node, "measured_cp", r.measured_cp, pose),
                   subscribe<geometry_msgs::PoseStamped>(i.node, "setpoint_cp", r.setpoint_cp, pose),
                   subscribe<sensor_msgs::JointState>(i.node, "measured_js", r.measured_js, joints),
                   subscribe<sensor_msgs::JointState>(i.node, "setpoint_js", r.setpoint_js, joints),
                   subscribe<sensor_msgs::JointState>(i.node, "jaw/measured_js", r.jaw_measured_js, joints),
                   subscribe<sensor_msgs::JointState>(i.node, "jaw/setpoint_js", r.jaw_setpoint_js, joints),
                   subscribe<std_msgs::String>(i.node, "error", r.error, text)};
}
ArmClient::~ArmClient() = default;

void ArmClient::state_command(const std::string& command) {
  crtk_msgs::StringStamped m;
  m.header.stamp = ::ros::Time::now();
  m.string = command;
  impl_->state_command.publish(m);
}
void ArmClient::servo_cp(const Pose& pose) {
  impl_->servo_cp.publish(to(pose));
}
void ArmClient::move_cp(const Pose& pose) {
  impl_->move_cp.publish(to(pose));
}
void ArmClient::servo_jp(const Joints& joints) {
  impl_->servo_jp.publish(to(joints));
}
void ArmClient::move_jp(const Joints& joints) {
  impl_->move_jp.publish(to(joints));
}
void ArmClient::jaw_servo_jp(const Joints& joints) {
  impl_->jaw_servo_jp.publish(to(joints));
}
void ArmClient::jaw_move_jp(const Joints& joints) {
  impl_->jaw_move_jp.publish(to(joints));
}
void ArmClient::hold() {
  impl_->hold.publish(std_msgs::Empty());
}

std::string ArmClient::topics_without_subscriber() const {
  std::string missing;
  for (const ::ros::Publisher* p : {&impl_->state_command, &impl_->servo_cp, &impl_->move_jp,
                                    &impl_->jaw_servo_jp, &impl_->jaw_move_jp, &impl_->hold}) {
    if (p->getNumSubscribers() == 0) missing += (missing.empty() ? "" : ", ") + p->getTopic();
  }
  return missing;
}

struct ArmServer::Impl {
  ::ros::NodeHandle node;
  ::ros::Publisher state, setpoint_cp, measured_cp, setpoint_js, measured_js, jaw_setpoint_js,
      jaw_measured_js, error;
  std::vector<::ros::Subscriber> subscribers;
};

ArmServer::ArmServer(const std::string& ros_namespace, Queue& queue, ArmCommands c)
    : impl_(std::make_unique<Impl>()) {
  Impl& i = *impl_;
  i.node = ::ros::NodeHandle(ros_namespace);
  i.node.setCallbackQueue(&queue.impl().queue);
  i.state = i.node.advertise<crtk_msgs::OperatingState>("operating_state", kQueue);
  i.setpoint_cp = i.node.advertise<geometry_msgs::PoseStamped>("setpoint_cp", kQueue);
  i.measured_cp = i.node.advertise<geometry_msgs::PoseStamped>("measured_cp", kQueue);
  i.setpoint_js = i.node.advertise<sensor_msgs::JointState>("setpoint_js", kQueue);
  i.measured_js = i.node.advertise<sensor_msgs::JointState>("measured_js", kQueue);
  i.jaw_setpoint_js = i.node.advertise<sensor_msgs::JointState>("jaw/setpoint_js", kQueue);
  i.jaw_measured_js = i.node.advertise<sensor_msgs::JointState>("jaw/measured_js", kQueue);
  i.error = i.node.advertise<std_msgs::String>("error", kQueue);
  const auto text = [](const crtk_msgs::StringStamped& m) { return m.string; };
  const auto pose = [](const geometry_msgs::PoseStamped& m) { return from(m); };
  const auto joints = [](const sensor_msgs::JointState& m) { return from(m); };
  const std::function<void(const bool&)> hold = [h = c.hold](const bool&) {
    if (h) h();
  };
  i.subscribers = {
      subscribe<crtk_msgs::StringStamped>(i.node, "state_command", c.state_command, text),
      subscribe<geometry_msgs::PoseStamped>(i.node, "servo_cp", c.servo_cp, pose),
      subscribe<geometry_msgs::PoseStamped>(i.node, "move_cp", c.move_cp, pose),
      subscribe<sensor_msgs::JointState>(i.node, "servo_jp", c.servo_jp, joints),
      subscribe<sensor_msgs::JointState>(i.node, "move_jp", c.move_jp, joints),
      subscribe<sensor_msgs::JointState>(i.node, "jaw/servo_jp", c.jaw_servo_jp, joints),
      subscribe<sensor_msgs::JointState>(i.node, "jaw/move_jp", c.jaw_move_jp, joints),
      subscribe<std_msgs::Empty>(i.node, "hold", hold, [](const std_msgs::Empty&) { return true; })};
}
ArmServer::~ArmServer() = default;

void ArmServer::publish(const Update& u) {
  crtk_msgs::OperatingState state;
  state.header = to(u.state.header);
  state.state = u.state.state;
  state.is_homed = u.state.is_homed;
  state.is_busy = u.state.is_busy;
  impl_->state.publish(state);
  impl_->setpoint_cp.publish(to(u.setpoint_cp));
  impl_->setpoint_js.publish(to(u.setpoint_js));
  impl_->jaw_setpoint_js.publish(to(u.jaw_setpoint_js));
  impl_->measured_cp.publish(to(u.measured_cp));
  impl_->measured_js.publish(to(u.measured_js));
  impl_->jaw_measured_js.publish(to(u.jaw_measured_js));
}

void ArmServer::error(const std::string& message) {
  std_msgs::String m;
  m.data = message;
  impl_->error.publish(m);
}

bool initialized() {
  return ::ros::isInitialized();
}
bool started() {
  return ::ros::isStarted();
}
void init(const std::string& name) {
  int argc = 0;
  ::ros::init(argc, nullptr, name,
              ::ros::init_options::AnonymousName | ::ros::init_options::NoSigintHandler |
                  ::ros::init_options::NoRosout);
}
bool master_answers(double timeout_s) {
  ::ros::master::setRetryTimeout(::ros::WallDuration(timeout_s));
  return ::ros::master::check();
}
void start() {
  ::ros::start();
}
bool ok() {
  return ::ros::ok();
}
void shutdown() {
  if (::ros::isStarted()) ::ros::shutdown();
}

std::string generated_md5(const std::string& type) {
  if (type == "crtk_msgs/OperatingState")
    return ::ros::message_traits::MD5Sum<crtk_msgs::OperatingState>::value();
  if (type == "crtk_msgs/StringStamped")
    return ::ros::message_traits::MD5Sum<crtk_msgs::StringStamped>::value();
  return {};
}
std::string generated_definition(const std::string& type) {
  if (type == "crtk_msgs/OperatingState")
    return ::ros::message_traits::Definition<crtk_msgs::OperatingState>::value();
  if (type == "crtk_msgs/StringStamped")
    return ::ros::message_traits::Definition<crtk_msgs::StringStamped>::value();
  return {};
}

}  // namespace fras::ros::wire
