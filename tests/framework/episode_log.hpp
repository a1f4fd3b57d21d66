#pragma once
// What an end-to-end test reads of an episode: every planning call (trigger, context, plan) and
// every action the loop started, in order.

#include "framework/episode.hpp"

#include <string>
#include <vector>

namespace fras::framework {

class EpisodeLog final : public EpisodeObserver {
 public:
  void on_plan(double, const std::string& trigger, const Context& context, const std::string&,
               const Plan& plan) override {
    triggers.push_back(trigger);
    contexts.push_back(context);
    plans.push_back(plan);
  }
  void on_action_start(double, const Action& action, const Vec3&) override { started.push_back(action); }
  /// The kinds of the actions started, in order.
  std::vector<ActionKind> started_kinds() const {
    std::vector<ActionKind> out;
    for (const Action& a : started) out.push_back(a.kind);
    return out;
  }
  std::vector<std::string> triggers;
  std::vector<Context> contexts;
  std::vector<Plan> plans;
  std::vector<Action> started;
};

}  // namespace fras::framework
