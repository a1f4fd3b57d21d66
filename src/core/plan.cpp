#include "core/plan.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <iterator>

namespace fras {

const char* to_string(ActionKind kind) {
  switch (kind) {
    case ActionKind::reach: return "reach";
    case ActionKind::grasp: return "grasp";
    case ActionKind::release: return "release";
    case ActionKind::pull: return "pull";
    case ActionKind::move: return "move";
  }
  return "?";
}

const char* to_string(ReplanKind kind) {
  switch (kind) {
    case ReplanKind::lateral: return "lateral";
    case ReplanKind::regrasp: return "regrasp";
    case ReplanKind::other: return "other";
  }
  return "?";
}

const char* to_string(PullTrajectory trajectory) {
  switch (trajectory) {
    case PullTrajectory::vertical: return "vertical";
    case PullTrajectory::tilt20: return "tilt20";
    case PullTrajectory::tilt40: return "tilt40";
    case PullTrajectory::pull_move: return "pull_move";
  }
  return "?";
}

PullTrajectory pull_trajectory_from_string(const std::string& name) {
  for (PullTrajectory trajectory : kPullTrajectories) {
    if (name == to_string(trajectory)) return trajectory;
  }
  throw InputError(
      fmt::format("pull trajectory: expected one of vertical, tilt20, tilt40, pull_move, got '{}'", name));
}

double tilt_deg(PullTrajectory trajectory) {
  switch (trajectory) {
    case PullTrajectory::tilt20: return 20.0;
    case PullTrajectory::tilt40: return 40.0;
    case PullTrajectory::vertical:
    case PullTrajectory::pull_move: return 0.0;
  }
  return 0.0;
}

std::string describe(PullTrajectory trajectory) {
  switch (trajectory) {
    case PullTrajectory::vertical: return "vertical pull";
    case PullTrajectory::tilt20:
    case PullTrajectory::tilt40:
      return fmt::format("pull tilted {:.0f}° away from the AP", tilt_deg(trajectory));
    case PullTrajectory::pull_move: return "pull then lateral move toward the ROI";
  }
  return "?";
}

std::string action_atom(const Action& action) {
  if (action.block) {
    return fmt::format("{}({},{},{})", to_string(action.kind), arm_name(action.arm),
                       block_term(*action.block), action.step);
  }
  return fmt::format("{}({},{})", to_string(action.kind), arm_name(action.arm), action.step);
}

ActionKind action_kind_from_string(const std::string& name) {
  for (ActionKind kind :
       {ActionKind::reach, ActionKind::grasp, ActionKind::release, ActionKind::pull, ActionKind::move}) {
    if (name == to_string(kind)) return kind;
  }
  throw InputError(
      fmt::format("action kind: expected one of reach, grasp, release, pull, move, got '{}'", name));
}

Arm arm_from_string(const std::string& name) {
  for (Arm arm : kArms) {
    if (name == arm_name(arm)) return arm;
  }
  throw InputError(fmt::format("arm: expected psm1 or psm2, got '{}'", name));
}

namespace {

/// A whole non-negative decimal integer, or nothing.
std::optional<int> parse_natural(const std::string& text) {
  int value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value < 0) return std::nullopt;
  return value;
}

}  // namespace

Action parse_action(const std::string& atom) {
  std::string text;
  std::copy_if(atom.begin(), atom.end(), std::back_inserter(text),
               [](unsigned char c) { return std::isspace(c) == 0; });
  if (!text.empty() && text.back() == '.') text.pop_back();
  const auto fail = [&](const std::string& what) {
    return InputError(fmt::format("action '{}': {}", atom, what));
  };
  const std::size_t open = text.find('(');
  if (open == std::string::npos || text.back() != ')')
    throw fail("expected kind(arm,b(i,j)), e.g. reach(psm2,b(2,3)), or release(arm)");
  Action action;
  try {
    action.kind = action_kind_from_string(text.substr(0, open));
  } catch (const InputError& e) {
    throw fail(e.what());
  }
  // The arguments: arm, then b(i,j) and/or the step, split at the commas outside b(...).
  std::vector<std::string> args(1);
  int depth = 0;
  for (char c : text.substr(open + 1, text.size() - open - 2)) {
    depth += c == '(' ? 1 : c == ')' ? -1 : 0;
    if (depth < 0) throw fail("unbalanced parentheses");
    if (c == ',' && depth == 0) {
      args.emplace_back();
    } else {
      args.back() += c;
    }
  }
  if (depth != 0) throw fail("unbalanced parentheses");
  if (args.size() > 3)
    throw fail(fmt::format("expected at most 3 arguments (arm, block, step), got {}", args.size()));
  try {
    action.arm = arm_from_string(args[0]);
  } catch (const InputError& e) {
    throw fail(e.what());
  }
  for (std::size_t k = 1; k < args.size(); ++k) {
    const std::string& arg = args[k];
    if (arg.size() > 3 && arg.compare(0, 2, "b(") == 0 && arg.back() == ')' && k == 1) {
      const std::string inner = arg.substr(2, arg.size() - 3);
      const std::size_t comma = inner.find(',');
      // 0 stands for "not a natural number" here: both are refused alike.
      const int i = parse_natural(inner.substr(0, comma)).value_or(0);
      const int j = comma == std::string::npos ? 0 : parse_natural(inner.substr(comma + 1)).value_or(0);
      if (i < 1 || j < 1) throw fail(fmt::format("block '{}': expected b(i,j) with integers i, j >= 1", arg));
      action.block = BlockId{i, j};
    } else if (const std::optional<int> step = parse_natural(arg); step && k == args.size() - 1) {
      action.step = *step;
    } else {
      throw fail(fmt::format("argument '{}': expected a block b(i,j) or a step (integer >= 0)", arg));
    }
  }
  if (action.kind != ActionKind::release && !action.block)
    throw fail(fmt::format("{} names a block: expected {}({},b(i,j))", to_string(action.kind),
                           to_string(action.kind), arm_name(action.arm)));
  return action;
}

}  // namespace fras
