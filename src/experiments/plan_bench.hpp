#pragma once
/// The planning benchmark of §IV-B and Table I, on the task reasoner alone: random ROI and APs
/// per run, initial planning time for every (N, f), re-planning times for Scenarios B and C.

#include "core/config.hpp"
#include "core/context.hpp"
#include "core/rng.hpp"
#include "reasoner/reasoner.hpp"

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace fras::experiments {

/// A random planning context as situation awareness would give it before the first action:
/// the N×N grid over a tissue of `tissue_mm` (x × y × z), each block point at the block centre
/// on the top surface (whole mm), round(f·N²) blocks fixed at random (f = `ap_fraction`), the
/// ROI uniform at random at least `roi_margin_mm` inside the tissue edges and outside the fixed
/// blocks, each block reachable by the arm on its side of the x-axis (psm1 for y ≥ 0), both
/// jaws open and off the grid. Same seed, same context.
/// @throws InputError for grid < 1 or ap_fraction outside [0, 1).
Context random_planning_context(int grid, double ap_fraction, Rng& rng,
                                const std::array<double, 3>& tissue_mm = {100.0, 120.0, 5.0},
                                double roi_margin_mm = 15.0);

/// `context` after a reach and grasp at `block` by `arm` whose pull the force limit stopped
/// (max_height): the state in which Scenarios B and C re-plan.
Context stopped_grasp_context(const Context& context, BlockId block, Arm arm);

/// The fixed block nearest the ROI that an arm reaches: where Scenario C's first grasp, which
/// ignores the APs, ends up when it trips the force limit. Empty if there is none.
std::optional<BlockId> nearest_fixed_to_roi(const Context& context);

struct PlanBenchOptions {
  std::vector<int> grids{5, 6, 7, 8, 9, 10};
  std::vector<int> aps_percent{10, 30, 50, 70};
  int runs = 25;
  int replan_aps_percent = 50;  ///< f at which re-planning is measured (Table I)
  std::uint64_t seed = 1;
  reasoner::Encoding encoding = reasoner::Encoding::fras;
  ReasonerConfig reasoner;
};

/// Mean and sample standard deviation of planning times, in ms.
struct TimeStats {
  int count = 0;
  double mean_ms = 0.0;
  double std_ms = 0.0;
};
TimeStats time_stats(const std::vector<double>& samples_ms);

struct PlanBenchRow {
  int grid = 0;
  int aps_percent = 0;
  TimeStats plan;            ///< initial plan, Reasoner::plan total wall time
  TimeStats ground;          ///< its grounding part
  TimeStats solve;           ///< its solving part
  TimeStats replan_lateral;  ///< Scenario B re-plan (only at replan_aps_percent)
  TimeStats replan_regrasp;  ///< Scenario C re-plan (only at replan_aps_percent)
  int lateral_moves = 0;     ///< B re-plans that were a lateral move (others: grasp over the ROI)
  int not_optimal = 0;       ///< plans cut by the deadline
  int no_plan = 0;           ///< plans with status no_plan (should stay 0)
};

/// Runs the protocol: for every N and f, `runs` random contexts (seeded from options.seed, N, f
/// and the run index); one Reasoner per episode, constructed outside the timing.
/// `progress` (may be empty) is called after each row.
std::vector<PlanBenchRow> run_plan_bench(const PlanBenchOptions& options,
                                         const std::function<void(const PlanBenchRow&)>& progress = {});

}  // namespace fras::experiments
