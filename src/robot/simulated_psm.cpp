#include "robot/simulated_psm.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fras::robot {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// The measured state counts as on its setpoint within these (rad or mm).
constexpr double kSettledTolerance = 1e-9;

}  // namespace

const char* to_string(OperatingState state) {
  switch (state) {
    case OperatingState::disabled: return "DISABLED";
    case OperatingState::enabled: return "ENABLED";
    case OperatingState::paused: return "PAUSED";
    case OperatingState::fault: return "FAULT";
  }
  return "FAULT";
}

SimulatedPsm::SimulatedPsm(std::string name, PsmKinematics kinematics, const Eigen::Isometry3d& rcm_in_tissue,
                           const Eigen::Matrix3d& tool_orientation, const JointVector& home, double jaw_rad)
    : name_(std::move(name)),
      kinematics_(std::move(kinematics)),
      rcm_in_tissue_(rcm_in_tissue),
      tool_orientation_(tool_orientation),
      q_measured_(home),
      q_setpoint_(home),
      jaw_(*this, jaw_rad) {
  if (const std::string violation = kinematics_.limit_violation(home); !violation.empty()) {
    throw InputError(fmt::format("{}: home joints outside the limits: {}", name_, violation));
  }
  const JawLimits& jaw = kinematics_.jaw_limits();
  if (!(jaw_rad >= jaw.q_min && jaw_rad <= jaw.q_max)) {
    throw InputError(fmt::format("{}: home jaw angle {:.1f}° outside [{:.1f}°, {:.1f}°]", name_,
                                 jaw_rad * kRadToDeg, jaw.q_min * kRadToDeg, jaw.q_max * kRadToDeg));
  }
}

CommandResult SimulatedPsm::enable() {
  if (state_ == OperatingState::paused)
    return CommandResult::refused(name_ + " is PAUSED: resume it instead");
  state_ = OperatingState::enabled;
  fault_reason_.clear();
  return CommandResult::ok();
}

void SimulatedPsm::fault(std::string reason) {
  state_ = OperatingState::fault;
  fault_reason_ = std::move(reason);
  hold();
}

CommandResult SimulatedPsm::disable() {
  // Power off: the arm stays where it is and forgets any motion in progress.
  state_ = OperatingState::disabled;
  hold();
  return CommandResult::ok();
}

CommandResult SimulatedPsm::pause() {
  if (state_ != OperatingState::enabled) {
    return CommandResult::refused(
        fmt::format("{} is {}: only an ENABLED arm can pause", name_, to_string(state_)));
  }
  state_ = OperatingState::paused;
  qd_measured_.setZero();
  return CommandResult::ok();
}

CommandResult SimulatedPsm::resume() {
  if (state_ != OperatingState::paused) {
    return CommandResult::refused(
        fmt::format("{} is {}: only a PAUSED arm can resume", name_, to_string(state_)));
  }
  state_ = OperatingState::enabled;
  return CommandResult::ok();
}

bool SimulatedPsm::is_busy() const {
  return move_.has_value() || (q_setpoint_ - q_measured_).cwiseAbs().maxCoeff() > kSettledTolerance ||
         jaw_.busy();
}

Eigen::Isometry3d SimulatedPsm::measured_cp() const {
  return rcm_in_tissue_ * kinematics_.forward(q_measured_);
}
Eigen::Isometry3d SimulatedPsm::setpoint_cp() const {
  return rcm_in_tissue_ * kinematics_.forward(q_setpoint_);
}

JointState SimulatedPsm::joint_state(const JointVector& q, const JointVector& qd) const {
  JointState js;
  for (int i = 0; i < kPsmJoints; ++i) {
    js.name.push_back(kinematics_.links()[i].name);
    js.position.push_back(q(i));
    js.velocity.push_back(qd(i));
  }
  return js;
}

JointState SimulatedPsm::measured_js() const {
  return joint_state(q_measured_, qd_measured_);
}
JointState SimulatedPsm::setpoint_js() const {
  return joint_state(q_setpoint_, JointVector::Zero());
}

CommandResult SimulatedPsm::check_enabled() const {
  if (state_ == OperatingState::enabled) return CommandResult::ok();
  return CommandResult::refused(fmt::format("{} is {}", name_, to_string(state_)));
}

IkSolution SimulatedPsm::inverse(const Eigen::Isometry3d& pose_in_tissue) const {
  return kinematics_.inverse(rcm_in_tissue_.inverse() * pose_in_tissue, q_setpoint_);
}

CommandResult SimulatedPsm::servo_cp(const Eigen::Isometry3d& pose) {
  if (CommandResult enabled = check_enabled(); !enabled) return enabled;
  const IkSolution ik = inverse(pose);
  if (!ik) {
    const Vec3 p = pose.translation();
    return CommandResult::refused(fmt::format("{} cannot reach ({:.1f}, {:.1f}, {:.1f}) mm: {}", name_, p.x(),
                                              p.y(), p.z(), ik.reason));
  }
  move_.reset();
  q_setpoint_ = *ik.joints;
  return CommandResult::ok();
}

CommandResult SimulatedPsm::servo_tip(const Vec3& tip_mm) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = tool_orientation_;
  pose.translation() = tip_mm;
  return servo_cp(pose);
}

std::optional<std::string> SimulatedPsm::check_reach(const Vec3& tip_mm) const {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = tool_orientation_;
  pose.translation() = tip_mm;
  const IkSolution ik = inverse(pose);
  if (ik) return std::nullopt;
  return ik.reason;
}

CommandResult SimulatedPsm::start_move(const JointVector& goal) {
  const JointVector delta = goal - q_setpoint_;
  // One normalised profile s(t) for all joints, slow enough for the most demanding one, so the
  // joints start and finish together (a synchronised joint-space move, as the dVRK's move_jp).
  double speed = std::numeric_limits<double>::infinity();
  double accel = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kPsmJoints; ++i) {
    const double d = std::abs(delta(i));
    if (d < kSettledTolerance) continue;
    speed = std::min(speed, kinematics_.links()[i].speed_max / d);
    accel = std::min(accel, kinematics_.links()[i].accel_max / d);
  }
  move_.reset();
  if (!std::isfinite(speed)) {
    q_setpoint_ = goal;
    return CommandResult::ok();
  }
  move_start_ = q_setpoint_;
  move_goal_ = goal;
  move_t_s_ = 0.0;
  move_.emplace(1.0, speed, accel);
  return CommandResult::ok();
}

CommandResult SimulatedPsm::move_cp(const Eigen::Isometry3d& pose) {
  if (CommandResult enabled = check_enabled(); !enabled) return enabled;
  const IkSolution ik = inverse(pose);
  if (!ik) {
    const Vec3 p = pose.translation();
    return CommandResult::refused(fmt::format("{} cannot reach ({:.1f}, {:.1f}, {:.1f}) mm: {}", name_, p.x(),
                                              p.y(), p.z(), ik.reason));
  }
  return start_move(*ik.joints);
}

namespace {

std::optional<JointVector> to_joint_vector(const std::vector<double>& position) {
  if (position.size() != static_cast<std::size_t>(kPsmJoints)) return std::nullopt;
  JointVector q;
  for (int i = 0; i < kPsmJoints; ++i) q(i) = position[static_cast<std::size_t>(i)];
  return q;
}

}  // namespace

CommandResult SimulatedPsm::servo_jp(const std::vector<double>& position) {
  if (CommandResult enabled = check_enabled(); !enabled) return enabled;
  const std::optional<JointVector> q = to_joint_vector(position);
  if (!q)
    return CommandResult::refused(
        fmt::format("{}: servo_jp needs {} joints, got {}", name_, kPsmJoints, position.size()));
  if (const std::string violation = kinematics_.limit_violation(*q); !violation.empty()) {
    return CommandResult::refused(fmt::format("{}: {}", name_, violation));
  }
  move_.reset();
  q_setpoint_ = *q;
  return CommandResult::ok();
}

CommandResult SimulatedPsm::move_jp(const std::vector<double>& position) {
  if (CommandResult enabled = check_enabled(); !enabled) return enabled;
  const std::optional<JointVector> q = to_joint_vector(position);
  if (!q)
    return CommandResult::refused(
        fmt::format("{}: move_jp needs {} joints, got {}", name_, kPsmJoints, position.size()));
  if (const std::string violation = kinematics_.limit_violation(*q); !violation.empty()) {
    return CommandResult::refused(fmt::format("{}: {}", name_, violation));
  }
  return start_move(*q);
}

CommandResult SimulatedPsm::hold() {
  move_.reset();
  q_setpoint_ = q_measured_;
  qd_measured_.setZero();
  jaw_.hold();
  return CommandResult::ok();
}

void SimulatedPsm::update(double dt_s) {
  if (!std::isfinite(dt_s) || dt_s <= 0.0) {
    throw InputError(fmt::format("{}: update needs a time step > 0 s, got {}", name_, dt_s));
  }
  if (state_ != OperatingState::enabled) {
    qd_measured_.setZero();
    return;
  }
  if (move_) {
    move_t_s_ += dt_s;
    q_setpoint_ = move_start_ + (move_goal_ - move_start_) * move_->position(move_t_s_);
    if (move_t_s_ >= move_->duration_s()) {
      q_setpoint_ = move_goal_;
      move_.reset();
    }
  }
  JointVector step = q_setpoint_ - q_measured_;
  double scale = 1.0;
  for (int i = 0; i < kPsmJoints; ++i) {
    const double reachable = kinematics_.links()[i].speed_max * dt_s;
    if (std::abs(step(i)) > reachable) scale = std::max(scale, std::abs(step(i)) / reachable);
  }
  step /= scale;
  q_measured_ += step;
  if (scale == 1.0) q_measured_ = q_setpoint_;
  qd_measured_ = step / dt_s;
  jaw_.update(dt_s);
}

double SimulatedPsm::jaw_deg() const {
  return jaw_.measured() * kRadToDeg;
}

// --- jaw ---

JointState SimulatedPsm::Jaw::measured_js() const {
  return {{"jaw"}, {measured_}, {velocity_}};
}
JointState SimulatedPsm::Jaw::setpoint_js() const {
  return {{"jaw"}, {setpoint_}, {0.0}};
}

CommandResult SimulatedPsm::Jaw::check(double angle_rad) const {
  if (CommandResult enabled = arm_.check_enabled(); !enabled) return enabled;
  const JawLimits& limits = arm_.kinematics_.jaw_limits();
  if (!std::isfinite(angle_rad) || angle_rad < limits.q_min || angle_rad > limits.q_max) {
    return CommandResult::refused(fmt::format("{}: jaw angle {:.1f}° outside [{:.1f}°, {:.1f}°]", arm_.name_,
                                              angle_rad * kRadToDeg, limits.q_min * kRadToDeg,
                                              limits.q_max * kRadToDeg));
  }
  return CommandResult::ok();
}

CommandResult SimulatedPsm::Jaw::servo_jp(double angle_rad) {
  if (CommandResult ok = check(angle_rad); !ok) return ok;
  move_.reset();
  setpoint_ = angle_rad;
  return CommandResult::ok();
}

CommandResult SimulatedPsm::Jaw::move_jp(double angle_rad) {
  if (CommandResult ok = check(angle_rad); !ok) return ok;
  const JawLimits& limits = arm_.kinematics_.jaw_limits();
  move_start_ = setpoint_;
  move_goal_ = angle_rad;
  move_t_s_ = 0.0;
  // Accelerate over a tenth of a second at most: the jaw is light (our choice).
  move_.emplace(std::abs(angle_rad - setpoint_), limits.speed_max, limits.speed_max * 10.0);
  return CommandResult::ok();
}

void SimulatedPsm::Jaw::update(double dt_s) {
  if (move_) {
    move_t_s_ += dt_s;
    const double direction = move_goal_ >= move_start_ ? 1.0 : -1.0;
    setpoint_ = move_start_ + direction * move_->position(move_t_s_);
    if (move_t_s_ >= move_->duration_s()) {
      setpoint_ = move_goal_;
      move_.reset();
    }
  }
  const double reachable = arm_.kinematics_.jaw_limits().speed_max * dt_s;
  const double step = std::clamp(setpoint_ - measured_, -reachable, reachable);
  measured_ += step;
  velocity_ = step / dt_s;
}

bool SimulatedPsm::Jaw::busy() const {
  return move_.has_value() || std::abs(setpoint_ - measured_) > kSettledTolerance;
}

void SimulatedPsm::Jaw::hold() {
  move_.reset();
  setpoint_ = measured_;
  velocity_ = 0.0;
}

}  // namespace fras::robot
