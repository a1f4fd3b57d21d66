// fras campaign: many episodes in parallel (threads, and MPI ranks under mpirun), summarised
// per scenario like §IV-A.

#include "command.hpp"
#include "common_options.hpp"
#include "core/errors.hpp"
#include "experiments/campaign.hpp"
#include "experiments/distributed.hpp"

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
  std::string faults;  ///< --faults NAME|FILE|all; "" = none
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
  experiments::CampaignSpec spec;
  spec.scenarios = experiments::parse_scenarios(o.scenario);
  spec.episodes = o.episodes;
  spec.seed0 = o.seed0;
  spec.jobs = o.jobs;
  spec.faults = o.faults;
  experiments::check_campaign_spec(spec);  // before --out is opened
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
  const auto progress = [&](framework::ScenarioKind scenario) -> experiments::Progress {
    return ProgressBar(framework::to_string(scenario), tty && !mpi.enabled());
  };
  const std::vector<experiments::ScenarioRun> runs = experiments::run_campaign(config, spec, &mpi, progress);
  if (!root) return kExitOk;
  if (out) {
    for (const experiments::ScenarioRun& run : runs) {
      for (const framework::EpisodeResult& r : run.results) *out << framework::to_json(r, true) << '\n';
    }
    out->close();
    std::filesystem::rename(out_tmp, o.out_path);
  }
  fmt::print("{}\n", experiments::summary_header());
  for (const experiments::ScenarioRun& run : runs) fmt::print("{}\n", experiments::summary_row(run.summary));
  if (!o.faults.empty()) {
    for (const experiments::ScenarioRun& run : runs) {
      fmt::print("\nfaults in {}:\n{}\n", framework::to_string(run.summary.scenario),
                 experiments::fault_summary_header());
      for (const auto& row : experiments::summarize_faults(run.results))
        fmt::print("{}\n", experiments::fault_summary_row(row));
    }
  }
  if (o.common.json) fmt::print("{}\n", experiments::campaign_json(runs));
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
      ->check(seed_check())
      ->capture_default_str();
  command->add_option("--jobs", o->jobs, "Threads (0 = all cores)")->capture_default_str();
  command->add_option("--out", o->out_path, "Write one JSON line per episode to this file");
  command->add_option(
      "--faults", o->faults,
      "Inject faults: a class (force_noise, force_bias, force_dropout, force_latency, "
      "force_invalid, kinematics_noise, kinematics_latency, grasp_slip, deadline_miss, fe_nonconvergence, "
      "arm_fault), all (each seed gets the class seed mod the number of classes, 11), or a YAML file with a "
      "faults: "
      "section");
  command->callback([&handler, o] { handler = [o] { return run(*o); }; });
}

}  // namespace fras::cli
