// The sim_bench lift (default tissue, solver.threads = 1, grasp at the centre, three APs far from
// it) tick by tick, for instruction counts that do not drift with the box's speed as wall-clock
// time does: lifts to 10 mm, then runs TICKS ticks of 1 mm and prints each tick's Newton
// iterations, factorisations, wall time and tool force. Under callgrind only those ticks are
// counted (BENCHMARKS.md, "sim: the FE tick"):
//   valgrind --tool=callgrind --collect-atstart=no build/<dir>/bench/sim/sim_ticks 5 10
// Arguments: element size in mm (default 5), ticks (default 10), material (stvk, neo_hookean or
// corotated; default stvk).

#include "lift.hpp"

#include <fmt/format.h>

#include <chrono>
#include <exception>
#include <stdexcept>
#include <string>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define FRAS_TOGGLE_COLLECT() CALLGRIND_TOGGLE_COLLECT
#else
#define FRAS_TOGGLE_COLLECT() \
  do {                        \
  } while (false)
#endif

int main(int argc, char** argv) try {
  using namespace fras;
  double element_mm = 5.0;
  int ticks = 10;
  MaterialModel material = MaterialModel::stvk;
  try {
    std::size_t used = 0;
    if (argc > 1 &&
        (element_mm = std::stod(argv[1], &used), used != std::string(argv[1]).size() || !(element_mm > 0.0)))
      throw std::invalid_argument(argv[1]);
    if (argc > 2 && (ticks = std::stoi(argv[2], &used), used != std::string(argv[2]).size() || ticks < 1))
      throw std::invalid_argument(argv[2]);
    if (argc > 3) {
      const std::string name = argv[3];
      if (name == "corotated")
        material = MaterialModel::corotated;
      else if (name == "neo_hookean")
        material = MaterialModel::neo_hookean;
      else if (name != "stvk")
        throw std::invalid_argument(name);
    }
  } catch (const std::logic_error&) {
    fmt::print(stderr,
               "sim_ticks: expected [ELEMENT_MM > 0] [TICKS >= 1] [stvk|neo_hookean|corotated], got '{}'\n",
               argc > 3   ? fmt::format("{} {} {}", argv[1], argv[2], argv[3])
               : argc > 2 ? fmt::format("{} {}", argv[1], argv[2])
                          : argv[1]);
    return 2;
  }
  sim::TissueSimulation s =
      bench::lifted(element_mm, sim::Ordering::least_fill, sim::Factorization::automatic, material);
  double total_ms = 0.0;
  FRAS_TOGGLE_COLLECT();
  for (int k = 1; k <= ticks; ++k) {
    const auto start = std::chrono::steady_clock::now();
    const sim::TickResult r = s.step({Vec3(0, 0, bench::kLiftStartMm + k), Vec3(0, 0, 5)});
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    total_ms += ms;
    fmt::print(
        "tick {} lift {} mm: {} Newton iterations, {} factorisations, {} PCG iterations, {:.2f} ms, tool "
        "force "
        "{:.15g} N\n",
        k, 10 + k, r.newton_iterations, r.factorizations, r.pcg_iterations, ms, r.tool_force_n[0]);
  }
  FRAS_TOGGLE_COLLECT();
  fmt::print("{} mm mesh, {} tets: {:.2f} ms per tick\n", element_mm, s.mesh().tet_count(), total_ms / ticks);
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "sim_ticks: error: {}\n", e.what());
  return 1;
}
