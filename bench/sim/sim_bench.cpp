// Quasi-static tick cost (1 mm lift increment, warm start, mid-lift) beside one CHOLMOD numeric
// factorisation of the same Newton matrix (factor_ms; own_factor_ms: the solver's own supernodal
// factorisation on CHOLMOD's symbolic factor, in single precision, the one the ticks use), on the
// default mesh (5 mm, 2 layers) and a fine mesh (2.5 mm, 2 layers, 23 040 tets). Single-threaded
// (solver.threads = 1). Run: build/<dir>/bench/sim/sim_bench --benchmark_counters_tabular=true

#include "lift.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace fras;

void BM_Tick(benchmark::State& state) {
  const double element_mm = static_cast<double>(state.range(0)) / 10.0;
  auto s = bench::lifted(element_mm, static_cast<sim::Ordering>(state.range(1)),
                         static_cast<sim::Factorization>(state.range(2)));
  double height = bench::kLiftStartMm;
  long iterations = 0, factorizations = 0;
  for (auto _ : state) {
    height += 1.0;
    const sim::TickResult r = s.step({Vec3(0, 0, height), Vec3(0, 0, 5)});
    iterations += r.newton_iterations;
    factorizations += r.factorizations;
    benchmark::DoNotOptimize(r.tool_force_n[0]);
  }
  // Each timer's five runs back to back: alternated, each evicted the other's factor from the cache
  // (CHOLMOD's double one 6.7 MB, the single-precision one 3.3 MB) and cholmod_factorize took 9.2–9.6
  // instead of 7.7 ms.
  double factor_ms = 1e300, solver_factor_ms = 1e300;
  for (int k = 0; k < 5; ++k)
    factor_ms = std::min(factor_ms, s.time_factorization_ms(sim::FactorizationTimer::cholmod));
  for (int k = 0; k < 5; ++k)
    solver_factor_ms = std::min(solver_factor_ms, s.time_factorization_ms(sim::FactorizationTimer::solver));
  state.counters["newton_per_tick"] =
      static_cast<double>(iterations) / static_cast<double>(state.iterations());
  state.counters["factor_ms"] = factor_ms;             // cholmod_factorize
  state.counters["own_factor_ms"] = solver_factor_ms;  // the one the ticks use (SparseCholesky)
  state.counters["factor_per_tick"] =
      static_cast<double>(factorizations) / static_cast<double>(state.iterations());
  state.counters["tets"] = s.mesh().tet_count();
  state.counters["dofs"] = s.free_dofs();
  state.counters["L_nnz"] = s.factor_nonzeros();
}

// Arguments: element size in 0.1 mm, ordering (0 amd, 1 metis, 2 nesdis, 4 least_fill: AMD or
// METIS, the default), kind (1 simplicial, 2 supernodal).
BENCHMARK(BM_Tick)
    ->Args({50, 4, 2})
    ->Args({25, 4, 2})
    ->Args({50, 0, 2})
    ->Args({50, 1, 2})
    ->Args({50, 2, 2})
    ->Args({50, 0, 1})
    ->Args({25, 0, 2})
    ->Args({25, 1, 2})
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond);

}  // namespace
