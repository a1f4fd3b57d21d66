// fras run: one tissue-retraction episode with its interpretable trace (DESIGN.md contract).

#include "command.hpp"
#include "core/errors.hpp"
#include "framework/fras_loop.hpp"
#include "framework/trace.hpp"

#include <fmt/format.h>

#include <memory>

namespace fras::cli {

namespace {

struct RunOptions {
  CommonOptions common;
  std::string scenario = "standard";
  std::uint64_t seed = 1;
  bool seed_given = false;
  std::string record_path;
  std::string vtk_dir;
  bool quiet = false;
};

int run(const RunOptions& o) {
  Config config = o.common.load();
  const framework::ScenarioKind scenario = framework::parse_scenario(o.scenario);
  const std::uint64_t seed = o.seed_given ? o.seed : config.seed;
  framework::TextTrace trace(stdout, o.quiet);
  std::unique_ptr<framework::JsonlRecorder> recorder;
  framework::ObserverList observers;
  observers.add(&trace);
  if (!o.record_path.empty()) {
    recorder = std::make_unique<framework::JsonlRecorder>(o.record_path);
    observers.add(recorder.get());
  }
  framework::EpisodeOptions options;
  options.scenario = scenario;
  options.seed = seed;
  options.vtk_dir = o.vtk_dir;
  options.observer = &observers;
  const framework::EpisodeResult result = framework::run_episode(config, options);
  if (recorder) recorder->commit();
  if (o.common.json) fmt::print("{}\n", framework::to_json(result, false));
  return result.visible ? kExitOk : kExitNoSuccess;
}

}  // namespace

void add_run_command(CLI::App& app, Handler& handler) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* command = app.add_subcommand("run", "One tissue-retraction episode with its interpretable trace");
  add_common_options(*command, o->common);
  command->add_option("--scenario", o->scenario, "standard | ignore_aps | nolimit")->capture_default_str();
  command->add_option("--seed", o->seed, "Seed of the random environment (default: the config's seed)")
      ->check(seed_check())
      ->each([o](const std::string&) { o->seed_given = true; });
  command->add_option("--record", o->record_path, "Write every tick as JSON lines to this file");
  command->add_option("--vtk", o->vtk_dir, "Write the tissue as a VTU/PVD time series into this folder");
  command->add_flag("--quiet", o->quiet, "Only planning calls and action boundaries, no per-tick lines");
  command->callback([&handler, o] { handler = [o] { return run(*o); }; });
}

}  // namespace fras::cli
