#pragma once
/// The observation of fras.RetractionEnv: what a learning agent sees of the episode, as numpy
/// arrays of fixed shapes for a given config (the layout is documented in python/fras/__init__.py
/// and given as data by RetractionEnv.observation_space).

#include "framework/episode.hpp"

#include <pybind11/pybind11.h>

namespace fras::python {

namespace py = pybind11;

/// The observation of `episode` now, whose situation awareness gives `context`:
/// the tissue (tissue_points_mm), the robot (tool_tips_mm, jaw_deg, tool_force_N), the task
/// (roi_mm, roi_block, ap_centers_mm, ap_radius_mm), each arm's fluents (grasp_block, at_block,
/// closed_gripper, max_height, moved), the grid's fluents as N x N arrays indexed [i-1, j-1]
/// (fixed, reachable [arm], failed, above_roi) and visibility.
py::dict observation(const framework::Episode& episode, const Context& context);

/// The number of AP discs of every environment of `config` (round(f N²), scenario.cpp).
int attachment_count(const Config& config);

}  // namespace fras::python
