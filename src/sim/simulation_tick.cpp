// TissueSimulation's tick: the tools' increment (or, for a settling tick, gravity) applied by load
// continuation, a predictor from the previous ticks, the free nodes following the tools where
// leaving them inverts an element, and dynamic relaxation where quasi-static Newton stalls even at
// the smallest increment.

#include "core/errors.hpp"
#include "sim/simulation_impl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace fras::sim {
namespace {

// Dynamic relaxation (TissueSimulation::Impl::relax): the first pseudo-time step kRelaxFirstDt puts
// m/Δt² at ~1 % of the 3 kPa tissue's nodal stiffness on the default mesh (a free fall of g Δt² ≈
// 1 mm per step); Δt doubles after each converged step up to kRelaxMaxDt, where the inertia term
// (1e-4 of the regularisation) no longer changes the step, and halves after a failed one down to
// kRelaxMinDt. kRelaxMaxSteps bounds the work of one relaxation; a moving tool's remaining
// increment is relaxed in kRelaxSubsteps equal parts.
constexpr double kRelaxFirstDt = 1e-2;  // s
constexpr double kRelaxMaxDt = 100.0;   // s
constexpr double kRelaxMinDt = 1e-5;    // s
constexpr int kRelaxMaxSteps = 200;
constexpr int kRelaxSubsteps = 8;

}  // namespace

/// One tick's load: where it started and where the tools go.
struct TissueSimulation::Impl::Tick {
  double start_ms = 0.0;
  std::array<Eigen::Vector3d, 2> tip_start, target;
  Eigen::VectorXd x_start;
  Eigen::Matrix<double, 6, 1> increment = Eigen::Matrix<double, 6, 1>::Zero();
  bool moved = false;
  TickResult out;
  long factorizations_start = 0, pcg_start = 0;
  int depth = 0;  // halvings so far
};

TickResult TissueSimulation::Impl::step(const std::array<Vec3, 2>& tip_mm) {
  Tick t;
  t.start_ms = now_ms();
  tick_start_ms = t.start_ms;
  ++tick;
  t.target = grasp_tip;
  for (int arm = 0; arm < 2; ++arm) {
    const auto a = static_cast<std::size_t>(arm);
    if (!tip_mm[a].allFinite())
      throw InputError(fmt::format("tick {}: tool tip of {} is not finite", tick, arm_name(kArms[a])));
    if (grasped[a].empty()) continue;
    t.target[a] = tip_mm[a] * kMm;
    t.increment.segment<3>(3 * arm) = t.target[a] - grasp_tip[a];
    if (t.increment.segment<3>(3 * arm).norm() > 1e-12) t.moved = true;
  }
  if (!t.moved && !need_solve && !solver.dynamic) {
    TickResult unchanged = result;
    unchanged.newton_iterations = 0;
    unchanged.factorizations = 0;
    unchanged.pcg_iterations = 0;
    unchanged.halvings = 0;
    unchanged.solved = false;
    unchanged.wall_ms = now_ms() - t.start_ms;
    result = unchanged;
    return unchanged;
  }
  if (!solver.dynamic && !held()) {
    throw InputError(fmt::format(
        "tick {}: no equilibrium: nothing holds the tissue against gravity (tissue.support is false, no "
        "attachment point, nothing grasped); set tissue.support: true, attachments.fraction > 0, or grasp it "
        "first",
        tick));
  }
  if (pattern_dirty) build_pattern();
  t.x_start = x;
  t.tip_start = grasp_tip;
  t.factorizations_start = newton->state().factorizations;
  t.pcg_start = newton->pcg_iterations();
  double residual = 0.0;
  solve_tick(t, residual);
  finish_tick(t, residual);
  return result;
}

/// The tick's load in increments: the whole first, halved after each failure (solver.max_halvings
/// times), a stalled solve resumed from where it stopped; then dynamic relaxation.
/// @throws SimulationError naming the tick when no equilibrium is found.
void TissueSimulation::Impl::solve_tick(Tick& t, double& residual) {
  double fraction = 0.0, h = 1.0;
  Eigen::VectorXd resume;  // empty unless the last try stalled (see below)
  while (fraction < 1.0) {
    if (over_budget(t.out.newton_iterations)) fail_over_budget(t);
    const double next = std::min(1.0, fraction + h);
    std::array<Eigen::Vector3d, 2> tips;
    for (std::size_t a = 0; a < 2; ++a) tips[a] = t.tip_start[a] + next * (t.target[a] - t.tip_start[a]);
    const Eigen::VectorXd x_before = x;
    if (solver.dynamic) {
      const double dt = solver.dt_s * (next - fraction);
      terms().inertia_target = x + dt * velocity;
      terms().inertia_weight = 1.0 / (dt * dt);
    }
    const bool predicted =
        t.depth == 0 && next == 1.0 && (t.moved ? predict(t.increment) : !settled && settle_guess());
    // A retry after a solve that ran out of iterations resumes from where it stopped: a valid state
    // of lower energy (a released tissue falling back tens of mm, or a buckle growing, needs more
    // iterations, not a smaller increment).
    const bool resumed = resume.size() > 0;
    if (resumed) {
      x = resume;
      resume.resize(0);
    }
    set_dirichlet_targets(tips);
    // With no tool increment (settling under gravity), the halvings ramp gravity instead.
    terms().gravity_scale = t.moved ? 1.0 : next;
    bool ok = true;
    if (!evaluate_state(x)) {
      if (predicted || resumed) {
        x = x_before;
        set_dirichlet_targets(tips);
      }
      ok = evaluate_state(x) || follow_dirichlet(x_before);
    }
    const bool solved_from_valid = ok;
    double reached = std::numeric_limits<double>::quiet_NaN();  // this try's residual
    if (ok) ok = solve_newton(t.out.newton_iterations, reached);
    residual = reached;
    if (ok) {
      if (solver.dynamic) velocity = (x - x_before) / (solver.dt_s * (next - fraction));
      fraction = next;
      continue;
    }
    if (solved_from_valid && newton->state().stalled) resume = x;
    x = x_before;
    ++t.depth;
    ++t.out.halvings;
    h *= 0.5;
    if (t.depth <= solver.max_halvings) continue;
    if (!solver.dynamic &&
        relax_remaining(fraction, t.tip_start, t.target, t.moved, t.out.newton_iterations, residual))
      return;
    if (over_budget(t.out.newton_iterations)) fail_over_budget(t);
    x = t.x_start;
    set_dirichlet_targets(t.tip_start);
    terms().gravity_scale = 1.0;
    const std::string load = t.moved ? fmt::format("the tool increment ({:.3g} mm)", t.increment.norm() / kMm)
                                     : "the gravity ramp";
    throw SimulationError(fmt::format("tick {}: no equilibrium after {} halvings of {}{}", tick,
                                      solver.max_halvings, load, failure(residual)));
  }
}

bool TissueSimulation::Impl::over_budget(int iterations) const {
  return iterations >= solver.tick_budget_newton_iterations ||
         now_ms() - tick_start_ms >= 1e3 * solver.tick_budget_s;
}

/// Leaves the tissue as it was at the tick's start and reports the spent budget.
void TissueSimulation::Impl::fail_over_budget(const Tick& t) {
  x = t.x_start;
  set_dirichlet_targets(t.tip_start);
  terms().gravity_scale = 1.0;
  terms().inertia = solver.dynamic;
  throw SimulationError(
      fmt::format("tick {}: no equilibrium within the budget ({} Newton iterations in {:.1f} s; "
                  "solver.tick_budget_newton_iterations = {}, solver.tick_budget_s = {})",
                  tick, t.out.newton_iterations, 1e-3 * (now_ms() - t.start_ms),
                  solver.tick_budget_newton_iterations, solver.tick_budget_s));
}

/// How the last try failed, for solve_tick's error: the residual it reached (`residual`, relative
/// to the weight), or NaN where it had no valid start.
std::string TissueSimulation::Impl::failure(double residual) const {
  const std::string what = solver.dynamic ? "" : " and dynamic relaxation";
  if (std::isnan(residual))
    return fmt::format(
        "{} (no valid start even at the smallest increment: an element would invert or a node "
        "cross the support)",
        what);
  return fmt::format(
      "{} (the smallest increment reached a residual of {:.3g} of the weight, tolerance {:.3g})", what,
      residual, solver.tolerance);
}

/// A valid start for the new Dirichlet targets, which x holds, where the free nodes left as in
/// `from` (the state solved at the previous targets) invert an element. Beyond a stretch of ~3 the
/// corotated law (like StVK beyond 1.8) contracts an element's cross-section until the collapse
/// barrier holds it (det F ~ 1e-3): such a sliver next to the grasp turns over when the tool moves
/// by a few µm. The free nodes then move by the linearised response to the Dirichlet move d,
/// K_ff Δx_f = −K_fd d at `from` (the tangent predictor of load stepping), which keeps the
/// sliver's det F to first order. @returns whether x is then valid (its energy and gradient in
/// the potential).
bool TissueSimulation::Impl::follow_dirichlet(const Eigen::VectorXd& from) {
  const Eigen::VectorXd move = x - from;  // nonzero at the Dirichlet dofs only
  std::vector<double> load, response;
  potential->dirichlet_load(from, move, load);
  if (!newton->linear_solve(*potential, from, load, response)) return false;
  const std::vector<int>& free = potential->free_dofs();
  for (std::size_t p = 0; p < free.size(); ++p) x(free[p]) = from(free[p]) + response[p];
  return evaluate_state(x);
}

/// Linear predictor along the previous tick's solution change, scaled by the increments (same
/// pattern, a parallel increment); second order when the tick before moved the tools by the same
/// increment: x(t) along the lift is smooth, so x_{n+1} ≈ x_n + Δx_n + (Δx_n − Δx_{n−1}).
bool TissueSimulation::Impl::predict(const Eigen::Matrix<double, 6, 1>& increment) {
  if (last_pattern_version != pattern_version || solver.dynamic) return false;
  const double denominator = last_tool_increment.squaredNorm();
  if (!(denominator > 0.0)) return false;
  const double scale = increment.dot(last_tool_increment) / denominator;
  if (!(scale > 0.0 && (increment - scale * last_tool_increment).norm() <= 1e-6 * increment.norm()))
    return false;
  x += scale * last_dx;
  if (previous_dx_valid && std::abs(scale - 1.0) <= 1e-6) x += last_dx - previous_dx;
  return true;
}

/// The first settling tick's start: the tissue at rest touches the support at the barrier's
/// singularity (d = ε), from where Newton needs ~10 iterations to float it up into the contact
/// layer. Lifted rigidly to the gap d* at which the barrier carries the mean bottom-node weight,
/// the free nodes start next to their equilibrium (AP nodes go back to their targets).
bool TissueSimulation::Impl::settle_guess() {
  const NodalTerms& nodal = terms();
  if (!nodal.support || solver.dynamic || mesh.bottom_nodes.empty()) return false;
  const SupportBarrier& barrier = nodal.barrier;
  const double load = weight / static_cast<double>(mesh.bottom_nodes.size());
  // −κ b'(d) falls from +∞ at d = 0 to 0 at d = d̂: bisection for −κ b'(d*) = load.
  double low = 0.0, high = barrier.gap;
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (low + high);
    (-barrier.stiffness * barrier.d1(mid) > load ? low : high) = mid;
  }
  const double lift = 0.5 * (low + high) - barrier.offset;
  if (!(lift > 0.0)) return false;
  for (int i = 0; i < n; ++i) {
    if (!dirichlet(i)) x(3 * i + 2) += lift;
  }
  return true;
}

/// The predictor's history, the reactions and the tick's figures.
void TissueSimulation::Impl::finish_tick(const Tick& t, double residual) {
  terms().gravity_scale = 1.0;
  const bool same_increment = last_pattern_version == pattern_version && t.out.halvings == 0 &&
                              (t.increment - last_tool_increment).norm() <= 1e-6 * t.increment.norm();
  previous_dx_valid = same_increment && t.increment.norm() > 0.0;
  if (previous_dx_valid) previous_dx.swap(last_dx);
  last_dx = x - t.x_start;
  last_tool_increment = t.increment;
  last_pattern_version = t.out.halvings == 0 ? pattern_version : -1;
  grasp_tip = t.target;
  need_solve = false;
  settled = true;
  result = t.out;
  compute_reactions();
  result.residual = residual;
  result.solved = true;
  result.newton_iterations = t.out.newton_iterations;
  result.halvings = t.out.halvings;
  result.factorizations = static_cast<int>(newton->state().factorizations - t.factorizations_start);
  result.pcg_iterations = static_cast<int>(newton->pcg_iterations() - t.pcg_start);
  result.wall_ms = now_ms() - t.start_ms;
}

/// Dynamic relaxation from the current x (valid, the loads and Dirichlet targets set): pseudo-time
/// steps of implicit Euler, each from rest, x_{k+1} = argmin E(x) + Σ_i m_i/(2Δt²)|x_i − x_k,i|²
/// (the kinetic energy is removed after every step, as kinetic damping does). Each step is a
/// proximal-point step: it lowers E and its Newton matrix is definite for a small enough Δt, so the
/// iteration walks into a stable equilibrium where Newton on E alone stalls (a tissue falling or
/// swinging far, a buckle). Δt as kRelaxFirstDt says. Ends when E's own free-node residual is within
/// the tolerance, or within NewtonSettings::floor_factor of it with a step that moved no node by
/// more than its step_tolerance_m (Newton's floor test). `residual` is then E's residual there, else
/// the lowest one it reached.
bool TissueSimulation::Impl::relax(int& iterations, double& residual) {
  const NewtonSettings& settings = newton->settings();
  NodalTerms& t = terms();
  double dt = kRelaxFirstDt;
  Eigen::VectorXd start;
  bool done = false;
  double best = potential->free_residual();  // x's: the caller evaluated it
  for (int k = 0; k < kRelaxMaxSteps && dt >= kRelaxMinDt && !done && !over_budget(iterations); ++k) {
    start = x;
    t.inertia = true;
    t.inertia_target = x;
    t.inertia_weight = 1.0 / (dt * dt);
    double step_residual = 0.0;
    const bool valid_start = evaluate_state(x);
    const bool converged = valid_start && solve_newton(iterations, step_residual);
    const bool lowered =
        converged || (valid_start && newton->state().stalled);  // a stalled Newton still lowered E
    t.inertia = solver.dynamic;
    if (!lowered || !evaluate_state(x)) {
      x = start;
      dt *= 0.5;
      continue;
    }
    const double reached = potential->free_residual();
    best = std::fmin(best, reached);
    const double moved = (x - start).lpNorm<Eigen::Infinity>();
    done = reached <= settings.tolerance ||
           (reached <= settings.floor_factor * settings.tolerance && moved <= settings.step_tolerance_m);
    if (done) best = reached;
    dt = converged ? std::min(2.0 * dt, kRelaxMaxDt) : 0.5 * dt;
  }
  t.inertia = solver.dynamic;
  residual = best;
  if (!done) return false;
  return evaluate_state(x);  // the potential's gradient is E's own again (compute_reactions)
}

/// The fallback of solve_tick(): from the converged state at `fraction` of the tick's load (x), the
/// rest of it by dynamic relaxation (relax), in kRelaxSubsteps parts of a tool increment, or in one
/// for gravity alone (a settling tick ramps gravity, not the tools). A part that fails is halved,
/// down to 2^−max_halvings of the tick. Leaves x at the tick's equilibrium, or as it was if that
/// fails; `residual` is the last part's (relax), NaN where that part had no valid start.
bool TissueSimulation::Impl::relax_remaining(double fraction, const std::array<Eigen::Vector3d, 2>& tip_start,
                                             const std::array<Eigen::Vector3d, 2>& target, bool moved,
                                             int& iterations, double& residual) {
  const Eigen::VectorXd x_start = x;
  // No part smaller than the smallest increment Newton tried (solver.max_halvings).
  const double min_part = std::ldexp(1.0, -solver.max_halvings);
  double part = std::max(min_part, moved ? (1.0 - fraction) / kRelaxSubsteps : 1.0 - fraction);
  while (fraction < 1.0) {
    const double next = std::min(1.0, fraction + part);
    std::array<Eigen::Vector3d, 2> tips;
    for (std::size_t a = 0; a < 2; ++a) tips[a] = tip_start[a] + next * (target[a] - tip_start[a]);
    const Eigen::VectorXd before = x;
    set_dirichlet_targets(tips);
    terms().gravity_scale = moved ? 1.0 : next;
    residual = std::numeric_limits<double>::quiet_NaN();
    if ((evaluate_state(x) || follow_dirichlet(before)) && relax(iterations, residual)) {
      fraction = next;
      continue;
    }
    x = before;
    part *= 0.5;
    if (part < min_part || over_budget(iterations)) {
      x = x_start;
      return false;
    }
  }
  return true;
}

}  // namespace fras::sim
