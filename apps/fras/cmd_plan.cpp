// fras plan --context FILE.lp [--explain] [--json]: the task reasoner's plan for an exported
// context (docs/architecture.md, "Command line"). The same files plan alike with `clingo asp/*.lp FILE.lp`.

#include "command.hpp"
#include "common_options.hpp"
#include "core/errors.hpp"
#include "reasoner/reasoner.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <memory>
#include <sstream>

namespace fras::cli {
namespace {

struct PlanOptions {
  std::string context_path;
  bool explain = false;
  std::string encoding = "fras";
};

int run_plan(const CommonOptions& common, const PlanOptions& o) {
  const Config config = common.load();
  std::ifstream in(o.context_path);
  if (!in) throw InputError(fmt::format("{}: cannot read the context file", o.context_path));
  std::stringstream text;
  text << in.rdbuf();
  reasoner::Reasoner reasoner(config.reasoner, reasoner::encoding_from_string(o.encoding));
  Plan plan;
  try {
    plan = reasoner.plan_asp(text.str());
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", o.context_path, e.what()));
  }
  if (o.explain) {
    for (const std::string& line : plan.explanation) fmt::print("{}\n", line);
  } else if (plan.status == PlanStatus::no_plan) {
    fmt::print("no plan: {}\n", plan.reason);
  } else {
    for (const Action& a : plan.actions) fmt::print("{}\n", action_atom(a));
  }
  if (!common.json)
    fmt::print("plan: {:.2f} ms (ground {:.2f}, solve {:.2f}), {}\n", plan.total_ms, plan.ground_ms,
               plan.solve_ms, plan.optimal ? "optimal" : "not proven optimal");
  if (common.json) {
    nlohmann::json actions = nlohmann::json::array();
    for (const Action& a : plan.actions) {
      nlohmann::json row = nlohmann::json::array({to_string(a.kind), arm_name(a.arm)});
      if (a.block) row.push_back(block_term(*a.block));
      row.push_back(a.step);
      actions.push_back(row);
    }
    nlohmann::json out{{"context", o.context_path},
                       {"encoding", o.encoding},
                       {"status", plan.status == PlanStatus::found          ? "found"
                                  : plan.status == PlanStatus::goal_reached ? "goal_reached"
                                                                            : "no_plan"},
                       {"reason", plan.reason},
                       {"actions", actions},
                       {"reasons", nlohmann::json::array()},
                       {"objective", plan.objective},
                       {"optimal", plan.optimal},
                       {"horizon", plan.horizon},
                       {"plan_ms", plan.total_ms},
                       {"ground_ms", plan.ground_ms},
                       {"solve_ms", plan.solve_ms},
                       {"explanation", plan.explanation},
                       {"atoms", plan.atoms}};
    for (const Action& a : plan.actions) out["reasons"].push_back(a.reason);
    fmt::print("{}\n", out.dump());
  }
  return plan.status == PlanStatus::no_plan ? kExitNoSuccess : kExitOk;
}

}  // namespace

void add_plan_command(CLI::App& app, Handler& handler) {
  auto common = std::make_shared<CommonOptions>();
  auto options = std::make_shared<PlanOptions>();
  CLI::App* command = app.add_subcommand("plan", "Plan for an exported context with the ASP task reasoner");
  add_common_options(*command, *common);
  command
      ->add_option("--context", options->context_path, "Context file (facts, as written by the episode loop)")
      ->required();
  command->add_flag("--explain", options->explain,
                    "Print the context in words and each action with its reason");
  command
      ->add_option("--encoding", options->encoding, "Knowledge base: fras (asp/*.lp) or paper (asp/baseline)")
      ->capture_default_str();
  command->callback(
      [&handler, common, options] { handler = [common, options] { return run_plan(*common, *options); }; });
}

}  // namespace fras::cli
