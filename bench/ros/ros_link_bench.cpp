// The robot link over loopback (BENCHMARKS.md, robot link): one episode with --robot ros against
// fras psm nodes that bench/ros/run.sh starts, and the same episode in process. Prints, per
// control tick, the wall time from the arms' readings being in to the next servo_cp leaving (FE
// tick and the loop's work included: the control tick's budget is motion.tick_s) and the one-way
// link latency of each measured_cp, as median and p99, and both episodes' wall times.
//
//   ros_link_bench [--scenario standard] [--seed S] [--top K: the K slowest ticks]   (ROS_MASTER_URI and two
//   fras psm nodes up)

#include "core/config.hpp"
#include "framework/episode.hpp"
#include "ros/ros_arm_pair.hpp"
#include "ros/ros_link.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace fras;
  std::string scenario = "standard";
  std::uint64_t seed = 3;
  std::size_t top = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--scenario") scenario = argv[i + 1];
    if (key == "--seed") seed = std::strtoull(argv[i + 1], nullptr, 10);
    if (key == "--top") top = std::strtoull(argv[i + 1], nullptr, 10);
  }
  const Config config = load_config(std::string(FRAS_SOURCE_DIR) + "/configs/robust.yaml");
  framework::EpisodeOptions options;
  options.scenario = framework::parse_scenario(scenario);
  options.seed = seed;
  const framework::EpisodeResult local = framework::run_episode(config, options);

  options.make_arms = [](const Config& c) { return ros::connect_arms(c); };
  std::optional<ros::LinkTimings> timings;
  framework::EpisodeResult remote;
  {
    framework::Episode episode(config, options);
    remote = episode.run();
    timings = ros::link_timings(episode.world().arms());
  }
  ros::shutdown_node();
  if (!timings) return 1;
  const auto& work = timings->reading_to_command_ms;
  const auto& link = timings->link_ms;
  const double tick_ms = config.motion.tick_s * 1e3;
  fmt::print("episode {} seed {}: {} ticks, end '{}' (in process: {} ticks, '{}')\n", scenario, seed,
             remote.ticks, remote.end_reason, local.ticks, local.end_reason);
  fmt::print(
      "reading in -> servo_cp out: median {:.2f} ms, p99 {:.2f} ms over {} ticks (spare at p99: {:.1f} of "
      "{:.0f} ms)\n",
      percentile(work, 0.5), percentile(work, 0.99), work.size(), tick_ms - percentile(work, 0.99), tick_ms);
  fmt::print("reading in -> servo_cp out: p95 {:.2f} ms, max {:.2f} ms\n", percentile(work, 0.95),
             work.empty() ? 0.0 : *std::max_element(work.begin(), work.end()));
  // The slowest ticks, to see what the tail is made of (e.g. the first tick of a grasp's pull).
  std::vector<std::size_t> order(work.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return work[a] > work[b]; });
  for (std::size_t i = 0; i < std::min<std::size_t>(top, order.size()); ++i)
    fmt::print("  slowest: interval {} {:.2f} ms\n", order[i] + 1, work[order[i]]);
  fmt::print("link (measured_cp stamp -> arrival): median {:.3f} ms, p99 {:.3f} ms over {} messages\n",
             percentile(link, 0.5), percentile(link, 0.99), link.size());
  fmt::print("episode wall time: {:.2f} s over ROS (simulated {:.2f} s), {:.2f} s in process\n",
             remote.wall_s, remote.episode_s, local.wall_s);
  return 0;
}
