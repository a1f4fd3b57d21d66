#pragma once
/// fras.RetractionEnv: the tissue-retraction episode as a Gym-style environment whose actions are
/// the task reasoner's high-level actions, each run to completion by fras's motion control.

#include <pybind11/pybind11.h>

namespace fras::python {

/// Adds the RetractionEnv class to the module.
void bind_retraction_env(pybind11::module_& m);

}  // namespace fras::python
