#pragma once
/// The operating field of Fig. 2: two PSMs (robot::ArmPair: fras's simulated PSMs in process, or
/// arms behind ROS) and the FE tissue. Motion control streams Cartesian setpoints and jaw
/// commands to the PSMs; every control tick the arms advance, and the FE simulation moves the
/// grasped tissue with the *measured* tool tips and solves the new equilibrium (the paper's
/// set-up: real arms, simulated tissue). An intra-operative tissue model would replace the
/// tissue here, not the loop.

#include "core/config.hpp"
#include "core/observation.hpp"
#include "framework/scenario.hpp"
#include "robot/arm_pair.hpp"
#include "robot/psm_setup.hpp"
#include "sim/simulation.hpp"

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace fras::framework {

class World {
 public:
  /// Builds the tissue (box or tissue.mesh), fixes the AP discs of `environment`; the arms are
  /// `arms`, or (null) two simulated PSMs at the registration of config.robot.
  /// @throws InputError for a bad mesh or placement.
  World(const Config& config, const Environment& environment, std::unique_ptr<robot::ArmPair> arms = nullptr);

  /// One control tick of tick_s: `arm` is servoed to `tip_mm` with jaw `jaw_deg` (the other arm
  /// holds), both PSMs advance, the tissue follows the measured tips.
  /// @returns the refusal reason if the PSM refused the setpoint (out of workspace or limits).
  std::optional<std::string> tick(Arm arm, const Vec3& tip_mm, double jaw_deg);
  /// Makes the next tick's FE solve fail (an injected non-convergence, src/safety): the PSMs
  /// move, the tissue does not, and the tick throws SimulationError (as it does when an arm's
  /// measured tip is not finite).
  void fail_next_solve() { fail_next_solve_ = true; }
  /// A tick in which no arm is commanded (both hold).
  void idle_tick();

  /// Jaws closed on the tissue: capture the nodes near the tip. @returns the count (0 = missed).
  int grasp(Arm arm) { return tissue_.grasp(arm, arms_->tip_mm(arm)); }
  void release(Arm arm) { tissue_.release(arm); }

  TissueObservation observe() const { return tissue_.observe(roi_mm_); }
  RobotState robot_state() const { return robot::robot_state(arms_->arm(Arm::psm1), arms_->arm(Arm::psm2)); }
  const sim::TickResult& last_tick() const { return tissue_.last_result(); }
  robot::CrtkArm& psm(Arm arm) { return arms_->arm(arm); }
  const robot::CrtkArm& psm(Arm arm) const { return arms_->arm(arm); }
  robot::ArmPair& arms() { return *arms_; }
  const robot::ArmPair& arms() const { return *arms_; }
  const sim::TissueSimulation& tissue() const { return tissue_; }
  robot::ReachCheck reach_check() const { return robot::make_reach_check(*arms_); }
  std::array<double, 2> arm_base_y_mm() const { return robot::arm_base_y_mm(*arms_); }
  /// Highest point of the tissue now, mm (for the reach's safe height).
  double tissue_top_z_mm() const;

 private:
  void advance();

  double tick_s_;
  Vec3 roi_mm_;
  std::unique_ptr<robot::ArmPair> arms_;
  sim::TissueSimulation tissue_;
  bool fail_next_solve_ = false;
};

}  // namespace fras::framework
