#pragma once
/// The element part of the incremental potential: Σ_e V_e Ψ(F_e) over the tets, its gradient and
/// its Hessian scattered into the Newton matrix's node blocks (NodeBlockMatrix). Tets are evaluated
/// kLanes at a time (Material::element_lanes), split over threads (TBB), each with its own gradient
/// and matrix values, summed after the pass.
///
/// The exact Hessian is assembled lazily (Newton with a slightly inexact Jacobian): an element whose
/// deformation gradient moved by at most kHessianReuse (each entry) since its Hessian was last
/// computed keeps that Hessian in the assembled matrix. The Hessian of every material here is smooth
/// in F, so the reused entries are off by ~1e-3 relative, two orders under the Newton solver's PCG
/// forcing term; the gradient, the energy and the convergence test are always exact. Elements
/// compressed below kHessianReuseMinJ (the collapse barrier's range and beyond) are always
/// recomputed; the per-thread sums are rebuilt from zero every kHessianRebuild assemblies and after
/// every pattern change, so round-off from the incremental updates cannot accumulate. With
/// lag_elements (a Newton solve's first iterate, the predictor's state, where a lift has moved nearly
/// every element past kHessianReuse) every element Hessian is kept from the last assembly: that
/// first step is limited by the nonlinearity anyway. BENCHMARKS.md has the measurements.
///
/// An assembly without the gradient at the positions of the last evaluation (the next Newton
/// iterate is the line search's accepted trial) takes their cached F, det F and energy instead of
/// evaluating every element again.

#include "sim/linalg/node_block_matrix.hpp"
#include "sim/material/material.hpp"
#include "sim/mesh/mesh.hpp"

#include <tbb/task_arena.h>
#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace fras::sim {

class ElementAssembly {
 public:
  static constexpr double kHessianReuse = 1e-3;
  static constexpr double kHessianReuseMinJ = 0.5;
  static constexpr int kHessianRebuild = 100;

  /// @param rest_m rest positions (m, 3 per node); `mass` (kg per node) receives the lumped mass of
  /// the tets at `density_kg_m3`. threads ≥ 1.
  ElementAssembly(const TetMesh& mesh, const Eigen::VectorXd& rest_m, std::unique_ptr<Material> material,
                  double density_kg_m3, int threads, Eigen::VectorXd& mass);
  ~ElementAssembly();
  ElementAssembly(ElementAssembly&&) noexcept;
  ElementAssembly& operator=(ElementAssembly&&) noexcept;

  /// A new pattern: the node-pair blocks each element adds to (free_index: per dof its free index
  /// or −1); every Hessian is recomputed at the next assembly.
  void set_pattern(const NodeBlockMatrix& matrix, const std::vector<int>& free_index);
  /// The next exact assembly recomputes every element Hessian.
  void invalidate_hessians() { hessian_cache_valid_ = false; }

  /// The elastic energy (J) at `at`, and with want_gradient its gradient over all dofs (overwrites
  /// `gradient`), with want_hessian the element Hessians' sum (elastic()): projected per element,
  /// or the exact one, lazily (see above). @returns false (and stops early) at an inverted element.
  bool evaluate(const Eigen::VectorXd& at, bool want_gradient, bool want_hessian, bool project,
                bool lag_elements, double& energy, Eigen::VectorXd& gradient);
  /// Adds to `out` (per free dof, free_index) the free rows of K d, K the exact element Hessians
  /// at `at` and d a displacement of the Dirichlet dofs (all dofs, zero at the free ones): the
  /// coupling K_fd d of the free dofs to a Dirichlet move. Only elements with a node where d ≠ 0
  /// are evaluated; `at` must be a valid state.
  void add_dirichlet_coupling(const Eigen::VectorXd& at, const Eigen::VectorXd& d,
                              const std::vector<int>& free_index, std::vector<double>& out) const;
  /// The block values of the last Hessian assembly.
  const std::vector<double>& elastic() const { return *elastic_; }

 private:
  struct Pass;
  void evaluate_range(int thread, Pass& pass);
  void reduce(const Pass& pass, Eigen::VectorXd& gradient);
  void load_lanes(std::ptrdiff_t first, int count, const Eigen::VectorXd& at, TetLanes& lanes) const;
  void add_gradient(std::ptrdiff_t e, int lane, const TetLanes& lanes, Eigen::VectorXd& g) const;

  const TetMesh* mesh_ = nullptr;
  std::unique_ptr<Material> material_;
  std::vector<LaneGeometry> lane_geometry_;  // tet e is lane e mod kLanes of group e / kLanes
  int threads_ = 1;
  std::unique_ptr<tbb::task_arena> arena_;
  // Per tet and node pair (kNodePair), the first slot of the node block its block of the element
  // Hessian adds to (−1: a Dirichlet node), and whether it adds transposed.
  std::vector<int> pair_slot_;
  std::vector<std::uint8_t> pair_transposed_;
  std::vector<double> values_;  // the summed element Hessians (thread 0's own, or the lazy sums)
  const std::vector<double>* elastic_ = &values_;
  std::vector<std::vector<double>> thread_values_;
  // Lazy exact Hessian: per scatter entry the value its element last added, per tet the F it was
  // computed at, per thread the sum of its elements' entries.
  std::vector<double> element_entries_;
  std::vector<Mat3> element_f_;
  std::vector<std::vector<double>> hessian_sum_;
  bool hessian_cache_valid_ = false;
  int hessian_cache_uses_ = 0;  // lazy assemblies since the sums were last rebuilt from zero
  // The deformation of the positions last evaluated (deformation_at_): per group F, det F, energy.
  std::vector<LaneDeformation> deformation_;
  Eigen::VectorXd deformation_at_;
  bool deformation_valid_ = false;
  std::vector<Eigen::VectorXd> thread_gradient_;
  std::vector<double> thread_energy_;
  std::vector<char> thread_valid_;
};

}  // namespace fras::sim
