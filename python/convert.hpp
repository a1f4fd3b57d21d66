#pragma once
/// Conversions between fras's C++ types and the Python objects of the `fras` module: the config
/// from (path, overrides), actions from dicts or atoms, contexts and plans as dicts, JSON text
/// as Python objects.

#include "core/config.hpp"
#include "core/context.hpp"
#include "core/plan.hpp"

#include <pybind11/pybind11.h>

#include <string>

namespace fras::python {

namespace py = pybind11;

/// load_config(path, overrides): `config` is a path (str or os.PathLike) or None (the built-in
/// defaults, equal to configs/robust.yaml); `overrides` is None, a mapping {"dotted.key": value}
/// (bool → true/false, list/tuple → a YAML flow list, other values by str()) or a sequence of
/// "key=value" strings as `fras --set` takes them.
/// @throws InputError (ValueError in Python) as load_config, or for an override of another type.
Config load_config(const py::object& config, const py::object& overrides);

/// A seed as fras takes it: a Python int in [0, 2^64).
/// @throws InputError naming `what` otherwise.
std::uint64_t to_seed(const py::object& seed, const char* what);

/// An action from {"kind", "arm", "block": (i, j)} (extra keys "step" and "reason", as plan()
/// gives them, are accepted) or from an ASP atom such as "reach(psm2,b(2,3))".
/// @throws InputError naming what is wrong.
Action to_action(const py::handle& action);

/// {"kind", "arm", "block": (i, j) or None, "step", "reason"}.
py::dict action_dict(const Action& action);

/// The context as plain Python data: grid, visibility, visible_roi, roi_mm, ignore_aps, blocks (a
/// list of per-block dicts), arms ({"psm1": {...}, "psm2": {...}}).
py::dict context_dict(const Context& context);

/// json.loads(text).
py::object from_json(const std::string& text);

}  // namespace fras::python
