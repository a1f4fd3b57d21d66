#include "experiments/campaign.hpp"

#include "core/errors.hpp"
#include "experiments/distributed.hpp"
#include "experiments/statistics.hpp"
#include "framework/episode.hpp"
#include "safety/fault_classes.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>

namespace fras::experiments {

std::vector<framework::EpisodeResult> run_episodes(const std::vector<std::uint64_t>& seeds, int jobs,
                                                   const EpisodeRunner& runner, const Progress& progress) {
  const int total = static_cast<int>(seeds.size());
  if (jobs <= 0) jobs = tbb::info::default_concurrency();
  jobs = std::min(jobs, std::max(total, 1));
  std::vector<framework::EpisodeResult> results(seeds.size());
  int finished = 0;
  std::mutex progress_mutex;
  // One episode per task, taken by the arena's `jobs` threads as they free up; the result slot of a
  // seed never depends on which thread ran it. When an episode throws, TBB starts no further
  // episode and rethrows its exception here once the running ones have finished. Each episode is
  // isolated, so that a thread waiting inside one never takes up another episode meanwhile.
  tbb::task_arena arena(jobs);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, total, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int k = range.begin(); k < range.end(); ++k) {
            tbb::this_task_arena::isolate(
                [&] { results[static_cast<std::size_t>(k)] = runner(seeds[static_cast<std::size_t>(k)]); });
            const std::lock_guard lock(progress_mutex);
            ++finished;
            if (progress) progress(finished, total);
          }
        },
        tbb::simple_partitioner());
  });
  return results;
}

ScenarioSummary summarize(framework::ScenarioKind scenario,
                          const std::vector<framework::EpisodeResult>& results, double wall_s) {
  ScenarioSummary s;
  s.scenario = scenario;
  s.episodes = static_cast<int>(results.size());
  s.wall_s = wall_s;
  std::vector<double> visibility, force, plan_ms, sim_ms;
  int successes = 0;
  for (const framework::EpisodeResult& r : results) {
    successes += r.visible;
    visibility.push_back(r.visibility);
    force.push_back(r.max_tool_force_n);
    s.max_force_peak_n = std::max(s.max_force_peak_n, r.max_tool_force_n);
    s.replans_lateral += r.replanned(framework::ReplanKind::lateral);
    s.replans_regrasp += r.replanned(framework::ReplanKind::regrasp);
    plan_ms.insert(plan_ms.end(), r.plan_ms.begin(), r.plan_ms.end());
    sim_ms.push_back(r.sim_ms_per_tick);
    s.safe_stops += r.safe_stop;
    s.safety_violations += r.safety_violations;
    s.max_true_force_peak_n = std::max(s.max_true_force_peak_n, r.max_true_force_n);
  }
  if (!results.empty()) s.success_rate = static_cast<double>(successes) / static_cast<double>(results.size());
  const MeanStd v = mean_std(visibility), f = mean_std(force);
  s.visibility_mean = v.mean, s.visibility_std = v.stddev;
  s.max_force_mean_n = f.mean, s.max_force_std_n = f.stddev;
  s.plan_ms_mean = mean_std(plan_ms).mean;
  s.sim_ms_per_tick_mean = mean_std(sim_ms).mean;
  return s;
}

std::string to_json(const ScenarioSummary& s) {
  const nlohmann::json j = {{"scenario", framework::to_string(s.scenario)},
                            {"episodes", s.episodes},
                            {"success_rate", s.success_rate},
                            {"visibility_mean", s.visibility_mean},
                            {"visibility_std", s.visibility_std},
                            {"replans_lateral", s.replans_lateral},
                            {"replans_regrasp", s.replans_regrasp},
                            {"max_force_mean_N", s.max_force_mean_n},
                            {"max_force_std_N", s.max_force_std_n},
                            {"max_force_peak_N", s.max_force_peak_n},
                            {"plan_ms_mean", s.plan_ms_mean},
                            {"sim_ms_per_tick_mean", s.sim_ms_per_tick_mean},
                            {"wall_s", s.wall_s},
                            {"safe_stops", s.safe_stops},
                            {"safety_violations", s.safety_violations},
                            {"max_true_force_peak_N", s.max_true_force_peak_n}};
  return j.dump();
}

std::vector<FaultClassSummary> summarize_faults(const std::vector<framework::EpisodeResult>& results) {
  std::vector<FaultClassSummary> rows;
  std::vector<std::map<std::string, int>> hazards;
  for (const framework::EpisodeResult& r : results) {
    auto it =
        std::find_if(rows.begin(), rows.end(), [&r](const auto& row) { return row.faults == r.faults; });
    if (it == rows.end()) {
      rows.push_back({});
      rows.back().faults = r.faults;
      hazards.emplace_back();
      it = rows.end() - 1;
    }
    FaultClassSummary& row = *it;
    ++row.episodes;
    row.success_rate += r.visible;
    row.safe_stops += r.safe_stop;
    row.safety_violations += r.safety_violations;
    row.max_true_force_peak_n = std::max(row.max_true_force_peak_n, r.max_true_force_n);
    row.replans += !r.replans.empty();
    if (r.safe_stop) ++hazards[static_cast<std::size_t>(it - rows.begin())][r.safety_hazard];
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    rows[k].success_rate /= rows[k].episodes;
    for (const auto& [hazard, count] : hazards[k])
      rows[k].hazards += fmt::format("{}{}×{}", rows[k].hazards.empty() ? "" : " ", hazard, count);
  }
  return rows;
}

std::string to_json(const FaultClassSummary& s) {
  const nlohmann::json j = {{"faults", s.faults},
                            {"episodes", s.episodes},
                            {"success_rate", s.success_rate},
                            {"safe_stops", s.safe_stops},
                            {"safety_violations", s.safety_violations},
                            {"max_true_force_peak_N", s.max_true_force_peak_n},
                            {"replanned", s.replans},
                            {"safe_stop_hazards", s.hazards}};
  return j.dump();
}

std::string fault_summary_header() {
  return fmt::format("{:<19} {:>8} {:>8} {:>10} {:>10} {:>14} {:>10}  {}", "faults", "episodes", "success",
                     "safe stops", "violations", "worst force [N]", "replanned", "safe stops by hazard");
}

std::string fault_summary_row(const FaultClassSummary& s) {
  return fmt::format("{:<19} {:>8} {:>7.1f}% {:>10} {:>10} {:>14.3f} {:>10}  {}",
                     s.faults.empty() ? "none" : s.faults, s.episodes, 100 * s.success_rate, s.safe_stops,
                     s.safety_violations, s.max_true_force_peak_n, s.replans, s.hazards);
}

std::vector<framework::ScenarioKind> parse_scenarios(const std::string& name) {
  if (name == "all") {
    return {framework::ScenarioKind::standard, framework::ScenarioKind::ignore_aps,
            framework::ScenarioKind::nolimit};
  }
  return {framework::parse_scenario(name)};
}

void check_campaign_spec(const CampaignSpec& spec) {
  if (spec.episodes < 1)
    throw InputError(fmt::format("--episodes: expected an integer >= 1, got {}", spec.episodes));
  if (spec.jobs < 0) throw InputError(fmt::format("--jobs: expected an integer >= 0, got {}", spec.jobs));
  if (spec.seed0 > UINT64_MAX - static_cast<std::uint64_t>(spec.episodes - 1)) {
    throw InputError(fmt::format("--seed0 {}: expected at most {} so that the {} seeds do not wrap",
                                 spec.seed0, UINT64_MAX - static_cast<std::uint64_t>(spec.episodes - 1),
                                 spec.episodes));
  }
}

namespace {

/// What --faults injects into the episode of a seed: the class name and its settings.
struct FaultChoice {
  std::string name;
  FaultConfig faults;
};

/// Resolves the faults of a campaign once: a class name, "all" (the class of each seed), or a
/// YAML file whose faults: section is used (named after the file).
std::function<FaultChoice(std::uint64_t)> fault_chooser(const std::string& option) {
  if (option.empty()) return [](std::uint64_t) { return FaultChoice{}; };
  if (option == "all") {
    return [](std::uint64_t seed) {
      const safety::FaultClass& c = safety::fault_class_for_seed(seed);
      return FaultChoice{c.name, c.faults};
    };
  }
  if (std::filesystem::exists(option) || option.find('/') != std::string::npos ||
      option.find(".yaml") != std::string::npos || option.find(".yml") != std::string::npos) {
    const FaultChoice choice{std::filesystem::path(option).stem().string(), load_config(option).faults};
    return [choice](std::uint64_t) { return choice; };
  }
  const safety::FaultClass& c = safety::fault_class(option);
  const FaultChoice choice{c.name, c.faults};
  return [choice](std::uint64_t) { return choice; };
}

}  // namespace

std::vector<ScenarioRun> run_campaign(const Config& config, const CampaignSpec& spec, const Distributed* mpi,
                                      const std::function<Progress(framework::ScenarioKind)>& progress) {
  check_campaign_spec(spec);
  const auto choose_faults = fault_chooser(spec.faults);
  const int rank = mpi ? mpi->rank() : 0;
  const int size = mpi ? mpi->size() : 1;
  Config episode_config = config;
  episode_config.solver.threads = 1;  // parallelism is across episodes
  std::vector<ScenarioRun> runs;
  for (framework::ScenarioKind scenario : spec.scenarios) {
    const auto start = std::chrono::steady_clock::now();
    // This rank's share of the seeds: k ≡ rank (mod size).
    std::vector<std::uint64_t> seeds;
    for (int k = rank; k < spec.episodes; k += size)
      seeds.push_back(spec.seed0 + static_cast<std::uint64_t>(k));
    const auto runner = [&](std::uint64_t seed) {
      framework::EpisodeOptions options;
      options.scenario = scenario;
      options.seed = seed;
      const FaultChoice faults = choose_faults(seed);
      Config faulted = episode_config;
      if (!faults.name.empty()) faulted.faults = faults.faults;
      framework::EpisodeResult result = framework::run_episode(faulted, options);
      result.faults = faults.name;
      return result;
    };
    std::vector<framework::EpisodeResult> results =
        run_episodes(seeds, spec.jobs, runner, progress ? progress(scenario) : Progress{});
    if (mpi) {
      std::vector<std::string> lines;
      lines.reserve(results.size());
      for (const framework::EpisodeResult& r : results) lines.push_back(framework::to_json(r, true));
      const std::vector<std::string> gathered = mpi->gather(lines);
      if (rank != 0) continue;
      results.clear();
      results.reserve(gathered.size());
      for (const std::string& line : gathered) results.push_back(framework::episode_from_json(line));
      std::sort(results.begin(), results.end(), [](const auto& a, const auto& b) { return a.seed < b.seed; });
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ScenarioSummary summary = summarize(scenario, results, wall_s);
    runs.push_back({summary, std::move(results)});
  }
  return runs;
}

std::string campaign_json(const std::vector<ScenarioRun>& runs) {
  std::string json = "{\"scenarios\":[";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (k > 0) json += ',';
    json += to_json(runs[k].summary);
  }
  json += "]";
  std::string classes;
  for (const ScenarioRun& run : runs) {
    if (run.results.empty() || run.results.front().faults.empty()) continue;
    for (const FaultClassSummary& row : summarize_faults(run.results)) {
      nlohmann::json item = nlohmann::json::parse(to_json(row));
      item["scenario"] = framework::to_string(run.summary.scenario);
      if (!classes.empty()) classes += ',';
      classes += item.dump();
    }
  }
  if (!classes.empty()) json += ",\"fault_classes\":[" + classes + "]";
  return json + "}";
}

std::string summary_header() {
  return fmt::format("{:<11} {:>8} {:>8} {:>16} {:>8} {:>8} {:>16} {:>8} {:>8} {:>6} {:>6}", "scenario",
                     "episodes", "success", "visibility", "lateral", "regrasp", "max force [N]", "peak [N]",
                     "wall [s]", "stops", "viol.");
}

std::string summary_row(const ScenarioSummary& s) {
  return fmt::format(
      "{:<11} {:>8} {:>7.1f}% {:>7.2f}% ± {:>5.2f}% {:>8} {:>8} {:>8.3f} ± {:>5.3f} {:>8.3f} {:>8.1f} {:>6} "
      "{:>6}",
      framework::to_string(s.scenario), s.episodes, 100 * s.success_rate, 100 * s.visibility_mean,
      100 * s.visibility_std, s.replans_lateral, s.replans_regrasp, s.max_force_mean_n, s.max_force_std_n,
      s.max_force_peak_n, s.wall_s, s.safe_stops, s.safety_violations);
}

}  // namespace fras::experiments
