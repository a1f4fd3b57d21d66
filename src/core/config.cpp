#include "core/config.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace fras {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// One setting: its dotted key, how to read it from a YAML node into the Config, and how to
/// write it back. The table below is the single source of truth for keys, types and ranges.
struct Field {
  std::string key;
  std::string expected;  ///< "a number in [0, 1]", for error messages
  std::function<void(Config&, const YAML::Node&, const std::string& where)> read;
  std::function<void(const Config&, YAML::Emitter&)> write;
};

[[noreturn]] void fail(const std::string& where, const std::string& key, const std::string& what) {
  throw InputError(fmt::format("{}: {}: {}", where, key, what));
}

double as_number(const YAML::Node& node, const std::string& where, const std::string& key,
                 const std::string& expected) {
  if (!node.IsScalar()) fail(where, key, "expected " + expected);
  const std::string text = node.Scalar();
  double value = 0.0;
  try {
    std::size_t used = 0;
    value = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    fail(where, key, fmt::format("expected {}, got '{}'", expected, text));
  }
  if (!std::isfinite(value)) fail(where, key, fmt::format("expected {}, got '{}'", expected, text));
  return value;
}

std::string describe_range(double lo, double hi, bool lo_open, bool hi_open) {
  if (hi == kInf) return fmt::format("a number {} {}", lo_open ? ">" : ">=", lo);
  return fmt::format("a number in {}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
}

/// A number as the shortest text that reads back as the same double (fmt's "{}"): 0.3, not the
/// 17 significant digits (0.29999999999999999) that yaml-cpp's emitter writes for a double.
std::string shortest(double value) {
  return fmt::format("{}", value);
}

template <typename Member>
Field number_field(std::string key, Member member, double lo, double hi, bool lo_open = false,
                   bool hi_open = false) {
  const std::string expected = describe_range(lo, hi, lo_open, hi_open);
  Field f;
  f.key = key;
  f.expected = expected;
  f.read = [=](Config& c, const YAML::Node& n, const std::string& where) {
    const double v = as_number(n, where, key, expected);
    if (v < lo || v > hi || (lo_open && v == lo) || (hi_open && v == hi)) {
      fail(where, key, fmt::format("expected {}, got {}", expected, n.Scalar()));
    }
    member(c) = v;
  };
  f.write = [=](const Config& c, YAML::Emitter& e) { e << shortest(member(c)); };
  return f;
}

/// A physical parameter: a number in [lo, hi], the range `why` justifies (in the error line, so that
/// a value off by orders of magnitude says what fras accepts and why instead of running for minutes).
template <typename Member>
Field physical_field(std::string key, Member member, double lo, double hi, const std::string& why) {
  Field f = number_field(key, member, lo, hi);
  const std::string expected = f.expected + " (" + why + ")";
  f.expected = expected;
  f.read = [=](Config& c, const YAML::Node& n, const std::string& where) {
    const double v = as_number(n, where, key, expected);
    if (v < lo || v > hi) fail(where, key, fmt::format("expected {}, got {}", expected, n.Scalar()));
    member(c) = v;
  };
  return f;
}

template <typename Member>
Field integer_field(std::string key, Member member, long long lo, long long hi) {
  const std::string expected = hi == std::numeric_limits<long long>::max()
                                   ? fmt::format("an integer >= {}", lo)
                                   : fmt::format("an integer in [{}, {}]", lo, hi);
  Field f;
  f.key = key;
  f.expected = expected;
  f.read = [=](Config& c, const YAML::Node& n, const std::string& where) {
    const double v = as_number(n, where, key, expected);
    if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
      fail(where, key, fmt::format("expected {}, got {}", expected, n.Scalar()));
    }
    member(c) = static_cast<std::remove_reference_t<decltype(member(c))>>(v);
  };
  f.write = [=](const Config& c, YAML::Emitter& e) { e << member(c); };
  return f;
}

template <typename Member>
Field bool_field(std::string key, Member member) {
  Field f;
  f.key = key;
  f.expected = "true or false";
  f.read = [=](Config& c, const YAML::Node& n, const std::string& where) {
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
      fail(where, key,
           fmt::format("expected true or false, got '{}'", n.IsScalar() ? n.Scalar() : "a collection"));
    }
    member(c) = v;
  };
  f.write = [=](const Config& c, YAML::Emitter& e) { e << member(c); };
  return f;
}

template <typename Member>
Field string_field(std::string key, Member member) {
  Field f;
  f.key = key;
  f.expected = "a string";
  f.read = [=](Config& c, const YAML::Node& n, const std::string& where) {
    if (!n.IsScalar()) fail(where, key, "expected a string");
    member(c) = n.Scalar();
  };
  f.write = [=](const Config& c, YAML::Emitter& e) { e << YAML::DoubleQuoted << member(c); };
  return f;
}

template <typename Enum, typename Member>
Field enum_field(std::string key, Member member, std::vector<std::pair<std::string, Enum>> names) {
  std::string expected = "one of";
  for (std::size_t i = 0; i < names.size(); ++i) expected += (i ? ", " : " ") + names[i].first;
  Field f;
  f.key = key;
  f.expected = expected;
  f.read = [=](Config& c, const YAML::Node& n, const std::string& where) {
    if (n.IsScalar()) {
      for (const auto& [name, value] : names) {
        if (n.Scalar() == name) {
          member(c) = value;
          return;
        }
      }
    }
    fail(where, key,
         fmt::format("expected {}, got '{}'", expected, n.IsScalar() ? n.Scalar() : "a collection"));
  };
  f.write = [=](const Config& c, YAML::Emitter& e) { e << to_string(member(c)); };
  return f;
}

#define FRAS_MEMBER(path) \
  [](auto& c) -> auto& {  \
    return c.path;        \
  }

/// tissue.size_mm: three lengths of 1 mm to 1 m (a tissue flap under a laparoscope, not a building).
Field tissue_size_field() {
  Field size;
  size.key = "tissue.size_mm";
  size.expected = "a list of 3 numbers in [1, 1000] (x, y, z in mm: a tissue of 1 mm to 1 m)";
  size.read = [expected = size.expected](Config& c, const YAML::Node& n, const std::string& where) {
    if (!n.IsSequence() || n.size() != 3) fail(where, "tissue.size_mm", "expected " + expected);
    for (std::size_t i = 0; i < 3; ++i) {
      const double v = as_number(n[i], where, "tissue.size_mm", expected);
      if (v < 1 || v > 1000) fail(where, "tissue.size_mm", fmt::format("expected {}, got {}", expected, v));
      c.tissue.size_mm[i] = v;
    }
  };
  size.write = [](const Config& c, YAML::Emitter& e) {
    e << YAML::Flow << YAML::BeginSeq << shortest(c.tissue.size_mm[0]) << shortest(c.tissue.size_mm[1])
      << shortest(c.tissue.size_mm[2]) << YAML::EndSeq;
  };
  return size;
}

/// tissue.*, attachments.* and roi.*: the simulated tissue, its attachment points and the ROI.
void add_tissue_fields(std::vector<Field>& f) {
  f.push_back(tissue_size_field());
  f.push_back(number_field("tissue.element_mm", FRAS_MEMBER(tissue.element_mm), 0.1, kInf));
  f.push_back(integer_field("tissue.layers", FRAS_MEMBER(tissue.layers), 1, 64));
  f.push_back(string_field("tissue.mesh", FRAS_MEMBER(tissue.mesh)));
  f.push_back(integer_field("tissue.max_nodes", FRAS_MEMBER(tissue.max_nodes), 8, 100000000));
  f.push_back(enum_field<MaterialModel>("tissue.material", FRAS_MEMBER(tissue.material),
                                        {{"stvk", MaterialModel::stvk},
                                         {"neo_hookean", MaterialModel::neo_hookean},
                                         {"corotated", MaterialModel::corotated}}));
  // The physical ranges (README, "Physical ranges"): what soft tissue and its surroundings span.
  f.push_back(physical_field("tissue.young_modulus_kpa", FRAS_MEMBER(tissue.young_modulus_kpa), 0.1, 5000,
                             "kPa: soft tissue spans about 0.1 kPa (brain, fat) to a few MPa (cartilage)"));
  f.push_back(
      physical_field("tissue.poisson_ratio", FRAS_MEMBER(tissue.poisson_ratio), 0, 0.49,
                     "soft tissue is nearly incompressible, 0.4-0.49; nearer 0.5 linear tetrahedra lock"));
  f.push_back(physical_field("tissue.density_kg_m3", FRAS_MEMBER(tissue.density_kg_m3), 500, 2500,
                             "kg/m^3: soft tissue is 900-1100, bone about 2000"));
  f.push_back(physical_field("tissue.gravity_m_s2", FRAS_MEMBER(tissue.gravity_m_s2), 0, 100,
                             "m/s^2: 0 (weightless) to about 10 g"));
  f.push_back(bool_field("tissue.support", FRAS_MEMBER(tissue.support)));
  f.push_back(number_field("attachments.fraction", FRAS_MEMBER(attachments.fraction), 0, 1));
  f.push_back(
      number_field("attachments.patch_radius_mm", FRAS_MEMBER(attachments.patch_radius_mm), 0, kInf, true));
  f.push_back(enum_field<AttachmentModel>("attachments.model", FRAS_MEMBER(attachments.model),
                                          {{"bottom", AttachmentModel::bottom},
                                           {"through", AttachmentModel::through},
                                           {"spring", AttachmentModel::spring}}));
  f.push_back(physical_field("attachments.spring_stiffness_n_m",
                             FRAS_MEMBER(attachments.spring_stiffness_n_m), 10, 1e6,
                             "N/m per disc: softer barely carries the tissue's weight, stiffer holds as a "
                             "fixed AP does (attachments.model: bottom)"));
  f.push_back(number_field("roi.margin_mm", FRAS_MEMBER(roi.margin_mm), 0, kInf));
  f.push_back(number_field("roi.attachment_clearance_mm", FRAS_MEMBER(roi.attachment_clearance_mm), 0, kInf));
}

/// awareness.*, force.*, grasp.* and motion.*: situation awareness, the force limit, the grasp and the arms'
/// motion.
void add_task_fields(std::vector<Field>& f) {
  f.push_back(integer_field("awareness.grid", FRAS_MEMBER(awareness.grid), 2, 64));
  f.push_back(
      number_field("awareness.visibility_threshold", FRAS_MEMBER(awareness.visibility_threshold), 0, 1));
  f.push_back(
      number_field("awareness.close_radius_mm", FRAS_MEMBER(awareness.close_radius_mm), 0, kInf, true));
  f.push_back(enum_field<ClosePoints>("awareness.close_points", FRAS_MEMBER(awareness.close_points),
                                      {{"top", ClosePoints::top}, {"all", ClosePoints::all}}));
  f.push_back(number_field("awareness.jaw_closed_deg", FRAS_MEMBER(awareness.jaw_closed_deg), 0, 180, true));
  f.push_back(number_field("awareness.at_radius_mm", FRAS_MEMBER(awareness.at_radius_mm), 0, kInf, true));
  f.push_back(enum_field<MoveTarget>("awareness.move_target", FRAS_MEMBER(awareness.move_target),
                                     {{"block_point", MoveTarget::block_point}, {"roi", MoveTarget::roi}}));
  f.push_back(number_field("force.limit_n", FRAS_MEMBER(force.limit_n), 0, kInf));
  f.push_back(bool_field("force.guard_move", FRAS_MEMBER(force.guard_move)));
  f.push_back(number_field("force.move_guard_fraction", FRAS_MEMBER(force.move_guard_fraction), 0, 10));
  f.push_back(enum_field<ForceMeasure>("force.measure", FRAS_MEMBER(force.measure),
                                       {{"tool", ForceMeasure::tool},
                                        {"max_node", ForceMeasure::max_node},
                                        {"ap_reaction", ForceMeasure::ap_reaction}}));
  f.push_back(number_field("grasp.capture_radius_mm", FRAS_MEMBER(grasp.capture_radius_mm), 0, kInf, true));
  f.push_back(enum_field<GraspModel>("grasp.model", FRAS_MEMBER(grasp.model),
                                     {{"rigid", GraspModel::rigid}, {"spring", GraspModel::spring}}));
  f.push_back(physical_field("grasp.spring_stiffness_n_m", FRAS_MEMBER(grasp.spring_stiffness_n_m), 10, 1e6,
                             "N/m: softer lets the tissue slip centimetres out of the jaws, stiffer holds "
                             "as a rigid grasp does (grasp.model: rigid)"));
  f.push_back(number_field("motion.pull_height_mm", FRAS_MEMBER(motion.pull_height_mm), 0, kInf, true));
  f.push_back(number_field("motion.speed_mm_s", FRAS_MEMBER(motion.speed_mm_s), 0, kInf, true));
  f.push_back(number_field("motion.accel_mm_s2", FRAS_MEMBER(motion.accel_mm_s2), 0, kInf, true));
  f.push_back(number_field("motion.safe_height_mm", FRAS_MEMBER(motion.safe_height_mm), 0, kInf));
  // At least 10 ms: an episode ends at 600 s of simulated time, so at most 60 000 ticks.
  f.push_back(number_field("motion.tick_s", FRAS_MEMBER(motion.tick_s), 0.01, 10));
  f.push_back(number_field("motion.jaw_time_s", FRAS_MEMBER(motion.jaw_time_s), 0, 60, true));
  f.push_back(bool_field("motion.stop_at_exposure", FRAS_MEMBER(motion.stop_at_exposure)));
}

/// reasoner.* and solver.*: the task planner and the FE solver.
void add_reasoner_and_solver_fields(std::vector<Field>& f) {
  f.push_back(enum_field<Objective>("reasoner.objective", FRAS_MEMBER(reasoner.objective),
                                    {{"clearance", Objective::clearance}, {"paper", Objective::paper}}));
  f.push_back(
      number_field("reasoner.clearance_cap_mm", FRAS_MEMBER(reasoner.clearance_cap_mm), 0, kInf, true));
  // At most an hour: the deadline becomes a std::chrono time point, which larger values overflow.
  f.push_back(number_field("reasoner.deadline_ms", FRAS_MEMBER(reasoner.deadline_ms), 0, 3.6e6, true));
  f.push_back(integer_field("reasoner.max_replans", FRAS_MEMBER(reasoner.max_replans), 0, 100));
  f.push_back(bool_field("reasoner.ignore_aps_first_grasp", FRAS_MEMBER(reasoner.ignore_aps_first_grasp)));
  f.push_back(integer_field("reasoner.max_horizon", FRAS_MEMBER(reasoner.max_horizon), 1, 100));
  f.push_back(bool_field("reasoner.prepare_ahead", FRAS_MEMBER(reasoner.prepare_ahead)));
  f.push_back(enum_field<Strategy>("reasoner.strategy", FRAS_MEMBER(reasoner.strategy),
                                   {{"paper", Strategy::paper}, {"predictive", Strategy::predictive}}));
  f.push_back(integer_field("reasoner.lookahead_k", FRAS_MEMBER(reasoner.lookahead_k), 1, 64));
  f.push_back(bool_field("reasoner.lookahead_widen", FRAS_MEMBER(reasoner.lookahead_widen)));
  f.push_back(enum_field<PredictionChoice>(
      "reasoner.prediction_choice", FRAS_MEMBER(reasoner.prediction_choice),
      {{"least_force", PredictionChoice::least_force}, {"most_visible", PredictionChoice::most_visible}}));
  f.push_back(
      number_field("reasoner.lookahead_element_mm", FRAS_MEMBER(reasoner.lookahead_element_mm), 0, kInf));
  f.push_back(number_field("reasoner.lookahead_tick_s", FRAS_MEMBER(reasoner.lookahead_tick_s), 0, 10));
  f.push_back(number_field("solver.tolerance", FRAS_MEMBER(solver.tolerance), 0, 1, true));
  f.push_back(
      integer_field("solver.max_newton_iterations", FRAS_MEMBER(solver.max_newton_iterations), 1, 1000));
  f.push_back(integer_field("solver.max_halvings", FRAS_MEMBER(solver.max_halvings), 0, 30));
  f.push_back(bool_field("solver.dynamic", FRAS_MEMBER(solver.dynamic)));
  f.push_back(number_field("solver.dt_s", FRAS_MEMBER(solver.dt_s), 0, 10, true));
  f.push_back(integer_field("solver.threads", FRAS_MEMBER(solver.threads), 0, 1024));
  f.push_back(integer_field("solver.tick_budget_newton_iterations",
                            FRAS_MEMBER(solver.tick_budget_newton_iterations), 1, 10000000));
  f.push_back(number_field("solver.tick_budget_s", FRAS_MEMBER(solver.tick_budget_s), 0, 86400, true));
}

/// safety.* and faults.*: the safety monitor and the injected faults.
void add_safety_fields(std::vector<Field>& f) {
  f.push_back(bool_field("safety.react", FRAS_MEMBER(safety.react)));
  f.push_back(
      number_field("safety.force_limit_factor", FRAS_MEMBER(safety.force_limit_factor), 0, 100, true));
  f.push_back(integer_field("safety.force_ticks", FRAS_MEMBER(safety.force_ticks), 0, 100));
  f.push_back(number_field("safety.stale_s", FRAS_MEMBER(safety.stale_s), 0, 60, true));
  f.push_back(number_field("safety.tear_strain", FRAS_MEMBER(safety.tear_strain), 0, 100));
  f.push_back(
      number_field("safety.tip_speed_max_mm_s", FRAS_MEMBER(safety.tip_speed_max_mm_s), 0, kInf, true));
  f.push_back(number_field("safety.rcm_tolerance_mm", FRAS_MEMBER(safety.rcm_tolerance_mm), 0, kInf, true));
  f.push_back(number_field("safety.workspace_margin_mm", FRAS_MEMBER(safety.workspace_margin_mm), 0, kInf));
  f.push_back(number_field("safety.workspace_floor_mm", FRAS_MEMBER(safety.workspace_floor_mm), 0, kInf));
  f.push_back(
      number_field("safety.workspace_ceiling_mm", FRAS_MEMBER(safety.workspace_ceiling_mm), 0, kInf, true));
  f.push_back(number_field("faults.force_noise_n", FRAS_MEMBER(faults.force_noise_n), 0, 1000));
  f.push_back(number_field("faults.force_bias_n", FRAS_MEMBER(faults.force_bias_n), -1000, 1000));
  f.push_back(number_field("faults.force_dropout", FRAS_MEMBER(faults.force_dropout), 0, 1));
  f.push_back(integer_field("faults.force_latency_ticks", FRAS_MEMBER(faults.force_latency_ticks), 0, 1000));
  f.push_back(number_field("faults.force_invalid", FRAS_MEMBER(faults.force_invalid), 0, 1));
  f.push_back(number_field("faults.kinematics_noise_mm", FRAS_MEMBER(faults.kinematics_noise_mm), 0, 1000));
  f.push_back(integer_field("faults.kinematics_latency_ticks", FRAS_MEMBER(faults.kinematics_latency_ticks),
                            0, 1000));
  f.push_back(number_field("faults.grasp_slip_n", FRAS_MEMBER(faults.grasp_slip_n), 0, kInf));
  f.push_back(number_field("faults.deadline_miss", FRAS_MEMBER(faults.deadline_miss), 0, 1));
  f.push_back(number_field("faults.fe_nonconvergence", FRAS_MEMBER(faults.fe_nonconvergence), 0, 1));
  f.push_back(number_field("faults.arm_fault", FRAS_MEMBER(faults.arm_fault), 0, 1));
  f.push_back(number_field("faults.link_drop", FRAS_MEMBER(faults.link_drop), 0, 1));
  f.push_back(number_field("faults.link_delay_s", FRAS_MEMBER(faults.link_delay_s), 0, 10));
  f.push_back(number_field("faults.link_freeze", FRAS_MEMBER(faults.link_freeze), 0, 1));
}

/// A list of three numbers (a tissue-frame vector).
template <typename Member>
Field vec3_field(std::string key, Member member, const char* what) {
  Field f;
  f.key = key;
  f.expected = fmt::format("a list of 3 numbers ({})", what);
  f.read = [key, member, expected = f.expected](Config& c, const YAML::Node& n, const std::string& where) {
    if (!n.IsSequence() || n.size() != 3) fail(where, key, "expected " + expected);
    for (std::size_t i = 0; i < 3; ++i) member(c)[i] = as_number(n[i], where, key, expected);
  };
  f.write = [member](const Config& c, YAML::Emitter& e) {
    e << YAML::Flow << YAML::BeginSeq << shortest(member(c)[0]) << shortest(member(c)[1])
      << shortest(member(c)[2]) << YAML::EndSeq;
  };
  return f;
}

/// robot.*: where the arms are and, over ROS, each arm's namespace, registration and link checks.
void add_robot_fields(std::vector<Field>& f) {
  f.push_back(enum_field<RobotBackend>("robot.backend", FRAS_MEMBER(robot.backend),
                                       {{"simulated", RobotBackend::simulated}, {"ros", RobotBackend::ros}}));
  const std::array<const char*, 2> names{"psm1", "psm2"};
  for (std::size_t a = 0; a < names.size(); ++a) {
    const std::string arm = fmt::format("robot.arms.{}.", names[a]);
    f.push_back(string_field(
        arm + "namespace", [a](auto& c) -> auto& { return c.robot.arms[a].ros_namespace; }));
    f.push_back(vec3_field(
        arm + "base_in_tissue.translation_mm",
        [a](auto& c) -> auto& { return c.robot.arms[a].base_translation_mm; }, "x, y, z in mm"));
    f.push_back(vec3_field(
        arm + "base_in_tissue.rotation_rpy_deg",
        [a](auto& c) -> auto& { return c.robot.arms[a].base_rotation_rpy_deg; },
        "roll, pitch, yaw in degrees"));
  }
  f.push_back(number_field("robot.connect_timeout_s", FRAS_MEMBER(robot.connect_timeout_s), 0, 60, true));
  f.push_back(number_field("robot.ready_timeout_s", FRAS_MEMBER(robot.ready_timeout_s), 0, 600, true));
  f.push_back(number_field("robot.reading_timeout_s", FRAS_MEMBER(robot.reading_timeout_s), 0, 60, true));
  f.push_back(number_field("robot.stale_s", FRAS_MEMBER(robot.stale_s), 0, 60, true));
  f.push_back(number_field("robot.tracking_mm", FRAS_MEMBER(robot.tracking_mm), 0, kInf, true));
}

/// Every key of the config, in the order of the YAML files and `fras config --dump`.
std::vector<Field> make_fields() {
  std::vector<Field> f;
  f.push_back(integer_field("seed", FRAS_MEMBER(seed), 0, std::numeric_limits<long long>::max()));
  add_tissue_fields(f);
  add_task_fields(f);
  add_reasoner_and_solver_fields(f);
  add_safety_fields(f);
  add_robot_fields(f);
  return f;
}

#undef FRAS_MEMBER

const std::vector<Field>& fields() {
  static const std::vector<Field> kFields = make_fields();
  return kFields;
}

const Field* find_field(const std::string& key) {
  for (const Field& f : fields()) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

bool is_group(const std::string& prefix) {
  for (const Field& f : fields()) {
    if (f.key.rfind(prefix + ".", 0) == 0) return true;
  }
  return false;
}

void read_map(Config& config, const YAML::Node& node, const std::string& prefix, const std::string& where) {
  for (const auto& item : node) {
    // A YAML complex key ("? a: b", a mapping or sequence as the key) or a null one has no name;
    // as<std::string>() would throw YAML::BadConversion (found by fuzz_config).
    if (!item.first.IsScalar()) {
      throw InputError(fmt::format("{}:{}: {}expected a setting name as the key, got a {}", where,
                                   item.first.Mark().line + 1, prefix.empty() ? "" : prefix + ": ",
                                   item.first.IsMap()        ? "mapping"
                                   : item.first.IsSequence() ? "sequence"
                                                             : "null"));
    }
    const std::string name = item.first.as<std::string>();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    if (const Field* field = find_field(key)) {
      field->read(config, item.second, where);
    } else if (is_group(key)) {
      if (!item.second.IsMap()) fail(where, key, "expected a mapping of settings");
      read_map(config, item.second, key, where);
    } else {
      fail(where, key, "unknown key");
    }
  }
}

void validate(const Config& c, const std::string& where) {
  if (2 * c.roi.margin_mm >= std::min(c.tissue.size_mm[0], c.tissue.size_mm[1])) {
    fail(where, "roi.margin_mm",
         fmt::format("expected less than half the smaller tissue side ({} mm), got {}",
                     0.5 * std::min(c.tissue.size_mm[0], c.tissue.size_mm[1]), c.roi.margin_mm));
  }
  if (c.tissue.mesh.empty() && c.tissue.element_mm > std::min(c.tissue.size_mm[0], c.tissue.size_mm[1])) {
    fail(where, "tissue.element_mm", "expected at most the smaller tissue side");
  }
  if (c.tissue.mesh.empty()) {
    // The box mesh's node count (sim/mesh/mesh.cpp: make_box_mesh), in double so that it cannot wrap.
    const auto cells = [&c](double side) { return std::max(1.0, std::round(side / c.tissue.element_mm)); };
    const double nodes =
        (cells(c.tissue.size_mm[0]) + 1) * (cells(c.tissue.size_mm[1]) + 1) * (c.tissue.layers + 1.0);
    if (nodes > c.tissue.max_nodes) {
      fail(where, "tissue.element_mm",
           fmt::format("the box mesh would have {:.0f} nodes, more than tissue.max_nodes = {}; expected "
                       "element_mm >= {:.2g} for this tissue (or raise tissue.max_nodes)",
                       nodes, c.tissue.max_nodes,
                       std::sqrt(c.tissue.size_mm[0] * c.tissue.size_mm[1] * (c.tissue.layers + 1.0) /
                                 c.tissue.max_nodes)));
    }
  }
}

}  // namespace

Config load_config(const std::filesystem::path& path, const std::vector<std::string>& overrides,
                   const std::string& overrides_name) {
  Config config;
  const std::string where = path.empty() ? std::string("<defaults>") : path.string();
  if (!path.empty()) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(path.string());
    } catch (const YAML::BadFile&) {
      throw InputError(fmt::format("{}: cannot open config file", where));
    } catch (const YAML::Exception& e) {
      throw InputError(fmt::format("{}:{}: invalid YAML: {}", where, e.mark.line + 1, e.msg));
    }
    if (root.IsNull()) {
      // An empty file means all defaults.
    } else if (!root.IsMap()) {
      throw InputError(fmt::format("{}: expected a mapping of settings at the top level", where));
    } else {
      read_map(config, root, "", where);
    }
  }
  for (const std::string& assignment : overrides) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError(fmt::format("{} {}: expected key=value", overrides_name, assignment));
    }
    const std::string key = assignment.substr(0, eq);
    const Field* field = find_field(key);
    if (!field) throw InputError(fmt::format("{}: {}: unknown key", overrides_name, key));
    YAML::Node value;
    try {
      value = YAML::Load(assignment.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw InputError(fmt::format("{}: {}: expected {}, cannot parse '{}'", overrides_name, key,
                                   field->expected, assignment.substr(eq + 1)));
    }
    if (value.IsNull()) value = YAML::Node(std::string());
    field->read(config, value, overrides_name);
  }
  validate(config, overrides.empty() ? where : where + " (with " + overrides_name + ")");
  return config;
}

std::string dump_config(const Config& config) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  std::string group;
  for (const Field& f : fields()) {
    const auto dot = f.key.find('.');
    const std::string g = dot == std::string::npos ? "" : f.key.substr(0, dot);
    const std::string name = dot == std::string::npos ? f.key : f.key.substr(dot + 1);
    if (g != group) {
      if (!group.empty()) out << YAML::EndMap;
      if (!g.empty()) out << YAML::Key << g << YAML::Value << YAML::BeginMap;
      group = g;
    }
    out << YAML::Key << name << YAML::Value;
    f.write(config, out);
  }
  if (!group.empty()) out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

const char* to_string(MaterialModel model) {
  switch (model) {
    case MaterialModel::stvk: return "stvk";
    case MaterialModel::neo_hookean: return "neo_hookean";
    case MaterialModel::corotated: return "corotated";
  }
  return "?";
}
const char* to_string(ForceMeasure measure) {
  switch (measure) {
    case ForceMeasure::tool: return "tool";
    case ForceMeasure::max_node: return "max_node";
    case ForceMeasure::ap_reaction: return "ap_reaction";
  }
  return "?";
}
const char* to_string(AttachmentModel model) {
  switch (model) {
    case AttachmentModel::bottom: return "bottom";
    case AttachmentModel::through: return "through";
    case AttachmentModel::spring: return "spring";
  }
  return "?";
}
const char* to_string(GraspModel model) {
  return model == GraspModel::rigid ? "rigid" : "spring";
}
const char* to_string(ClosePoints points) {
  return points == ClosePoints::top ? "top" : "all";
}
const char* to_string(MoveTarget target) {
  return target == MoveTarget::roi ? "roi" : "block_point";
}

const char* to_string(RobotBackend backend) {
  return backend == RobotBackend::ros ? "ros" : "simulated";
}

const char* to_string(Strategy strategy) {
  return strategy == Strategy::paper ? "paper" : "predictive";
}

const char* to_string(PredictionChoice choice) {
  return choice == PredictionChoice::least_force ? "least_force" : "most_visible";
}

const char* to_string(Objective objective) {
  return objective == Objective::clearance ? "clearance" : "paper";
}

}  // namespace fras
