// fras sim: grasp the top surface at (X, Y) mm and lift vertically in 1 mm steps, printing the
// tool force per step (docs/architecture.md, "Command line").

#include "command.hpp"
#include "common_options.hpp"
#include "core/errors.hpp"
#include "sim/mesh/mesh.hpp"
#include "sim/mesh/mesh_io.hpp"
#include "sim/simulation.hpp"
#include "sim/vtk_series.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

namespace fras::cli {
namespace {

struct SimOptions {
  CommonOptions common;
  std::string grasp;
  double lift_mm = 0.0;
  std::string mesh;
  std::string vtk;
  std::vector<std::string> aps;
};

std::pair<double, double> parse_xy(const std::string& text, const char* option) {
  std::istringstream in(text);
  double x = 0.0, y = 0.0;
  char comma = 0;
  if (!(in >> x >> comma >> y) || comma != ',' || !(in >> std::ws).eof() || !std::isfinite(x) ||
      !std::isfinite(y)) {
    throw InputError(fmt::format("{} {}: expected X,Y in mm (e.g. 10,-20)", option, text));
  }
  return {x, y};
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t mid = values.size() / 2;
  return values.size() % 2 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

/// What each tick of the lift reports, for --json.
struct LiftSeries {
  std::vector<double> heights_mm, tool_force_n, max_node_force_n, max_ap_force_n, tick_ms;
  std::vector<int> newton_iterations;

  nlohmann::json json() const {
    nlohmann::json out;
    out["heights_mm"] = heights_mm;
    out["tool_force_N"] = tool_force_n;
    out["max_node_force_N"] = max_node_force_n;
    out["max_ap_force_N"] = max_ap_force_n;
    out["newton_iters"] = newton_iterations;
    out["tick_ms"] = tick_ms;
    out["tick_ms_median"] = median(tick_ms);
    return out;
  }
};

/// The height of the top-surface node nearest to the grasp point (gx, gy): where the tip starts.
/// @throws InputError when no top node lies within grasp.capture_radius_mm, naming the nearest.
double grasp_height_mm(const sim::TetMesh& mesh, double gx, double gy, const std::string& grasp,
                       double capture_radius_mm) {
  double tip_z = 0.0, best = 1e300;
  for (int v : mesh.top_nodes) {
    const Vec3& p = mesh.rest_mm[static_cast<std::size_t>(v)];
    const double d = std::hypot(p.x() - gx, p.y() - gy);
    if (d < best) {
      best = d;
      tip_z = p.z();
    }
  }
  // A grasp point off the tissue would lift nothing and report zero forces as if that were a result.
  if (best > capture_radius_mm) {
    const Vec3* nearest = nullptr;
    for (int v : mesh.top_nodes) {
      const Vec3& p = mesh.rest_mm[static_cast<std::size_t>(v)];
      if (std::hypot(p.x() - gx, p.y() - gy) == best) nearest = &p;
    }
    throw InputError(fmt::format(
        "--grasp {}: no tissue within grasp.capture_radius_mm = {:g} mm; the nearest top-surface node is at "
        "({:.1f}, {:.1f}) mm, {:.1f} mm away",
        grasp, capture_radius_mm, nearest ? nearest->x() : 0.0, nearest ? nearest->y() : 0.0, best));
  }
  return tip_z;
}

int run_sim(const SimOptions& options) {
  Config config = options.common.load();
  const auto [gx, gy] = parse_xy(options.grasp, "--grasp");
  // 1 mm per tick: the upper bound keeps a mistyped height from running for hours.
  constexpr double kMaxLiftMm = 500.0;
  if (!(options.lift_mm > 0.0) || !(options.lift_mm <= kMaxLiftMm)) {
    throw InputError(
        fmt::format("--lift {}: expected a height in (0, {:g}] mm", options.lift_mm, kMaxLiftMm));
  }
  const std::string mesh_path = options.mesh.empty() ? config.tissue.mesh : options.mesh;
  sim::TetMesh mesh = mesh_path.empty() ? sim::make_box_mesh(config.tissue) : sim::read_mesh(mesh_path);
  std::vector<sim::AttachmentDisc> discs;
  for (const auto& ap : options.aps) {
    const auto [ax, ay] = parse_xy(ap, "--ap");
    discs.push_back({Vec3(ax, ay, 0.0), config.attachments.patch_radius_mm});
  }
  const int nodes = mesh.node_count(), tets = mesh.tet_count();
  // The tip starts on the top surface: at (X, Y) and the height of the nearest top node.
  const double tip_z = grasp_height_mm(mesh, gx, gy, options.grasp, config.grasp.capture_radius_mm);
  sim::TissueSimulation simulation(config, std::move(mesh), discs);
  std::optional<sim::VtkSeriesWriter> vtk;
  if (!options.vtk.empty()) vtk.emplace(options.vtk);
  const Arm arm = gy >= 0.0 ? Arm::psm1 : Arm::psm2;  // PSM1 on the +y side (§III-A)
  const Vec3 start(gx, gy, tip_z);
  std::array<Vec3, 2> tips{start, start};
  // Settle under gravity on the support or the APs, then grasp; a tissue that nothing else holds
  // is grasped at rest and settles hanging from the tool.
  const bool held = config.tissue.support || !simulation.attachment_nodes().empty();
  if (held) simulation.step(tips);
  const int captured = simulation.grasp(arm, start);
  if (captured == 0) {
    throw InputError(fmt::format("--grasp {}: the grasp at ({:.1f}, {:.1f}, {:.1f}) mm captured no node",
                                 options.grasp, gx, gy, tip_z));
  }
  if (!held) simulation.step(tips);
  if (vtk) vtk->write(simulation, 0.0);
  fmt::print(
      "fras sim: {} nodes, {} tets, {} APs; {} grasps ({:.1f}, {:.1f}, {:.1f}) mm: {} nodes captured\n",
      nodes, tets, simulation.attachment_nodes().size(), arm_name(arm), gx, gy, tip_z, captured);
  const int steps = static_cast<int>(std::ceil(options.lift_mm - 1e-9));
  LiftSeries series;
  fmt::print("{:>10} {:>14} {:>14} {:>12} {:>8} {:>9} {:>10}\n", "height_mm", "tool_force_N", "max_node_N",
             "max_ap_N", "newton", "halvings", "tick_ms");
  for (int k = 1; k <= steps; ++k) {
    const double h = std::min(static_cast<double>(k), options.lift_mm);
    tips[static_cast<std::size_t>(arm_index(arm))] = start + Vec3(0.0, 0.0, h);
    const sim::TickResult r = simulation.step(tips);
    series.heights_mm.push_back(h);
    series.tool_force_n.push_back(r.tool_force_n[static_cast<std::size_t>(arm_index(arm))]);
    series.max_node_force_n.push_back(r.max_node_force_n);
    series.max_ap_force_n.push_back(r.max_ap_force_n);
    series.newton_iterations.push_back(r.newton_iterations);
    series.tick_ms.push_back(r.wall_ms);
    fmt::print("{:>10.1f} {:>14.5f} {:>14.5f} {:>12.5f} {:>8d} {:>9d} {:>10.2f}\n", h,
               series.tool_force_n.back(), r.max_node_force_n, r.max_ap_force_n, r.newton_iterations,
               r.halvings, r.wall_ms);
    if (vtk) vtk->write(simulation, static_cast<double>(k) * config.motion.tick_s);
  }
  const double factor_ms = simulation.time_factorization_ms();
  fmt::print("fras sim: median tick {:.2f} ms, one numeric factorisation {:.2f} ms\n", median(series.tick_ms),
             factor_ms);
  if (vtk) fmt::print("fras sim: ParaView series in {}\n", vtk->pvd_path().string());
  if (options.common.json) {
    nlohmann::json out = series.json();
    out["factor_ms"] = factor_ms;
    out["nodes"] = nodes;
    out["tets"] = tets;
    out["captured_nodes"] = captured;
    out["weight_N"] = simulation.weight_n();
    fmt::print("{}\n", out.dump());
  }
  return kExitOk;
}

}  // namespace

void add_sim_command(CLI::App& app, Handler& handler) {
  auto options = std::make_shared<SimOptions>();
  CLI::App* command = app.add_subcommand("sim", "Grasp the tissue at a point and lift it (FE simulation)");
  add_common_options(*command, options->common);
  command->add_option("--grasp", options->grasp, "Grasp point X,Y on the top surface, mm")->required();
  command->add_option("--lift", options->lift_mm, "Lift height, mm (1 mm per tick)")->required();
  command->add_option("--mesh", options->mesh,
                      "Tetrahedral mesh (.msh, .vtk, .vtu); default: the box of tissue.*");
  command->add_option("--vtk", options->vtk, "Write a VTU + PVD time series for ParaView into this folder");
  command->add_option("--ap", options->aps,
                      "Attachment point X,Y mm (repeatable; radius attachments.patch_radius_mm)");
  command->callback([&handler, options] { handler = [options] { return run_sim(*options); }; });
}

}  // namespace fras::cli
