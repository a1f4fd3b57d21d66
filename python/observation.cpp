#include "observation.hpp"

#include <pybind11/numpy.h>

#include <cmath>

namespace fras::python {

namespace {

using Index = py::ssize_t;

/// A block as (i, j), (0, 0) for none.
void put_block(py::detail::unchecked_mutable_reference<std::int64_t, 2>& out, Index row,
               const std::optional<BlockId>& block) {
  out(row, 0) = block ? block->i : 0;
  out(row, 1) = block ? block->j : 0;
}

py::dict task_part(const framework::Episode& episode, const Context& context) {
  const auto& patches = episode.environment().attachments;
  py::array_t<double> centres({static_cast<Index>(patches.size()), Index{3}});
  py::array_t<double> radii(static_cast<Index>(patches.size()));
  auto c = centres.mutable_unchecked<2>();
  auto r = radii.mutable_unchecked<1>();
  for (std::size_t k = 0; k < patches.size(); ++k) {
    for (Index d = 0; d < 3; ++d) c(static_cast<Index>(k), d) = patches[k].centre_mm[d];
    r(static_cast<Index>(k)) = patches[k].radius_mm;
  }
  py::array_t<double> roi(3);
  auto p = roi.mutable_unchecked<1>();
  for (Index d = 0; d < 3; ++d) p(d) = context.roi_mm[d];
  py::array_t<std::int64_t> roi_ij(2);
  const std::optional<BlockId> above = roi_block(context);
  auto b = roi_ij.mutable_unchecked<1>();
  b(0) = above ? above->i : 0;
  b(1) = above ? above->j : 0;
  py::dict task;
  task["roi_mm"] = roi;
  task["roi_block"] = roi_ij;
  task["ap_centers_mm"] = centres;
  task["ap_radius_mm"] = radii;
  return task;
}

void add_arm_fluents(py::dict& obs, const Context& context) {
  py::array_t<std::int64_t> grasp({Index{2}, Index{2}}), at({Index{2}, Index{2}});
  py::array_t<std::int8_t> closed(2), max_height(2), moved(2);
  auto g = grasp.mutable_unchecked<2>();
  auto a = at.mutable_unchecked<2>();
  auto cl = closed.mutable_unchecked<1>();
  auto mh = max_height.mutable_unchecked<1>();
  auto mv = moved.mutable_unchecked<1>();
  for (Index k = 0; k < 2; ++k) {
    const ArmFacts& f = context.arms[static_cast<std::size_t>(k)];
    put_block(g, k, f.in_hand);
    put_block(a, k, f.at);
    cl(k) = f.closed_gripper;
    mh(k) = f.max_height;
    mv(k) = f.moved;
  }
  obs["grasp_block"] = grasp;
  obs["at_block"] = at;
  obs["closed_gripper"] = closed;
  obs["max_height"] = max_height;
  obs["moved"] = moved;
}

void add_grid_fluents(py::dict& obs, const Context& context) {
  const auto n = static_cast<Index>(context.grid);
  py::array_t<std::int8_t> fixed({n, n}), failed({n, n}), above({n, n}), reachable({Index{2}, n, n});
  auto fx = fixed.mutable_unchecked<2>();
  auto fl = failed.mutable_unchecked<2>();
  auto ab = above.mutable_unchecked<2>();
  auto re = reachable.mutable_unchecked<3>();
  for (const BlockFacts& b : context.blocks) {
    const Index i = b.id.i - 1, j = b.id.j - 1;
    fx(i, j) = b.fixed;
    fl(i, j) = b.failed;
    ab(i, j) = b.above_roi;
    for (Index arm = 0; arm < 2; ++arm)
      re(arm, i, j) = b.reachable_by && arm_index(*b.reachable_by) == static_cast<int>(arm);
  }
  obs["fixed"] = fixed;
  obs["reachable"] = reachable;
  obs["failed"] = failed;
  obs["above_roi"] = above;
}

}  // namespace

py::dict observation(const framework::Episode& episode, const Context& context) {
  const TissueObservation tissue = episode.world().observe();
  const RobotState robot = episode.world().robot_state();
  py::array_t<double> points({static_cast<Index>(tissue.top_points_mm.size()), Index{3}});
  auto p = points.mutable_unchecked<2>();
  for (Index k = 0; k < p.shape(0); ++k) {
    for (Index c = 0; c < 3; ++c) p(k, c) = tissue.top_points_mm[static_cast<std::size_t>(k)][c];
  }
  py::array_t<double> tips({Index{2}, Index{3}});
  py::array_t<double> jaw(2), force(2);
  auto t = tips.mutable_unchecked<2>();
  auto j = jaw.mutable_unchecked<1>();
  auto f = force.mutable_unchecked<1>();
  for (Index a = 0; a < 2; ++a) {
    for (Index c = 0; c < 3; ++c) t(a, c) = robot.tip_mm[static_cast<std::size_t>(a)][c];
    j(a) = robot.jaw_deg[static_cast<std::size_t>(a)];
    f(a) = tissue.tool_force_n[static_cast<std::size_t>(a)];
  }
  py::dict obs = task_part(episode, context);
  obs["tissue_points_mm"] = points;
  obs["tool_tips_mm"] = tips;
  obs["jaw_deg"] = jaw;
  obs["tool_force_N"] = force;
  add_arm_fluents(obs, context);
  add_grid_fluents(obs, context);
  obs["visibility"] = context.visibility;
  return obs;
}

int attachment_count(const Config& config) {
  const double n = config.awareness.grid;
  return static_cast<int>(std::lround(config.attachments.fraction * n * n));
}

}  // namespace fras::python
