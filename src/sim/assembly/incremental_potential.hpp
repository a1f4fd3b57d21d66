#pragma once
/// The incremental potential of a quasi-static or implicit-Euler tick (simulation.hpp):
///   E(x) = Σ_e V_e Ψ(F_e) + Σ_i m_i g z_i + κ Σ_i b(z_i + ε) + Σ_s k_s/2 |x_s − x̄_s|²
///          [+ Σ_i m_i/(2Δt²)|x_i − x̃_i|²]
/// over the free dofs, with its gradient and Newton matrix: the element part (ElementAssembly)
/// plus the nodal terms on the diagonal (NodalTerms). It is the NewtonProblem the tissue's Newton
/// solver minimises.

#include "sim/assembly/element_assembly.hpp"
#include "sim/contact/support_barrier.hpp"
#include "sim/linalg/newton_problem.hpp"
#include "sim/linalg/node_block_matrix.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace fras::sim {

/// A zero-length spring holding a free node toward an anchor: energy k/2 |x − anchor|².
struct NodeSpring {
  int node = 0;
  double stiffness_n_m = 0.0;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  ///< grasp: anchor − tip at grasp time
  Eigen::Vector3d anchor_m = Eigen::Vector3d::Zero();  ///< x̄: the rest position (AP), tip + offset (grasp)
};

/// The per-node terms of the potential and what they read.
struct NodalTerms {
  Eigen::VectorXd mass;        ///< lumped, kg per node
  double gravity = 0.0;        ///< m/s², along −z
  double gravity_scale = 1.0;  ///< < 1 only while a settling tick ramps gravity
  bool support = true;         ///< the support barrier acts (on free nodes not glued by an AP spring)
  SupportBarrier barrier;
  std::vector<std::uint8_t> fixed;     ///< per node: 1 for a Dirichlet node
  std::vector<std::uint8_t> attached;  ///< per node: 1 for an AP node
  bool spring_attachments = false;     ///< AP nodes are spring-held (and glued to the support)
  std::vector<NodeSpring> springs;
  bool inertia = false;            ///< the inertia term acts (implicit Euler, dynamic relaxation)
  double inertia_weight = 0.0;     ///< 1/Δt², s⁻²
  Eigen::VectorXd inertia_target;  ///< x̃, m
  /// Hessian-only regularisation m_i × this (s⁻²; a pseudo-inertia of Δt = 1 s, ~1e-6 of the
  /// elastic stiffness): keeps the Newton matrix definite when the tissue can slide on the
  /// frictionless support without APs. It changes the search direction, not the equilibrium.
  double regularisation = 1.0;

  bool dirichlet(int node) const { return fixed[static_cast<std::size_t>(node)] != 0; }
  /// Whether the barrier acts on a free node (not on a spring-held AP node, glued to the plane as a
  /// fixed one is).
  bool barrier_acts(int node) const {
    return support && !(spring_attachments && attached[static_cast<std::size_t>(node)] != 0);
  }
};

class IncrementalPotential final : public NewtonProblem {
 public:
  IncrementalPotential(ElementAssembly elements, NodalTerms terms, double force_scale_n);

  NodalTerms& terms() { return terms_; }
  const NodalTerms& terms() const { return terms_; }
  ElementAssembly& elements() { return elements_; }
  /// A new set of Dirichlet nodes (terms().fixed): the free dofs, the matrix pattern, the elements'
  /// scatter map.
  void build_pattern(const std::vector<std::array<int, 4>>& tets);
  const std::vector<int>& free_index() const { return free_index_; }
  /// y = (matrix + shift I) v.
  void multiply(const std::vector<double>& v, double shift, std::vector<double>& y) const {
    matrix_.multiply(elements_.elastic(), nodal_, v, shift, y);
  }
  /// −K_fd d at `at` (valid), per free dof: the load that a move d of the Dirichlet dofs (all dofs,
  /// zero at the free ones) puts on the free dofs to first order. Only the elements couple nodes.
  void dirichlet_load(const Eigen::VectorXd& at, const Eigen::VectorXd& d, std::vector<double>& load) const;
  /// |∂E/∂x| over the free dofs / the force scale.
  double free_residual() const;

  bool evaluate(const Eigen::VectorXd& at, bool want_gradient, bool want_hessian, bool project,
                bool lag_elements, double& energy) override;
  const Eigen::VectorXd& gradient() const override { return gradient_; }
  const std::vector<int>& free_dofs() const override { return free_dofs_; }
  const NodeBlockMatrix& matrix() const override { return matrix_; }
  const std::vector<double>& elastic() const override { return elements_.elastic(); }
  const std::vector<double>& nodal() const override { return nodal_; }
  void project_step(const Eigen::VectorXd& x, std::vector<double>& step) const override;
  double step_cap(const Eigen::VectorXd& x, const std::vector<double>& step) const override;
  double force_scale() const override { return force_scale_; }

 private:
  bool add_nodal_terms(const Eigen::VectorXd& at, bool want_gradient, bool want_hessian, double& energy);

  ElementAssembly elements_;
  NodalTerms terms_;
  double force_scale_ = 1.0;
  NodeBlockMatrix matrix_;
  std::vector<int> free_index_;  // per dof, −1 if Dirichlet
  std::vector<int> free_dofs_;   // free dof → dof
  std::vector<double> nodal_;    // the nodal terms' Hessian, per free dof
  Eigen::VectorXd gradient_;     // ∂E/∂x over all dofs at the last evaluation, N
};

}  // namespace fras::sim
