#include "prediction/candidate.hpp"

#include "awareness/situation_awareness.hpp"
#include "core/errors.hpp"
#include "motion/primitive.hpp"
#include "robot/psm_setup.hpp"
#include "sim/mesh/mesh_io.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <limits>

namespace fras::prediction {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

/// The pull of the candidate from the block point, as the episode's motion control builds it.
std::unique_ptr<motion::Primitive> pull_primitive(const LookaheadWorld& world, const Candidate& candidate,
                                                  const Context& context,
                                                  const TissueObservation& observation, const Vec3& tip_mm) {
  Action pull{ActionKind::pull, candidate.arm, candidate.block, 0, "", candidate.trajectory};
  const std::optional<BlockId> roi = roi_block(context);
  const Vec3 roi_point = roi ? context.block(*roi).point_mm : world.roi_mm;
  const Vec3 reference =
      motion::pull_reference_mm(candidate.trajectory, tip_mm, observation.attachment_points_mm, roi_point);
  return motion::make_primitive(pull, tip_mm, reference, motion::kJawClosedDeg, world.config.motion);
}

}  // namespace

LookaheadWorld make_lookahead_world(const Config& config, std::vector<sim::AttachmentDisc> discs,
                                    const Vec3& roi_mm, bool episode_mesh) {
  LookaheadWorld world;
  world.config = config;
  world.config.solver.threads = 1;
  if (!episode_mesh && config.reasoner.lookahead_element_mm > 0.0)
    world.config.tissue.element_mm = config.reasoner.lookahead_element_mm;
  if (!episode_mesh && config.reasoner.lookahead_tick_s > 0.0)
    world.config.motion.tick_s = config.reasoner.lookahead_tick_s;
  world.mesh = world.config.tissue.mesh.empty() ? sim::make_box_mesh(world.config.tissue)
                                                : sim::read_mesh(world.config.tissue.mesh);
  world.discs = std::move(discs);
  world.roi_mm = roi_mm;
  const auto psms = robot::make_psm_pair(config.tissue.size_mm);
  world.arm_base_y_mm = robot::arm_base_y_mm(*psms[0], *psms[1]);
  return world;
}

Outcome simulate_candidate(const LookaheadWorld& world, const Candidate& candidate, bool any_force) {
  const auto start = std::chrono::steady_clock::now();
  Outcome out;
  out.candidate = candidate;
  out.visibility_any_force = out.force_any_n = std::numeric_limits<double>::quiet_NaN();
  sim::TissueSimulation tissue(world.config, world.mesh, world.discs);
  const awareness::SituationAwareness awareness(world.config.awareness, world.config.force,
                                                tissue.observe(world.roi_mm), world.arm_base_y_mm);
  const int grid = world.config.awareness.grid;
  if (candidate.block.i < 1 || candidate.block.j < 1 || candidate.block.i > grid ||
      candidate.block.j > grid) {
    throw InputError(fmt::format("prediction: block {} outside the {} × {} grid",
                                 block_label(candidate.block), grid, grid));
  }
  const double limit = world.config.force.limit_n;
  try {
    // The reach's ticks settle the tissue before the jaw closes on it (nothing is held yet).
    RobotState robot;
    const Context rest = awareness.compute_fluents(tissue.observe(world.roi_mm), robot);
    const Vec3 tip = rest.block(candidate.block).point_mm;
    tissue.step({tip, tip});
    const TissueObservation settled = tissue.observe(world.roi_mm);
    const Context context = awareness.compute_fluents(settled, robot);
    const Vec3 grasp_tip = context.block(candidate.block).point_mm;
    tissue.grasp(candidate.arm, grasp_tip);
    auto pull = pull_primitive(world, candidate, context, settled, grasp_tip);
    double force_max = 0.0;
    TissueObservation observation = settled;
    while (!pull->done()) {
      const motion::Setpoint setpoint = pull->tick(world.config.motion.tick_s);
      tissue.step({setpoint.tip_mm, setpoint.tip_mm});
      ++out.ticks;
      observation = tissue.observe(world.roi_mm);
      const double force = awareness.measured_force_n(observation, candidate.arm);
      force_max = std::max(force_max, force);
      if (!out.limit_reached) {
        out.force_n = force_max;
        out.visibility = awareness.roi_visibility(observation).first;
        out.lift_mm = (setpoint.tip_mm - grasp_tip).norm();
        // Alg. 1 line 8: the limit stops the pull on the tick the force reaches ε.
        if (limit > 0.0 && force >= limit) {
          out.limit_reached = true;
          if (!any_force) break;
        }
      }
    }
    if (any_force) {
      out.visibility_any_force = awareness.roi_visibility(observation).first;
      out.force_any_n = force_max;
    }
  } catch (const SimulationError& e) {
    out.error = e.what();
  }
  out.wall_ms = ms_since(start);
  return out;
}

std::vector<Outcome> simulate_candidates(const LookaheadWorld& world,
                                         const std::vector<Candidate>& candidates, bool any_force,
                                         int threads) {
  std::vector<Outcome> outcomes(candidates.size());
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(threads));
  tbb::parallel_for(std::size_t{0}, candidates.size(), [&](std::size_t k) {
    outcomes[k] = simulate_candidate(world, candidates[k], any_force);
  });
  return outcomes;
}

Prediction to_prediction(const Outcome& outcome, double force_limit_n) {
  Prediction p;
  p.block = outcome.candidate.block;
  p.trajectory = outcome.candidate.trajectory;
  if (!outcome.error.empty()) {
    p.visible_pct = 0;
    p.force_centi_n = static_cast<int>(std::ceil(100.0 * force_limit_n));
    return p;
  }
  p.visible_pct = static_cast<int>(std::floor(100.0 * outcome.visibility + 1e-9));
  p.force_centi_n = static_cast<int>(std::ceil(100.0 * outcome.force_n - 1e-9));
  return p;
}

}  // namespace fras::prediction
