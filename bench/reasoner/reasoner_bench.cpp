// The task reasoner's planning and re-planning times: initial plan for N×N grids,
// re-plans for Scenarios B (lateral move) and C (release and regrasp), with a fresh clingo
// Control per call, prepared ahead between plans or built in the call (Cold). Results:
// BENCHMARKS.md.

#include "core/rng.hpp"
#include "experiments/plan_bench.hpp"
#include "reasoner/reasoner.hpp"

#include <benchmark/benchmark.h>

#include <stdexcept>

namespace {

using fras::reasoner::Encoding;
using fras::reasoner::Reasoner;

enum class Phase { initial, lateral, regrasp };

fras::Context context_for(int grid, std::uint64_t seed) {
  fras::Rng rng(seed);
  return fras::experiments::random_planning_context(grid, 0.5, rng);
}

/// Plans one phase repeatedly on a rotating set of 8 contexts; the Reasoner (one episode) is
/// built outside the timing, as in the episode loop.
/// `ahead`: reasoner.prepare_ahead, the next Control built between plans (outside the timing, as
/// an episode's motion would hide it); without it each plan builds its Control itself.
void plan_phase(benchmark::State& state, Phase phase, Encoding encoding, bool ahead = true) {
  const int grid = static_cast<int>(state.range(0));
  fras::ReasonerConfig config;
  config.deadline_ms = 60000.0;
  config.prepare_ahead = ahead;
  Reasoner reasoner(config, encoding);
  std::vector<fras::Context> contexts;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const fras::Context c = context_for(grid, seed);
    if (phase == Phase::initial) {
      contexts.push_back(c);
    } else if (phase == Phase::lateral) {
      const fras::Plan p = reasoner.plan(c);
      contexts.push_back(fras::experiments::stopped_grasp_context(c, *p.actions[0].block, p.actions[0].arm));
    } else {
      const fras::BlockId near_ap = *fras::experiments::nearest_fixed_to_roi(c);
      contexts.push_back(
          fras::experiments::stopped_grasp_context(c, near_ap, *c.block(near_ap).reachable_by));
    }
  }
  std::size_t k = 0;
  double ground = 0.0, solve = 0.0;
  for (auto _ : state) {
    if (ahead) {
      state.PauseTiming();
      reasoner.await_prepared();
      state.ResumeTiming();
    }
    const fras::Plan p = reasoner.plan(contexts[k++ % contexts.size()]);
    if (p.status != fras::PlanStatus::found) throw std::runtime_error("reasoner_bench: no plan");
    ground += p.ground_ms;
    solve += p.solve_ms;
    benchmark::DoNotOptimize(p.actions.data());
  }
  state.counters["ground_ms"] = benchmark::Counter(ground, benchmark::Counter::kAvgIterations);
  state.counters["solve_ms"] = benchmark::Counter(solve, benchmark::Counter::kAvgIterations);
}

void BM_InitialFresh(benchmark::State& s) {
  plan_phase(s, Phase::initial, Encoding::fras);
}
void BM_LateralFresh(benchmark::State& s) {
  plan_phase(s, Phase::lateral, Encoding::fras);
}
void BM_RegraspFresh(benchmark::State& s) {
  plan_phase(s, Phase::regrasp, Encoding::fras);
}
void BM_InitialCold(benchmark::State& s) {
  plan_phase(s, Phase::initial, Encoding::fras, false);
}
void BM_LateralCold(benchmark::State& s) {
  plan_phase(s, Phase::lateral, Encoding::fras, false);
}
void BM_RegraspCold(benchmark::State& s) {
  plan_phase(s, Phase::regrasp, Encoding::fras, false);
}
void BM_InitialPaper(benchmark::State& s) {
  plan_phase(s, Phase::initial, Encoding::paper);
}

BENCHMARK(BM_InitialFresh)->Arg(2)->Arg(5)->Arg(7)->Arg(10)->Arg(20)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LateralFresh)->Arg(7)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RegraspFresh)->Arg(7)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InitialCold)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LateralCold)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RegraspCold)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InitialPaper)->Arg(5)->Arg(7)->Unit(benchmark::kMillisecond);

}  // namespace
