#pragma once
/// Projected Newton for the incremental potential (the solver of TissueSimulation): inexact Newton
/// steps by conjugate gradients on the current Hessian, preconditioned by a lagged single-precision
/// Cholesky factor (SparseCholesky), refactorised when it stops being a good preconditioner; a
/// shifted or per-element projected Hessian where the exact one is indefinite; a backtracking line
/// search that never leaves the problem's valid states.

#include "sim/linalg/newton_problem.hpp"
#include "sim/linalg/node_block_matrix.hpp"
#include "sim/linalg/pcg.hpp"
#include "sim/linalg/sparse_cholesky.hpp"

#include <Eigen/Core>

#include <memory>
#include <utility>
#include <vector>

namespace fras::sim {

/// How NewtonSolver works; the defaults are the tissue simulation's (BENCHMARKS.md has the
/// measurements behind them).
struct NewtonSettings {
  double tolerance = 1e-6;  ///< converged: free-node residual ≤ this × the problem's force scale
  int max_iterations = 30;  ///< Newton iterations before the solve gives up (stalled)
  /// Round-off floor: within floor_factor × tolerance, a full step from a fresh factorisation that
  /// moves no free dof by more than step_tolerance_m also converges (the stiff support barrier can
  /// put the attainable residual near the tolerance; Li et al. 2020 §4's Newton step test).
  double floor_factor = 100.0;
  double step_tolerance_m = 1e-7;
  double armijo = 1e-4;     ///< sufficient decrease of the line search
  double min_step = 1e-10;  ///< the smallest step fraction tried after a fresh factorisation
  /// Lagged steps: PCG to this relative residual (the forcing term η of inexact Newton, Eisenstat &
  /// Walker 1996) within pcg_max_iterations; a PCG that ends above pcg_accept is replaced by a fresh
  /// factorisation at once, one that needed more than pcg_refactor_iterations (a stale factor) or
  /// ended short of the tolerance is taken and the factor renewed at the next iterate.
  double pcg_tolerance = 0.1;
  int pcg_max_iterations = 12;
  double pcg_accept = 0.5;
  int pcg_refactor_iterations = 4;
  /// The step right after a (single-precision) factorisation: PCG preconditioned by the fresh factor
  /// to this accuracy, else the factor's direct solve.
  double fresh_pcg_tolerance = 1e-3;
  int fresh_pcg_max_iterations = 50;
  /// The lagged factor's preconditioner follows diagonal nodal terms that fell by more than
  /// nodal_drop of the factored diagonal (nodes lifting off the support lose the barrier's
  /// stiffness), at most max_nodal_drops of them, exactly (SparseCholesky::set_diagonal_change).
  double nodal_drop = 0.1;
  int max_nodal_drops = 64;
  /// A shifted or projected factor is renewed while the residual falls by less than this per step.
  double lag_rate = 0.25;
  /// A full step of a projected or shifted Hessian is lengthened (doubled while the energy falls)
  /// up to this many times: such a Hessian overestimates the curvature where the exact one is
  /// indefinite and would walk a long descent path in short steps.
  double max_expansion = 64.0;
};

/// The factor NewtonSolver keeps between solves, and what the last solve did.
struct NewtonState {
  bool factor_valid = false;      ///< the factor holds a definite matrix of the current pattern
  bool factor_projected = false;  ///< ... of the per-element projected Hessian (else the exact one)
  double factor_shift = 0.0;      ///< ... plus this τ on the diagonal, N/m
  long factorizations = 0;        ///< numeric factorisations so far, failed ones included
  bool stalled = false;           ///< the last solve ran out of iterations from a valid state
  std::vector<double> factored_nodal, factored_diagonal;  ///< of the last factorised matrix
};

class NewtonSolver {
 public:
  NewtonSolver(NewtonSettings settings, Ordering ordering, Factorization kind);

  /// A new pattern (the problem's matrix()): its symbolic analysis, with the fill-reducing
  /// `ordering` if given (SparseCholesky::analyze); the factor is invalid.
  void analyze(const NodeBlockMatrix& matrix, const std::vector<int>* ordering = nullptr);
  /// Newton from x, whose energy and gradient the problem's last evaluate() left (start_energy).
  /// @returns whether it converged; x is then the solution (else a valid state of lower energy
  /// when state().stalled, or undefined).
  bool solve(NewtonProblem& problem, Eigen::VectorXd& x, double start_energy, int& iterations,
             double& residual);
  /// The solution of the Newton matrix at x for `rhs` (free dofs): a fresh factorisation of the
  /// exact Hessian, else of the shifted or projected one as a solve's refactorisation falls back;
  /// the next solve starts from that factor. @returns false at an invalid x or where no factor or
  /// no finite solution was found.
  bool linear_solve(NewtonProblem& problem, const Eigen::VectorXd& x, const std::vector<double>& rhs,
                    std::vector<double>& solution);
  /// Numeric factorisation of the problem's matrix + shift I (single precision, or by
  /// cholmod_factorize itself with `with_cholmod`). @returns false if it is not definite.
  bool factorize(const NewtonProblem& problem, double shift = 0.0, bool with_cholmod = false);
  /// Chooses CHOLMOD's ordering and factorisation kind; the next analyze() uses them.
  void set_linear_solver(Ordering ordering, Factorization kind);

  NewtonState& state() { return state_; }
  const NewtonSettings& settings() const { return settings_; }
  long pcg_iterations() const { return cg_.total_iterations(); }
  double factor_nonzeros() const { return cholesky_->factor_nonzeros(); }

 private:
  struct Iteration;
  double residual_of(const NewtonProblem& problem) const;
  double pcg(const NewtonProblem& problem, const std::vector<double>& rhs, std::vector<double>& step,
             double tolerance, int max_iterations);
  void follow_nodal_drops(const NewtonProblem& problem);
  bool refactorize(NewtonProblem& problem, const Eigen::VectorXd& x, Iteration& it);
  bool lagged_step(NewtonProblem& problem, const Eigen::VectorXd& x, Iteration& it, int iteration);
  bool measure_step(const NewtonProblem& problem, const Eigen::VectorXd& x, Iteration& it) const;
  int line_search(NewtonProblem& problem, Eigen::VectorXd& x, Iteration& it);

  NewtonSettings settings_;
  NewtonState state_;
  std::unique_ptr<SparseCholesky> cholesky_;
  ConjugateGradients cg_;
  std::vector<double> csc_values_;
  std::vector<std::pair<double, int>> nodal_drops_;
  std::vector<int> drop_rows_;
  std::vector<double> drop_sizes_;
  std::vector<double> diagonal_;
};

}  // namespace fras::sim
