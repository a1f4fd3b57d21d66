#pragma once
/// Helpers shared by the simulator's test files: a small tissue configuration and the lowest point
/// of the tissue (what the support checks read).

#include "core/config.hpp"
#include "sim/simulation.hpp"

#include <algorithm>

namespace fras::sim::test_support {

/// The default configuration on an x_mm × y_mm × 5 mm tissue, solved on one thread.
inline Config small_config(double x_mm = 40.0, double y_mm = 40.0) {
  Config c;
  c.tissue.size_mm = {x_mm, y_mm, 5.0};
  c.solver.threads = 1;
  return c;
}

/// The lowest z of the deformed tissue, mm.
inline double lowest_z_mm(const TissueSimulation& s) {
  double low = 1e300;
  for (const auto& p : s.positions_mm()) low = std::min(low, p.z());
  return low;
}

}  // namespace fras::sim::test_support
