// The console's controls on a real episode, through the HTTP server: a held episode runs exactly the
// ticks it is stepped, an abort ends it "aborted by the supervisor" with a complete result, and a
// rejected plan makes the reasoner re-plan with the supervisor's veto as the trigger.

#include "console/server.hpp"
#include "core/config.hpp"
#include "framework/episode.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <future>
#include <thread>

namespace fras::console {
namespace {

using namespace std::chrono_literals;

/// The paper's setup (the defaults), on one solver thread as the other episode tests.
Config paper() {
  Config config;
  config.solver.threads = 1;
  return config;
}

/// An episode served to the console over HTTP, and a client of the server.
struct ServedEpisode {
  explicit ServedEpisode(ConsoleOptions options, const Config& config = paper())
      : console(options), episode(config, episode_options()) {
    console.attach(episode.world().tissue());
    server = std::make_unique<ConsoleServer>(console, ListenAddress{"127.0.0.1", 0}, token, WebFiles{});
    client = std::make_unique<httplib::Client>("127.0.0.1", server->port());
    client->set_read_timeout(10, 0);
  }
  framework::EpisodeOptions episode_options() {
    framework::EpisodeOptions options;
    options.seed = 1;
    options.observer = &console;
    options.control = &console;
    return options;
  }
  int command(const std::string& name) {
    const auto r = client->Post("/api/control", {{"Authorization", "Bearer " + token}},
                                nlohmann::json{{"command", name}}.dump(), "application/json");
    return r ? r->status : -1;
  }
  nlohmann::json state() { return nlohmann::json::parse(client->Get("/api/state")->body); }

  std::string token = make_token();
  Console console;
  framework::Episode episode;
  std::unique_ptr<ConsoleServer> server;
  std::unique_ptr<httplib::Client> client;
};

TEST(ConsoleEpisode, StepsThenAbortEndTheEpisodeAsTheSupervisorAsked) {
  ServedEpisode served(ConsoleOptions{.pace = 0, .start_paused = true});
  auto run = std::async(std::launch::async, [&] { return served.episode.run(); });
  EXPECT_EQ(run.wait_for(200ms), std::future_status::timeout) << "the episode ran while paused";
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(served.command("step"), 200);
    // Each step lets one before_tick through: the first plans and runs tick 1, then ticks 2, 3.
    for (int wait = 0; wait < 600 && served.state()["tick"].get<int>() < k; ++wait)
      std::this_thread::sleep_for(10ms);
  }
  for (int wait = 0; wait < 600 && served.state()["tick"].get<int>() < 2; ++wait)
    std::this_thread::sleep_for(10ms);
  EXPECT_EQ(served.state()["tick"], 2)
      << "two of the three steps ran ticks (the first let the first plan through)";
  ASSERT_EQ(served.command("abort"), 200);
  ASSERT_EQ(run.wait_for(30s), std::future_status::ready);
  const framework::EpisodeResult result = run.get();
  EXPECT_EQ(result.end_reason, "aborted by the supervisor");
  EXPECT_EQ(result.ticks, 2);
  EXPECT_FALSE(result.visible);
  EXPECT_EQ(result.plan_ms.size(), 1u);
  EXPECT_EQ(served.command("resume"), 409) << "the episode is over";
  served.server->stop(0ms);
}

TEST(ConsoleEpisode, RejectedPlanIsReplannedWithTheVeto) {
  ServedEpisode served(ConsoleOptions{.pace = 0, .approve_plans = true});
  auto run = std::async(std::launch::async, [&] { return served.episode.run(); });
  for (int wait = 0; wait < 1000 && !served.state()["awaiting_approval"].get<bool>(); ++wait)
    std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(served.state()["awaiting_approval"].get<bool>());
  EXPECT_EQ(served.state()["tick"], 0) << "nothing moved before the approval";
  ASSERT_EQ(served.command("reject"), 200);
  for (int wait = 0; wait < 1000; ++wait) {
    const nlohmann::json s = served.state();
    if (s["awaiting_approval"].get<bool>() &&
        s["plan"]["trigger"].get<std::string>().find("vetoed") != std::string::npos)
      break;
    std::this_thread::sleep_for(10ms);
  }
  const nlohmann::json s = served.state();
  EXPECT_NE(s["plan"]["trigger"].get<std::string>().find("the supervisor vetoed the plan"), std::string::npos)
      << s["plan"]["trigger"];
  ASSERT_EQ(served.command("abort"), 200);
  ASSERT_EQ(run.wait_for(30s), std::future_status::ready);
  const framework::EpisodeResult result = run.get();
  EXPECT_EQ(result.end_reason, "aborted by the supervisor");
  EXPECT_EQ(result.ticks, 0);
  EXPECT_EQ(result.plan_ms.size(), 2u);
  served.server->stop(0ms);
}

}  // namespace
}  // namespace fras::console
