#include "experiments/oracle.hpp"

#include "awareness/situation_awareness.hpp"
#include "experiments/statistics.hpp"
#include "framework/scenario.hpp"
#include "framework/world.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace fras::experiments {
namespace {

nlohmann::json candidate_json(const prediction::Outcome& o, bool any_force) {
  nlohmann::json j = {{"block", block_label(o.candidate.block)},
                      {"arm", arm_name(o.candidate.arm)},
                      {"trajectory", to_string(o.candidate.trajectory)},
                      {"visibility", any_force ? o.visibility_any_force : o.visibility},
                      {"force_N", any_force ? o.force_any_n : o.force_n},
                      {"lift_mm", o.lift_mm},
                      {"limit_reached", o.limit_reached}};
  if (o.partner) {
    j["partner"] = {{"block", block_label(o.partner->block)},
                    {"arm", arm_name(o.partner->arm)},
                    {"trajectory", to_string(o.partner->trajectory)}};
  }
  return j;
}

prediction::Candidate read_grasp(const nlohmann::json& c) {
  prediction::Candidate g;
  const std::string block = c.at("block").get<std::string>();  // "(i,j)"
  std::sscanf(block.c_str(), "(%d,%d)", &g.block.i, &g.block.j);
  g.arm = arm_from_string(c.at("arm").get<std::string>());
  g.trajectory = pull_trajectory_from_string(c.at("trajectory").get<std::string>());
  return g;
}

}  // namespace

OracleEnvironment oracle_environment(const Config& base, std::uint64_t seed, int threads, bool any_force,
                                     int pair_top) {
  const Config config = framework::scenario_config(base, framework::ScenarioKind::standard);
  const framework::Environment environment = framework::make_environment(config, seed);
  const framework::World world(config, environment);
  const awareness::SituationAwareness awareness(config.awareness, config.force, world.observe(),
                                                world.arm_base_y_mm(), world.reach_check());
  const Context context = awareness.compute_fluents(world.observe(), world.robot_state());
  std::vector<sim::AttachmentDisc> discs;
  for (const framework::AttachmentPatch& p : environment.attachments)
    discs.push_back({p.centre_mm, p.radius_mm});
  const prediction::LookaheadWorld lookahead =
      prediction::make_lookahead_world(config, std::move(discs), environment.roi_mm, true);
  OracleEnvironment out;
  out.seed = seed;
  out.threshold = config.awareness.visibility_threshold;
  out.result =
      prediction::run_oracle(lookahead, prediction::all_candidates(context), threads, any_force, pair_top);
  return out;
}

std::vector<OracleEnvironment> oracle_campaign(const Config& config, std::uint64_t seed0, int count,
                                               int threads, const Distributed* mpi, bool any_force,
                                               int pair_top) {
  const int rank = mpi ? mpi->rank() : 0;
  const int size = mpi ? mpi->size() : 1;
  std::vector<std::string> lines;
  for (int k = rank; k < count; k += size)
    lines.push_back(oracle_json(
        oracle_environment(config, seed0 + static_cast<std::uint64_t>(k), threads, any_force, pair_top)));
  if (mpi && mpi->enabled()) lines = mpi->gather(lines);
  if (rank != 0) return {};
  std::vector<OracleEnvironment> environments;
  environments.reserve(lines.size());
  for (const std::string& line : lines) environments.push_back(oracle_from_json(line));
  std::sort(environments.begin(), environments.end(),
            [](const OracleEnvironment& a, const OracleEnvironment& b) { return a.seed < b.seed; });
  return environments;
}

std::string oracle_json(const OracleEnvironment& e) {
  const prediction::OracleResult& r = e.result;
  const bool any = std::isfinite(r.best_any);
  const nlohmann::json j = {
      {"seed", e.seed},
      {"threshold", e.threshold},
      {"best_under_limit", r.best_under_limit},
      {"best_any", any ? nlohmann::json(r.best_any) : nlohmann::json()},
      {"exposable_under_limit", r.best_under_limit > e.threshold},
      {"candidate", candidate_json(r.best_under_limit_outcome, false)},
      {"candidate_any", any ? candidate_json(r.best_any_outcome, true) : nlohmann::json()},
      {"pairs", r.pairs},
      {"best_both_arms", r.pairs > 0 ? nlohmann::json(r.best_both_arms) : nlohmann::json()},
      {"both_arms_raise_the_limit", r.pairs > 0 && r.best_both_arms > r.best_under_limit},
      {"candidate_both_arms",
       r.pairs > 0 ? candidate_json(r.best_both_arms_outcome, false) : nlohmann::json()},
      {"candidates", r.candidates},
      {"failed", r.failed},
      {"wall_s", r.wall_s},
      {"candidate_ms_mean", r.candidate_ms_mean}};
  return j.dump();
}

OracleEnvironment oracle_from_json(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  OracleEnvironment e;
  e.seed = j.at("seed").get<std::uint64_t>();
  e.threshold = j.at("threshold").get<double>();
  prediction::OracleResult& r = e.result;
  r.best_under_limit = j.at("best_under_limit").get<double>();
  r.best_any =
      j.at("best_any").is_null() ? std::numeric_limits<double>::quiet_NaN() : j.at("best_any").get<double>();
  const auto read_candidate = [](const nlohmann::json& c, prediction::Outcome& o, bool any_force) {
    o.candidate = read_grasp(c);
    if (c.contains("partner")) o.partner = read_grasp(c.at("partner"));
    (any_force ? o.visibility_any_force : o.visibility) = c.at("visibility").get<double>();
    (any_force ? o.force_any_n : o.force_n) = c.at("force_N").get<double>();
    o.lift_mm = c.at("lift_mm").get<double>();
    o.limit_reached = c.at("limit_reached").get<bool>();
  };
  read_candidate(j.at("candidate"), r.best_under_limit_outcome, false);
  if (!j.at("candidate_any").is_null()) read_candidate(j.at("candidate_any"), r.best_any_outcome, true);
  r.pairs = j.at("pairs").get<int>();
  if (r.pairs > 0) {
    r.best_both_arms = j.at("best_both_arms").get<double>();
    read_candidate(j.at("candidate_both_arms"), r.best_both_arms_outcome, false);
  }
  r.candidates = j.at("candidates").get<int>();
  r.failed = j.at("failed").get<int>();
  r.wall_s = j.at("wall_s").get<double>();
  r.candidate_ms_mean = j.at("candidate_ms_mean").get<double>();
  return e;
}

std::string oracle_campaign_json(const std::vector<OracleEnvironment>& environments) {
  std::vector<double> under, any, wall, candidate_ms, both;
  int exposable = 0, raised = 0, exposable_both = 0;
  nlohmann::json list = nlohmann::json::array();
  for (const OracleEnvironment& e : environments) {
    under.push_back(e.result.best_under_limit);
    if (std::isfinite(e.result.best_any)) any.push_back(e.result.best_any);
    wall.push_back(e.result.wall_s);
    candidate_ms.push_back(e.result.candidate_ms_mean);
    if (e.result.best_under_limit > e.threshold) ++exposable;
    if (e.result.pairs > 0) {
      both.push_back(std::max(e.result.best_under_limit, e.result.best_both_arms));
      if (e.result.best_both_arms > e.result.best_under_limit) ++raised;
      if (std::max(e.result.best_under_limit, e.result.best_both_arms) > e.threshold) ++exposable_both;
    }
    list.push_back(nlohmann::json::parse(oracle_json(e)));
  }
  const auto n = static_cast<double>(std::max<std::size_t>(environments.size(), 1));
  const MeanStd u = mean_std(under), a = mean_std(any);
  const nlohmann::json j = {
      {"environments", environments.size()},
      {"exposable_under_limit", exposable / n},
      {"best_under_limit_mean", u.mean},
      {"best_under_limit_std", u.stddev},
      {"best_any_mean", any.empty() ? nlohmann::json() : nlohmann::json(a.mean)},
      {"best_any_std", any.empty() ? nlohmann::json() : nlohmann::json(a.stddev)},
      {"both_arms_raise_the_limit", both.empty() ? nlohmann::json() : nlohmann::json(raised / n)},
      {"exposable_with_both_arms", both.empty() ? nlohmann::json() : nlohmann::json(exposable_both / n)},
      {"best_with_both_arms_mean", both.empty() ? nlohmann::json() : nlohmann::json(mean_std(both).mean)},
      {"wall_s_mean", mean_std(wall).mean},
      {"candidate_ms_mean", mean_std(candidate_ms).mean},
      {"per_environment", list}};
  return j.dump();
}

}  // namespace fras::experiments
