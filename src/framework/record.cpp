#include "framework/record.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>

namespace fras::framework {

namespace {

nlohmann::json vec(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json action_json(const Action& a) {
  nlohmann::json j = {{"name", to_string(a.kind)}, {"arm", arm_name(a.arm)}, {"step", a.step}};
  if (a.block) j["block"] = {a.block->i, a.block->j};
  return j;
}

/// Rounds to `digits` decimals so that the record does not carry 17 digits of round-off.
double rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(value * scale) / scale;
}

nlohmann::json vec_rounded(const Vec3& v, int digits) {
  return {rounded(v.x(), digits), rounded(v.y(), digits), rounded(v.z(), digits)};
}

constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64(const std::vector<std::uint8_t>& bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 2 < bytes.size(); k += 3) {
    const std::uint32_t v =
        (std::uint32_t{bytes[k]} << 16) | (std::uint32_t{bytes[k + 1]} << 8) | bytes[k + 2];
    out += kBase64[(v >> 18) & 63];
    out += kBase64[(v >> 12) & 63];
    out += kBase64[(v >> 6) & 63];
    out += kBase64[v & 63];
  }
  if (k < bytes.size()) {
    const bool two = k + 1 < bytes.size();
    const std::uint32_t v = (std::uint32_t{bytes[k]} << 16) | (two ? std::uint32_t{bytes[k + 1]} << 8 : 0);
    out += kBase64[(v >> 18) & 63];
    out += kBase64[(v >> 12) & 63];
    out += two ? kBase64[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

const char* plan_status(const Plan& plan) {
  switch (plan.status) {
    case PlanStatus::found: return "found";
    case PlanStatus::goal_reached: return "goal_reached";
    case PlanStatus::no_plan: return "no_plan";
  }
  return "?";
}

/// The look-ahead's predicted candidates of a planning call (the predictive strategy), best first
/// (highest predicted visibility, then least force): block, trajectory, predicted visibility and
/// force, whether it is predicted to expose the ROI (> δ) and whether the plan pulls it.
nlohmann::json predictions_json(const Context& context, const Plan& plan) {
  nlohmann::json out = nlohmann::json::array();
  for (const Prediction& p : context.predictions_best_first()) {
    const bool chosen = std::any_of(plan.actions.begin(), plan.actions.end(), [&p](const Action& a) {
      return a.kind == ActionKind::pull && a.block == p.block && a.trajectory == p.trajectory;
    });
    out.push_back({{"block", {p.block.i, p.block.j}},
                   {"trajectory", to_string(p.trajectory)},
                   {"visible_pct", p.visible_pct},
                   {"force_N", p.force_centi_n / 100.0},
                   {"exposes", context.predicted_to_expose(p)},
                   {"chosen", chosen}});
  }
  return out;
}

}  // namespace

TopSurface top_surface(const sim::TetMesh& mesh) {
  TopSurface surface;
  surface.nodes = mesh.top_nodes;
  std::sort(surface.nodes.begin(), surface.nodes.end());
  std::vector<int> vertex_of(mesh.rest_mm.size(), -1);
  for (std::size_t v = 0; v < surface.nodes.size(); ++v)
    vertex_of[static_cast<std::size_t>(surface.nodes[v])] = static_cast<int>(v);

  // Each tet's four faces, keyed by their sorted nodes; a face seen once is on the boundary.
  struct Face {
    std::array<int, 3> nodes;  ///< oriented outward
    int count = 0;
  };
  std::map<std::array<int, 3>, Face> faces;
  for (const std::array<int, 4>& tet : mesh.tets) {
    for (int opposite = 0; opposite < 4; ++opposite) {
      std::array<int, 3> f{};
      for (int k = 0, n = 0; k < 4; ++k)
        if (k != opposite) f[static_cast<std::size_t>(n++)] = tet[static_cast<std::size_t>(k)];
      const Vec3& a = mesh.rest_mm[static_cast<std::size_t>(f[0])];
      const Vec3 normal = (mesh.rest_mm[static_cast<std::size_t>(f[1])] - a)
                              .cross(mesh.rest_mm[static_cast<std::size_t>(f[2])] - a);
      if (normal.dot(mesh.rest_mm[static_cast<std::size_t>(tet[static_cast<std::size_t>(opposite)])] - a) > 0)
        std::swap(f[1], f[2]);
      std::array<int, 3> key = f;
      std::sort(key.begin(), key.end());
      Face& face = faces[key];
      face.nodes = f;
      ++face.count;
    }
  }
  for (const auto& [key, face] : faces) {
    if (face.count != 1) continue;
    const Vec3& a = mesh.rest_mm[static_cast<std::size_t>(face.nodes[0])];
    const Vec3 normal = (mesh.rest_mm[static_cast<std::size_t>(face.nodes[1])] - a)
                            .cross(mesh.rest_mm[static_cast<std::size_t>(face.nodes[2])] - a);
    if (normal.norm() <= 0 || normal.z() / normal.norm() <= 0.7) continue;
    std::array<int, 3> triangle{};
    bool on_top = true;
    for (std::size_t k = 0; k < 3; ++k) {
      triangle[k] = vertex_of[static_cast<std::size_t>(face.nodes[k])];
      on_top = on_top && triangle[k] >= 0;
    }
    if (on_top) surface.triangles.push_back(triangle);
  }
  double extent_mm = 0.0;
  for (int node : surface.nodes) {
    surface.rest_mm.push_back(mesh.rest_mm[static_cast<std::size_t>(node)]);
    extent_mm = std::max(extent_mm, mesh.rest_mm[static_cast<std::size_t>(node)].cwiseAbs().maxCoeff());
  }
  // int16 steps: 0.01 mm, coarser only for a tissue so large that ±2× its extent would not fit.
  surface.quantum_mm = std::max(0.01, 2.0 * extent_mm / 32767.0);
  return surface;
}

std::string encode_surface(const TopSurface& surface, const std::vector<Vec3>& positions_mm) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(surface.nodes.size() * 6);
  for (int node : surface.nodes) {
    const Vec3& p = positions_mm[static_cast<std::size_t>(node)];
    for (int k = 0; k < 3; ++k) {
      const double steps = std::clamp(std::round(p[k] / surface.quantum_mm), -32767.0, 32767.0);
      const auto value = static_cast<std::uint16_t>(static_cast<std::int16_t>(steps));
      bytes.push_back(static_cast<std::uint8_t>(value & 0xff));
      bytes.push_back(static_cast<std::uint8_t>(value >> 8));
    }
  }
  return base64(bytes);
}

std::vector<int> surface_vertices(const TopSurface& surface, const std::vector<int>& nodes) {
  std::vector<int> vertices;
  for (int node : nodes) {
    const auto it = std::lower_bound(surface.nodes.begin(), surface.nodes.end(), node);
    if (it != surface.nodes.end() && *it == node)
      vertices.push_back(static_cast<int>(it - surface.nodes.begin()));
  }
  return vertices;
}

std::string start_line(const Config& c, ScenarioKind s, const Environment& e, int nodes, int tets) {
  nlohmann::json aps = nlohmann::json::array();
  for (const AttachmentPatch& p : e.attachments) {
    aps.push_back(
        {{"block", {p.block.i, p.block.j}}, {"centre_mm", vec(p.centre_mm)}, {"radius_mm", p.radius_mm}});
  }
  nlohmann::json j{{"type", "start"},
                   {"version", kRecordVersion},
                   {"scenario", to_string(s)},
                   {"seed", e.seed},
                   {"roi_mm", vec(e.roi_mm)},
                   {"attachments", aps},
                   {"nodes", nodes},
                   {"tets", tets},
                   {"grid", c.awareness.grid},
                   {"tick_s", c.motion.tick_s},
                   {"force_limit_N", c.force.limit_n},
                   {"visibility_threshold", c.awareness.visibility_threshold},
                   {"tissue_size_mm", c.tissue.size_mm},
                   {"environment", describe(e)}};
  return j.dump();
}

std::string mesh_line(const TopSurface& surface, const std::string& positions) {
  std::vector<double> vertices;
  vertices.reserve(surface.rest_mm.size() * 3);
  for (const Vec3& p : surface.rest_mm)
    for (int k = 0; k < 3; ++k) vertices.push_back(rounded(p[k], 4));
  std::vector<int> triangles;
  triangles.reserve(surface.triangles.size() * 3);
  for (const auto& t : surface.triangles) triangles.insert(triangles.end(), t.begin(), t.end());
  return nlohmann::json{{"type", "mesh"},
                        {"vertices_mm", vertices},
                        {"triangles", triangles},
                        {"quantum_mm", surface.quantum_mm},
                        {"surface", positions}}
      .dump();
}

std::string plan_line(double t_s, const std::string& trigger, const Context& context,
                      const std::string& words, const Plan& plan) {
  nlohmann::json actions = nlohmann::json::array();
  for (const Action& a : plan.actions) actions.push_back(action_json(a));
  nlohmann::json blocks = nlohmann::json::array();
  for (const BlockFacts& b : context.blocks) {
    blocks.push_back({{"block", {b.id.i, b.id.j}},
                      {"point_mm", vec_rounded(b.point_mm, 2)},
                      {"fixed", b.fixed},
                      {"above_roi", b.above_roi},
                      {"reachable_by", b.reachable_by ? arm_name(*b.reachable_by) : ""},
                      {"failed", b.failed}});
  }
  nlohmann::json arms = nlohmann::json::array();
  for (const ArmFacts& a : context.arms) {
    arms.push_back({{"closed_gripper", a.closed_gripper},
                    {"at", a.at ? nlohmann::json{a.at->i, a.at->j} : nlohmann::json()},
                    {"in_hand", a.in_hand ? nlohmann::json{a.in_hand->i, a.in_hand->j} : nlohmann::json()},
                    {"max_height", a.max_height},
                    {"moved", a.moved}});
  }
  return nlohmann::json{{"type", "plan"},
                        {"t_s", t_s},
                        {"trigger", trigger},
                        {"context_asp", context_to_asp(context, 1000000)},
                        {"context_text", words},
                        {"blocks", blocks},
                        {"arms", arms},
                        {"visibility", context.visibility},
                        {"status", plan_status(plan)},
                        {"reason", plan.reason},
                        {"actions", actions},
                        {"explanation", plan.explanation},
                        {"predictions", predictions_json(context, plan)},
                        {"objective", plan.objective},
                        {"optimal", plan.optimal},
                        {"plan_ms", plan.total_ms}}
      .dump();
}

std::string action_start_line(double t_s, const Action& action, const Vec3& target_mm) {
  return nlohmann::json{
      {"type", "action_start"}, {"t_s", t_s}, {"action", action_json(action)}, {"target_mm", vec(target_mm)}}
      .dump();
}

std::string action_end_line(double t_s, const Action& action, const std::string& outcome) {
  return nlohmann::json{
      {"type", "action_end"}, {"t_s", t_s}, {"action", action_json(action)}, {"outcome", outcome}}
      .dump();
}

std::string tick_line(const TickRecord& t, const std::string& surface_positions,
                      const std::array<std::vector<int>, 2>& grasped, bool with_grasped) {
  nlohmann::json j{{"type", "tick"},
                   {"tick", t.tick},
                   {"t_s", t.t_s},
                   {"tip_mm", {vec(t.tip_mm[0]), vec(t.tip_mm[1])}},
                   {"jaw_deg", t.jaw_deg},
                   {"tool_force_N", t.tool_force_n},
                   {"max_node_force_N", t.max_node_force_n},
                   {"visibility", t.visibility},
                   {"action", t.action},
                   {"action_progress", t.action_progress},
                   {"lift_mm", t.lift_mm},
                   {"newton_iterations", t.newton_iterations},
                   {"sim_ms", t.sim_ms},
                   {"context_id", t.context_id}};
  if (!surface_positions.empty()) j["surface"] = surface_positions;
  if (with_grasped) j["grasped"] = {grasped[0], grasped[1]};
  return j.dump();
}

std::string end_line(const EpisodeResult& result) {
  return "{\"type\":\"end\",\"result\":" + to_json(result, false) + "}";
}

namespace {

/// Why `j` (one line of type `type`) is not as fras writes it, in what the console reads of it
/// (console::Console::replay and its /api/state): the field and the JSON type it must have, or
/// "" when it is fine. Fields the console does not read are not checked.
std::string misshapen_field(const std::string& type, const nlohmann::json& j) {
  using Kind = bool (nlohmann::json::*)() const noexcept;
  struct Field {
    const char* name;
    Kind is;
    const char* what;
  };
  auto first_wrong = [&j](std::initializer_list<Field> fields) -> std::string {
    for (const Field& f : fields) {
      if (j.contains(f.name) && !(j[f.name].*f.is)())
        return fmt::format("\"{}\" must be {}, found {}", f.name, f.what, j[f.name].type_name());
    }
    return "";
  };
  const Field t_s{"t_s", &nlohmann::json::is_number, "a number"};
  const Field visibility{"visibility", &nlohmann::json::is_number, "a number"};
  if (type == "tick") {
    std::string wrong = first_wrong({{"tick", &nlohmann::json::is_number_integer, "an integer"},
                                     t_s,
                                     visibility,
                                     {"action", &nlohmann::json::is_string, "a string"},
                                     {"action_progress", &nlohmann::json::is_number, "a number"},
                                     {"tool_force_N", &nlohmann::json::is_array, "an array of two numbers"}});
    if (wrong.empty() && j.contains("tool_force_N")) {
      const nlohmann::json& force = j["tool_force_N"];
      if (force.size() != 2 || !force[0].is_number() || !force[1].is_number())
        wrong = fmt::format("\"tool_force_N\" must be an array of two numbers, found {}",
                            force.dump().substr(0, 40));
    }
    return wrong;
  }
  if (type == "plan") {
    return first_wrong({t_s,
                        visibility,
                        {"trigger", &nlohmann::json::is_string, "a string"},
                        {"status", &nlohmann::json::is_string, "a string"},
                        {"context_text", &nlohmann::json::is_string, "a string"},
                        {"context_asp", &nlohmann::json::is_string, "a string"},
                        {"actions", &nlohmann::json::is_array, "an array"},
                        {"explanation", &nlohmann::json::is_array, "an array"}});
  }
  if (type == "end" && j.contains("result")) {
    if (!j["result"].is_object())
      return fmt::format("\"result\" must be an object, found {}", j["result"].type_name());
    if (j["result"].contains("end_reason") && !j["result"]["end_reason"].is_string())
      return fmt::format("\"result\".\"end_reason\" must be a string, found {}",
                         j["result"]["end_reason"].type_name());
  }
  return "";
}

}  // namespace

std::vector<std::string> read_record(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open the record", path.string()));
  return read_record(in, path.string());
}

std::vector<std::string> read_record(std::istream& in, const std::string& name) {
  std::vector<std::string> lines;
  std::string line;
  std::string last_type;
  std::size_t number = 0, last_number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    last_number = number;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception&) {
      throw InputError(fmt::format("{}:{}: not a JSON line of a fras record{}", name, number,
                                   in.peek() == EOF ? " (the record was cut short)" : ""));
    }
    if (!j.is_object() || !j.contains("type") || !j["type"].is_string())
      throw InputError(fmt::format("{}:{}: expected a JSON object with a \"type\"", name, number));
    last_type = j["type"].get<std::string>();
    if (lines.empty()) {
      if (last_type != "start")
        throw InputError(fmt::format("{}:{}: expected the start line of a fras record, found \"{}\"", name,
                                     number, last_type.substr(0, 40)));
      if (!j.contains("version") || !j["version"].is_number_integer())
        throw InputError(fmt::format(
            "{}:{}: record written by an older fras (format 1, no \"version\"); this fras reads version {}: "
            "record it again with fras run --record",
            name, number, kRecordVersion));
      if (j["version"] != kRecordVersion)
        throw InputError(fmt::format("{}:{}: record format version {}, this fras reads version {}", name,
                                     number, j["version"].dump(), kRecordVersion));
    }
    if (const std::string wrong = misshapen_field(last_type, j); !wrong.empty())
      throw InputError(fmt::format("{}:{}: {} line: {}", name, number, last_type, wrong));
    lines.push_back(std::move(line));
  }
  if (lines.empty())
    throw InputError(fmt::format("{}: empty record, expected a fras run --record file", name));
  if (last_type != "end")
    throw InputError(fmt::format("{}:{}: the record was cut short: its last line is \"{}\", expected \"end\"",
                                 name, last_number, last_type.substr(0, 40)));
  return lines;
}

}  // namespace fras::framework
