#include "framework/step.hpp"

#include <fmt/format.h>

namespace fras::framework {

EpisodeEnd roi_exposed() {
  return {EndKind::roi_exposed, "ROI exposed"};
}
EpisodeEnd no_plan(const std::string& why) {
  return {EndKind::no_plan, "no plan: " + why};
}
EpisodeEnd no_executable_action() {
  return {EndKind::no_executable, "no executable action left (the knowledge base allows none)"};
}
EpisodeEnd replan_limit(int max_replans) {
  return {EndKind::replan_limit, fmt::format("re-plan limit ({}) reached", max_replans)};
}
EpisodeEnd safe_stop_end(const std::string& why) {
  return {EndKind::safe_stop, "safe stop: " + why};
}
EpisodeEnd aborted_end() {
  return {EndKind::aborted, "aborted by the supervisor"};
}
EpisodeEnd time_limit(double max_episode_s) {
  return {EndKind::time_limit, fmt::format("time limit: {:g} s of simulated time reached", max_episode_s)};
}
EpisodeEnd step_limit(int max_steps) {
  return {EndKind::step_limit, fmt::format("step limit: {} steps reached", max_steps)};
}

EpisodeEnd ended_by_caller(const std::string& why) {
  return {EndKind::aborted, why.empty() ? std::string("ended by the caller") : why};
}

std::optional<EpisodeEnd> agent_step_end(const StepOutcome& outcome, bool roi_visible,
                                         const std::function<bool()>& any_executable, int steps,
                                         int max_steps) {
  if (outcome.end && outcome.end->kind == EndKind::safe_stop) return outcome.end;
  if (roi_visible) return roi_exposed();
  if (outcome.end) return outcome.end;
  if (!any_executable()) return no_executable_action();
  if (steps >= max_steps) return step_limit(max_steps);
  return std::nullopt;
}

}  // namespace fras::framework
