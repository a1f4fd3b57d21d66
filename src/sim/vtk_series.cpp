#include "sim/vtk_series.hpp"

#include "core/errors.hpp"
#include "sim/mesh/mesh_io.hpp"

#include <fmt/format.h>

#include <fstream>

namespace fras::sim {

VtkSeriesWriter::VtkSeriesWriter(std::filesystem::path directory, std::string stem)
    : directory_(std::move(directory)), stem_(std::move(stem)) {
  std::error_code error;
  std::filesystem::create_directories(directory_, error);
  if (error || !std::filesystem::is_directory(directory_)) {
    throw InputError(
        fmt::format("--vtk {}: cannot create the folder ({})", directory_.string(), error.message()));
  }
  pvd_ = directory_ / (stem_ + ".pvd");
}

std::filesystem::path VtkSeriesWriter::write(const TissueSimulation& simulation, double time_s) {
  const std::string name = fmt::format("{}_{:05d}.vtu", stem_, entries_.size());
  const std::filesystem::path path = directory_ / name;
  std::ofstream out(path);
  if (!out) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
  const auto positions = simulation.positions_mm();
  const auto& rest = simulation.rest_positions_mm();
  const auto& reactions = simulation.reaction_forces_n();
  const auto support = simulation.support_forces_n();
  const auto& mesh = simulation.mesh();
  std::vector<int> kind(positions.size(), 0);
  for (int v : simulation.attachment_nodes()) kind[static_cast<std::size_t>(v)] = 1;
  for (Arm arm : kArms) {
    for (int v : simulation.grasped_nodes(arm)) kind[static_cast<std::size_t>(v)] = 2 + arm_index(arm);
  }
  const auto vectors = [&](const char* label, const auto& value) {
    out << "<DataArray type=\"Float64\" Name=\"" << label
        << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < positions.size(); ++i) {
      const Vec3 v = value(i);
      out << fmt::format("{:.9g} {:.9g} {:.9g}\n", v.x(), v.y(), v.z());
    }
    out << "</DataArray>\n";
  };
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
         "byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << positions.size() << "\" NumberOfCells=\""
      << mesh.tets.size() << "\">\n<PointData Vectors=\"displacement_mm\">\n";
  vectors("displacement_mm", [&](std::size_t i) { return Vec3(positions[i] - rest[i]); });
  vectors("reaction_force_N", [&](std::size_t i) { return reactions[i]; });
  vectors("support_force_N", [&](std::size_t i) { return support[i]; });
  out << "<DataArray type=\"Int32\" Name=\"node_kind\" format=\"ascii\">\n";
  for (int k : kind) out << k << "\n";
  out << "</DataArray>\n</PointData>\n<Points>\n";
  vectors("position_mm", [&](std::size_t i) { return positions[i]; });
  out << "</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  detail::write_vtu_cells_and_close(out, mesh);
  if (!out) throw InputError(fmt::format("{}: write failed", path.string()));
  out.close();

  entries_.emplace_back(time_s, name);
  std::ofstream pvd(pvd_);
  if (!pvd) throw InputError(fmt::format("{}: cannot open for writing", pvd_.string()));
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n"
      << "<Collection>\n";
  for (const auto& [t, file] : entries_) {
    pvd << fmt::format("<DataSet timestep=\"{:.6g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, file);
  }
  pvd << "</Collection>\n</VTKFile>\n";
  return path;
}

}  // namespace fras::sim
