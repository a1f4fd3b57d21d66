// The safety monitor's cost per control tick (its budget: a small fraction of a tick, BENCHMARKS.md), on the
// paper's world (configs/robust.yaml, seed 1's environment, solver.threads = 1) with PSM1 holding the tissue
// at the centre of its top surface, lifted 10 mm. Each iteration is one control tick moving the
// tip 0.5 mm (up and down in turn, so the state stays put):
//   BM_Tick             the tick without the monitor (both PSMs advance, the FE solve);
//   BM_TickWithMonitor  the same tick, then the monitor's work as Episode::after_tick does it
//                       (the robot state, the ground truth read from the world, every check);
//   BM_Monitor          the monitor's work alone, on the state of the last tick.
// Alternated, as BENCHMARKS.md quotes it:
//   build/release/bench/framework/safety_bench --benchmark_repetitions=10
//       --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true

#include "core/config.hpp"
#include "framework/safety_bridge.hpp"
#include "framework/scenario.hpp"
#include "framework/world.hpp"
#include "safety/monitor.hpp"

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace fras::bench {
namespace {

constexpr double kLiftMm = 10.0;
constexpr double kWiggleMm = 0.5;

/// The world, the monitor and the scratch space of one benchmark, set up once.
struct Field {
  Config config;
  framework::Environment environment;
  std::unique_ptr<framework::World> world;
  std::unique_ptr<safety::SafetyMonitor> monitor;
  framework::TruthBuffers buffers;
  Vec3 tip_mm = Vec3::Zero();
  double t_s = 0.0;
  bool up = true;

  Field() {
    config = load_config(FRAS_SOURCE_DIR "/configs/robust.yaml", {"solver.threads=1"});
    environment = framework::make_environment(config, 1);
    world = std::make_unique<framework::World>(config, environment);
    // Bring PSM1's tip to the top of the tissue's centre at the loop's speed, grasp, lift.
    const Vec3 grasp_mm(0.0, 0.0, world->tissue_top_z_mm());
    const double step_mm = config.motion.speed_mm_s * config.motion.tick_s;
    tip_mm = world->arms().tip_mm(Arm::psm1);
    for (int k = 0; k < 10000 && (tip_mm - grasp_mm).norm() > 1e-9; ++k) {
      const Vec3 to = grasp_mm - tip_mm;
      tip_mm += to.norm() > step_mm ? to.normalized() * step_mm : to;
      tick();
    }
    if (world->grasp(Arm::psm1) == 0) throw std::runtime_error("safety_bench: the grasp captured no node");
    for (double z = 0.0; z < kLiftMm; z += step_mm) {
      tip_mm.z() += step_mm;
      tick();
    }
    monitor = std::make_unique<safety::SafetyMonitor>(framework::monitor_setup(config, *world, environment));
  }

  void tick() {
    if (const auto refused = world->tick(Arm::psm1, tip_mm, 0.0))
      throw std::runtime_error(fmt::format("safety_bench: the PSM refused the setpoint: {}", *refused));
    t_s += config.motion.tick_s;
  }

  void wiggle_tick() {
    tip_mm.z() += up ? kWiggleMm : -kWiggleMm;
    up = !up;
    tick();
  }

  /// What Episode::after_tick does after a tick without faults.
  void check() {
    const RobotState robot = world->robot_state();
    safety::TickInputs in = framework::tick_truth(*world, t_s, false, "", buffers);
    in.observed_force_n = world->last_tick().tool_force_n;
    in.observed_tip_mm = robot.tip_mm;
    in.force_sample_t_s = in.kinematics_sample_t_s = t_s;
    benchmark::DoNotOptimize(monitor->check(in));
  }
};

Field& field() {
  static Field f;
  return f;
}

void BM_Tick(benchmark::State& state) {
  Field& f = field();
  for (auto _ : state) f.wiggle_tick();
}

void BM_TickWithMonitor(benchmark::State& state) {
  Field& f = field();
  for (auto _ : state) {
    f.wiggle_tick();
    f.check();
  }
}

void BM_Monitor(benchmark::State& state) {
  Field& f = field();
  for (auto _ : state) f.check();
}

BENCHMARK(BM_Tick)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TickWithMonitor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Monitor)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fras::bench
