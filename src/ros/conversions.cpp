#include "ros/conversions.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fras::ros {

wire::Pose to_wire(const Eigen::Isometry3d& pose_in_base_mm, const std::string& frame_id) {
  wire::Pose msg;
  msg.header.stamp_s = wire::now_s();
  msg.header.frame_id = frame_id;
  const Eigen::Vector3d p = pose_in_base_mm.translation() * kMetresPerMm;
  msg.position_m = {p.x(), p.y(), p.z()};
  const Eigen::Quaterniond q(pose_in_base_mm.linear());
  msg.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
  return msg;
}

std::optional<Eigen::Isometry3d> from_wire(const wire::Pose& pose, std::string& why) {
  const Eigen::Vector3d p(pose.position_m[0], pose.position_m[1], pose.position_m[2]);
  const auto& o = pose.orientation_xyzw;
  const Eigen::Quaterniond q(o[3], o[0], o[1], o[2]);
  if (!p.allFinite() || !q.coeffs().allFinite()) {
    why = "a pose with a NaN or infinite value";
    return std::nullopt;
  }
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > 1e-3) {
    why = fmt::format("a pose whose quaternion has norm {:g} (expected 1)", norm);
    return std::nullopt;
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = q.normalized().toRotationMatrix();
  out.translation() = p / kMetresPerMm;
  return out;
}

std::optional<std::vector<double>> joint_positions(const wire::Joints& js, std::size_t expected,
                                                   std::string& why) {
  if (js.position.size() != expected) {
    why = fmt::format("a joint state with {} positions (expected {})", js.position.size(), expected);
    return std::nullopt;
  }
  for (double v : js.position) {
    if (!std::isfinite(v)) {
      why = "a joint state with a NaN or infinite position";
      return std::nullopt;
    }
  }
  return js.position;
}

namespace {
constexpr std::size_t kInsertion = 2;  // the PSM's prismatic joint (robot/psm_kinematics.hpp)
}

std::vector<double> psm_joints_from_wire(std::vector<double> q) {
  if (q.size() > kInsertion) q[kInsertion] /= kMetresPerMm;
  return q;
}
std::vector<double> psm_joints_to_wire(std::vector<double> q) {
  if (q.size() > kInsertion) q[kInsertion] *= kMetresPerMm;
  return q;
}

wire::Joints joints_to_wire(const std::vector<std::string>& name, const std::vector<double>& position,
                            const std::vector<double>& velocity) {
  wire::Joints js;
  js.header.stamp_s = wire::now_s();
  js.name = name;
  js.position = position;
  js.velocity = velocity;
  return js;
}

}  // namespace fras::ros
