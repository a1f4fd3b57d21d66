// fras run: one tissue-retraction episode with its interpretable trace (docs/architecture.md, "Command
// line").

#include "command.hpp"
#include "common_options.hpp"
#include "console/console.hpp"
#include "console/server.hpp"
#include "core/errors.hpp"
#include "framework/episode.hpp"
#include "framework/trace.hpp"
#include "reasoner/reasoner.hpp"
#include "signals.hpp"
#ifdef FRAS_HAVE_ROS
#include "ros/ros_arm_pair.hpp"
#include "ros/ros_link.hpp"
#endif

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <system_error>

namespace fras::cli {

namespace {

struct RunOptions {
  CommonOptions common;
  std::string scenario = "standard";
  std::uint64_t seed = 1;
  bool seed_given = false;
  std::string record_path;
  std::string vtk_dir;
  std::string export_context_dir;  ///< --export-context DIR, "" = none
  bool quiet = false;
  std::string monitor_address;  ///< --monitor [HOST:]PORT, "" = no console
  bool start_paused = false;
  bool approve = false;
  double pace = 1.0;
  bool pace_given = false;
  std::string robot;  ///< --robot simulated | ros ("" = robot.backend of the config)
};

/// The arms of robot.backend: null for the simulated PSMs, a factory of the ROS link for ros.
std::function<std::unique_ptr<robot::ArmPair>(const Config&)> arm_factory(const Config& config) {
  if (config.robot.backend == RobotBackend::simulated) return {};
#ifdef FRAS_HAVE_ROS
  return [](const Config& c) { return ros::connect_arms(c); };
#else
  throw InputError(
      "robot.backend ros: this fras was built without ROS 1 (scripts/setup.sh installs it; rebuild)");
#endif
}

/// Ends this process's ROS node, if it has one, after the episode (and its arms) are gone.
struct RosNodeGuard {
  RosNodeGuard() = default;
  RosNodeGuard(const RosNodeGuard&) = delete;
  RosNodeGuard& operator=(const RosNodeGuard&) = delete;
  ~RosNodeGuard() {
#ifdef FRAS_HAVE_ROS
    ros::shutdown_node();
#endif
  }
};

/// --export-context DIR: each planning call's context as DIR/context_NNN.lp (NNN from 001), the
/// facts `fras plan --context` and `clingo asp/*.lp` plan for as the loop did.
class ContextExporter final : public framework::EpisodeObserver {
 public:
  explicit ContextExporter(std::filesystem::path dir) : dir_(std::move(dir)) {
    std::error_code error;
    std::filesystem::create_directories(dir_, error);
    if (error || !std::filesystem::is_directory(dir_))
      throw InputError(fmt::format("--export-context {}: cannot create the folder", dir_.string()));
  }
  void on_start(const Config& config, framework::ScenarioKind, const framework::Environment&, int,
                int) override {
    reasoner_ = config.reasoner;
  }
  void on_plan(double, const std::string&, const Context& context, const std::string&, const Plan&) override {
    reasoner::write_context_file(dir_ / fmt::format("context_{:03}.lp", ++count_), context, reasoner_);
  }

 private:
  std::filesystem::path dir_;
  ReasonerConfig reasoner_;
  int count_ = 0;
};

int run(const RunOptions& o) {
  CommonOptions common = o.common;
  if (!o.robot.empty()) common.overrides.push_back("robot.backend=" + o.robot);
  Config config = common.load();
  const framework::ScenarioKind scenario = framework::parse_scenario(o.scenario);
  const std::uint64_t seed = o.seed_given ? o.seed : config.seed;
  if (o.monitor_address.empty()) {
    // The console's options mean nothing without it: say so rather than run unsupervised.
    for (const auto& [given, name] : {std::pair{o.start_paused, "--start-paused"},
                                      std::pair{o.approve, "--approve"}, std::pair{o.pace_given, "--pace"}})
      if (given) throw InputError(fmt::format("{} needs --monitor [HOST:]PORT", name));
  }
  std::unique_ptr<console::Console> console;
  console::ListenAddress address;
  console::WebFiles web_files;
  if (!o.monitor_address.empty()) {
    address = console::parse_listen_address(o.monitor_address, "--monitor");
    if (!(o.pace >= 0.0))
      throw InputError(fmt::format("--pace {}: expected a number ≥ 0 (0 = as fast as possible)", o.pace));
    web_files = console::load_web_files(console::default_web_dir(), console::default_three_dir());
    console = std::make_unique<console::Console>(
        console::ConsoleOptions{.pace = o.pace, .start_paused = o.start_paused, .approve_plans = o.approve});
  }
  framework::TextTrace trace(stdout, o.quiet);
  std::unique_ptr<framework::JsonlRecorder> recorder;
  framework::ObserverList observers;
  observers.add(&trace);
  if (!o.record_path.empty()) {
    recorder = std::make_unique<framework::JsonlRecorder>(o.record_path);
    observers.add(recorder.get());
  }
  std::unique_ptr<ContextExporter> exporter;
  if (!o.export_context_dir.empty()) {
    exporter = std::make_unique<ContextExporter>(o.export_context_dir);
    observers.add(exporter.get());
  }
  framework::EpisodeOptions options;
  options.scenario = scenario;
  options.seed = seed;
  options.vtk_dir = o.vtk_dir;
  if (console) {
    observers.add(console.get());
    options.control = console.get();
  }
  options.observer = &observers;
  options.make_arms = arm_factory(config);
  const RosNodeGuard ros_node;
  framework::Episode episode(config, options);
  if (recorder) recorder->record_surface(episode.world().tissue());
  std::unique_ptr<console::ConsoleServer> server;
  std::unique_ptr<InterruptGuard> interrupt;
  if (console) {
    console->attach(episode.world().tissue());
    server = std::make_unique<console::ConsoleServer>(*console, address, console::make_token(),
                                                      std::move(web_files));
    // Ctrl-C aborts the episode as the supervisor's abort does: motion stops, the result and the
    // record are complete, the server stops.
    interrupt = std::make_unique<InterruptGuard>();
    console->set_interrupt_flag(&interrupt->flag());
    fmt::print("monitor: {}\n", server->url());
    std::fflush(stdout);
  }
  const framework::EpisodeResult result = episode.run();
  if (server) server->stop(std::chrono::milliseconds(1000));  // the pages receive the end first
  if (recorder) recorder->commit();
  if (o.common.json) fmt::print("{}\n", framework::to_json(result, false));
  // An episode the supervisor aborted did not succeed, even if the ROI happened to be exposed by then.
  return result.visible && !episode.aborted() ? kExitOk : kExitNoSuccess;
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
  command->add_option("--export-context", o->export_context_dir,
                      "Write each planning call's context as DIR/context_NNN.lp, for fras plan --context");
  command->add_flag("--quiet", o->quiet, "Only planning calls and action boundaries, no per-tick lines");
  command->add_option(
      "--monitor", o->monitor_address,
      "Serve the supervisor's console at [HOST:]PORT (host 127.0.0.1 unless given; port 0 = a free "
      "one); prints the page's address as 'monitor: URL'");
  command->add_flag("--start-paused", o->start_paused,
                    "With --monitor: hold before the first tick until play");
  command->add_flag("--approve", o->approve,
                    "With --monitor: every plan waits for the supervisor's approve/reject");
  command->add_option("--pace", o->pace, "With --monitor: run at X × real time (0 = as fast as possible)")
      ->capture_default_str()
      ->each([o](const std::string&) { o->pace_given = true; });
  command->add_option(
      "--robot", o->robot,
      "simulated | ros: fras's simulated PSMs, or each PSM behind ROS 1 (robot.arms.*.namespace, "
      "dVRK 2.x CRTK topics); sets robot.backend");
  command->callback([&handler, o] { handler = [o] { return run(*o); }; });
}

}  // namespace fras::cli
