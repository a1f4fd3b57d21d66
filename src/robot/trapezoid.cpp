#include "robot/trapezoid.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fras::robot {

TrapezoidalProfile::TrapezoidalProfile(double distance, double speed_max, double accel_max)
    : distance_(distance), accel_(accel_max) {
  if (!std::isfinite(distance) || distance < 0.0) {
    throw InputError(fmt::format("trapezoidal profile: distance must be finite and >= 0, got {}", distance));
  }
  if (!std::isfinite(speed_max) || speed_max <= 0.0 || !std::isfinite(accel_max) || accel_max <= 0.0) {
    throw InputError(
        fmt::format("trapezoidal profile: speed and acceleration limits must be > 0, got {} and {}",
                    speed_max, accel_max));
  }
  // Distance covered while accelerating to speed_max and braking back: v²/a.
  if (distance * accel_max >= speed_max * speed_max) {
    peak_speed_ = speed_max;
    accel_time_s_ = speed_max / accel_max;
    cruise_time_s_ = (distance - speed_max * speed_max / accel_max) / speed_max;
  } else {
    peak_speed_ = std::sqrt(distance * accel_max);
    accel_time_s_ = peak_speed_ / accel_max;
    cruise_time_s_ = 0.0;
  }
  duration_s_ = 2.0 * accel_time_s_ + cruise_time_s_;
}

double TrapezoidalProfile::position(double t_s) const {
  if (t_s <= 0.0) return 0.0;
  if (t_s >= duration_s_) return distance_;
  const double ta = accel_time_s_;
  if (t_s < ta) return 0.5 * accel_ * t_s * t_s;
  const double accel_distance = 0.5 * accel_ * ta * ta;
  if (t_s < ta + cruise_time_s_) return accel_distance + peak_speed_ * (t_s - ta);
  const double remaining = duration_s_ - t_s;
  return distance_ - 0.5 * accel_ * remaining * remaining;
}

double TrapezoidalProfile::speed(double t_s) const {
  if (t_s <= 0.0 || t_s >= duration_s_) return 0.0;
  if (t_s < accel_time_s_) return accel_ * t_s;
  if (t_s < accel_time_s_ + cruise_time_s_) return peak_speed_;
  return accel_ * (duration_s_ - t_s);
}

double TrapezoidalProfile::acceleration(double t_s) const {
  if (t_s <= 0.0 || t_s >= duration_s_) return 0.0;
  if (t_s < accel_time_s_) return accel_;
  if (t_s < accel_time_s_ + cruise_time_s_) return 0.0;
  return -accel_;
}

}  // namespace fras::robot
