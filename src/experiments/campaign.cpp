#include "experiments/campaign.hpp"

#include "core/errors.hpp"
#include "experiments/distributed.hpp"
#include "framework/fras_loop.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

namespace fras::experiments {

std::vector<framework::EpisodeResult> run_episodes(const std::vector<std::uint64_t>& seeds, int jobs,
                                                   const EpisodeRunner& runner, const Progress& progress) {
  const int total = static_cast<int>(seeds.size());
  if (jobs <= 0) jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = std::min(jobs, std::max(total, 1));
  std::vector<framework::EpisodeResult> results(seeds.size());
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  int finished = 0;
  std::mutex mutex;
  std::exception_ptr error;
  // Work stealing by index: the result slot of a seed never depends on which thread ran it.
  auto worker = [&] {
    for (int k = next++; k < total && !failed; k = next++) {
      try {
        results[static_cast<std::size_t>(k)] = runner(seeds[static_cast<std::size_t>(k)]);
      } catch (...) {
        const std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
      const std::lock_guard lock(mutex);
      ++finished;
      if (progress) progress(finished, total);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < jobs; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return results;
}

namespace {

void mean_std(const std::vector<double>& values, double& mean, double& stddev) {
  mean = stddev = 0.0;
  if (values.empty()) return;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  if (values.size() < 2) return;
  double sum = 0.0;
  for (double v : values) sum += (v - mean) * (v - mean);
  stddev = std::sqrt(sum / static_cast<double>(values.size() - 1));
}

}  // namespace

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
  mean_std(visibility, s.visibility_mean, s.visibility_std);
  mean_std(force, s.max_force_mean_n, s.max_force_std_n);
  double unused = 0.0;
  mean_std(plan_ms, s.plan_ms_mean, unused);
  mean_std(sim_ms, s.sim_ms_per_tick_mean, unused);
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
      for (const framework::EpisodeResult& r : results) lines.push_back(framework::to_json(r, true));
      const std::vector<std::string> gathered = mpi->gather(lines);
      if (rank != 0) continue;
      results.clear();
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
