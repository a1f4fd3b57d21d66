#include "ros/ros_arm_pair.hpp"

#include "core/errors.hpp"
#include "ros/ros_arm.hpp"
#include "ros/ros_link.hpp"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <thread>

namespace fras::ros {
namespace {

using Seconds = std::chrono::duration<double>;

class RosArmPair final : public robot::ArmPair {
 public:
  explicit RosArmPair(const Config& config);
  ~RosArmPair() override;
  RosArmPair(const RosArmPair&) = delete;
  RosArmPair& operator=(const RosArmPair&) = delete;

  robot::CrtkArm& arm(Arm a) override { return ros_arm(a); }
  const robot::CrtkArm& arm(Arm a) const override { return *arms_[static_cast<std::size_t>(arm_index(a))]; }
  const robot::ArmModel& model(Arm a) const override {
    return models_[static_cast<std::size_t>(arm_index(a))];
  }
  void advance(double tick_s) override;
  void fault(Arm a, const std::string& reason) override { ros_arm(a).fault(reason); }
  const std::string& fault_reason(Arm a) const override {
    return arms_[static_cast<std::size_t>(arm_index(a))]->fault_reason();
  }
  std::optional<robot::LinkHealth> link_health(Arm a) const override {
    return arms_[static_cast<std::size_t>(arm_index(a))]->health();
  }
  LinkTimings timings() const {
    LinkTimings t{reading_to_command_ms_, {}};
    for (const auto& arm : arms_)
      t.link_ms.insert(t.link_ms.end(), arm->link_ms().begin(), arm->link_ms().end());
    return t;
  }

 private:
  RosArm& ros_arm(Arm a) { return *arms_[static_cast<std::size_t>(arm_index(a))]; }
  /// Runs the callbacks that arrive until `done` holds or `timeout_s` passes. @returns done().
  bool poll_until(const std::function<bool()>& done, double timeout_s);
  void wait_ready(const std::string& what, const std::function<bool(const RosArm&)>& ready,
                  const std::function<std::string(const RosArm&)>& last);
  void move_to_start(const std::array<double, 3>& tissue_size_mm);

  RobotConfig robot_;
  std::array<robot::ArmModel, 2> models_;
  wire::Queue queue_;
  std::array<std::unique_ptr<RosArm>, 2> arms_;
  std::optional<Clock::time_point> deadline_;  ///< end of the current control tick, wall clock
  std::optional<Clock::time_point> ready_at_;  ///< when the last tick's readings were all in
  std::vector<double> reading_to_command_ms_;
};

RosArmPair::RosArmPair(const Config& config)
    : robot_(config.robot), models_(robot::arm_models(config.robot)) {
  start_node("fras", robot_.connect_timeout_s);
  for (Arm a : kArms) {
    const auto i = static_cast<std::size_t>(arm_index(a));
    arms_[i] = std::make_unique<RosArm>(arm_name(a), robot_.arms[i].ros_namespace, models_[i], queue_,
                                        config.faults, config.seed * 2 + i);
  }
  wait_ready(
      "connected (an operating_state and a peer on every topic)",
      [](const RosArm& arm) { return arm.heard() && arm.missing_topics().empty(); },
      [](const RosArm& arm) {
        return arm.heard() ? "nothing yet on " + arm.missing_topics()
                           : std::string("no operating_state received");
      });
  for (Arm a : kArms)
    if (ros_arm(a).reported_state() != "ENABLED") ros_arm(a).enable();
  wait_ready(
      "ENABLED", [](const RosArm& arm) { return arm.reported_state() == "ENABLED"; },
      [](const RosArm& arm) { return arm.describe_state(); });
  for (Arm a : kArms)
    if (!ros_arm(a).homed()) ros_arm(a).home();
  wait_ready(
      "ENABLED and homed", [](const RosArm& arm) { return arm.reported_state() == "ENABLED" && arm.homed(); },
      [](const RosArm& arm) { return arm.describe_state(); });
  move_to_start(config.tissue.size_mm);
  for (auto& arm : arms_) arm->mark_tick();
}

RosArmPair::~RosArmPair() {
  // The arms stay where the episode left them.
  for (auto& arm : arms_) arm->hold();
}

bool RosArmPair::poll_until(const std::function<bool()>& done, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(Seconds(timeout_s));
  while (!done()) {
    const double left = Seconds(deadline - Clock::now()).count();
    if (left <= 0.0) return done();
    queue_.poll(std::min(left, 0.01));
    for (auto& arm : arms_) arm->pump();
  }
  return true;
}

void RosArmPair::wait_ready(const std::string& what, const std::function<bool(const RosArm&)>& ready,
                            const std::function<std::string(const RosArm&)>& last) {
  const bool all = poll_until([&] { return ready(*arms_[0]) && ready(*arms_[1]); }, robot_.ready_timeout_s);
  if (all) return;
  for (const auto& arm : arms_) {
    if (ready(*arm)) continue;
    throw InputError(
        fmt::format("{} ({}): not {} within robot.ready_timeout_s = {:g} s (last state: {}); no "
                    "motion was commanded",
                    arm->name(), arm->ros_namespace(), what, robot_.ready_timeout_s, last(*arm)));
  }
}

void RosArmPair::move_to_start(const std::array<double, 3>& tissue_size_mm) {
  const double open_jaw_rad = 60.0 * robot::kDeg;
  std::array<robot::JointVector, 2> goals;
  for (Arm a : kArms) {
    const auto i = static_cast<std::size_t>(arm_index(a));
    goals[i] = robot::home_joints(models_[i], a, tissue_size_mm);
    const std::vector<double> q(goals[i].data(), goals[i].data() + robot::kPsmJoints);
    for (const robot::CommandResult& sent : {ros_arm(a).move_jp(q), ros_arm(a).jaw().move_jp(open_jaw_rad)})
      if (!sent)
        throw InputError(fmt::format("{}: cannot move to its start pose: {}", arm_name(a), sent.reason));
  }
  const auto there = [&](const RosArm& arm, std::size_t i) {
    const robot::JointState js = arm.measured_js();
    if (arm.is_busy() || js.position.size() != static_cast<std::size_t>(robot::kPsmJoints)) return false;
    for (int k = 0; k < robot::kPsmJoints; ++k)
      if (!(std::abs(js.position[static_cast<std::size_t>(k)] - goals[i](k)) < 1e-9)) return false;
    return std::abs(arm.jaw().measured_js().position.at(0) - open_jaw_rad) < 1e-9;
  };
  wait_ready(
      "at its start pose", [&](const RosArm& arm) { return there(arm, &arm == arms_[0].get() ? 0 : 1); },
      [](const RosArm& arm) { return arm.describe_state(); });
}

void RosArmPair::advance(double tick_s) {
  // Wall-clock time at the control tick: the tick ends tick_s after the last one ended (a tick
  // that overran starts the count again instead of hurrying the next ones).
  const auto tick = std::chrono::duration_cast<Clock::duration>(Seconds(tick_s));
  const Clock::time_point now = Clock::now();
  if (ready_at_) {
    for (const auto& arm : arms_) {
      if (arm->servo_sent_at() && *arm->servo_sent_at() > *ready_at_)
        reading_to_command_ms_.push_back(
            std::chrono::duration<double, std::milli>(*arm->servo_sent_at() - *ready_at_).count());
    }
  }
  deadline_ = (!deadline_ || now > *deadline_ + tick) ? now + tick : *deadline_ + tick;
  // The readings that queued while the loop worked are taken first; the link's latency is
  // measured only on those that arrive while the pair listens.
  queue_.poll(0.0);
  for (auto& arm : arms_) arm->measure_link(true);
  poll_until([] { return false; }, Seconds(*deadline_ - Clock::now()).count());
  // Then the arms' readings of this tick's commands; an arm that does not answer within
  // robot.reading_timeout_s keeps its last reading, which the safety monitor finds stale.
  poll_until([this] { return arms_[0]->tick_complete() && arms_[1]->tick_complete(); },
             robot_.reading_timeout_s);
  ready_at_ = Clock::now();
  for (auto& arm : arms_) {
    arm->measure_link(false);
    arm->mark_tick();
  }
}

}  // namespace

std::unique_ptr<robot::ArmPair> connect_arms(const Config& config) {
  return std::make_unique<RosArmPair>(config);
}

std::optional<LinkTimings> link_timings(const robot::ArmPair& arms) {
  if (const auto* ros_arms = dynamic_cast<const RosArmPair*>(&arms)) return ros_arms->timings();
  return std::nullopt;
}

}  // namespace fras::ros
