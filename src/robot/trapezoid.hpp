#pragma once
/// Rest-to-rest trapezoidal velocity profile along a scalar path coordinate (a distance in mm,
/// or a normalised coordinate in [0, 1]). Used by the simulated PSM's joint-space moves and by
/// the Cartesian motion primitives (docs/architecture.md, "Modelling choices": trapezoidal
/// profile, 10 mm/s, 50 mm/s²).

namespace fras::robot {

/// s(t) that starts and ends at rest, accelerates at `accel_max`, cruises at `speed_max`, and
/// decelerates at `accel_max`. When the distance is too short to reach `speed_max` the profile is
/// triangular with peak speed sqrt(distance · accel_max) (Biagiotti & Melchiorri, "Trajectory
/// Planning for Automatic Machines and Robots", §3.2).
class TrapezoidalProfile {
 public:
  /// @param distance path length ≥ 0 (any unit u); @param speed_max u/s > 0; @param accel_max
  /// u/s² > 0. @throws InputError for a negative or non-finite distance or a non-positive limit.
  TrapezoidalProfile(double distance, double speed_max, double accel_max);

  /// Path coordinate at time t (s), clamped to [0, distance] outside [0, duration].
  double position(double t_s) const;
  /// Path speed (u/s) at time t, 0 outside [0, duration].
  double speed(double t_s) const;
  /// Path acceleration (u/s²) at time t (piecewise constant).
  double acceleration(double t_s) const;

  double distance() const { return distance_; }
  double duration_s() const { return duration_s_; }
  /// Peak speed actually reached (≤ speed_max).
  double peak_speed() const { return peak_speed_; }

 private:
  double distance_;
  double accel_;
  double peak_speed_;
  double accel_time_s_;
  double cruise_time_s_;
  double duration_s_;
};

}  // namespace fras::robot
