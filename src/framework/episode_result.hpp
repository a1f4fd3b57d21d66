#pragma once
/// The result of one tissue-retraction episode, what `fras run` and campaigns report
/// (docs/architecture.md, "Episode JSON"), and its JSON form.

#include "core/context.hpp"
#include "core/plan.hpp"
#include "framework/scenario.hpp"

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fras::framework {

/// How a re-plan recovers: the plan's replan_kind (core/plan.hpp), read from the knowledge base.
using fras::ReplanKind;

struct Replan {
  ReplanKind kind = ReplanKind::other;
  double t_s = 0.0;     ///< episode time of the re-plan
  std::string trigger;  ///< "force limit", "grasp captured nothing", "expected effect ...", ...
};

/// One executed pull the predictive strategy's look-ahead had predicted: what it predicted and
/// what then happened (visibility at the pull's end, or where ε stopped it; the largest measured
/// force during the pull).
struct PredictionCheck {
  double predicted_visibility = 0.0;
  double executed_visibility = 0.0;
  double predicted_force_n = 0.0;
  double executed_force_n = 0.0;
};

struct EpisodeResult {
  std::uint64_t seed = 0;
  ScenarioKind scenario = ScenarioKind::standard;
  bool visible = false;     ///< visibility ≥ δ at the end (campaign success)
  double visibility = 0.0;  ///< |P_v| / |P_close| at the end
  std::vector<Replan> replans;
  double max_tool_force_n = 0.0;     ///< over the episode, the measure the force limit uses
  std::vector<double> plan_ms;       ///< each planning call
  std::vector<double> lookahead_ms;  ///< each look-ahead of the predictive strategy (ranking and simulation)
  std::vector<PredictionCheck> prediction_checks;  ///< the predictive strategy's executed pulls
  int ticks = 0;
  double sim_ms_per_tick = 0.0;  ///< mean FE time per control tick that moved the tissue
  double wall_s = 0.0;
  double episode_s = 0.0;  ///< simulated time
  std::string end_reason;  ///< "ROI exposed", "no admissible grasp: ...", "re-plan limit (5) reached", ...
  /// The safety monitor (src/safety): ticks on which a hazard held before any safe stop (from
  /// the ground truth; nonzero only with safety.react = false), whether it stopped the episode,
  /// the hazard that stopped it ("" = none), the largest true tool force in N.
  std::string faults;  ///< the fault class injected ("" = none; `fras campaign --faults`)
  int safety_violations = 0;
  bool safe_stop = false;
  std::string safety_hazard;
  double max_true_force_n = 0.0;
  double max_strain = 0.0;          ///< largest mesh-edge strain the monitor saw (grasped nodes excluded)
  double safety_ms_per_tick = 0.0;  ///< mean wall time of the safety monitor per tick, ms
  std::map<std::string, int> hazard_ticks;  ///< ticks on which each hazard held (by name)
  /// (tool height above its grasp height in mm, tool force in N) at every pull tick.
  std::vector<std::array<double, 2>> force_curve;

  bool replanned(ReplanKind kind) const;
};

/// The episode as one JSON object (docs/architecture.md, "Episode JSON": seed, scenario, visible, visibility,
/// replans, max_tool_force_N, plan_ms, ticks, sim_ms_per_tick, wall_s, end_reason; plus force_curve when
/// `with_curve`).
std::string to_json(const EpisodeResult& result, bool with_curve);
/// Parses what to_json wrote (used to gather results across MPI ranks and to re-read --out files).
/// @throws InputError for malformed text.
EpisodeResult episode_from_json(const std::string& text);

}  // namespace fras::framework
