#include "safety/fault_injector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fras::safety {
namespace {

/// SplitMix64 (Steele, Lea, Flood 2014): independent streams from one seed, one per fault kind.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

bool any_fault(const FaultConfig& f) {
  return f.force_noise_n > 0 || f.force_bias_n != 0 || f.force_dropout > 0 || f.force_latency_ticks > 0 ||
         f.force_invalid > 0 || f.kinematics_noise_mm > 0 || f.kinematics_latency_ticks > 0 ||
         f.grasp_slip_n > 0 || f.deadline_miss > 0 || f.fe_nonconvergence > 0 || f.arm_fault > 0;
}

}  // namespace

double standard_normal(Rng& rng) {
  // u1 in (0, 1] so that the logarithm is finite.
  const double u1 = 1.0 - rng.uniform(0.0, 1.0);
  const double u2 = rng.uniform(0.0, 1.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

FaultInjector::FaultInjector(const FaultConfig& faults, std::uint64_t seed)
    : faults_(faults),
      active_(any_fault(faults)),
      force_rng_(stream_seed(seed, 0)),
      kinematics_rng_(stream_seed(seed, 1)),
      fe_rng_(stream_seed(seed, 2)),
      arm_rng_(stream_seed(seed, 3)),
      deadline_rng_(stream_seed(seed, 4)),
      invalid_rng_(stream_seed(seed, 5)) {}

void FaultInjector::sample(double t_s, const std::array<double, 2>& tool_force_n, double max_node_force_n,
                           const std::array<Vec3, 2>& tip_mm) {
  // Force: the true sample enters the latency line; the reading is the oldest sample in it, with
  // noise and bias, unless this tick's sample is dropped (the reading then keeps its old value
  // and time, and grows stale).
  force_history_.push_back({tool_force_n, max_node_force_n, t_s});
  while (static_cast<int>(force_history_.size()) > faults_.force_latency_ticks + 1)
    force_history_.pop_front();
  const bool dropped =
      faults_.force_dropout > 0 && sampled_ && force_rng_.uniform(0.0, 1.0) < faults_.force_dropout;
  if (!dropped) {
    ForceReading r = force_history_.front();
    if (faults_.force_noise_n > 0 || faults_.force_bias_n != 0) {
      for (double& f : r.tool_force_n) {
        const double noise =
            faults_.force_noise_n > 0 ? faults_.force_noise_n * standard_normal(force_rng_) : 0.0;
        f = std::max(0.0, f + faults_.force_bias_n + noise);  // a magnitude
      }
      const double noise =
          faults_.force_noise_n > 0 ? faults_.force_noise_n * standard_normal(force_rng_) : 0.0;
      r.max_node_force_n = std::max(0.0, r.max_node_force_n + faults_.force_bias_n + noise);
    }
    // An invalid sample: NaN in every channel, as the loop receives it (the safety monitor's
    // non_finite check must stop on it before anything acts on the reading).
    if (faults_.force_invalid > 0 && invalid_rng_.uniform(0.0, 1.0) < faults_.force_invalid) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      r.tool_force_n = {nan, nan};
      r.max_node_force_n = nan;
    }
    force_ = r;
  }
  // Kinematics: the same latency line, noise on each coordinate.
  kinematics_history_.push_back({tip_mm, t_s});
  while (static_cast<int>(kinematics_history_.size()) > faults_.kinematics_latency_ticks + 1)
    kinematics_history_.pop_front();
  KinematicsReading k = kinematics_history_.front();
  if (faults_.kinematics_noise_mm > 0) {
    for (Vec3& p : k.tip_mm) {
      for (int i = 0; i < 3; ++i) p(i) += faults_.kinematics_noise_mm * standard_normal(kinematics_rng_);
    }
  }
  kinematics_ = k;
  sampled_ = true;
}

bool FaultInjector::fe_fails() {
  return faults_.fe_nonconvergence > 0 && fe_rng_.uniform(0.0, 1.0) < faults_.fe_nonconvergence;
}

std::optional<Arm> FaultInjector::arm_faults() {
  if (!(faults_.arm_fault > 0) || !(arm_rng_.uniform(0.0, 1.0) < faults_.arm_fault)) return std::nullopt;
  return arm_rng_.below(2) == 0 ? Arm::psm1 : Arm::psm2;
}

bool FaultInjector::deadline_missed() {
  return faults_.deadline_miss > 0 && deadline_rng_.uniform(0.0, 1.0) < faults_.deadline_miss;
}

}  // namespace fras::safety
