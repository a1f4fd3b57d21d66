#pragma once
/// Motion control (§III-B.3): one motion primitive per action of the plan, producing a tool-tip
/// setpoint (tissue frame, mm) and a jaw angle each control tick. Only linear Cartesian segments
/// with a fixed tool orientation (the paper: "we consider only linear trajectories, keeping a
/// fixed orientation at the end-effector"); each segment follows a rest-to-rest trapezoidal
/// velocity profile with motion.speed_mm_s and motion.accel_mm_s2.
///
///  - reach(A, B): rise vertically to a safe height, travel horizontally above the target,
///    descend onto it. Safe height z_s = max(z_start, max(z_target, z_top) + safe_height_mm) with
///    z_top the highest tissue point the caller knows of (default: the target's height).
///  - grasp(A, B) / release(A): close the jaw to kJawClosedDeg / open it to kJawOpenDeg, linearly
///    over motion.jaw_time_s, the tip held still ("direct joint closing and opening commands").
///  - pull(A, B): vertically up to (x_i, y_i, z_i + h), h = motion.pull_height_mm. The predictive
///    strategy's variants (Action::trajectory, core/plan.hpp) keep the path length h: tilted by θ
///    (20° or 40°) from the vertical, leaning away from a point p_away (the nearest AP centre) in
///    x–y, to p_i + h (sin θ û, cos θ) with û the unit x–y vector from p_away to p_i (vertical
///    when p_i is over p_away); or pull_move, the vertical pull to h, then laterally at that height
///    to (x_R, y_R) of a point p_R (the block above the ROI), as Scenario B's lateral move.
///  - move(A, B): laterally to (x_B, y_B, z_i) at the current height; the target comes from
///    situation awareness' compute_target.
/// A primitive can be interrupted at any tick (the force limit during a pull, Alg. 1 line 8): it
/// then holds its last setpoint and reports done.

#include "core/config.hpp"
#include "core/plan.hpp"
#include "core/types.hpp"
#include "robot/trapezoid.hpp"

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace fras::motion {

/// Jaw angle commanded by grasp (closed; below awareness.jaw_closed_deg) and release (open), deg.
inline constexpr double kJawClosedDeg = 0.0;
inline constexpr double kJawOpenDeg = 60.0;

/// What the arm is commanded to each tick: tool tip (tissue frame, mm) and jaw angle (deg). The
/// orientation is the fixed tool orientation of the task.
struct Setpoint {
  Vec3 tip_mm = Vec3::Zero();
  double jaw_deg = 0.0;
};

/// A straight tool-tip segment with a trapezoidal profile, starting at t_start_s of its primitive.
struct Segment {
  Vec3 from_mm = Vec3::Zero();
  Vec3 to_mm = Vec3::Zero();
  robot::TrapezoidalProfile profile{0.0, 1.0, 1.0};
  double t_start_s = 0.0;
};

class Primitive {
 public:
  /// A path of segments (each from the previous one's end), then a linear jaw ramp from
  /// `jaw_from_deg` to `jaw_to_deg` over `jaw_time_s` (used alone by grasp/release).
  Primitive(ActionKind kind, Arm arm, const Vec3& start_mm, std::vector<Segment> segments,
            double jaw_from_deg, double jaw_to_deg, double jaw_time_s);

  /// Advance by dt_s and return the setpoint for the new time. After done() the last setpoint is
  /// returned again. @throws InputError for dt_s ≤ 0 or non-finite.
  Setpoint tick(double dt_s);
  /// The setpoint at the current time (the start before the first tick).
  Setpoint current() const { return current_; }
  /// Finished, or interrupted.
  bool done() const { return interrupted_ || elapsed_s_ >= duration_s_; }
  /// Stop now: hold the current setpoint; done() becomes true, progress() stays where it was.
  void interrupt() { interrupted_ = true; }
  bool interrupted() const { return interrupted_; }
  /// Share of the primitive's duration elapsed, in [0, 1].
  double progress() const;

  ActionKind kind() const { return kind_; }
  Arm arm() const { return arm_; }
  double duration_s() const { return duration_s_; }
  double elapsed_s() const { return elapsed_s_; }
  const std::vector<Segment>& segments() const { return segments_; }
  /// Where the tip ends when the primitive runs to completion.
  Vec3 final_tip_mm() const;
  /// The setpoint at time t_s of the primitive (no state change).
  Setpoint at(double t_s) const;
  /// e.g. "reach psm1: rise to z = 15 mm, travel 42 mm, descend to (10, 20, 5) mm; 7.1 s".
  std::string describe() const;

 private:
  ActionKind kind_;
  Arm arm_;
  Vec3 start_mm_;
  std::vector<Segment> segments_;
  double jaw_from_deg_;
  double jaw_to_deg_;
  double jaw_time_s_;
  double jaw_start_s_;
  double duration_s_;
  double elapsed_s_ = 0.0;
  bool interrupted_ = false;
  Setpoint current_;
};

/// Where a pull of `trajectory` from `start_mm` ends before any lateral part: the tilted pull's
/// end p_i + h (sin θ û, cos θ) (see the file comment), p_i + (0, 0, h) otherwise.
/// @param away_mm p_away for a tilted pull (x–y used), ignored otherwise.
Vec3 pull_end_mm(PullTrajectory trajectory, const Vec3& start_mm, const Vec3& away_mm, double pull_height_mm);

/// The target_mm make_primitive takes for a pull of `trajectory` from `tip_mm`: for a tilted pull
/// the AP centre nearest the tip in x–y (the tip itself when there is none: the pull is then
/// vertical), for pull_move `roi_block_point_mm`, for the vertical pull nothing (NaN).
Vec3 pull_reference_mm(PullTrajectory trajectory, const Vec3& tip_mm, const std::vector<Vec3>& ap_centres_mm,
                       const Vec3& roi_block_point_mm);

/// The primitive for `action`, starting from the arm's current tip and jaw.
/// @param target_mm for reach: the block point; for move: (x_B, y_B, z_i) (its z is ignored, the
///        move stays at the start height); for a tilted pull: p_away, the point it leans away from;
///        for pull_move: p_R, where its lateral part ends (z ignored); ignored by grasp, release
///        and the vertical pull.
/// @param tissue_top_z_mm highest tissue point for the reach's safe height (default: target z).
/// @throws InputError for non-finite inputs or an invalid MotionConfig.
std::unique_ptr<Primitive> make_primitive(const Action& action, const Vec3& start_tip_mm,
                                          const Vec3& target_mm, double start_jaw_deg,
                                          const MotionConfig& config,
                                          double tissue_top_z_mm = -std::numeric_limits<double>::infinity());

}  // namespace fras::motion
