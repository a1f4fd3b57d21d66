#pragma once
/// What the safety monitor reads from the world, as plain data (src/safety trusts nothing above
/// core): the PSMs' measured joints, limits and shaft, the tissue's true node positions, reaction
/// forces and grasped nodes. Read here from the simulation directly, never from what situation
/// awareness or motion control computed.

#include "framework/scenario.hpp"
#include "framework/world.hpp"
#include "robot/arm_pair.hpp"
#include "safety/monitor.hpp"

#include <array>
#include <vector>

namespace fras::framework {

/// One PSM as it measures itself (CRTK measured_js, measured_cp): joints, limits, tool tip, port
/// (its RCM) and two points of the shaft axis (DH frames 3 and 4 of the arm's model at the measured
/// joints, which lie on the shaft), tissue frame; CRTK FAULT state; for a remote arm, its link.
safety::ArmTruth arm_truth(const robot::ArmPair& arms, Arm arm);

/// The monitor's fixed facts for this world: ε, tick, rest mesh, AP discs, the workspace box
/// around the tissue's rest x–y extent, Scenario C's exemption.
safety::MonitorSetup monitor_setup(const Config& config, const World& world, const Environment& environment);

/// Scratch space for one tick's ground truth, reused across ticks (no allocation per tick).
struct TruthBuffers {
  std::vector<Vec3> positions_mm;
  std::array<std::vector<Vec3>, 2> grasped_rest_mm;
};

/// The ground truth of the tick that just ended (`solver_failed`: the tick's FE solve threw).
/// The spans of the result point into `buffers`.
safety::TickInputs tick_truth(const World& world, double t_s, bool solver_failed,
                              const std::string& solver_reason, TruthBuffers& buffers);

}  // namespace fras::framework
