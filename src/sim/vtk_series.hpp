#pragma once
/// ParaView time series of the simulation: one VTU per written tick plus a PVD collection that
/// is rewritten after every tick, so the folder is loadable at any moment (`fras sim --vtk DIR`).

#include "sim/simulation.hpp"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace fras::sim {

class VtkSeriesWriter {
 public:
  /// Creates `directory` if needed; files are `<stem>_NNNNN.vtu` and `<stem>.pvd`.
  /// @throws InputError if the folder cannot be created.
  explicit VtkSeriesWriter(std::filesystem::path directory, std::string stem = "tissue");

  /// Writes the current state at time `time_s`: points in mm (current positions), tets, and
  /// point data displacement_mm, reaction_force_N (Dirichlet nodes), support_force_N and
  /// node_kind (0 free, 1 AP, 2 grasped by psm1, 3 grasped by psm2).
  /// @returns the path of the VTU written.
  std::filesystem::path write(const TissueSimulation& simulation, double time_s);

  const std::filesystem::path& pvd_path() const { return pvd_; }

 private:
  std::filesystem::path directory_;
  std::string stem_;
  std::filesystem::path pvd_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace fras::sim
