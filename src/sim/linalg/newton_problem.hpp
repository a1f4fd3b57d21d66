#pragma once
/// The interface between a nonlinear problem and its Newton solver: the incremental potential
/// (assembly/) implements it, NewtonSolver (solver/) minimises any implementation. Here, below
/// both, so that neither includes the other.

#include "sim/linalg/node_block_matrix.hpp"

#include <Eigen/Core>

#include <vector>

namespace fras::sim {

/// What NewtonSolver (solver/newton.hpp) minimises: an energy E of a state x (all dofs, the Dirichlet ones at
/// their targets) over its free dofs, with its gradient and Newton matrix elastic() + diag(nodal()) on
/// matrix()'s pattern.
class NewtonProblem {
 public:
  virtual ~NewtonProblem() = default;
  /// E(at), J; with want_gradient also gradient(); with want_hessian the Newton matrix: the exact
  /// Hessian, or (project) the per-element projected one; lag_elements keeps the element Hessians
  /// of the last exact assembly. @returns false at an invalid state (E undefined there).
  virtual bool evaluate(const Eigen::VectorXd& at, bool want_gradient, bool want_hessian, bool project,
                        bool lag_elements, double& energy) = 0;
  virtual const Eigen::VectorXd& gradient() const = 0;  ///< ∂E/∂x at the last evaluation, N
  virtual const std::vector<int>& free_dofs() const = 0;
  virtual const NodeBlockMatrix& matrix() const = 0;
  virtual const std::vector<double>& elastic() const = 0;  ///< the matrix's block values
  virtual const std::vector<double>& nodal() const = 0;    ///< its diagonal nodal terms, per free dof
  /// Removes from a step (free dofs) what E cannot see (exact symmetries, see TissueSimulation).
  virtual void project_step(const Eigen::VectorXd& x, std::vector<double>& step) const = 0;
  /// The largest step fraction along `step` that stays clear of E's singularities.
  virtual double step_cap(const Eigen::VectorXd& x, const std::vector<double>& step) const = 0;
  virtual double force_scale() const = 0;  ///< what the residual is relative to (the weight), N
};

}  // namespace fras::sim
