// fras oracle: the physical limit of an environment — every candidate grasp and pull simulated on
// the episode's own mesh with the force limit active (src/prediction/oracle.hpp); the campaign form
// over many seeds, under mpirun like fras campaign.

#include "command.hpp"
#include "common_options.hpp"
#include "experiments/campaign.hpp"
#include "experiments/distributed.hpp"
#include "experiments/oracle.hpp"

#include <fmt/format.h>

#include <cmath>
#include <memory>

namespace fras::cli {

namespace {

struct OracleOptions {
  CommonOptions common;
  std::uint64_t seed = 1;
  int episodes = 0;
  bool campaign = false;  ///< --episodes given: the campaign form (else the environment of --seed)
  std::uint64_t seed0 = 1;
  int jobs = 0;
  bool under_limit_only = false;  ///< stop every candidate at ε: no limit at any force
  int both_arms_top = 3;          ///< both arms together from each arm's this many best blocks
};

void print_environment(const experiments::OracleEnvironment& e) {
  const prediction::OracleResult& r = e.result;
  const prediction::Outcome& u = r.best_under_limit_outcome;
  const prediction::Outcome& a = r.best_any_outcome;
  const std::string any_force =
      std::isfinite(r.best_any)
          ? fmt::format(", at any force {:.1f} % by {} {} ({:.2f} N)", 100 * r.best_any,
                        block_label(a.candidate.block), describe(a.candidate.trajectory), a.force_any_n)
          : std::string();
  fmt::print(
      "seed {}: under ε {:.1f} % by {} {} ({} {:.2f} N{}){}; {} candidates{}, {:.1f} s ({:.0f} ms each)\n",
      e.seed, 100 * r.best_under_limit, block_label(u.candidate.block), describe(u.candidate.trajectory),
      arm_name(u.candidate.arm), u.force_n, u.limit_reached ? ", stopped at ε" : "", any_force, r.candidates,
      r.failed > 0 ? fmt::format(" ({} failed)", r.failed) : std::string(), r.wall_s, r.candidate_ms_mean);
  if (r.pairs == 0) return;
  const prediction::Outcome& b = r.best_both_arms_outcome;
  fmt::print("  both arms, {} pairs: {:.1f} % by {} {} ({}) with {} {} ({}), {:.2f} N{}: {}\n", r.pairs,
             100 * r.best_both_arms, block_label(b.candidate.block), describe(b.candidate.trajectory),
             arm_name(b.candidate.arm), b.partner ? block_label(b.partner->block) : "-",
             b.partner ? describe(b.partner->trajectory) : "-", b.partner ? arm_name(b.partner->arm) : "-",
             b.force_n, b.limit_reached ? ", stopped at ε" : "",
             r.best_both_arms > r.best_under_limit ? "raises the limit" : "does not raise the limit");
}

int run(const OracleOptions& o) {
  // The single environment is checked as a campaign of one from --seed (its --jobs).
  experiments::CampaignSpec spec;
  spec.episodes = o.campaign ? o.episodes : 1;
  spec.seed0 = o.campaign ? o.seed0 : o.seed;
  spec.jobs = o.jobs;
  experiments::check_campaign_spec(spec);
  const Config config = o.common.load();
  const experiments::Distributed mpi;
  if (!o.campaign) {
    const experiments::OracleEnvironment e =
        experiments::oracle_environment(config, o.seed, o.jobs, !o.under_limit_only, o.both_arms_top);
    print_environment(e);
    if (o.common.json) fmt::print("{}\n", experiments::oracle_json(e));
    return kExitOk;
  }
  const std::vector<experiments::OracleEnvironment> environments = experiments::oracle_campaign(
      config, o.seed0, o.episodes, o.jobs, &mpi, !o.under_limit_only, o.both_arms_top);
  if (mpi.rank() != 0) return kExitOk;
  for (const experiments::OracleEnvironment& e : environments) print_environment(e);
  if (o.common.json) fmt::print("{}\n", experiments::oracle_campaign_json(environments));
  return kExitOk;
}

}  // namespace

void add_oracle_command(CLI::App& app, Handler& handler) {
  auto o = std::make_shared<OracleOptions>();
  CLI::App* command = app.add_subcommand(
      "oracle", "The physical limit: every candidate grasp and pull of an environment, on its own mesh");
  add_common_options(*command, o->common);
  CLI::Option* seed = command->add_option("--seed", o->seed, "The environment's seed")
                          ->check(seed_check())
                          ->capture_default_str();
  CLI::Option* episodes =
      command->add_option("--episodes", o->episodes, "Campaign form: this many environments from --seed0")
          ->excludes(seed);
  command->add_option("--seed0", o->seed0, "Seed of the campaign's first environment")
      ->check(seed_check())
      ->needs(episodes)
      ->capture_default_str();
  command->add_option("--jobs", o->jobs, "Threads for the candidates (0 = all cores)")->capture_default_str();
  command->add_flag("--under-limit-only", o->under_limit_only,
                    "Stop every candidate where ε stops it: the limit under ε alone, for less time");
  command
      ->add_option("--both-arms-top", o->both_arms_top,
                   "Both arms together: pair each arm's this many best blocks under ε (0 = one arm only)")
      ->check(CLI::Range(0, 49))
      ->capture_default_str();
  command->callback([&handler, o, episodes] {
    o->campaign = episodes->count() > 0;
    handler = [o] { return run(*o); };
  });
}

}  // namespace fras::cli
