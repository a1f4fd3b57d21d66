#include "motion/primitive.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace fras::motion {
namespace {

// Segments shorter than this (mm) are dropped: nothing to move.
constexpr double kMinSegmentMm = 1e-9;

std::string mm3(const Vec3& p) {
  return fmt::format("({}, {}, {}) mm", std::lround(p.x()), std::lround(p.y()), std::lround(p.z()));
}

void validate(const MotionConfig& config) {
  auto positive = [](double v, const char* key) {
    if (!std::isfinite(v) || v <= 0.0)
      throw InputError(fmt::format("{}: expected a value > 0, got {}", key, v));
  };
  positive(config.speed_mm_s, "motion.speed_mm_s");
  positive(config.accel_mm_s2, "motion.accel_mm_s2");
  positive(config.pull_height_mm, "motion.pull_height_mm");
  if (!std::isfinite(config.safe_height_mm) || config.safe_height_mm < 0.0) {
    throw InputError(fmt::format("motion.safe_height_mm: expected >= 0, got {}", config.safe_height_mm));
  }
  if (!std::isfinite(config.jaw_time_s) || config.jaw_time_s < 0.0) {
    throw InputError(fmt::format("motion.jaw_time_s: expected >= 0, got {}", config.jaw_time_s));
  }
}

// Straight segments through `waypoints` (the first is the start), each a trapezoid.
std::vector<Segment> path_through(const std::vector<Vec3>& waypoints, const MotionConfig& config) {
  std::vector<Segment> segments;
  double t = 0.0;
  for (std::size_t k = 1; k < waypoints.size(); ++k) {
    const Vec3& from = segments.empty() ? waypoints.front() : segments.back().to_mm;
    const double length = (waypoints[k] - from).norm();
    if (length < kMinSegmentMm) continue;
    Segment s{from, waypoints[k], robot::TrapezoidalProfile(length, config.speed_mm_s, config.accel_mm_s2),
              t};
    t += s.profile.duration_s();
    segments.push_back(std::move(s));
  }
  return segments;
}

std::vector<Vec3> pull_waypoints(const Action& action, const Vec3& start, const Vec3& target,
                                 const MotionConfig& config) {
  const Vec3 top = pull_end_mm(action.trajectory, start, target, config.pull_height_mm);
  if (action.trajectory == PullTrajectory::pull_move)
    return {start, top, Vec3(target.x(), target.y(), top.z())};
  return {start, top};
}

}  // namespace

Vec3 pull_end_mm(PullTrajectory trajectory, const Vec3& start_mm, const Vec3& away_mm,
                 double pull_height_mm) {
  const double tilt = tilt_deg(trajectory) * 3.14159265358979323846 / 180.0;
  Eigen::Vector2d away = (start_mm - away_mm).head<2>();
  if (tilt <= 0.0 || away.norm() < kMinSegmentMm) return start_mm + Vec3(0.0, 0.0, pull_height_mm);
  away.normalize();
  return start_mm +
         pull_height_mm * Vec3(std::sin(tilt) * away.x(), std::sin(tilt) * away.y(), std::cos(tilt));
}

Vec3 pull_reference_mm(PullTrajectory trajectory, const Vec3& tip_mm, const std::vector<Vec3>& ap_centres_mm,
                       const Vec3& roi_block_point_mm) {
  switch (trajectory) {
    case PullTrajectory::vertical: return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    case PullTrajectory::pull_move: return roi_block_point_mm;
    case PullTrajectory::tilt20:
    case PullTrajectory::tilt40: break;
  }
  Vec3 nearest = tip_mm;
  double best = std::numeric_limits<double>::infinity();
  for (const Vec3& c : ap_centres_mm) {
    const double d = (c - tip_mm).head<2>().norm();
    if (d < best) best = d, nearest = c;
  }
  return nearest;
}

Primitive::Primitive(ActionKind kind, Arm arm, const Vec3& start_mm, std::vector<Segment> segments,
                     double jaw_from_deg, double jaw_to_deg, double jaw_time_s)
    : kind_(kind),
      arm_(arm),
      start_mm_(start_mm),
      segments_(std::move(segments)),
      jaw_from_deg_(jaw_from_deg),
      jaw_to_deg_(jaw_to_deg),
      jaw_time_s_(jaw_time_s) {
  jaw_start_s_ = segments_.empty() ? 0.0 : segments_.back().t_start_s + segments_.back().profile.duration_s();
  duration_s_ = jaw_start_s_ + jaw_time_s_;
  current_ = at(0.0);
}

Vec3 Primitive::final_tip_mm() const {
  return segments_.empty() ? start_mm_ : segments_.back().to_mm;
}

Setpoint Primitive::at(double t_s) const {
  Setpoint s;
  s.tip_mm = start_mm_;
  for (const Segment& segment : segments_) {
    if (t_s < segment.t_start_s) break;
    const double length = segment.profile.distance();
    const double along = segment.profile.position(t_s - segment.t_start_s);
    s.tip_mm = segment.from_mm + (segment.to_mm - segment.from_mm) * (along / length);
  }
  if (jaw_time_s_ <= 0.0) {
    s.jaw_deg = t_s >= jaw_start_s_ ? jaw_to_deg_ : jaw_from_deg_;
  } else {
    const double share = std::clamp((t_s - jaw_start_s_) / jaw_time_s_, 0.0, 1.0);
    s.jaw_deg = jaw_from_deg_ + (jaw_to_deg_ - jaw_from_deg_) * share;
  }
  return s;
}

Setpoint Primitive::tick(double dt_s) {
  if (!std::isfinite(dt_s) || dt_s <= 0.0) {
    throw InputError(fmt::format("motion: tick needs a time step > 0 s, got {}", dt_s));
  }
  if (done()) return current_;
  elapsed_s_ = std::min(elapsed_s_ + dt_s, duration_s_);
  current_ = at(elapsed_s_);
  return current_;
}

double Primitive::progress() const {
  if (duration_s_ <= 0.0) return 1.0;
  return std::clamp(elapsed_s_ / duration_s_, 0.0, 1.0);
}

std::string Primitive::describe() const {
  std::string path;
  for (const Segment& s : segments_) {
    const Vec3 d = s.to_mm - s.from_mm;
    std::string step;
    if (std::abs(d.z()) > kMinSegmentMm && d.head<2>().norm() <= kMinSegmentMm) {
      step = fmt::format("{} {:.0f} mm to z = {:.0f} mm", d.z() > 0 ? "up" : "down", std::abs(d.z()),
                         s.to_mm.z());
    } else {
      step = fmt::format("{:.0f} mm to {}", d.norm(), mm3(s.to_mm));
    }
    path += fmt::format("{}{}", path.empty() ? "" : ", ", step);
  }
  if (jaw_from_deg_ != jaw_to_deg_) {
    path += fmt::format("{}jaw {:.0f}° → {:.0f}°", path.empty() ? "" : ", ", jaw_from_deg_, jaw_to_deg_);
  }
  if (path.empty()) path = "stay";
  return fmt::format("{} {}: {}; {:.1f} s", to_string(kind_), arm_name(arm_), path, duration_s_);
}

std::unique_ptr<Primitive> make_primitive(const Action& action, const Vec3& start_tip_mm,
                                          const Vec3& target_mm, double start_jaw_deg,
                                          const MotionConfig& config, double tissue_top_z_mm) {
  validate(config);
  if (!start_tip_mm.allFinite() || !std::isfinite(start_jaw_deg)) {
    throw InputError(fmt::format("motion: {} starts from a non-finite tip or jaw", action_atom(action)));
  }
  const bool needs_target =
      action.kind == ActionKind::reach || action.kind == ActionKind::move ||
      (action.kind == ActionKind::pull && action.trajectory != PullTrajectory::vertical);
  if (needs_target && !target_mm.allFinite()) {
    throw InputError(fmt::format("motion: {} needs a finite target, got ({}, {}, {})", action_atom(action),
                                 target_mm.x(), target_mm.y(), target_mm.z()));
  }
  switch (action.kind) {
    case ActionKind::reach: {
      const double top =
          std::isnan(tissue_top_z_mm) ? target_mm.z() : std::max(target_mm.z(), tissue_top_z_mm);
      const double safe_z = std::max(start_tip_mm.z(), top + config.safe_height_mm);
      const std::vector<Vec3> waypoints{start_tip_mm, Vec3(start_tip_mm.x(), start_tip_mm.y(), safe_z),
                                        Vec3(target_mm.x(), target_mm.y(), safe_z), target_mm};
      return std::make_unique<Primitive>(action.kind, action.arm, start_tip_mm,
                                         path_through(waypoints, config), start_jaw_deg, start_jaw_deg, 0.0);
    }
    case ActionKind::pull: {
      const std::vector<Vec3> waypoints = pull_waypoints(action, start_tip_mm, target_mm, config);
      return std::make_unique<Primitive>(action.kind, action.arm, start_tip_mm,
                                         path_through(waypoints, config), start_jaw_deg, start_jaw_deg, 0.0);
    }
    case ActionKind::move: {
      const std::vector<Vec3> waypoints{start_tip_mm, Vec3(target_mm.x(), target_mm.y(), start_tip_mm.z())};
      return std::make_unique<Primitive>(action.kind, action.arm, start_tip_mm,
                                         path_through(waypoints, config), start_jaw_deg, start_jaw_deg, 0.0);
    }
    case ActionKind::grasp:
      return std::make_unique<Primitive>(action.kind, action.arm, start_tip_mm, std::vector<Segment>{},
                                         start_jaw_deg, kJawClosedDeg, config.jaw_time_s);
    case ActionKind::release:
      return std::make_unique<Primitive>(action.kind, action.arm, start_tip_mm, std::vector<Segment>{},
                                         start_jaw_deg, kJawOpenDeg, config.jaw_time_s);
  }
  throw InputError(fmt::format("motion: unknown action kind {}", static_cast<int>(action.kind)));
}

}  // namespace fras::motion
