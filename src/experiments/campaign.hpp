#pragma once
/// Campaigns of episodes (§IV-A): many seeds run in parallel, summarised per scenario.
/// Each episode depends only on its config and seed, so results are identical whatever the
/// number of threads or MPI ranks.

#include "core/config.hpp"
#include "framework/episode_result.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace fras::experiments {

/// The §IV-A figures of one scenario.
struct ScenarioSummary {
  framework::ScenarioKind scenario = framework::ScenarioKind::standard;
  int episodes = 0;
  double success_rate = 0.0;  ///< share of episodes with visibility ≥ δ
  double visibility_mean = 0.0, visibility_std = 0.0;
  int replans_lateral = 0;  ///< episodes that re-planned a lateral move (Scenario B)
  int replans_regrasp = 0;  ///< episodes that re-grasped (Scenario C)
  double max_force_mean_n = 0.0, max_force_std_n = 0.0, max_force_peak_n = 0.0;
  double plan_ms_mean = 0.0;
  double sim_ms_per_tick_mean = 0.0;
  double wall_s = 0.0;                 ///< wall time of the whole scenario
  int safe_stops = 0;                  ///< episodes the safety monitor stopped
  int safety_violations = 0;           ///< Σ over episodes of hazard ticks before a safe stop
  double max_true_force_peak_n = 0.0;  ///< largest true tool force of any episode
};

/// A fault campaign's figures per fault class (EpisodeResult::faults).
struct FaultClassSummary {
  std::string faults;
  int episodes = 0;
  double success_rate = 0.0;
  int safe_stops = 0;
  int safety_violations = 0;
  double max_true_force_peak_n = 0.0;
  int replans = 0;  ///< episodes that re-planned at least once (recovered or tried to)
  /// Safe stops by hazard, "hazard×count" joined by spaces.
  std::string hazards;
};

using EpisodeRunner = std::function<framework::EpisodeResult(std::uint64_t seed)>;
/// Called after each finished episode with (finished, total).
using Progress = std::function<void(int, int)>;

/// Runs `runner` for every seed on `jobs` threads (0 = all cores); results in seed order.
/// An episode that throws stops the campaign with that error after the running ones finish.
std::vector<framework::EpisodeResult> run_episodes(const std::vector<std::uint64_t>& seeds, int jobs,
                                                   const EpisodeRunner& runner,
                                                   const Progress& progress = {});

/// Mean, sample std (n − 1) and counts over the episodes; `wall_s` as measured by the caller.
ScenarioSummary summarize(framework::ScenarioKind scenario,
                          const std::vector<framework::EpisodeResult>& results, double wall_s);

std::string to_json(const ScenarioSummary& summary);

class Distributed;

/// What `fras campaign` (and Python's fras.campaign) runs: for each scenario, episodes with the
/// seeds seed0, seed0 + 1, …, seed0 + episodes − 1 on `jobs` threads (0 = all cores).
struct CampaignSpec {
  std::vector<framework::ScenarioKind> scenarios;
  int episodes = 100;
  std::uint64_t seed0 = 1;
  int jobs = 0;
  /// Fault injection: "" = none, a class of safety/fault_classes.hpp, "all" (each
  /// seed gets the class seed mod the number of classes), or a YAML file whose faults: section is used.
  std::string faults;
};

/// "all" → standard, ignore_aps, nolimit; otherwise the one scenario named.
/// @throws InputError for an unknown name.
std::vector<framework::ScenarioKind> parse_scenarios(const std::string& name);

/// One scenario of a campaign: its summary and its episodes in seed order.
struct ScenarioRun {
  ScenarioSummary summary;
  std::vector<framework::EpisodeResult> results;
};

/// @throws InputError when episodes < 1, jobs < 0, the seeds would pass 2⁶⁴ − 1, or faults names
/// no class or file (named as the CLI's --episodes / --jobs / --seed0 / --faults).
void check_campaign_spec(const CampaignSpec& spec);

/// Runs the campaign: every episode with `config` (solver.threads = 1: the parallelism is across
/// episodes). With `mpi`, this rank runs the seeds k ≡ rank (mod size) and rank 0 gathers all
/// episodes; other ranks get an empty vector. `progress(scenario)` may give a per-scenario
/// progress callback. Each summary's wall_s is that scenario's wall time.
/// @throws InputError as check_campaign_spec, or from an episode (bad config, mesh).
std::vector<ScenarioRun> run_campaign(const Config& config, const CampaignSpec& spec,
                                      const Distributed* mpi = nullptr,
                                      const std::function<Progress(framework::ScenarioKind)>& progress = {});

/// One row per fault class present in `results`, in order of first appearance.
std::vector<FaultClassSummary> summarize_faults(const std::vector<framework::EpisodeResult>& results);
std::string to_json(const FaultClassSummary& summary);
std::string fault_summary_header();
std::string fault_summary_row(const FaultClassSummary& summary);

/// The JSON object `fras campaign --json` prints: {"scenarios": [to_json(summary), ...]}, and
/// "fault_classes": [{scenario, to_json(row)...}] when the episodes carry faults.
std::string campaign_json(const std::vector<ScenarioRun>& runs);
/// A fixed-width table row, and its header, for the terminal.
std::string summary_header();
std::string summary_row(const ScenarioSummary& summary);

}  // namespace fras::experiments
