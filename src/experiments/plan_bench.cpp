#include "experiments/plan_bench.hpp"

#include "core/errors.hpp"
#include "experiments/statistics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fras::experiments {

Context random_planning_context(int grid, double ap_fraction, Rng& rng,
                                const std::array<double, 3>& tissue_mm, double roi_margin_mm) {
  if (grid < 1) throw InputError(fmt::format("plan-bench: grid must be >= 1, got {}", grid));
  if (!(ap_fraction >= 0.0 && ap_fraction < 1.0)) {
    throw InputError(fmt::format("plan-bench: AP fraction must be in [0, 1), got {}", ap_fraction));
  }
  Context c;
  c.grid = grid;
  const double sx = tissue_mm[0] / grid, sy = tissue_mm[1] / grid;
  for (int j = 1; j <= grid; ++j) {
    for (int i = 1; i <= grid; ++i) {
      BlockFacts b;
      b.id = {i, j};
      // Whole-mm points: the fras and paper encodings then see exactly the same distances.
      b.point_mm = Vec3(std::round(-tissue_mm[0] / 2 + sx * (i - 0.5)),
                        std::round(-tissue_mm[1] / 2 + sy * (j - 0.5)), std::round(tissue_mm[2]));
      b.reachable_by = b.point_mm.y() >= 0.0 ? Arm::psm1 : Arm::psm2;
      c.blocks.push_back(b);
    }
  }
  // round(f·N²) fixed blocks, a partial Fisher–Yates shuffle.
  const std::size_t n = c.blocks.size();
  const auto fixed_count = static_cast<std::size_t>(std::lround(ap_fraction * static_cast<double>(n)));
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t k = 0; k < fixed_count; ++k) {
    std::swap(order[k], order[k + rng.below(n - k)]);
    c.blocks[order[k]].fixed = true;
  }
  // ROI: rejection sampling inside the margin and outside the fixed blocks.
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const double x = rng.uniform(-tissue_mm[0] / 2 + roi_margin_mm, tissue_mm[0] / 2 - roi_margin_mm);
    const double y = rng.uniform(-tissue_mm[1] / 2 + roi_margin_mm, tissue_mm[1] / 2 - roi_margin_mm);
    const int i = std::clamp(static_cast<int>((x + tissue_mm[0] / 2) / sx) + 1, 1, grid);
    const int j = std::clamp(static_cast<int>((y + tissue_mm[1] / 2) / sy) + 1, 1, grid);
    if (c.block({i, j}).fixed) continue;
    c.roi_mm = Vec3(x, y, 0.0);
    c.block({i, j}).above_roi = true;
    return c;
  }
  throw InputError(fmt::format("plan-bench: no ROI position outside the APs on a {}×{} grid with f = {}",
                               grid, grid, ap_fraction));
}

Context stopped_grasp_context(const Context& context, BlockId block, Arm arm) {
  Context c = context;
  ArmFacts& a = c.arms[arm_index(arm)];
  a.closed_gripper = true;
  a.at = block;
  a.in_hand = block;
  a.max_height = true;
  a.tip_mm = c.block(block).point_mm;
  return c;
}

std::optional<BlockId> nearest_fixed_to_roi(const Context& context) {
  const std::optional<BlockId> roi = roi_block(context);
  if (!roi) return std::nullopt;
  std::optional<BlockId> best;
  int best_mm = 0;
  for (const BlockFacts& b : context.blocks) {
    if (!b.fixed || !b.reachable_by) continue;
    const int d = block_distance_mm(context, b.id, *roi);
    if (!best || d < best_mm) best = b.id, best_mm = d;
  }
  return best;
}

TimeStats time_stats(const std::vector<double>& samples_ms) {
  const MeanStd m = mean_std(samples_ms);
  return TimeStats{static_cast<int>(samples_ms.size()), m.mean, m.stddev};
}

std::vector<PlanBenchRow> run_plan_bench(const PlanBenchOptions& options,
                                         const std::function<void(const PlanBenchRow&)>& progress) {
  if (options.runs < 1)
    throw InputError(fmt::format("plan-bench: --runs must be >= 1, got {}", options.runs));
  std::vector<PlanBenchRow> rows;
  for (int grid : options.grids) {
    for (int aps : options.aps_percent) {
      PlanBenchRow row;
      row.grid = grid;
      row.aps_percent = aps;
      std::vector<double> plan_ms, ground_ms, solve_ms, lateral_ms, regrasp_ms;
      for (int run = 0; run < options.runs; ++run) {
        Rng rng(options.seed * 1000003ULL + static_cast<std::uint64_t>(grid) * 10007ULL +
                static_cast<std::uint64_t>(aps) * 101ULL + static_cast<std::uint64_t>(run));
        const Context context = random_planning_context(grid, aps / 100.0, rng);
        auto tally = [&row](const Plan& p) {
          if (!p.optimal) ++row.not_optimal;
          if (p.status == PlanStatus::no_plan) ++row.no_plan;
        };
        // Episode A/B: the initial plan, then the force limit stops its pull.
        reasoner::Reasoner episode(options.reasoner, options.encoding);
        const Plan initial = episode.plan(context);
        tally(initial);
        plan_ms.push_back(initial.total_ms);
        ground_ms.push_back(initial.ground_ms);
        solve_ms.push_back(initial.solve_ms);
        if (aps != options.replan_aps_percent || initial.actions.empty() || !initial.actions.front().block)
          continue;
        const Action& reach = initial.actions.front();
        // A re-plan follows the motion of the previous plan, during which the Reasoner prepares
        // its next Control (reasoner.prepare_ahead); the time is from the observation to the plan.
        episode.await_prepared();
        const Plan lateral = episode.plan(stopped_grasp_context(context, *reach.block, reach.arm));
        tally(lateral);
        lateral_ms.push_back(lateral.total_ms);
        if (!lateral.actions.empty() && lateral.actions.front().kind == ActionKind::move) ++row.lateral_moves;
        // Episode C: the first grasp ignores the APs and lands near one; the limit trips at once.
        reasoner::Reasoner episode_c(options.reasoner, options.encoding);
        Context first = context;
        first.ignore_aps = true;
        tally(episode_c.plan(first));
        if (const std::optional<BlockId> near_ap = nearest_fixed_to_roi(context)) {
          episode_c.await_prepared();
          const Plan regrasp =
              episode_c.plan(stopped_grasp_context(context, *near_ap, *context.block(*near_ap).reachable_by));
          tally(regrasp);
          regrasp_ms.push_back(regrasp.total_ms);
        }
      }
      row.plan = time_stats(plan_ms);
      row.ground = time_stats(ground_ms);
      row.solve = time_stats(solve_ms);
      row.replan_lateral = time_stats(lateral_ms);
      row.replan_regrasp = time_stats(regrasp_ms);
      rows.push_back(row);
      if (progress) progress(row);
    }
  }
  return rows;
}

}  // namespace fras::experiments
