#include "robot/psm_kinematics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace fras::robot {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Isometry3d dh_transform(const DhLink& link, double q) {
  const double theta = link.theta_rad + (link.type == JointType::revolute ? link.offset + q : 0.0);
  const double d = link.d_mm + (link.type == JointType::prismatic ? link.offset + q : 0.0);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(link.alpha_rad, Eigen::Vector3d::UnitX()));
  t.translate(Eigen::Vector3d(link.a_mm, 0.0, 0.0));
  t.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(0.0, 0.0, d));
  return t;
}

double wrap_pi(double angle) {
  return std::remainder(angle, 2.0 * kPi);
}

}  // namespace

double joint_display_value(const DhLink& link, double q) {
  return link.type == JointType::revolute ? q / kDeg : q;
}

PsmKinematics PsmKinematics::large_needle_driver() {
  PsmKinematics k;
  const double half_pi = kPi / 2.0;
  // name, type, alpha, a, theta, d, offset, q_min, q_max, v_max, a_max.
  // Arm (psm.json): yaw and pitch 180°/s and 180°/s², insertion 0.2 m/s and 0.2 m/s².
  k.links_[0] = {"outer_yaw", JointType::revolute, half_pi,     0.0,          0.0,         0.0,
                 half_pi,     -91.0 * kDeg,        91.0 * kDeg, 180.0 * kDeg, 180.0 * kDeg};
  k.links_[1] = {"outer_pitch", JointType::revolute, -half_pi,    0.0,          0.0,         0.0,
                 -half_pi,      -53.0 * kDeg,        53.0 * kDeg, 180.0 * kDeg, 180.0 * kDeg};
  k.links_[2] = {
      "outer_insertion", JointType::prismatic, half_pi, 0.0, 0.0, 0.0, -431.8, 0.0, 240.0, 200.0, 200.0};
  // Tool (LARGE_NEEDLE_DRIVER_400006.json): wrist joints 1080°/s and 720°/s².
  k.links_[3] = {"outer_roll", JointType::revolute, 0.0,          0.0,           0.0,         416.2,
                 0.0,          -260.0 * kDeg,       260.0 * kDeg, 1080.0 * kDeg, 720.0 * kDeg};
  k.links_[4] = {"outer_wrist_pitch", JointType::revolute, -half_pi,      0.0,         0.0, 0.0, -half_pi,
                 -80.0 * kDeg,        80.0 * kDeg,         1080.0 * kDeg, 720.0 * kDeg};
  k.links_[5] = {"outer_wrist_yaw", JointType::revolute, -half_pi,    9.1,           0.0,         0.0,
                 -half_pi,          -80.0 * kDeg,        80.0 * kDeg, 1080.0 * kDeg, 720.0 * kDeg};
  // "tooltip-offset" rotation to the ISI convention; no translation in the published file.
  k.tooltip_rotation_ << 0.0, -1.0, 0.0,  //
      0.0, 0.0, 1.0,                      //
      -1.0, 0.0, 0.0;
  // Jaw: user-guide range [-20°, 80°]; speed limit as the other tool joints (our choice).
  k.jaw_ = {-20.0 * kDeg, 80.0 * kDeg, 1080.0 * kDeg};
  return k;
}

std::array<Eigen::Isometry3d, kPsmJoints + 1> PsmKinematics::link_frames(const JointVector& q) const {
  std::array<Eigen::Isometry3d, kPsmJoints + 1> frames;
  frames[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kPsmJoints; ++i) frames[i + 1] = frames[i] * dh_transform(links_[i], q(i));
  return frames;
}

Eigen::Isometry3d PsmKinematics::forward(const JointVector& q) const {
  Eigen::Isometry3d tip = link_frames(q)[kPsmJoints];
  tip.linear() = tip.linear() * tooltip_rotation_;
  return tip;
}

std::string PsmKinematics::limit_violation(const JointVector& q) const {
  for (int i = 0; i < kPsmJoints; ++i) {
    const DhLink& link = links_[i];
    if (!std::isfinite(q(i))) return fmt::format("{} is not finite", link.name);
    if (q(i) < link.q_min || q(i) > link.q_max) {
      const char* unit = link.type == JointType::revolute ? "°" : " mm";
      return fmt::format("{} would be {:.1f}{} (limits {:.1f}{} to {:.1f}{})", link.name,
                         joint_display_value(link, q(i)), unit, joint_display_value(link, link.q_min), unit,
                         joint_display_value(link, link.q_max), unit);
    }
  }
  return {};
}

IkSolution PsmKinematics::inverse(const Eigen::Isometry3d& tip_in_base, const JointVector& reference) const {
  const Eigen::Vector3d p = tip_in_base.translation();
  if (!p.allFinite() || !tip_in_base.linear().allFinite()) return {std::nullopt, "target pose is not finite"};
  // Last DH frame from the tip frame.
  const Eigen::Matrix3d r6 = tip_in_base.linear() * tooltip_rotation_.transpose();
  const Eigen::Vector3d x6 = r6.col(0);
  const Eigen::Vector3d z6 = r6.col(2);  // wrist-yaw axis; equals y of frame 5
  const double pitch_to_yaw_mm = links_[5].a_mm;
  // Frame 4/5 origin (wrist pitch) lies at (q3 + offset3 + d4) along the shaft from the RCM.
  const double shaft_offset_mm = links_[2].offset + links_[3].d_mm;

  // The shaft s, x5 (pitch point → yaw point) and z6 are coplanar and the plane holds the RCM, so
  // x5 is ± the part of p normal to z6.
  const Eigen::Vector3d normal_part = p - p.dot(z6) * z6;
  if (normal_part.norm() < 1e-9) return {std::nullopt, "the wrist-yaw axis would pass through the RCM"};

  std::string first_reason;
  for (const double sign : {1.0, -1.0}) {
    const Eigen::Vector3d x5 = sign * normal_part.normalized();
    const Eigen::Vector3d p5 = p - pitch_to_yaw_mm * x5;
    const double shaft_length = p5.norm();
    if (shaft_length < 1e-6) {
      if (first_reason.empty()) first_reason = "the wrist would sit at the RCM";
      continue;
    }
    const Eigen::Vector3d s = p5 / shaft_length;
    JointVector q;
    // z3 = (sin q1 cos q2, −sin q2, −cos q1 cos q2) in the base frame (product of the first three
    // DH rotations).
    q(1) = -std::asin(std::clamp(s.y(), -1.0, 1.0));
    q(0) = std::atan2(s.x(), -s.z());
    q(2) = shaft_length - shaft_offset_mm;
    // Frame 3 orientation from the first three joints.
    JointVector arm_only = JointVector::Zero();
    arm_only.head<3>() = q.head<3>();
    const Eigen::Matrix3d r3 = link_frames(arm_only)[3].linear();
    const Eigen::Vector3d x5_in3 = r3.transpose() * x5;
    const Eigen::Vector3d z6_in3 = r3.transpose() * z6;
    // x5 = (sin q5 cos q4, sin q5 sin q4, cos q5), z6 = (cos q5 cos q4, cos q5 sin q4, −sin q5) in frame 3.
    q(4) = std::atan2(-z6_in3.z(), x5_in3.z());
    const double s5 = std::sin(q(4));
    const double c5 = std::cos(q(4));
    q(3) = std::atan2(x5_in3.y() * s5 + z6_in3.y() * c5, x5_in3.x() * s5 + z6_in3.x() * c5);
    // Roll: the 2π-equivalent nearest the reference (the roll range exceeds one turn).
    const double ref_roll = std::isfinite(reference(3)) ? reference(3) : 0.0;
    q(3) = ref_roll + wrap_pi(q(3) - ref_roll);
    if (q(3) > links_[3].q_max) q(3) -= 2.0 * kPi;
    if (q(3) < links_[3].q_min) q(3) += 2.0 * kPi;
    // x6 = cos θ6 x5 − sin θ6 z5 with θ6 = q6 − π/2 and z5 = x5 × z6.
    const Eigen::Vector3d z5 = x5.cross(z6);
    q(5) = wrap_pi(std::atan2(-x6.dot(z5), x6.dot(x5)) - links_[5].offset);
    const std::string violation = limit_violation(q);
    if (violation.empty()) {
      const Eigen::Isometry3d check = forward(q);
      const double position_error = (check.translation() - p).norm();
      const double rotation_error = (check.linear() - tip_in_base.linear()).norm();
      if (position_error < 1e-6 && rotation_error < 1e-6) return {q, {}};
      if (first_reason.empty()) {
        first_reason = fmt::format("the orientation is not a rotation the wrist can take (error {:.2g})",
                                   rotation_error);
      }
      continue;
    }
    if (first_reason.empty()) first_reason = violation;
  }
  return {std::nullopt, first_reason};
}

}  // namespace fras::robot
