#include "prediction/candidate.hpp"

#include "awareness/situation_awareness.hpp"
#include "core/errors.hpp"
#include "motion/primitive.hpp"
#include "robot/psm_setup.hpp"
#include "sim/mesh/mesh_io.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <tuple>
#include <utility>

namespace fras::prediction {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

/// body(k) for every k < n in parallel (TBB), at most `threads` at once (0 = all cores).
template <class Body>
void in_parallel(std::size_t n, int threads, const Body& body) {
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(threads));
  tbb::parallel_for(std::size_t{0}, n, body);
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

namespace {

/// What one pull has done so far: the outcome under ε, frozen once ε is reached, and the largest
/// force whatever it was.
struct PullRecord {
  Outcome out;
  double force_max = 0.0;

  /// Takes a tick's reading: the limit stops the pull on the tick the force reaches ε (Alg. 1 line 8).
  void take(double force_n, double visibility, double lift_mm, double limit_n) {
    force_max = std::max(force_max, force_n);
    if (out.limit_reached) return;
    out.force_n = force_max;
    out.visibility = visibility;
    out.lift_mm = lift_mm;
    if (limit_n > 0.0 && force_n >= limit_n) out.limit_reached = true;
  }
  void finish(double visibility, bool any_force) {
    if (!any_force) return;
    out.visibility_any_force = visibility;
    out.force_any_n = force_max;
  }
};

Outcome as_vertical(Outcome o) {
  o.candidate.trajectory = PullTrajectory::vertical;
  return o;
}

/// One arm's part of a candidate: where it grasped and its pull.
struct ArmPull {
  Candidate candidate;
  Vec3 grasp_tip = Vec3::Zero();
  std::unique_ptr<motion::Primitive> primitive;
};

/// The simulation of `grasps` pulled together (one candidate, or both arms; see simulate_candidate
/// and simulate_pair), on its own copy of the tissue.
class PullRun {
 public:
  PullRun(const LookaheadWorld& world, const std::vector<Candidate>& grasps)
      : world_(world),
        grasps_(grasps),
        tissue_(world.config, world.mesh, world.discs),
        awareness_(world.config.awareness, world.config.force, tissue_.observe(world.roi_mm),
                   world.arm_base_y_mm) {
    const int grid = world.config.awareness.grid;
    for (const Candidate& c : grasps) {
      if (c.block.i < 1 || c.block.j < 1 || c.block.i > grid || c.block.j > grid)
        throw InputError(
            fmt::format("prediction: block {} outside the {} × {} grid", block_label(c.block), grid, grid));
    }
  }

  /// The reach's ticks settle the tissue before the jaws close on it (nothing is held yet); then
  /// each arm grasps its block point and its pull's primitive (motion/) is built.
  void grasp_at_rest() {
    const RobotState robot;
    const Context rest = awareness_.compute_fluents(tissue_.observe(world_.roi_mm), robot);
    const Vec3 first_tip = rest.block(grasps_.front().block).point_mm;
    tissue_.step({first_tip, first_tip});
    const TissueObservation settled = tissue_.observe(world_.roi_mm);
    const Context context = awareness_.compute_fluents(settled, robot);
    tips_ = {first_tip, first_tip};
    for (const Candidate& c : grasps_) {
      ArmPull pull{c, context.block(c.block).point_mm, nullptr};
      tissue_.grasp(c.arm, pull.grasp_tip);
      pull.primitive = pull_primitive(world_, c, context, settled, pull.grasp_tip);
      tip(c.arm) = pull.grasp_tip;
      pulls_.push_back(std::move(pull));
    }
  }

  /// Advances every pull by a tick: false once all are done.
  bool tick() {
    const bool running =
        std::any_of(pulls_.begin(), pulls_.end(), [](const ArmPull& p) { return !p.primitive->done(); });
    if (!running) return false;
    for (ArmPull& p : pulls_) tip(p.candidate.arm) = p.primitive->tick(world_.config.motion.tick_s).tip_mm;
    return true;
  }

  /// Solves the tissue with the tools at `at` and reads it: the largest measured force of the
  /// pulling arms, the ROI's visibility, the first arm's path from its grasp.
  std::tuple<double, double, double> reading(const std::array<Vec3, 2>& at) {
    tissue_.step(at);
    ++ticks_;
    const TissueObservation observation = tissue_.observe(world_.roi_mm);
    double force = 0.0;
    for (const ArmPull& p : pulls_)
      force = std::max(force, awareness_.measured_force_n(observation, p.candidate.arm));
    const Vec3& first = at[static_cast<std::size_t>(arm_index(grasps_.front().arm))];
    return {force, awareness_.roi_visibility(observation).first, (first - pulls_.front().grasp_tip).norm()};
  }

  const std::array<Vec3, 2>& tips() const { return tips_; }
  /// The first pull's vertical segment: where it ends and when.
  const motion::Segment& rise() const { return pulls_.front().primitive->segments().front(); }
  double elapsed_s() const { return pulls_.front().primitive->elapsed_s(); }
  int ticks() const { return ticks_; }

 private:
  Vec3& tip(Arm arm) { return tips_[static_cast<std::size_t>(arm_index(arm))]; }

  const LookaheadWorld& world_;
  const std::vector<Candidate>& grasps_;
  sim::TissueSimulation tissue_;
  const awareness::SituationAwareness awareness_;
  std::vector<ArmPull> pulls_;
  std::array<Vec3, 2> tips_{Vec3::Zero(), Vec3::Zero()};
  int ticks_ = 0;
};

/// Runs `grasps` (PullRun) with ε of world.config.force. With `vertical` (a single pull_move only),
/// also the vertical pull's outcome: pull_move is the vertical pull to h and then a lateral move,
/// their setpoints are the same tick by tick up to the end of the vertical segment, so the
/// vertical pull is the same simulation stopped there. On the tick that passes h, the tissue is
/// first solved with the tip at h (the vertical pull's last setpoint; it then holds still), then
/// at pull_move's setpoint.
Outcome run_pulls(const LookaheadWorld& world, const std::vector<Candidate>& grasps, bool any_force,
                  Outcome* vertical, const Cancel& cancel) {
  const auto start = std::chrono::steady_clock::now();
  PullRecord record;
  record.out.candidate = grasps.front();
  if (grasps.size() > 1) record.out.partner = grasps[1];
  record.out.visibility_any_force = record.out.force_any_n = std::numeric_limits<double>::quiet_NaN();
  const auto cancelled = [&] {
    if (!cancel || !cancel()) return false;
    record.out.cancelled = true;
    return true;
  };
  bool vertical_pending = vertical != nullptr;
  const double limit = world.config.force.limit_n;
  if (!cancelled()) {
    PullRun run(world, grasps);
    try {
      run.grasp_at_rest();
      const double rise_end_s = run.rise().t_start_s + run.rise().profile.duration_s();
      double visibility = 0.0;
      while (!cancelled() && run.tick()) {
        if (vertical_pending && run.elapsed_s() >= rise_end_s) {
          // The vertical pull's last tick: its setpoint is h, where it then holds still.
          const auto [force, seen, lift] = run.reading({run.rise().to_mm, run.rise().to_mm});
          record.take(force, seen, lift, limit);
          PullRecord at_h = record;
          at_h.finish(seen, any_force);
          at_h.out.ticks = run.ticks();
          *vertical = as_vertical(at_h.out);
          vertical->wall_ms = ms_since(start);
          vertical_pending = false;
          visibility = seen;
          if (record.out.limit_reached && !any_force) break;
        }
        const auto [force, seen, lift] = run.reading(run.tips());
        visibility = seen;
        const bool was_reached = record.out.limit_reached;
        record.take(force, seen, lift, limit);
        if (record.out.limit_reached && !was_reached && !any_force) break;
      }
      record.finish(visibility, any_force);
    } catch (const SimulationError& e) {
      record.out.error = e.what();
    }
    record.out.ticks = run.ticks();
  }
  record.out.wall_ms = ms_since(start);
  // The pull ended (ε, a failed solve, a cancel) before h: the vertical pull ended with it.
  if (vertical_pending) *vertical = as_vertical(record.out);
  return record.out;
}

}  // namespace

Outcome simulate_candidate(const LookaheadWorld& world, const Candidate& candidate, bool any_force) {
  return run_pulls(world, {candidate}, any_force, nullptr, {});
}

std::pair<Outcome, Outcome> simulate_vertical_and_pull_move(const LookaheadWorld& world, Arm arm,
                                                            BlockId block, bool any_force) {
  Outcome vertical;
  Outcome pull_move = run_pulls(world, {{arm, block, PullTrajectory::pull_move}}, any_force, &vertical, {});
  return {vertical, pull_move};
}

Outcome simulate_pair(const LookaheadWorld& world, const Candidate& first, const Candidate& second,
                      bool any_force) {
  if (first.arm == second.arm)
    throw InputError(fmt::format("prediction: both grasps of a pair are {}'s; a pair is one grasp per arm",
                                 arm_name(first.arm)));
  return run_pulls(world, {first, second}, any_force, nullptr, {});
}

std::vector<Outcome> simulate_pairs(const LookaheadWorld& world,
                                    const std::vector<std::pair<Candidate, Candidate>>& pairs, bool any_force,
                                    int threads) {
  std::vector<Outcome> outcomes(pairs.size());
  in_parallel(pairs.size(), threads, [&](std::size_t k) {
    outcomes[k] = simulate_pair(world, pairs[k].first, pairs[k].second, any_force);
  });
  return outcomes;
}

std::vector<Outcome> simulate_candidates(const LookaheadWorld& world,
                                         const std::vector<Candidate>& candidates, bool any_force,
                                         int threads, const Cancel& cancel, const Progress& progress) {
  // One task per candidate, except that a vertical pull whose pull_move is also asked for is
  // taken from the pull_move's simulation.
  struct Task {
    std::size_t index = 0;
    std::optional<std::size_t> vertical;
  };
  std::vector<Task> tasks;
  std::vector<bool> shared(candidates.size(), false);
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (candidates[k].trajectory != PullTrajectory::pull_move) continue;
    Task task{k, std::nullopt};
    for (std::size_t v = 0; v < candidates.size() && !task.vertical; ++v) {
      if (!shared[v] && candidates[v].trajectory == PullTrajectory::vertical &&
          candidates[v].arm == candidates[k].arm && candidates[v].block == candidates[k].block) {
        shared[v] = true;
        task.vertical = v;
      }
    }
    tasks.push_back(task);
  }
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (candidates[k].trajectory != PullTrajectory::pull_move && !shared[k])
      tasks.push_back({k, std::nullopt});
  }
  std::vector<Outcome> outcomes(candidates.size());
  const int total = static_cast<int>(candidates.size());
  int done = 0;
  std::mutex progress_mutex;
  if (progress) progress(0, total);
  in_parallel(tasks.size(), threads, [&](std::size_t t) {
    const Task& task = tasks[t];
    Outcome vertical;
    outcomes[task.index] =
        run_pulls(world, {candidates[task.index]}, any_force, task.vertical ? &vertical : nullptr, cancel);
    if (task.vertical) outcomes[*task.vertical] = vertical;
    if (progress) {
      const std::lock_guard lock(progress_mutex);
      done += task.vertical ? 2 : 1;
      progress(done, total);
    }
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
  p.visible_pct = visibility_pct(outcome.visibility);
  p.force_centi_n = static_cast<int>(std::ceil(100.0 * outcome.force_n - 1e-9));
  return p;
}

}  // namespace fras::prediction
