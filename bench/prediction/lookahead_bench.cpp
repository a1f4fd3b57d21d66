// lookahead_bench CONFIG SEED [REPEATS] [key=value ...]: on the standard environment of SEED,
// the wall time of one look-ahead candidate (the first-ranked grasp point, vertical pull) and of
// the first predictive decision (Episode::plan: ranking by the reasoner, every candidate
// simulated, the plan), REPEATS times each; min and median in ms. Overrides as `--set` takes them.
#include "core/config.hpp"
#include "framework/episode.hpp"
#include "prediction/candidate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void report(const std::string& what, std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  fmt::print("{}: min {:.1f} ms, median {:.1f} ms over {}\n", what, ms.front(), ms[ms.size() / 2], ms.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    fmt::print(stderr, "usage: lookahead_bench CONFIG SEED [REPEATS] [key=value ...]\n");
    return 2;
  }
  std::vector<std::string> overrides{"reasoner.strategy=predictive"};
  for (int k = 4; k < argc; ++k) overrides.emplace_back(argv[k]);
  const fras::Config config = fras::load_config(argv[1], overrides);
  const auto seed = static_cast<std::uint64_t>(std::strtoull(argv[2], nullptr, 10));
  const int repeats = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  std::vector<double> decision_ms, lookahead_ms, candidate_ms;
  int candidates = 0;
  fras::framework::EpisodeOptions options;
  options.seed = seed;
  for (int r = 0; r < repeats; ++r) {
    fras::framework::Episode episode(config, options);
    const auto start = std::chrono::steady_clock::now();
    const fras::Plan plan = episode.plan("initial plan");
    decision_ms.push_back(ms_since(start));
    (void)plan;
  }
  fras::framework::Episode episode(config, options);
  episode.plan("initial plan");
  lookahead_ms = episode.finish("bench").lookahead_ms;
  std::vector<fras::sim::AttachmentDisc> discs;
  for (const auto& p : episode.environment().attachments) discs.push_back({p.centre_mm, p.radius_mm});
  const fras::prediction::LookaheadWorld world =
      fras::prediction::make_lookahead_world(config, discs, episode.environment().roi_mm, false);
  const fras::Context context = episode.sense();
  for (const fras::BlockFacts& b : context.blocks) {
    if (!b.reachable_by || b.fixed) continue;
    for (int r = 0; r < repeats; ++r) {
      const auto o = fras::prediction::simulate_candidate(
          world, {*b.reachable_by, b.id, fras::PullTrajectory::vertical}, false);
      candidate_ms.push_back(o.wall_ms);
      candidates = o.ticks;
    }
    break;
  }
  fmt::print("look-ahead mesh {} mm ({} nodes), tick {} s, k = {}\n", world.config.tissue.element_mm,
             world.mesh.node_count(), world.config.motion.tick_s, config.reasoner.lookahead_k);
  report(fmt::format("one candidate ({} ticks)", candidates), candidate_ms);
  report("one decision (ranking, look-ahead, plan)", decision_ms);
  if (!lookahead_ms.empty()) fmt::print("its look-ahead: {:.1f} ms\n", lookahead_ms.front());
  return 0;
}
