#pragma once
// An episode's observer calls without an episode: what the console's tests feed a Console.

#include "console/console.hpp"
#include "framework/scenario.hpp"

#include <nlohmann/json.hpp>

namespace fras::console::testing {

inline Plan two_step_plan() {
  Plan plan;
  plan.status = PlanStatus::found;
  plan.optimal = true;
  Action reach;
  reach.kind = ActionKind::reach;
  reach.arm = Arm::psm1;
  reach.block = BlockId{2, 3};
  reach.step = 0;
  Action grasp = reach;
  grasp.kind = ActionKind::grasp;
  grasp.step = 1;
  plan.actions = {reach, grasp};
  plan.explanation = {"psm1 grasps (2,3): farthest from the APs"};
  return plan;
}

/// on_start and one planning call.
inline void start_episode(Console& console) {
  Config config;
  const framework::Environment environment = framework::make_environment(config, 2);
  console.on_start(config, framework::ScenarioKind::standard, environment, 100, 300);
  Context context;
  context.grid = 1;
  context.blocks.push_back(BlockFacts{});
  console.on_plan(0.0, "initial plan", context, "the ROI is hidden\n", two_step_plan());
}

inline framework::TickRecord tick(int k) {
  framework::TickRecord record;
  record.tick = k;
  record.t_s = 0.05 * k;
  record.tool_force_n = {0.1 * k, 0.0};
  record.visibility = 0.01 * k;
  record.action = "reach(psm1,b(2,3))";
  return record;
}

inline nlohmann::json state(const Console& console) {
  return nlohmann::json::parse(console.state_json());
}

}  // namespace fras::console::testing
