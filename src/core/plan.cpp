#include "core/plan.hpp"

#include <fmt/format.h>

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

std::string action_atom(const Action& action) {
  if (action.block) {
    return fmt::format("{}({},{},{})", to_string(action.kind), arm_name(action.arm),
                       block_term(*action.block), action.step);
  }
  return fmt::format("{}({},{})", to_string(action.kind), arm_name(action.arm), action.step);
}

}  // namespace fras
