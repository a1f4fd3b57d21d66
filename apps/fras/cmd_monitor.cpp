// fras monitor --replay run.jsonl: a recorded episode (fras run --record) in the supervisor's console.

#include "command.hpp"
#include "console/console.hpp"
#include "console/server.hpp"
#include "core/errors.hpp"
#include "framework/record.hpp"
#include "signals.hpp"

#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <thread>

namespace fras::cli {

namespace {

struct MonitorCommandOptions {
  std::string replay_path;
  std::string host = "127.0.0.1";
  int port = 0;
};

int serve_replay(const MonitorCommandOptions& o) {
  // The whole record is checked before anything is served: an old or cut-short file is one error line.
  std::vector<std::string> lines = framework::read_record(o.replay_path);
  const console::ListenAddress address =
      console::parse_listen_address(fmt::format("{}:{}", o.host, o.port), "--host/--port");
  console::WebFiles files = console::load_web_files(console::default_web_dir(), console::default_three_dir());
  const std::unique_ptr<console::Console> replay = console::Console::replay(std::move(lines));
  InterruptGuard interrupt;
  console::ConsoleServer server(*replay, address, console::make_token(), std::move(files));
  fmt::print("monitor: {} (replay of {}; Ctrl-C stops)\n", server.url(), o.replay_path);
  std::fflush(stdout);
  while (!interrupt.flag().load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server.stop(std::chrono::milliseconds(0));
  return kExitOk;
}

}  // namespace

void add_monitor_command(CLI::App& app, Handler& handler) {
  auto o = std::make_shared<MonitorCommandOptions>();
  CLI::App* command = app.add_subcommand("monitor", "The supervisor's console for a recorded episode");
  command->add_option("--replay", o->replay_path, "A record written by fras run --record")->required();
  command->add_option("--port", o->port, "Port to serve on (0 = a free one)")->capture_default_str();
  command->add_option("--host", o->host, "Address to serve on")->capture_default_str();
  command->callback([&handler, o] { handler = [o] { return serve_replay(*o); }; });
}

}  // namespace fras::cli
