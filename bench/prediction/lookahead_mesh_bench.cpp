// lookahead_mesh_bench CONFIG ELEMENT_MM SEED_FROM SEED_TO [key=value ...]: would a coarser mesh do
// for the look-ahead, as a screen before the episode's mesh? For each seed's standard environment,
// the first decision's candidates (the objective's reasoner.lookahead_k best blocks × every pull
// trajectory, ranked as the predictive strategy ranks them) are simulated on the episode's mesh and
// on ELEMENT_MM (the episode's tick on both). Prints each candidate's two visibilities and forces,
// then per seed and over all: the mean and largest visibility difference (points), how many
// candidates each mesh predicts to expose the ROI (> δ), how many of the episode mesh's the coarse
// one misses, and each mesh's mean wall time per candidate. Overrides as `--set` takes them.
#include "core/config.hpp"
#include "framework/episode.hpp"
#include "framework/predictive.hpp"
#include "prediction/candidate.hpp"
#include "reasoner/reasoner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

struct Tally {
  double error_sum = 0.0, error_max = 0.0, fine_ms = 0.0, coarse_ms = 0.0;
  int candidates = 0, fine_exposes = 0, coarse_exposes = 0, missed = 0;
  void print(const std::string& what) const {
    fmt::print(
        "{}: {} candidates, visibility off by {:.1f} points mean, {:.1f} max; expose: {} on the episode's "
        "mesh, "
        "{} on the coarse one, {} missed; {:.0f} / {:.0f} ms per candidate\n",
        what, candidates, error_sum / std::max(candidates, 1), error_max, fine_exposes, coarse_exposes,
        missed, fine_ms / std::max(candidates, 1), coarse_ms / std::max(candidates, 1));
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    fmt::print(stderr, "usage: lookahead_mesh_bench CONFIG ELEMENT_MM SEED_FROM SEED_TO [key=value ...]\n");
    return 2;
  }
  std::vector<std::string> overrides{"reasoner.strategy=predictive"};
  for (int k = 5; k < argc; ++k) overrides.emplace_back(argv[k]);
  const fras::Config config = fras::load_config(argv[1], overrides);
  fras::Config coarse = config;
  coarse.reasoner.lookahead_element_mm = std::atof(argv[2]);
  coarse.reasoner.lookahead_tick_s = 0.0;
  const double delta = config.awareness.visibility_threshold;
  Tally all;
  for (long seed = std::atol(argv[3]); seed <= std::atol(argv[4]); ++seed) {
    fras::framework::EpisodeOptions options;
    options.seed = static_cast<std::uint64_t>(seed);
    fras::framework::Episode episode(config, options);
    std::vector<fras::sim::AttachmentDisc> discs;
    for (const auto& p : episode.environment().attachments) discs.push_back({p.centre_mm, p.radius_mm});
    const fras::Context context = episode.sense();
    fras::reasoner::Reasoner reasoner(config.reasoner);
    std::vector<fras::prediction::Candidate> candidates;
    for (fras::BlockId b :
         fras::framework::ranked_grasp_points(reasoner, context, config.reasoner.lookahead_k)) {
      for (fras::PullTrajectory t : fras::kPullTrajectories)
        candidates.push_back({*context.block(b).reachable_by, b, t});
    }
    const auto roi = episode.environment().roi_mm;
    const auto fine = fras::prediction::simulate_candidates(
        fras::prediction::make_lookahead_world(config, discs, roi, true), candidates, false);
    const auto rough = fras::prediction::simulate_candidates(
        fras::prediction::make_lookahead_world(coarse, discs, roi, false), candidates, false);
    Tally tally;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const auto& f = fine[k];
      const auto& c = rough[k];
      fmt::print("seed {} {} {:<9}  episode mesh {:5.1f} % {:.3f} N{}  coarse {:5.1f} % {:.3f} N{}\n", seed,
                 fras::block_label(candidates[k].block), fras::to_string(candidates[k].trajectory),
                 100 * f.visibility, f.force_n, f.limit_reached ? " ε" : "  ", 100 * c.visibility, c.force_n,
                 c.limit_reached ? " ε" : "  ");
      for (Tally* t : {&tally, &all}) {
        const double error = 100 * std::abs(f.visibility - c.visibility);
        t->error_sum += error;
        t->error_max = std::max(t->error_max, error);
        t->fine_ms += f.wall_ms;
        t->coarse_ms += c.wall_ms;
        ++t->candidates;
        t->fine_exposes += f.visibility > delta;
        t->coarse_exposes += c.visibility > delta;
        t->missed += f.visibility > delta && !(c.visibility > delta);
      }
    }
    tally.print(fmt::format("seed {}", seed));
  }
  all.print(fmt::format("all, {} mm against the episode's {} mm", coarse.reasoner.lookahead_element_mm,
                        config.tissue.element_mm));
  return 0;
}
