// fras plan-bench --grid 5-10 --aps 10,30,50,70 --runs 25 --encoding fras|paper [--json]: the
// planning benchmark of §IV-B and Table I on the task reasoner alone (src/experiments/plan_bench).

#include "command.hpp"
#include "common_options.hpp"
#include "core/allocator.hpp"
#include "core/errors.hpp"
#include "experiments/plan_bench.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <memory>
#include <sstream>

namespace fras::cli {
namespace {

struct PlanBenchCli {
  std::string grid = "5-10";
  std::string aps = "10,30,50,70";
  int runs = 25;
  std::string encoding = "fras";
  std::uint64_t seed = 1;
};

int parse_int(const std::string& text, const char* option) {
  try {
    std::size_t used = 0;
    const int value = std::stoi(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  throw InputError(fmt::format("{}: expected an integer, got '{}'", option, text));
}

/// "5-10" or "5,7,10".
std::vector<int> parse_list(const std::string& text, const char* option) {
  std::vector<int> values;
  if (const auto dash = text.find('-'); dash != std::string::npos && text.find(',') == std::string::npos) {
    const int lo = parse_int(text.substr(0, dash), option), hi = parse_int(text.substr(dash + 1), option);
    if (lo > hi) throw InputError(fmt::format("{}: empty range '{}'", option, text));
    for (int v = lo; v <= hi; ++v) values.push_back(v);
    return values;
  }
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) values.push_back(parse_int(item, option));
  if (values.empty()) throw InputError(fmt::format("{}: expected a list, got '{}'", option, text));
  return values;
}

nlohmann::json stats_json(const experiments::TimeStats& s) {
  return {{"count", s.count}, {"mean_ms", s.mean_ms}, {"std_ms", s.std_ms}};
}

int run_plan_bench_command(const CommonOptions& common, const PlanBenchCli& o) {
  const Config config = common.load();
  experiments::PlanBenchOptions options;
  options.grids = parse_list(o.grid, "--grid");
  options.aps_percent = parse_list(o.aps, "--aps");
  for (int g : options.grids) {
    if (g < 1 || g > 40) throw InputError(fmt::format("--grid: expected N in 1..40, got {}", g));
  }
  for (int f : options.aps_percent) {
    if (f < 0 || f >= 100) throw InputError(fmt::format("--aps: expected percentages in 0..99, got {}", f));
  }
  if (o.runs < 1) throw InputError(fmt::format("--runs: expected an integer >= 1, got {}", o.runs));
  options.runs = o.runs;
  options.seed = o.seed;
  options.encoding = reasoner::encoding_from_string(o.encoding);
  options.reasoner = config.reasoner;
  if (!common.json) {
    fmt::print("plan-bench: encoding {}, {} runs per cell, objective {}, deadline {} ms, heap {}\n",
               o.encoding, o.runs, to_string(config.reasoner.objective), config.reasoner.deadline_ms,
               allocator_name());
    fmt::print("{:>3} {:>4} {:>18} {:>18} {:>18} {:>6}\n", "N", "f%", "plan ms", "re-plan B ms",
               "re-plan C ms", "cut");
  }
  auto cell = [](const experiments::TimeStats& s) {
    return s.count == 0 ? std::string("-") : fmt::format("{:.3f} ± {:.3f}", s.mean_ms, s.std_ms);
  };
  const auto rows = experiments::run_plan_bench(options, [&](const experiments::PlanBenchRow& r) {
    if (!common.json) {
      fmt::print("{:>3} {:>4} {:>18} {:>18} {:>18} {:>6}\n", r.grid, r.aps_percent, cell(r.plan),
                 cell(r.replan_lateral), cell(r.replan_regrasp), r.not_optimal);
      std::fflush(stdout);
    }
  });
  if (common.json) {
    nlohmann::json out{
        {"encoding", o.encoding}, {"runs", o.runs}, {"seed", o.seed}, {"rows", nlohmann::json::array()}};
    for (const auto& r : rows) {
      out["rows"].push_back({{"grid", r.grid},
                             {"aps", r.aps_percent},
                             {"plan_ms_mean", r.plan.mean_ms},
                             {"plan_ms_std", r.plan.std_ms},
                             {"replan_lateral_ms_mean", r.replan_lateral.mean_ms},
                             {"replan_lateral_ms_std", r.replan_lateral.std_ms},
                             {"replan_regrasp_ms_mean", r.replan_regrasp.mean_ms},
                             {"replan_regrasp_ms_std", r.replan_regrasp.std_ms},
                             {"replans_measured", r.replan_lateral.count},
                             {"lateral_moves", r.lateral_moves},
                             {"ground_ms_mean", r.ground.mean_ms},
                             {"solve_ms_mean", r.solve.mean_ms},
                             {"not_optimal", r.not_optimal},
                             {"no_plan", r.no_plan},
                             {"plan", stats_json(r.plan)}});
    }
    fmt::print("{}\n", out.dump());
  }
  for (const auto& r : rows) {
    if (r.no_plan > 0) return kExitNoSuccess;
  }
  return kExitOk;
}

}  // namespace

void add_plan_bench_command(CLI::App& app, Handler& handler) {
  auto common = std::make_shared<CommonOptions>();
  auto options = std::make_shared<PlanBenchCli>();
  CLI::App* command = app.add_subcommand("plan-bench", "The Table I planning benchmark");
  add_common_options(*command, *common);
  command->add_option("--grid", options->grid, "Grid sizes N: a range 5-10 or a list 5,7")
      ->capture_default_str();
  command->add_option("--aps", options->aps, "AP percentages f")->capture_default_str();
  command->add_option("--runs", options->runs, "Random contexts per (N, f)")->capture_default_str();
  command->add_option("--encoding", options->encoding, "fras or paper")->capture_default_str();
  command->add_option("--seed", options->seed, "Seed of the random ROI and APs")
      ->check(seed_check())
      ->capture_default_str();
  command->callback([&handler, common, options] {
    handler = [common, options] { return run_plan_bench_command(*common, *options); };
  });
}

}  // namespace fras::cli
