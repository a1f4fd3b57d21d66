#pragma once
/// Fault injection between the world and the loop: the force and kinematics readings
/// the loop works from are the true values with noise, bias, dropouts and latency; the injector
/// also decides, tick by tick, whether the FE solve fails, a PSM goes to FAULT or the grasp slips,
/// and, per reasoner call, whether the call misses its deadline. Every fault kind draws from its
/// own generator seeded by the episode seed, so a faulted episode is a function of its seed and
/// switching one fault on does not change the draws of another.

#include "core/config.hpp"
#include "core/rng.hpp"
#include "core/types.hpp"

#include <array>
#include <cstdint>
#include <deque>
#include <optional>

namespace fras::safety {

/// A reading as the loop sees it and when it was taken.
struct ForceReading {
  std::array<double, 2> tool_force_n{0.0, 0.0};  ///< per arm, N
  double max_node_force_n = 0.0;                 ///< N
  double sample_t_s = 0.0;
};
struct KinematicsReading {
  std::array<Vec3, 2> tip_mm{Vec3::Zero(), Vec3::Zero()};  ///< tissue frame, mm
  double sample_t_s = 0.0;
};

/// Standard normal draw by Box–Muller from Rng::uniform (portable, unlike std::normal_distribution).
double standard_normal(Rng& rng);

class FaultInjector {
 public:
  /// @param seed the episode's seed.
  FaultInjector(const FaultConfig& faults, std::uint64_t seed);

  /// True when any fault is switched on.
  bool active() const { return active_; }
  const FaultConfig& config() const { return faults_; }

  /// The true readings of the tick ending at t_s; computes the loop's readings of this tick.
  void sample(double t_s, const std::array<double, 2>& tool_force_n, double max_node_force_n,
              const std::array<Vec3, 2>& tip_mm);
  /// The loop's readings (the true ones until the first sample()).
  const ForceReading& force() const { return force_; }
  const KinematicsReading& kinematics() const { return kinematics_; }
  bool sampled() const { return sampled_; }

  /// Per tick, before the world steps: does the FE solve of this tick fail?
  bool fe_fails();
  /// Per tick: the arm that goes to FAULT on this tick, if any.
  std::optional<Arm> arm_faults();
  /// Per reasoner call: does this call miss its deadline?
  bool deadline_missed();
  /// Whether the grasp slips at this true tool force (faults.grasp_slip_n; 0 = never).
  bool slips(double true_tool_force_n) const {
    return faults_.grasp_slip_n > 0.0 && true_tool_force_n > faults_.grasp_slip_n;
  }

 private:
  FaultConfig faults_;
  bool active_ = false;
  Rng force_rng_, kinematics_rng_, fe_rng_, arm_rng_, deadline_rng_, invalid_rng_;
  std::deque<ForceReading> force_history_;  ///< the last force_latency_ticks + 1 true samples
  std::deque<KinematicsReading> kinematics_history_;
  ForceReading force_;
  KinematicsReading kinematics_;
  bool sampled_ = false;
};

}  // namespace fras::safety
