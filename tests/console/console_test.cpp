#include "console/console.hpp"

#include "console_fixture.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

namespace fras::console {
namespace {

using namespace std::chrono_literals;
using testing::start_episode;
using testing::state;
using testing::tick;

TEST(Console, StateShowsTheLastTickPlanAndContext) {
  Console console(ConsoleOptions{.pace = 0});
  start_episode(console);
  console.on_tick(tick(1));
  console.on_tick(tick(2));
  const nlohmann::json s = state(console);
  EXPECT_EQ(s["mode"], "live");
  EXPECT_EQ(s["tick"], 2);
  EXPECT_DOUBLE_EQ(s["t_s"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(s["tool_force_N"][0].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s["visibility"].get<double>(), 0.02);
  EXPECT_EQ(s["plan"]["trigger"], "initial plan");
  EXPECT_EQ(s["plan"]["actions"].size(), 2u);
  EXPECT_EQ(s["context"]["text"], "the ROI is hidden\n");
  EXPECT_FALSE(s["paused"].get<bool>());
}

TEST(Console, StartPausedHoldsTheFirstTickUntilResumed) {
  Console console(ConsoleOptions{.pace = 0, .start_paused = true});
  start_episode(console);
  auto first = std::async(std::launch::async, [&] { return console.before_tick(0, 0.0); });
  EXPECT_EQ(first.wait_for(300ms), std::future_status::timeout) << "the tick ran while paused";
  EXPECT_TRUE(state(console)["paused"].get<bool>());
  EXPECT_EQ(console.command("resume").status, 200);
  ASSERT_EQ(first.wait_for(5s), std::future_status::ready);
  EXPECT_TRUE(first.get());
}

TEST(Console, StepRunsExactlyOneTick) {
  Console console(ConsoleOptions{.pace = 0, .start_paused = true});
  start_episode(console);
  EXPECT_EQ(console.command("step").status, 200);
  EXPECT_TRUE(console.before_tick(0, 0.0));  // granted at once
  auto second = std::async(std::launch::async, [&] { return console.before_tick(1, 0.05); });
  EXPECT_EQ(second.wait_for(300ms), std::future_status::timeout) << "a second tick ran after one step";
  EXPECT_EQ(console.command("abort").status, 200);
  ASSERT_EQ(second.wait_for(5s), std::future_status::ready);
  EXPECT_FALSE(second.get()) << "abort stops the held loop";
}

TEST(Console, AbortStopsTheNextTickAndLaterCommandsConflict) {
  Console console(ConsoleOptions{.pace = 0});
  start_episode(console);
  EXPECT_TRUE(console.before_tick(0, 0.0));
  EXPECT_TRUE(state(console)["lookahead"].is_null());
  console.on_lookahead(0.0, 5, 32);
  EXPECT_EQ(state(console)["lookahead"], (nlohmann::json{{"done", 5}, {"total", 32}}));
  EXPECT_FALSE(console.stop_requested());
  EXPECT_EQ(console.command("abort").status, 200);
  EXPECT_TRUE(console.stop_requested()) << "the look-ahead between two ticks stops on it too";
  EXPECT_FALSE(console.before_tick(1, 0.05));
  EXPECT_EQ(console.command("pause").status, 409);
  framework::EpisodeResult result;
  result.end_reason = "aborted by the supervisor";
  console.on_end(result);
  EXPECT_TRUE(state(console)["lookahead"].is_null()) << "no look-ahead runs after the end";
  // The wall time counts from the start and stops at the end.
  const double wall_at_end = nlohmann::json::parse(console.state_json())["wall_s"];
  EXPECT_GT(wall_at_end, 0.0);
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(nlohmann::json::parse(console.state_json())["wall_s"], wall_at_end);
  const CommandResult after = console.command("resume");
  EXPECT_EQ(after.status, 409);
  EXPECT_NE(after.message.find("aborted by the supervisor"), std::string::npos);
}

TEST(Console, InterruptFlagAbortsAHeldLoop) {
  Console console(ConsoleOptions{.pace = 0, .start_paused = true});
  std::atomic<bool> interrupted{false};
  console.set_interrupt_flag(&interrupted);
  start_episode(console);
  auto held = std::async(std::launch::async, [&] { return console.before_tick(0, 0.0); });
  interrupted = true;
  ASSERT_EQ(held.wait_for(5s), std::future_status::ready);
  EXPECT_FALSE(held.get());
}

TEST(Console, ApprovalModeWaitsForTheVerdict) {
  Console console(ConsoleOptions{.pace = 0, .approve_plans = true});
  start_episode(console);
  EXPECT_EQ(console.command("approve").status, 409) << "no plan is waiting";
  const Context context;
  auto review =
      std::async(std::launch::async, [&] { return console.review_plan(context, testing::two_step_plan()); });
  EXPECT_EQ(review.wait_for(300ms), std::future_status::timeout) << "the plan ran unapproved";
  EXPECT_TRUE(state(console)["awaiting_approval"].get<bool>());
  EXPECT_EQ(console.command("reject").status, 200);
  ASSERT_EQ(review.wait_for(5s), std::future_status::ready);
  EXPECT_EQ(review.get(), framework::PlanVerdict::reject);
  EXPECT_FALSE(state(console)["awaiting_approval"].get<bool>());
  EXPECT_EQ(console.command("reject").status, 409) << "the verdict was given";
}

TEST(Console, WithoutApprovalModePlansRunAtOnce) {
  Console console(ConsoleOptions{.pace = 0});
  start_episode(console);
  EXPECT_EQ(console.review_plan(Context{}, testing::two_step_plan()), framework::PlanVerdict::approve);
}

TEST(Console, PaceHoldsTicksToRealTime) {
  Console console(ConsoleOptions{.pace = 2.0});
  start_episode(console);
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k <= 4; ++k) ASSERT_TRUE(console.before_tick(k, 0.05 * k));
  // 0.2 s of episode at 2 × real time: at least 0.1 s of wall time (no upper bound: the machine may be slow).
  EXPECT_GE(std::chrono::steady_clock::now() - start, 95ms);
}

TEST(Console, UnknownCommandIsRejected) {
  Console console(ConsoleOptions{});
  start_episode(console);
  EXPECT_EQ(console.command("faster").status, 400);
}

TEST(Console, StreamSendsTheHistoryThenFinishesAtTheEnd) {
  Console console(ConsoleOptions{.pace = 0});
  start_episode(console);
  console.on_tick(tick(1));
  StreamCursor cursor;
  Console::StreamChunk chunk = console.next_events(cursor, 10ms);
  EXPECT_NE(chunk.text.find("\"type\":\"start\""), std::string::npos) << "the start, plan and tick lines";
  EXPECT_NE(chunk.text.find("\"type\":\"plan\""), std::string::npos);
  EXPECT_NE(chunk.text.find("\"type\":\"tick\""), std::string::npos);
  EXPECT_FALSE(chunk.finished);
  const auto idle_start = std::chrono::steady_clock::now();
  chunk = console.next_events(cursor, 50ms);
  EXPECT_TRUE(chunk.text.empty());
  EXPECT_GE(std::chrono::steady_clock::now() - idle_start, 45ms) << "an idle stream waits";
  console.on_end(framework::EpisodeResult{});
  chunk = console.next_events(cursor, 1000ms);
  EXPECT_NE(chunk.text.find("\"type\":\"end\""), std::string::npos);
  EXPECT_TRUE(chunk.finished);
}

TEST(Console, ReplayServesTheRecordAndRefusesControl) {
  const std::vector<std::string> lines = {
      R"j({"type":"start","version":2,"grid":6})j",
      R"j({"type":"mesh","vertices_mm":[0,0,5,1,0,5,0,1,5],"triangles":[0,1,2],"quantum_mm":0.01,"surface":"AAAA"})j",
      R"j({"type":"plan","t_s":0,"trigger":"initial plan","context_text":"hidden","actions":[],"explanation":[]})j",
      R"j({"type":"tick","tick":7,"t_s":0.35,"tool_force_N":[0.3,0],"visibility":0.5,"action":"pull(psm1)"})j",
      R"j({"type":"end","result":{"end_reason":"ROI exposed","wall_s":2.5}})j"};
  const auto console = Console::replay(lines);
  const nlohmann::json s = state(*console);
  EXPECT_EQ(s["mode"], "replay");
  EXPECT_EQ(s["wall_s"], 2.5) << "a replay reports the recorded episode's wall time";
  EXPECT_EQ(s["tick"], 7);
  EXPECT_EQ(s["end_reason"], "ROI exposed");
  EXPECT_EQ(nlohmann::json::parse(console->mesh_json())["triangles"].size(), 3u);
  EXPECT_EQ(console->command("pause").status, 409);
  StreamCursor cursor;
  const Console::StreamChunk chunk = console->next_events(cursor, 10ms);
  EXPECT_TRUE(chunk.finished);
  EXPECT_NE(chunk.text.find("\"tick\":7"), std::string::npos);
}

}  // namespace
}  // namespace fras::console
