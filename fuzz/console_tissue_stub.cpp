// The console's fuzz target never attaches a tissue to its Console (console.cpp reads the top
// surface only after Console::attach), so the three TissueSimulation members console.cpp refers
// to are defined here to stop instead of linking the whole FE simulation into the fuzz build.

#include "sim/simulation.hpp"

#include <cstdlib>

namespace fras::sim {

std::vector<Vec3> TissueSimulation::positions_mm() const {
  std::abort();
}
const TetMesh& TissueSimulation::mesh() const {
  std::abort();
}
const std::vector<int>& TissueSimulation::grasped_nodes(Arm) const {
  std::abort();
}

}  // namespace fras::sim
