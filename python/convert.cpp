#include "convert.hpp"

#include "core/data_dir.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <vector>

namespace fras::python {

namespace {

/// An integer in Python's sense: int or anything with __index__ (numpy's integers), not bool.
bool is_integer(const py::handle& value) {
  return PyIndex_Check(value.ptr()) != 0 && !py::isinstance<py::bool_>(value);
}

/// A Python value as the YAML text `--set key=value` would carry.
std::string yaml_value(const py::handle& value, const std::string& key) {
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    std::string text = "[";
    bool first = true;
    for (const py::handle item : value) {
      if (!first) text += ", ";
      text += yaml_value(item, key);
      first = false;
    }
    return text + "]";
  }
  if (is_integer(value))
    return py::str(py::int_(py::reinterpret_borrow<py::object>(value))).cast<std::string>();
  // Python's repr of a float (numpy's floats included) is the shortest text that reads back exactly.
  if (py::isinstance<py::float_>(value))
    return py::repr(py::float_(py::reinterpret_borrow<py::object>(value))).cast<std::string>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  throw InputError(fmt::format("overrides: {}: expected a bool, number, string or list, got {}", key,
                               py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>()));
}

}  // namespace

Config load_config(const py::object& config, const py::object& overrides) {
  std::filesystem::path path;
  if (!config.is_none()) {
    const std::string text = py::str(py::module_::import("os").attr("fspath")(config)).cast<std::string>();
    try {
      path = resolve_config(text);
    } catch (const InputError& e) {
      throw InputError(fmt::format("config {}", e.what()));
    }
  }
  std::vector<std::string> settings;
  if (py::isinstance<py::dict>(overrides)) {
    for (const auto& [key, value] : overrides.cast<py::dict>()) {
      const std::string name = py::str(key).cast<std::string>();
      settings.push_back(name + "=" + yaml_value(value, name));
    }
  } else if (!overrides.is_none()) {
    if (py::isinstance<py::str>(overrides))
      throw InputError(
          "overrides: expected a dict {\"key\": value} or a list of \"key=value\" strings, got a str");
    for (const py::handle item : overrides) {
      if (!py::isinstance<py::str>(item))
        throw InputError("overrides: expected a dict {\"key\": value} or a list of \"key=value\" strings");
      settings.push_back(item.cast<std::string>());
    }
  }
  return fras::load_config(path, settings, "overrides");
}

std::uint64_t to_seed(const py::object& seed, const char* what) {
  if (!is_integer(seed))
    throw InputError(
        fmt::format("{}: expected an integer >= 0, got {}", what, py::repr(seed).cast<std::string>()));
  const py::int_ value(seed);
  if (py::int_(0) > value || value.attr("bit_length")().cast<int>() > 64)
    throw InputError(fmt::format("{}: expected an integer in [0, 2^64), got {}", what,
                                 py::repr(seed).cast<std::string>()));
  return value.cast<std::uint64_t>();
}

Action to_action(const py::handle& action) {
  if (py::isinstance<py::str>(action)) return parse_action(action.cast<std::string>());
  if (!py::isinstance<py::dict>(action))
    throw InputError(
        fmt::format("action: expected a dict {{\"kind\", \"arm\", \"block\": (i, j)}} or an atom like "
                    "\"reach(psm2,b(2,3))\", "
                    "got {}",
                    py::repr(action).cast<std::string>()));
  const py::dict d = action.cast<py::dict>();
  for (const auto& [key, value] : d) {
    const std::string name = py::str(key).cast<std::string>();
    if (name != "kind" && name != "arm" && name != "block" && name != "step" && name != "reason")
      throw InputError(fmt::format(
          "action: unknown key '{}'; expected kind, arm, block (and optionally step, reason)", name));
  }
  if (!d.contains("kind") || !d.contains("arm"))
    throw InputError(
        fmt::format("action {}: expected the keys kind and arm", py::repr(d).cast<std::string>()));
  const auto text = [&](const char* key) {
    if (!py::isinstance<py::str>(d[key]))
      throw InputError(
          fmt::format("action: {}: expected a string, got {}", key, py::repr(d[key]).cast<std::string>()));
    return d[key].cast<std::string>();
  };
  Action a;
  a.kind = action_kind_from_string(text("kind"));
  a.arm = arm_from_string(text("arm"));
  if (d.contains("block") && !d["block"].is_none()) {
    const py::object block = d["block"];
    std::vector<py::object> ij;
    if (PySequence_Check(block.ptr()) != 0 && !py::isinstance<py::str>(block)) {  // tuple, list, numpy array
      for (const py::handle item : block) ij.push_back(py::reinterpret_borrow<py::object>(item));
    }
    const auto natural = [](const py::object& v) {
      return is_integer(v) && py::int_(v) >= py::int_(1) && py::int_(v) < py::int_(1 << 20);
    };
    if (ij.size() != 2 || !natural(ij[0]) || !natural(ij[1]))
      throw InputError(fmt::format("action: block: expected (i, j) with integers i, j >= 1, got {}",
                                   py::repr(block).cast<std::string>()));
    a.block = BlockId{py::int_(ij[0]).cast<int>(), py::int_(ij[1]).cast<int>()};
  }
  if (d.contains("step") && !d["step"].is_none()) {
    if (!is_integer(d["step"]) || py::int_(d["step"]) < py::int_(0) ||
        py::int_(d["step"]) > py::int_(1 << 20))
      throw InputError(fmt::format("action: step: expected an integer >= 0, got {}",
                                   py::repr(d["step"]).cast<std::string>()));
    a.step = py::int_(d["step"]).cast<int>();
  }
  if (a.kind != ActionKind::release && !a.block)
    throw InputError(fmt::format("action {}: {} names a block: expected \"block\": (i, j)",
                                 py::repr(d).cast<std::string>(), to_string(a.kind)));
  return a;
}

py::dict action_dict(const Action& action) {
  py::dict d;
  d["kind"] = to_string(action.kind);
  d["arm"] = arm_name(action.arm);
  d["block"] =
      action.block ? py::object(py::make_tuple(action.block->i, action.block->j)) : py::object(py::none());
  d["step"] = action.step;
  d["reason"] = action.reason;
  return d;
}

namespace {

py::tuple vec(const Vec3& v) {
  return py::make_tuple(v.x(), v.y(), v.z());
}

py::object block_or_none(const std::optional<BlockId>& block) {
  return block ? py::object(py::make_tuple(block->i, block->j)) : py::object(py::none());
}

}  // namespace

py::dict context_dict(const Context& context) {
  py::list blocks;
  for (const BlockFacts& b : context.blocks) {
    py::dict block;
    block["block"] = py::make_tuple(b.id.i, b.id.j);
    block["point_mm"] = vec(b.point_mm);
    block["fixed"] = b.fixed;
    block["above_roi"] = b.above_roi;
    block["reachable_by"] =
        b.reachable_by ? py::object(py::str(arm_name(*b.reachable_by))) : py::object(py::none());
    block["unreachable_reason"] = b.unreachable_reason;
    block["failed"] = b.failed;
    blocks.append(block);
  }
  py::dict arms;
  for (Arm arm : kArms) {
    const ArmFacts& f = context.arms[static_cast<std::size_t>(arm_index(arm))];
    py::dict facts;
    facts["closed_gripper"] = f.closed_gripper;
    facts["at"] = block_or_none(f.at);
    facts["in_hand"] = block_or_none(f.in_hand);
    facts["max_height"] = f.max_height;
    facts["moved"] = f.moved;
    facts["tip_mm"] = vec(f.tip_mm);
    arms[arm_name(arm)] = facts;
  }
  py::dict d;
  d["grid"] = context.grid;
  d["visibility"] = context.visibility;
  d["visible_roi"] = context.visible_roi;
  d["roi_mm"] = vec(context.roi_mm);
  d["ignore_aps"] = context.ignore_aps;
  d["blocks"] = blocks;
  d["arms"] = arms;
  return d;
}

py::object from_json(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

}  // namespace fras::python
