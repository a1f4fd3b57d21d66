#include "sim/solver/newton.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace fras::sim {

/// One solve's loop state (NewtonSolver::solve).
struct NewtonSolver::Iteration {
  std::vector<double> rhs, step;
  Eigen::VectorXd trial, expanded;
  double energy = 0.0;    // E at x (when gradient_at_x), J
  double residual = 0.0;  // at x
  double previous_residual = std::numeric_limits<double>::infinity();
  bool refactor = false;       // factorise at this iterate
  bool refactor_next = false;  // a truncated PCG step was taken: refactorise at the next iterate
  bool exact = false;          // the current factor is of the exact Hessian
  bool skip_exact = false;     // the exact Hessian failed at the last refactorisation
  bool gradient_at_x = true;   // `energy` and the problem's gradient are x's
  int assembled = -1;          // the Hessian in the matrix at x: −1 none yet, 0 exact, 1 projected
  double alpha_cap = 0.0;      // the step's largest fraction (NewtonProblem::step_cap)
  double alpha = 0.0;          // the fraction the line search took
  double descent = 0.0;        // g · step
  double step_max = 0.0;       // |step|∞
};

NewtonSolver::NewtonSolver(NewtonSettings settings, Ordering ordering, Factorization kind)
    : settings_(settings), cholesky_(std::make_unique<SparseCholesky>(ordering, kind)) {}

void NewtonSolver::set_linear_solver(Ordering ordering, Factorization kind) {
  cholesky_ = std::make_unique<SparseCholesky>(ordering, kind);
  state_.factor_valid = false;
}

void NewtonSolver::analyze(const NodeBlockMatrix& matrix, const std::vector<int>* ordering) {
  if (matrix.size() > 0) cholesky_->analyze(matrix.size(), matrix.col_ptr(), matrix.row_index(), ordering);
  state_.factor_valid = false;
}

double NewtonSolver::residual_of(const NewtonProblem& problem) const {
  double sum = 0.0;
  const Eigen::VectorXd& g = problem.gradient();
  for (int dof : problem.free_dofs()) sum += g(dof) * g(dof);
  return std::sqrt(sum) / std::max(problem.force_scale(), 1e-300);
}

bool NewtonSolver::factorize(const NewtonProblem& problem, double shift, bool with_cholmod) {
  problem.matrix().gather_csc(problem.elastic(), problem.nodal(), shift, csc_values_,
                              state_.factored_diagonal);
  state_.factored_nodal = problem.nodal();
  return with_cholmod ? cholesky_->factorize_with_cholmod(csc_values_)
                      : cholesky_->factorize(csc_values_, Precision::single);
}

double NewtonSolver::pcg(const NewtonProblem& problem, const std::vector<double>& rhs,
                         std::vector<double>& step, double tolerance, int max_iterations) {
  const NodeBlockMatrix& matrix = problem.matrix();
  const double shift = state_.factor_shift;
  return cg_.solve(
      rhs, step, tolerance, max_iterations,
      [&](const std::vector<double>& v, std::vector<double>& y) {
        matrix.multiply(problem.elastic(), problem.nodal(), v, shift, y);
      },
      [&](const std::vector<double>& r, std::vector<double>& z) { cholesky_->solve_approximate(r, z); });
}

/// Lowers the lagged factor's diagonal to the current nodal terms where they fell (nodal_drop).
/// Where the lowered matrix would not be definite (an exact Hessian that only the barrier made
/// definite) the factor stays as it is.
void NewtonSolver::follow_nodal_drops(const NewtonProblem& problem) {
  const std::vector<double>& nodal = problem.nodal();
  const std::vector<double>& factored = state_.factored_nodal;
  nodal_drops_.clear();
  for (std::size_t p = 0; p < nodal.size(); ++p) {
    const double fall = factored[p] - nodal[p];
    if (fall > settings_.nodal_drop * state_.factored_diagonal[p])
      nodal_drops_.emplace_back(fall / state_.factored_diagonal[p], static_cast<int>(p));
  }
  const auto most = static_cast<std::size_t>(settings_.max_nodal_drops);
  if (nodal_drops_.size() > most) {
    std::nth_element(nodal_drops_.begin(), nodal_drops_.begin() + settings_.max_nodal_drops,
                     nodal_drops_.end(), std::greater<>());
    nodal_drops_.resize(most);
  }
  drop_rows_.clear();
  drop_sizes_.clear();
  for (const auto& [relative, p] : nodal_drops_) {
    drop_rows_.push_back(p);
    drop_sizes_.push_back(factored[static_cast<std::size_t>(p)] - nodal[static_cast<std::size_t>(p)]);
  }
  cholesky_->set_diagonal_change(drop_rows_, drop_sizes_);
}

/// A step by PCG on the current exact Hessian, preconditioned by the lagged factor (decides
/// it.refactor / it.refactor_next as NewtonSettings::pcg_accept says). At a solve's first
/// iterate the element Hessians are lagged (the predictor's state; see ElementAssembly).
bool NewtonSolver::lagged_step(NewtonProblem& problem, const Eigen::VectorXd& x, Iteration& it,
                               int iteration) {
  if (!problem.evaluate(x, false, true, false, iteration == 0, it.energy)) return false;
  it.assembled = 0;
  follow_nodal_drops(problem);
  const double reached = pcg(problem, it.rhs, it.step, settings_.pcg_tolerance, settings_.pcg_max_iterations);
  if (reached > settings_.pcg_accept)
    it.refactor = true;
  else if (reached > settings_.pcg_tolerance || cg_.iterations() > settings_.pcg_refactor_iterations)
    it.refactor_next = true;
  return true;
}

/// Factorises the Hessian at x and takes the fresh factor's step. The exact Hessian is tried first
/// at every refactorisation (where Cholesky succeeds Newton keeps its quadratic convergence); where
/// it is indefinite, first the exact one shifted by τ I (Levenberg–Marquardt; Nocedal & Wright
/// §3.4; τ from 1e-4 of the median diagonal up by 100× per try: unlike the per-element projection
/// it keeps the small curvature of a developing buckle), then the per-element projected one, which
/// the next refactorisation skips (at most one failed factorisation per two). The median, not the
/// mean: the support barrier's diagonal is ~100× the elastic one.
bool NewtonSolver::refactorize(NewtonProblem& problem, const Eigen::VectorXd& x, Iteration& it) {
  if (it.assembled != static_cast<int>(it.skip_exact) &&
      !problem.evaluate(x, false, true, it.skip_exact, false, it.energy))
    return false;
  it.exact = !it.skip_exact;
  state_.factor_valid = factorize(problem);
  ++state_.factorizations;
  state_.factor_projected = it.skip_exact;
  state_.factor_shift = 0.0;
  if (!state_.factor_valid && it.exact) {
    it.exact = false;
    const std::size_t nf = problem.free_dofs().size();
    diagonal_.resize(nf);
    for (std::size_t k = 0; k < nf; ++k)
      diagonal_[k] = problem.matrix().diagonal(problem.elastic(), problem.nodal(), k);
    std::nth_element(diagonal_.begin(), diagonal_.begin() + static_cast<std::ptrdiff_t>(nf / 2),
                     diagonal_.end());
    const double median = diagonal_[nf / 2];
    double applied = 0.0;
    for (double tau = 1e-4 * median; tau <= 1.01 * median && !state_.factor_valid; tau *= 100.0) {
      applied = tau;
      state_.factor_valid = factorize(problem, applied);
      ++state_.factorizations;
    }
    state_.factor_shift = applied;
  }
  bool projected = it.skip_exact;
  if (!state_.factor_valid && !it.skip_exact) {
    projected = true;
    if (!problem.evaluate(x, true, true, true, false, it.energy)) return false;
    state_.factor_valid = factorize(problem);
    ++state_.factorizations;
    state_.factor_projected = true;
    state_.factor_shift = 0.0;
  }
  it.skip_exact = projected && !it.skip_exact;
  if (!state_.factor_valid) return false;
  // The step of a fresh factorisation (single precision): PCG on it, else its direct solve.
  if (!(pcg(problem, it.rhs, it.step, settings_.fresh_pcg_tolerance, settings_.fresh_pcg_max_iterations) <=
        settings_.fresh_pcg_tolerance))
    cholesky_->solve(it.rhs, it.step);
  return true;
}

bool NewtonSolver::linear_solve(NewtonProblem& problem, const Eigen::VectorXd& x,
                                const std::vector<double>& rhs, std::vector<double>& solution) {
  Iteration it;
  it.rhs = rhs;
  it.step.assign(rhs.size(), 0.0);
  if (!refactorize(problem, x, it)) return false;
  solution.swap(it.step);
  return std::all_of(solution.begin(), solution.end(), [](double v) { return std::isfinite(v); });
}

/// The step's descent g · step, its largest entry and the longest admissible fraction of it.
/// @returns false for a step that is not finite.
bool NewtonSolver::measure_step(const NewtonProblem& problem, const Eigen::VectorXd& x, Iteration& it) const {
  const std::vector<int>& free = problem.free_dofs();
  it.descent = 0.0;
  it.step_max = 0.0;
  for (std::size_t p = 0; p < free.size(); ++p) {
    const double s = it.step[p];
    if (!std::isfinite(s)) return false;
    it.descent += problem.gradient()(free[p]) * s;
    it.step_max = std::max(it.step_max, std::abs(s));
  }
  it.alpha_cap = problem.step_cap(x, it.step);
  return true;
}

/// Backtracking from the longest admissible step to an Armijo decrease (near convergence, where the
/// decrease drowns in round-off, a lower residual instead), then, for a full step of a non-exact
/// Hessian, lengthened while the energy falls (NewtonSettings::max_expansion). Leaves the accepted
/// trial in it.trial. @returns 0 rejected, 1 accepted, 2 accepted and lengthened.
int NewtonSolver::line_search(NewtonProblem& problem, Eigen::VectorXd& x, Iteration& it) {
  const std::vector<int>& free = problem.free_dofs();
  const auto nf = static_cast<int>(free.size());
  const double scale = std::abs(it.energy) + problem.force_scale() * 1e-3;
  const double slack = 1e-13 * scale;
  const double min_step = it.refactor ? settings_.min_step : 1e-3;  // a poor lagged step: refactor instead
  double alpha = std::min(1.0, it.alpha_cap), trial_energy = 0.0;
  bool accepted = false;
  while (alpha >= min_step) {
    it.trial = x;
    for (int p = 0; p < nf; ++p)
      it.trial(free[static_cast<std::size_t>(p)]) += alpha * it.step[static_cast<std::size_t>(p)];
    // With the gradient: a step taken needs it at the top of the next iteration anyway.
    const bool evaluated = problem.evaluate(it.trial, true, false, true, false, trial_energy);
    if (evaluated && trial_energy <= it.energy + settings_.armijo * alpha * it.descent + slack) {
      accepted = true;
      break;
    }
    if (evaluated && -alpha * it.descent < 1e-10 * scale && residual_of(problem) < it.residual) {
      accepted = true;
      break;
    }
    alpha *= 0.5;
  }
  if (!accepted) return 0;
  bool expanded = false;
  if (alpha == 1.0 && !it.exact) {
    double best_energy = trial_energy;
    for (double longer = 2.0; longer <= settings_.max_expansion && longer <= it.alpha_cap; longer *= 2.0) {
      it.expanded = x;
      for (int p = 0; p < nf; ++p)
        it.expanded(free[static_cast<std::size_t>(p)]) += longer * it.step[static_cast<std::size_t>(p)];
      double expanded_energy = 0.0;
      if (!problem.evaluate(it.expanded, false, false, true, false, expanded_energy) ||
          !(expanded_energy < best_energy))
        break;
      best_energy = expanded_energy;
      it.trial.swap(it.expanded);
      alpha = longer;
      expanded = true;
    }
  }
  it.alpha = alpha;
  if (!expanded) it.energy = trial_energy;
  return expanded ? 2 : 1;
}

/// Newton from x. The factorisation is kept between iterations and solves; meanwhile each step
/// solves the current Hessian (exact, or exact + τ I for a shifted factor) by PCG with the lagged
/// factor as preconditioner (lagged_step). A projected factor gives chord steps (its Hessian costs a
/// 9×9 eigendecomposition per compressed element, about one factorisation per assembly). The
/// Hessian is refactorised at the current iterate (refactorize) when PCG fails or was slow, when
/// the residual did not fall (for a shifted or projected factor: fell less than lag_rate), or when
/// a lagged step fails the line search. Converged: residual ≤ tolerance, or the round-off floor
/// test (NewtonSettings::floor_factor).
bool NewtonSolver::solve(NewtonProblem& problem, Eigen::VectorXd& x, double start_energy, int& iterations,
                         double& residual) {
  state_.stalled = false;
  const std::vector<int>& free = problem.free_dofs();
  const auto nf = static_cast<int>(free.size());
  Iteration it;
  it.rhs.resize(static_cast<std::size_t>(nf));
  it.step.resize(static_cast<std::size_t>(nf));
  it.trial.resize(x.size());
  it.expanded.resize(x.size());
  it.energy = start_energy;
  it.refactor = !state_.factor_valid;
  it.exact = !state_.factor_projected && state_.factor_shift == 0.0;
  for (int iteration = 0;; ++iteration) {
    if (!it.gradient_at_x) {
      if (!problem.evaluate(x, true, it.refactor, it.skip_exact, false, it.energy)) return false;
    } else if (it.refactor && !problem.evaluate(x, false, true, it.skip_exact, false, it.energy)) {
      return false;
    }
    it.gradient_at_x = false;
    residual = it.residual = residual_of(problem);
    if (!std::isfinite(residual)) return false;
    if (residual <= settings_.tolerance || nf == 0) return true;
    if (iteration >= settings_.max_iterations) {
      state_.stalled = true;  // a valid state of lower energy than the start: worth resuming from
      return false;
    }
    const Eigen::VectorXd& g = problem.gradient();
    for (int p = 0; p < nf; ++p) it.rhs[static_cast<std::size_t>(p)] = -g(free[static_cast<std::size_t>(p)]);
    it.assembled = it.refactor ? static_cast<int>(it.skip_exact) : -1;
    // A slow fall keeps the old rule where a fresh factorisation changes the step: a shifted or
    // projected factor. With an exact factor PCG already solves the current exact Hessian, so only
    // a residual that did not fall at all renews it (which also reaches the floor test).
    if (!it.refactor && residual > settings_.lag_rate * it.previous_residual &&
        (!it.exact || residual >= it.previous_residual))
      it.refactor = true;
    if (!it.refactor && state_.factor_projected) {
      cholesky_->solve(it.rhs, it.step);
    } else if (!it.refactor && !lagged_step(problem, x, it, iteration)) {
      return false;
    }
    if (it.refactor && !refactorize(problem, x, it)) return false;
    problem.project_step(x, it.step);
    ++iterations;
    if (!measure_step(problem, x, it)) return false;
    const bool at_floor = it.refactor && residual <= settings_.floor_factor * settings_.tolerance &&
                          it.step_max <= settings_.step_tolerance_m;
    if (it.descent >= 0.0 && !it.refactor) {
      // A lagged step that is no descent direction (round-off in PCG): retry with a fresh factor.
      it.refactor = true;
      it.refactor_next = false;
      it.previous_residual = std::numeric_limits<double>::infinity();
      it.gradient_at_x = true;  // x did not move
      continue;
    }
    if (it.descent >= 0.0) return at_floor;  // the factor is of a definite matrix: round-off only
    const int searched = line_search(problem, x, it);
    if (searched == 0) {
      // A stalled line search at the round-off floor is convergence, not failure.
      if (at_floor) return true;
      if (it.refactor) return false;
      it.refactor = true;  // retry this iterate with a fresh Hessian
      it.refactor_next = false;
      it.previous_residual = std::numeric_limits<double>::infinity();
      continue;
    }
    x.swap(it.trial);
    it.gradient_at_x = searched == 1;
    if (at_floor && it.alpha == 1.0) {
      // Converged on the step: the gradient at the new x is the reported residual.
      if (!it.gradient_at_x && !problem.evaluate(x, true, false, true, false, it.energy)) return false;
      residual = residual_of(problem);
      return std::isfinite(residual) && residual <= settings_.floor_factor * settings_.tolerance;
    }
    it.previous_residual = residual;
    it.refactor = it.refactor_next;
    it.refactor_next = false;
  }
}

}  // namespace fras::sim
