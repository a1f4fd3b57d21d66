#pragma once
/// Internals of the reasoner (reasoner.hpp): the context facts of an exported context file
/// (write_context_file) read back into a view, and the view's distance sums as facts.

#include "reasoner/explanation.hpp"

#include <string>

namespace fras::reasoner::detail {

/// The exported facts read back into a view (for the explanation and the externals): ground facts
/// only, grid(N) with N in 1..64 and every block of the grid. The caller holds clingo_mutex().
/// @throws InputError naming what is wrong (the line of a statement that is not a ground fact).
ContextView view_of_facts(const std::string& facts);

/// ap_distance_sum/2 lines for a view.
std::string ap_sum_facts(const ContextView& view);

}  // namespace fras::reasoner::detail
