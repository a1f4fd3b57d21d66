#pragma once
/// The simulated operating field of Fig. 2: two simulated dVRK PSMs and the FE tissue. Motion
/// control streams Cartesian setpoints and jaw commands to the PSMs; every control tick the
/// PSMs advance under their joint limits, and the FE simulation moves the grasped tissue with
/// the *measured* tool tips and solves the new equilibrium. A bridge to a real dVRK and an
/// intra-operative tissue model would replace this class, not the loop.

#include "core/config.hpp"
#include "core/observation.hpp"
#include "framework/scenario.hpp"
#include "robot/psm_setup.hpp"
#include "robot/simulated_psm.hpp"
#include "sim/simulation.hpp"

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace fras::framework {

class World {
 public:
  /// Builds the tissue (box or tissue.mesh), fixes the AP discs of `environment`, places the PSMs.
  /// @throws InputError for a bad mesh or placement.
  World(const Config& config, const Environment& environment);

  /// One control tick of tick_s: `arm` is servoed to `tip_mm` with jaw `jaw_deg` (the other arm
  /// holds), both PSMs advance, the tissue follows the measured tips.
  /// @returns the refusal reason if the PSM refused the setpoint (out of workspace or limits).
  std::optional<std::string> tick(Arm arm, const Vec3& tip_mm, double jaw_deg);
  /// Makes the next tick's FE solve fail (an injected non-convergence, src/safety): the PSMs
  /// move, the tissue does not, and the tick throws SimulationError.
  void fail_next_solve() { fail_next_solve_ = true; }
  /// A tick in which no arm is commanded (both hold).
  void idle_tick();

  /// Jaws closed on the tissue: capture the nodes near the tip. @returns the count (0 = missed).
  int grasp(Arm arm) { return tissue_.grasp(arm, psm(arm).tip_mm()); }
  void release(Arm arm) { tissue_.release(arm); }

  TissueObservation observe() const { return tissue_.observe(roi_mm_); }
  RobotState robot_state() const { return robot::robot_state(*psms_[0], *psms_[1]); }
  const sim::TickResult& last_tick() const { return tissue_.last_result(); }
  robot::SimulatedPsm& psm(Arm arm) { return *psms_[static_cast<std::size_t>(arm_index(arm))]; }
  const robot::SimulatedPsm& psm(Arm arm) const { return *psms_[static_cast<std::size_t>(arm_index(arm))]; }
  const sim::TissueSimulation& tissue() const { return tissue_; }
  robot::ReachCheck reach_check() const { return robot::make_reach_check(*psms_[0], *psms_[1]); }
  std::array<double, 2> arm_base_y_mm() const { return robot::arm_base_y_mm(*psms_[0], *psms_[1]); }
  /// Highest point of the tissue now, mm (for the reach's safe height).
  double tissue_top_z_mm() const;

 private:
  void advance();

  double tick_s_;
  Vec3 roi_mm_;
  std::array<std::unique_ptr<robot::SimulatedPsm>, 2> psms_;
  sim::TissueSimulation tissue_;
  bool fail_next_solve_ = false;
};

}  // namespace fras::framework
