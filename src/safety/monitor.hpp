#pragma once
/// The independent safety monitor (docs/architecture.md, "Safety"). Every control tick it
/// checks the hazards of hazard.hpp on the simulation's ground truth (node positions, reaction
/// forces, the arms' measured joints) and on the readings the loop worked from, and asks for a
/// safe stop when one holds. It counts safety_violations: ticks on which a hazard held while no
/// safe stop had been started (nonzero only in shadow mode, safety.react = false, or if the loop
/// failed to stop). A failed FE solve stops the episode in shadow mode too: without an
/// equilibrium there is nothing to simulate on from.

#include "core/config.hpp"
#include "core/types.hpp"
#include "safety/hazard.hpp"

#include <array>
#include <span>
#include <string>
#include <vector>

namespace fras::safety {

/// What the monitor reads on one tick, as plain data.
struct TickInputs {
  double t_s = 0.0;  ///< simulated time at the end of the tick
  // Ground truth.
  std::array<double, 2> tool_force_n{0.0, 0.0};          ///< |Σ reactions over each arm's grasped nodes|, N
  std::array<std::span<const Vec3>, 2> grasped_rest_mm;  ///< rest positions of each arm's grasped nodes
  std::array<std::span<const int>, 2> grasped_nodes;     ///< their node indices
  std::array<ArmTruth, 2> arms;
  std::span<const Vec3> positions_mm;  ///< current node positions
  bool solver_failed = false;
  std::string solver_reason;
  // What the loop saw (the fault injector's output).
  std::array<double, 2> observed_force_n{0.0, 0.0};
  std::array<Vec3, 2> observed_tip_mm{Vec3::Zero(), Vec3::Zero()};
  double force_sample_t_s = 0.0;       ///< when the loop's force reading was taken
  double kinematics_sample_t_s = 0.0;  ///< when the loop's tool-tip reading was taken
};

/// The fixed facts of an episode the monitor checks against.
struct MonitorSetup {
  SafetyConfig safety;
  double force_limit_n = 0.5;  ///< ε; 0 = no force hazard (the nolimit scenario)
  double tick_s = 0.05;
  std::span<const Vec3> rest_mm;             ///< rest node positions
  std::span<const std::array<int, 4>> tets;  ///< mesh tets, for the strain edges
  std::vector<Disc> attachments;             ///< AP discs
  Workspace workspace;
  bool first_grasp_exempt = false;  ///< Scenario C: the first grasp may lie on an AP
  double link_stale_s = 0.1;        ///< robot.stale_s: a remote arm's reading older than this
  double tracking_mm = 5.0;         ///< robot.tracking_mm
};

/// Counters of one episode.
struct MonitorSummary {
  int ticks = 0;
  int violations = 0;                          ///< hazard ticks before any safe stop
  int hazard_ticks = 0;                        ///< ticks with at least one hazard
  bool safe_stop = false;                      ///< a safe stop was started
  std::string safe_stop_reason;                ///< "hazard: detail" of the first finding that stopped
  std::array<int, kHazardCount> per_hazard{};  ///< hazard ticks per hazard
  double max_true_force_n = 0.0;
  double max_strain = 0.0;
};

class SafetyMonitor {
 public:
  explicit SafetyMonitor(MonitorSetup setup);

  /// Checks one tick. @returns the hazards that hold (empty: none). When safety.react is on and
  /// something holds, or the solve failed (whatever safety.react), the monitor marks the safe stop
  /// as started: the caller must stop now.
  std::vector<Finding> check(const TickInputs& in);
  /// True once a hazard asked for a safe stop (react on, or a failed solve).
  bool stop_requested() const { return summary_.safe_stop; }
  const MonitorSummary& summary() const { return summary_; }
  const MonitorSetup& setup() const { return setup_; }

 private:
  /// One arm's checks of check(): non-finite values, the force limit, a grasp in an attachment,
  /// the arm's fault, joint limits, RCM, workspace and speeds (against the previous tick).
  void check_arm(int arm, const TickInputs& in, std::vector<Finding>& found);
  /// Counts a tick's findings in the summary and starts the safe stop they call for.
  void count_findings(const std::vector<Finding>& found);

  MonitorSetup setup_;
  std::vector<std::array<int, 2>> edges_;
  std::vector<char> grasped_mask_;  ///< per node: held by a grasp this tick (strain check skips it)
  MonitorSummary summary_;
  bool have_previous_ = false;
  std::array<ArmTruth, 2> previous_arms_;
  std::array<int, 2> force_above_ticks_{0, 0};
  // Grasp bookkeeping for Scenario C's exemption: grasp onsets so far and each arm's current one.
  int grasps_ = 0;
  std::array<int, 2> grasp_index_{-1, -1};
  std::array<Vec3, 2> grasp_signature_{Vec3::Zero(), Vec3::Zero()};
};

}  // namespace fras::safety
