#include "experiments/campaign.hpp"

#include "core/errors.hpp"
#include "experiments/distributed.hpp"
#include "experiments/statistics.hpp"
#include "framework/fras_loop.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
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
                            {"wall_s", s.wall_s}};
  return j.dump();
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
}

std::vector<ScenarioRun> run_campaign(const Config& config, const CampaignSpec& spec, const Distributed* mpi,
                                      const std::function<Progress(framework::ScenarioKind)>& progress) {
  check_campaign_spec(spec);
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
      return framework::run_episode(episode_config, options);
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
  json += "]}";
  return json;
}

std::string summary_header() {
  return fmt::format("{:<11} {:>8} {:>8} {:>16} {:>8} {:>8} {:>16} {:>8} {:>8}", "scenario", "episodes",
                     "success", "visibility", "lateral", "regrasp", "max force [N]", "peak [N]", "wall [s]");
}

std::string summary_row(const ScenarioSummary& s) {
  return fmt::format(
      "{:<11} {:>8} {:>7.1f}% {:>7.2f}% ± {:>5.2f}% {:>8} {:>8} {:>8.3f} ± {:>5.3f} {:>8.3f} {:>8.1f}",
      framework::to_string(s.scenario), s.episodes, 100 * s.success_rate, 100 * s.visibility_mean,
      100 * s.visibility_std, s.replans_lateral, s.replans_regrasp, s.max_force_mean_n, s.max_force_std_n,
      s.max_force_peak_n, s.wall_s);
}

}  // namespace fras::experiments
