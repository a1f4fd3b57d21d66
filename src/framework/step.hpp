#pragma once
/// One action of an episode as its callers see it: the FRAS loop (Episode::run), the Python
/// environment and the console run the same step (Episode::step) and read the same end reasons,
/// so that an episode ends alike whoever chooses the actions.

#include "core/plan.hpp"

#include <functional>
#include <optional>
#include <string>

namespace fras::framework {

/// Why an episode ended. success: the ROI is exposed. The others are failures; time_limit and
/// step_limit cut an episode short (Gymnasium's truncation), the rest end it in a terminal state.
enum class EndKind {
  roi_exposed,    ///< the ROI is visible (Alg. 2: visibility > δ)
  no_plan,        ///< the reasoner found no plan (no admissible grasp, nothing within the horizon)
  no_executable,  ///< nothing the knowledge base allows is left to do (an agent's episode)
  replan_limit,   ///< reasoner.max_replans re-plans without exposure
  safe_stop,      ///< the safety monitor stopped the arms (a hazard, a failed FE solve)
  aborted,        ///< the supervisor aborted
  time_limit,     ///< the episode's simulated time ran out
  step_limit,     ///< an agent's step limit
};

struct EpisodeEnd {
  EndKind kind = EndKind::roi_exposed;
  std::string reason;  ///< the end reason in words: "ROI exposed", "safe stop: ...", ...
  bool success() const { return kind == EndKind::roi_exposed; }
  /// Cut short by a limit rather than ended in a terminal state (Gymnasium's truncated).
  bool truncated() const { return kind == EndKind::time_limit || kind == EndKind::step_limit; }
  /// Ended in a terminal state (Gymnasium's terminated): success or a failure that is no limit.
  bool terminated() const { return !truncated(); }
};

/// The end reasons, in the words of the trace, the record and `fras run --json`.
EpisodeEnd roi_exposed();
EpisodeEnd no_plan(const std::string& why);
EpisodeEnd no_executable_action();
EpisodeEnd replan_limit(int max_replans);
EpisodeEnd safe_stop_end(const std::string& why);
EpisodeEnd aborted_end();
EpisodeEnd time_limit(double max_episode_s);
EpisodeEnd step_limit(int max_steps);
/// An episode its caller ends (RetractionEnv.result() before the episode ended): `why`, or
/// "ended by the caller".
EpisodeEnd ended_by_caller(const std::string& why);

/// What one action did (Episode::step).
struct StepOutcome {
  /// Why the action stopped short or missed its expected effect (the loop's re-plan trigger:
  /// the force limit, a refused target, a grasp that captured nothing, ...); nullopt when it had
  /// its expected effect.
  std::optional<std::string> failure;
  std::string outcome;  ///< how it ended in words: failure, or "done", "done: ROI exposed ..."
  int ticks = 0;        ///< control ticks it ran
  /// The largest force the force limit compares with ε on the acting arm during the step, N, and
  /// whether that force reached ε while rising above its value at the step's start: force the
  /// action itself caused, not force another arm (or this one, before) was already holding.
  double max_force_n = 0.0;
  bool caused_force_limit = false;
  /// The episode ended with this step: a safe stop, an abort or the time limit. Exposure is not
  /// decided here: the loop asks the reasoner (an empty plan), an agent reads the context.
  std::optional<EpisodeEnd> end;
};

/// How an agent's step ended the episode, if it did: the step's safe stop, else the ROI exposed
/// (`roi_visible`: situation awareness after the step), else the step's own end (an abort, the
/// time limit), else nothing executable left (`any_executable`, asked only then), else the step
/// limit (`steps` taken of `max_steps`). An agent (the Python environment) chooses the actions
/// itself; the loop (Episode::run) instead ends when the reasoner finds the goal reached.
std::optional<EpisodeEnd> agent_step_end(const StepOutcome& outcome, bool roi_visible,
                                         const std::function<bool()>& any_executable, int steps,
                                         int max_steps);

}  // namespace fras::framework
