#pragma once
/// The episode record (`fras run --record`, JSON lines) and the live stream of the supervisor's
/// console share one format: each line is one JSON object with a "type" —
///   start         version, scenario, seed, ROI, AP discs, grid, ε, δ, tick_s
///   mesh          (when the tissue is known) its top surface: rest vertices, triangles, and the
///                 current positions ("surface", see encode_surface)
///   plan          trigger, context (ASP facts and words), status, actions, explanation, timings
///   action_start, action_end, tick (tool tips, jaws, forces, visibility, action; and the top
///                 surface's positions when they changed: "surface", see encode_surface), end.
/// A record opens with its start line and closes with its end line; read_record rejects one that
/// does not (written by an older fras, or cut short).

#include "core/context.hpp"
#include "core/plan.hpp"
#include "framework/episode_result.hpp"
#include "framework/scenario.hpp"
#include "framework/trace.hpp"
#include "sim/mesh/mesh.hpp"

#include <array>
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

namespace fras::framework {

/// Version of the record format. 1 (no "version" field): fras before the console; 2: version,
/// δ, tissue size and the top surface (rest mesh in the start line, positions in the ticks).
inline constexpr int kRecordVersion = 2;

/// The tissue's upward-facing boundary: the faces of exactly one tet whose outward unit normal has
/// n_z > 0.7 (the rule of sim::assign_surfaces_by_normals), on the mesh's top nodes.
struct TopSurface {
  std::vector<int> nodes;                     ///< mesh node of each surface vertex (sorted)
  std::vector<std::array<int, 3>> triangles;  ///< surface vertex indices, counter-clockwise from +z
  std::vector<Vec3> rest_mm;                  ///< rest position of each vertex, tissue frame
  double quantum_mm = 0.01;                   ///< position step of encode_surface
};
TopSurface top_surface(const sim::TetMesh& mesh);

/// The surface vertices' positions (taken from all-node `positions_mm` by surface.nodes) as
/// little-endian int16 multiples of surface.quantum_mm, x y z per vertex, base64-encoded: 8 bytes
/// of text per vertex (0.01 mm steps up to ±327 mm on the default tissue).
std::string encode_surface(const TopSurface& surface, const std::vector<Vec3>& positions_mm);

/// The mesh node indices in `nodes` that lie on the surface, as surface vertex indices.
std::vector<int> surface_vertices(const TopSurface& surface, const std::vector<int>& nodes);

/// One line of each type (JSON, no trailing newline).
std::string start_line(const Config& config, ScenarioKind scenario, const Environment& environment, int nodes,
                       int tets);
/// `positions`: encode_surface of the tissue now.
std::string mesh_line(const TopSurface& surface, const std::string& positions);
std::string plan_line(double t_s, const std::string& trigger, const Context& context,
                      const std::string& words, const Plan& plan);
std::string action_start_line(double t_s, const Action& action, const Vec3& target_mm);
std::string action_end_line(double t_s, const Action& action, const std::string& outcome);
/// `surface_positions` from encode_surface ("" = unchanged, omitted); `grasped` are the surface
/// vertices each arm holds (written when `with_grasped`).
std::string tick_line(const TickRecord& tick, const std::string& surface_positions,
                      const std::array<std::vector<int>, 2>& grasped, bool with_grasped);
std::string end_line(const EpisodeResult& result);

/// Reads a record and checks that it is one this fras wrote whole: every line JSON with a
/// "type", the first a start line of version kRecordVersion, the last an end line, and the
/// fields the console reads of a line (console::Console::replay, /api/state) of the JSON type
/// fras writes them with.
/// @returns the lines, in order.
/// @throws InputError "<path>:<line>: ..." naming what is wrong (older version, cut short, bad JSON,
///         a field of the wrong type).
std::vector<std::string> read_record(const std::filesystem::path& path);
/// The same from a stream; `name` stands for the path in the errors.
std::vector<std::string> read_record(std::istream& in, const std::string& name);

}  // namespace fras::framework
