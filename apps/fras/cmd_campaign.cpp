// fras campaign: many episodes in parallel (threads, and MPI ranks under mpirun), summarised
// per scenario like §IV-A.

#include "command.hpp"
#include "core/errors.hpp"
#include "experiments/campaign.hpp"
#include "experiments/distributed.hpp"
#include "framework/fras_loop.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace fras::cli {

namespace {

struct CampaignOptions {
  CommonOptions common;
  std::string scenario = "all";
  int episodes = 100;
  std::uint64_t seed0 = 1;
  int jobs = 0;
  std::string out_path;
};

/// A progress bar with ETA on stderr, only when stderr is a terminal.
class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled)
      : label_(std::move(label)), enabled_(enabled), start_(std::chrono::steady_clock::now()) {}
  void operator()(int done, int total) const {
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done > 0 ? elapsed / done * (total - done) : 0.0;
    const int width = 30, filled = total > 0 ? width * done / total : width;
    fmt::print(stderr, "\r{:<11} [{:<{}}] {}/{}  {:.0f} s elapsed, ETA {:.0f} s ", label_,
               std::string(static_cast<std::size_t>(filled), '#'), width, done, total, elapsed, eta);
    if (done == total) fmt::print(stderr, "\n");
  }

 private:
  std::string label_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
};

int run(const CampaignOptions& o) {
  const Config config = o.common.load();
  if (o.episodes < 1)
    throw InputError(fmt::format("--episodes: expected an integer >= 1, got {}", o.episodes));
  if (o.jobs < 0) throw InputError(fmt::format("--jobs: expected an integer >= 0, got {}", o.jobs));
  std::vector<framework::ScenarioKind> scenarios;
  if (o.scenario == "all") {
    scenarios = {framework::ScenarioKind::standard, framework::ScenarioKind::ignore_aps,
                 framework::ScenarioKind::nolimit};
  } else {
    scenarios = {framework::parse_scenario(o.scenario)};
  }
  const experiments::Distributed mpi;
  const bool root = mpi.rank() == 0;
  std::unique_ptr<std::ofstream> out;
  std::filesystem::path out_tmp;
  if (root && !o.out_path.empty()) {
    // Written to a temporary file and renamed at the end: nothing half-written is left behind.
    out_tmp = o.out_path + ".part";
    out = std::make_unique<std::ofstream>(out_tmp);
    if (!*out) throw InputError(fmt::format("--out {}: cannot open for writing", o.out_path));
  }
  const bool tty = root && isatty(fileno(stderr)) != 0;
  if (root) {
    fmt::print("campaign: {} episode(s) per scenario from seed {}, {} thread(s){}\n", o.episodes, o.seed0,
               o.jobs == 0 ? std::string("all") : std::to_string(o.jobs),
               mpi.enabled() ? fmt::format(" on each of {} MPI ranks", mpi.size()) : std::string());
  }
  std::vector<experiments::ScenarioSummary> summaries;
  for (framework::ScenarioKind scenario : scenarios) {
    const auto start = std::chrono::steady_clock::now();
    // This rank's share of the seeds: k ≡ rank (mod size).
    std::vector<std::uint64_t> seeds;
    for (int k = mpi.rank(); k < o.episodes; k += mpi.size())
      seeds.push_back(o.seed0 + static_cast<std::uint64_t>(k));
    Config episode_config = config;
    episode_config.solver.threads = 1;  // parallelism is across episodes
    const auto runner = [&](std::uint64_t seed) {
      framework::EpisodeOptions options;
      options.scenario = scenario;
      options.seed = seed;
      return framework::run_episode(episode_config, options);
    };
    const ProgressBar bar(framework::to_string(scenario), tty && !mpi.enabled());
    std::vector<framework::EpisodeResult> local =
        experiments::run_episodes(seeds, o.jobs, runner, std::cref(bar));
    std::vector<std::string> lines;
    for (const framework::EpisodeResult& r : local) lines.push_back(framework::to_json(r, true));
    const std::vector<std::string> gathered = mpi.gather(lines);
    if (!root) continue;
    std::vector<framework::EpisodeResult> results;
    for (const std::string& line : gathered) results.push_back(framework::episode_from_json(line));
    std::sort(results.begin(), results.end(), [](const auto& a, const auto& b) { return a.seed < b.seed; });
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    summaries.push_back(experiments::summarize(scenario, results, wall_s));
    if (out) {
      for (const framework::EpisodeResult& r : results) *out << framework::to_json(r, true) << '\n';
    }
  }
  if (!root) return kExitOk;
  if (out) {
    out->close();
    std::filesystem::rename(out_tmp, o.out_path);
  }
  fmt::print("{}\n", experiments::summary_header());
  for (const auto& s : summaries) fmt::print("{}\n", experiments::summary_row(s));
  if (o.common.json) {
    std::string json = "{\"scenarios\":[";
    for (std::size_t k = 0; k < summaries.size(); ++k)
      json += (k ? "," : "") + experiments::to_json(summaries[k]);
    json += "]}";
    fmt::print("{}\n", json);
  }
  return kExitOk;
}

}  // namespace

void add_campaign_command(CLI::App& app, Handler& handler) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* command = app.add_subcommand("campaign", "Many episodes in parallel, summarised like §IV-A");
  add_common_options(*command, o->common);
  command->add_option("--scenario", o->scenario, "standard | ignore_aps | nolimit | all")
      ->capture_default_str();
  command->add_option("--episodes", o->episodes, "Episodes per scenario")->capture_default_str();
  command->add_option("--seed0", o->seed0, "Seed of the first episode; episode k uses seed0 + k")
      ->capture_default_str();
  command->add_option("--jobs", o->jobs, "Threads (0 = all cores)")->capture_default_str();
  command->add_option("--out", o->out_path, "Write one JSON line per episode to this file");
  command->callback([&handler, o] { handler = [o] { return run(*o); }; });
}

}  // namespace fras::cli
