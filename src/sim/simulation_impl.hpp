#pragma once
/// TissueSimulation's state, shared by its source files: the tissue and its holds
/// (simulation.cpp) and the tick's load stepping (simulation_tick.cpp), the probes (simulation_probes.cpp).
/// Private to src/sim.

#include "sim/assembly/incremental_potential.hpp"
#include "sim/simulation.hpp"
#include "sim/solver/newton.hpp"

#include <Eigen/Core>

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fras::sim {

constexpr double kMm = 1e-3;  // m per mm

/// The steady clock in ms, for the ticks' wall times (TickResult).
inline double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// What holds a node: nothing, an AP, or an arm's grasp (fixed as a Dirichlet node, or by a spring:
/// NodalTerms::fixed, springs).
enum NodeKind : std::uint8_t { kFree = 0, kAttached = 1, kGraspPsm1 = 2, kGraspPsm2 = 3 };

struct TissueSimulation::Impl {
  TissueConfig tissue;
  SolverConfig solver;
  GraspConfig grasp_config;
  AttachmentConfig attachment_config;
  TetMesh mesh;
  std::vector<AttachmentDisc> discs;

  int n = 0;             // nodes
  Eigen::VectorXd x;     // current positions, m, 3n
  Eigen::VectorXd rest;  // rest positions, m
  double weight = 0.0;   // N
  std::vector<Vec3> rest_mm;
  RestBounds bounds;  // of rest_mm

  std::vector<std::uint8_t> kind;  // NodeKind: what holds the node
  std::vector<int> ap_nodes;
  std::vector<int> ap_group;     // per node, its AP disc (fix_nodes(): discs.size()); −1: none
  bool has_fixed_nodes = false;  // fix_nodes() was used
  std::vector<int> spring_arm;   // per spring of the potential's terms: −1 AP, else the arm
  std::array<std::vector<int>, 2> grasped;
  std::array<std::vector<Eigen::Vector3d>, 2> grasp_offset;  // m
  std::array<Eigen::Vector3d, 2> grasp_tip{Eigen::Vector3d::Zero(),
                                           Eigen::Vector3d::Zero()};  // m, last solved

  std::unique_ptr<IncrementalPotential> potential;
  std::unique_ptr<NewtonSolver> newton;
  Ordering ordering;  // the linear solver's (set_linear_solver)
  Factorization factorization;
  std::shared_ptr<const std::vector<int>> mesh_ordering;  // of every dof (whole_mesh_ordering)
  bool pattern_dirty = true;
  bool need_solve = true;
  int pattern_version = 0;

  // Predictor and dynamics.
  Eigen::VectorXd last_dx;  // change of x over the last solved tick
  Eigen::Matrix<double, 6, 1> last_tool_increment = Eigen::Matrix<double, 6, 1>::Zero();
  int last_pattern_version = -1;
  Eigen::VectorXd previous_dx;  // change of x over the tick before, when it had the same increment
  bool previous_dx_valid = false;
  bool settled = false;      // a tick has been solved (settle_guess() only before)
  Eigen::VectorXd velocity;  // m/s (dynamic)

  double state_energy = 0.0;    // J, of the state evaluate_state() last accepted
  std::vector<Vec3> reactions;  // N
  TickResult result;
  int tick = 0;

  Impl(const TissueConfig& tissue_config, const SolverConfig& solver_config,
       const GraspConfig& grasp_settings, const AttachmentConfig& attachment_settings, TetMesh tet_mesh,
       std::vector<AttachmentDisc> attachment_discs);

  NodalTerms& terms() { return potential->terms(); }
  const NodalTerms& terms() const { return potential->terms(); }
  bool dirichlet(int node) const { return terms().dirichlet(node); }
  bool in_contact(int node) const { return !dirichlet(node) && terms().barrier_acts(node); }

  // simulation.cpp: the tissue and its holds.
  void attach_discs();
  template <typename Predicate>
  void remove_springs(const Predicate& drop);
  void build_pattern();
  void set_dirichlet_targets(const std::array<Eigen::Vector3d, 2>& tips_m);
  bool held() const;
  void compute_reactions();
  /// Whether `at` is a valid state; if so its energy is in state_energy and its gradient the
  /// potential's.
  bool evaluate_state(const Eigen::VectorXd& at) {
    return potential->evaluate(at, true, false, true, false, state_energy);
  }
  bool solve_newton(int& iterations, double& residual) {
    return newton->solve(*potential, x, state_energy, iterations, residual);
  }

  // simulation_tick.cpp: the tick.
  struct Tick;
  TickResult step(const std::array<Vec3, 2>& tip_mm);
  void solve_tick(Tick& t, double& residual);
  bool predict(const Eigen::Matrix<double, 6, 1>& increment);
  bool settle_guess();
  bool relax(int& iterations, double& residual);
  bool relax_remaining(double fraction, const std::array<Eigen::Vector3d, 2>& tip_start,
                       const std::array<Eigen::Vector3d, 2>& target, bool moved, int& iterations,
                       double& residual);
  void finish_tick(const Tick& t, double residual);
  std::string failure(double residual) const;
  /// Whether this tick has spent its budget (solver.tick_budget_*): `iterations` Newton iterations
  /// so far, wall time since tick_start_ms.
  bool over_budget(int iterations) const;
  [[noreturn]] void fail_over_budget(const Tick& t);
  double tick_start_ms = 0.0;
  bool follow_dirichlet(const Eigen::VectorXd& from);
};

template <typename Predicate>
void TissueSimulation::Impl::remove_springs(const Predicate& drop) {
  auto& springs = terms().springs;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < springs.size(); ++k) {
    if (drop(springs[k], spring_arm[k])) continue;
    springs[kept] = springs[k];
    spring_arm[kept] = spring_arm[k];
    ++kept;
  }
  springs.resize(kept);
  spring_arm.resize(kept);
}

}  // namespace fras::sim
