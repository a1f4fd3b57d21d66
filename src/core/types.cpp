#include "core/types.hpp"

#include <fmt/format.h>

namespace fras {

std::string block_term(BlockId block) {
  return fmt::format("b({},{})", block.i, block.j);
}
std::string block_label(BlockId block) {
  return fmt::format("({},{})", block.i, block.j);
}

}  // namespace fras
