#pragma once
/// The FE tissue simulation of §III-B.4 (docs/architecture.md, "Simulation"): per control tick, the tools
/// move by one increment and the tissue's equilibrium is found by minimising the incremental
/// potential
///   E(x) = Σ_e V_e Ψ(F_e) + Σ_i m_i g z_i + κ Σ_i b(z_i + ε) + Σ_s k_s/2 |x_s − x̄_s|²
///          [+ Σ_i m_i/(2Δt²)|x_i − x̃_i|²]
/// over the free nodes, with attachment-point (AP) and grasped nodes as Dirichlet conditions, or
/// (attachments.model / grasp.model = spring) held by zero-length springs toward their rest
/// position (AP) or their grasped offset from the tool tip. Positions at the API are in mm in the
/// tissue frame (centred in x–y, bottom at z = 0, z up); forces in N.
///
/// The units, each in its folder of src/sim: material/ (Ψ of the hyperelastic laws), contact/
/// (the support plane z = 0 as an IPC barrier b, SupportBarrier), assembly/ (E, its gradient and
/// Newton matrix: IncrementalPotential, a NewtonProblem), linalg/ (the node-block matrix, PCG,
/// sparse Cholesky, the NewtonProblem interface), solver/ (projected Newton, NewtonSolver). This
/// class holds the tissue: its nodes, what holds them, the reactions (simulation.cpp); its tick,
/// the load continuation and dynamic relaxation, is simulation_tick.cpp.

#include "core/config.hpp"
#include "core/observation.hpp"
#include "core/types.hpp"
#include "sim/linalg/sparse_cholesky.hpp"
#include "sim/mesh/mesh.hpp"

#include <array>
#include <memory>
#include <vector>

namespace fras::sim {

/// An attachment point: bottom-surface nodes whose x–y distance to centre_mm is at most
/// radius_mm are fixed (docs/architecture.md, "Modelling choices"); see AttachmentConfig::model for the other
/// ways a disc can hold the tissue.
struct AttachmentDisc {
  Vec3 centre_mm = Vec3::Zero();  ///< tissue frame, mm (z ignored)
  double radius_mm = 5.0;
};

/// Which numeric factorisation TissueSimulation::time_factorization_ms times.
enum class FactorizationTimer { cholmod, solver };

/// What one control tick produced.
struct TickResult {
  std::array<double, 2> tool_force_n{0.0, 0.0};  ///< |Σ reactions over the arm's grasped nodes|, N
  std::array<Vec3, 2> tool_force_vec_n{Vec3::Zero(),
                                       Vec3::Zero()};  ///< the sum itself (force on the tissue), N
  double max_node_force_n =
      0.0;  ///< max over held (Dirichlet or spring) nodes of |reaction| (the paper's max Σ), N
  double max_ap_force_n = 0.0;  ///< max over AP (fixed or spring) nodes of |reaction|, N
  /// Per AP disc (then, if fix_nodes() was used, one entry for those nodes): Σ of the reactions
  /// (or spring forces) of its nodes, the force that AP exerts on the tissue, N.
  std::vector<Vec3> ap_reaction_vec_n;
  /// max over the AP discs of |ap_reaction_vec_n|: the load of the most loaded attachment, N.
  double ap_reaction_n = 0.0;
  int newton_iterations = 0;  ///< over all sub-steps of this tick
  int halvings = 0;           ///< tool-increment halvings needed (0 = the full increment solved)
  int factorizations = 0;     ///< CHOLMOD numeric factorisations in this tick (incl. failed ones)
  int pcg_iterations = 0;     ///< conjugate-gradient iterations of this tick's Newton steps
  double residual = 0.0;      ///< final free-node force residual / tissue weight
  double wall_ms = 0.0;
  bool solved = false;  ///< false when nothing changed and the previous state was returned
};

/// The incremental potential and its derivatives at given positions (TissueSimulation::
/// probe_potential), for checking the assembly by finite differences.
struct PotentialProbe {
  bool valid = false;          ///< false: an inverted element or a node at the barrier's singularity
  double energy_j = 0.0;       ///< E, J
  Eigen::VectorXd gradient_n;  ///< ∂E/∂x over all 3 × nodes dofs (node-major), N
  /// The Newton matrix on the free dofs (dense; free dofs in node-major order, free_dofs): the exact
  /// Hessian of every term plus the Hessian-only regularisation on the diagonal.
  Eigen::MatrixXd free_hessian_n_m;
  Eigen::VectorXd regularisation_n_m;  ///< that regularisation, per free dof, N/m
  std::vector<int> free_dofs;          ///< free dof → dof
};

class TissueSimulation {
 public:
  /// @param mesh rest mesh in mm (validated here); @param attachments AP discs.
  /// @throws InputError for invalid material parameters or mesh.
  TissueSimulation(const TissueConfig& tissue, const SolverConfig& solver, const GraspConfig& grasp,
                   const AttachmentConfig& attachment, TetMesh mesh, std::vector<AttachmentDisc> attachments);
  TissueSimulation(const Config& config, TetMesh mesh, std::vector<AttachmentDisc> attachments);
  ~TissueSimulation();
  TissueSimulation(TissueSimulation&&) noexcept;
  TissueSimulation& operator=(TissueSimulation&&) noexcept;

  /// Captures the free nodes within grasp.capture_radius_mm of tip_mm (current positions; AP
  /// nodes and nodes held by the other arm excluded). They then follow this arm's tip rigidly,
  /// keeping their offset at grasp time (grasp.model = rigid), or are pulled toward that offset by
  /// springs sharing grasp.spring_stiffness_n_m (spring). Replaces a previous grasp of the arm.
  /// @returns the number of captured nodes; 0 is a valid answer (nothing is held).
  int grasp(Arm arm, const Vec3& tip_mm);
  /// Holds extra nodes fixed at their rest positions (e.g. a clamped end); they are treated as
  /// AP nodes (attachment_nodes(), max_ap_force_n).
  /// @throws InputError for an index out of range or a node held by a grasp.
  void fix_nodes(const std::vector<int>& nodes);
  /// Frees the arm's grasped nodes (no-op when it holds none).
  void release(Arm arm);

  /// One control tick: grasped nodes move with the tips (tissue frame, mm), then the
  /// equilibrium is solved from the previous state (warm start, linear predictor along the
  /// previous increment; where moving the grasped nodes alone would invert an element, the free
  /// nodes follow them by the linearised response). A failed solve is retried with the tool
  /// increment halved, up to solver.max_halvings times, then by dynamic relaxation. Quasi-static
  /// ticks in which nothing moved and no grasp changed return at once with the previous solution
  /// (solved = false).
  /// @throws SimulationError naming the tick and how its last try failed (the residual it reached,
  /// or no valid start) when no equilibrium is found.
  TickResult step(const std::array<Vec3, 2>& tip_mm);

  /// Does ahead of the next step() what it would do first and what needs no tool position: before
  /// the first tick, the rest state under gravity with nothing grasped (the solve the first step()
  /// would make; not a tick: tick() is unchanged; not in the dynamic solver, whose first ticks are
  /// the settle), and after a grasp or a release changed the free dofs, the matrix pattern and the
  /// factor's analysis. The loop calls it while a control tick elapses (after the tick's commands
  /// left, before its readings are in), so that over a robot link this work adds nothing to the
  /// time from a reading to the next command.
  /// @throws SimulationError as step() does.
  void prepare();

  const TickResult& last_result() const;
  /// Current node positions, mm.
  std::vector<Vec3> positions_mm() const;
  Vec3 position_mm(int node) const;
  const std::vector<Vec3>& rest_positions_mm() const;
  const TetMesh& mesh() const;
  const std::vector<int>& top_nodes() const;
  const std::vector<int>& attachment_nodes() const;
  const std::vector<AttachmentDisc>& attachments() const;
  const std::vector<int>& grasped_nodes(Arm arm) const;
  bool grasping(Arm arm) const;
  /// Reaction force at every node (N; force the constraint or spring exerts on the tissue):
  /// nonzero at AP and grasped nodes only.
  const std::vector<Vec3>& reaction_forces_n() const;
  /// Contact force of the support on every node (N, along +z).
  std::vector<Vec3> support_forces_n() const;
  /// Total weight m g of the tissue, N.
  double weight_n() const;
  /// Ticks stepped so far.
  int tick() const;
  /// Unknowns of the Newton system (3 × free nodes).
  int free_dofs() const;

  /// S_E for situation awareness (Alg. 1): top-surface and all node positions, AP centres,
  /// tool forces, max nodal force, grasped node counts and the rest x–y extent.
  TissueObservation observe(const Vec3& roi_mm) const;

  /// Wall time (ms) of one numeric factorisation of the last Newton matrix, for comparing a tick
  /// with the cost of one factorisation: by cholmod_factorize (the default, `fras sim`'s factor_ms),
  /// or by the solver's own supernodal factorisation on CHOLMOD's symbolic factor as the ticks use it
  /// (SparseCholesky, in single precision where float does not break down).
  double time_factorization_ms(FactorizationTimer timer = FactorizationTimer::cholmod);

  /// E, its gradient and (with_hessian) its Newton matrix at positions_mm (one per node, mm; the
  /// held nodes as given), with the current Dirichlet targets, spring anchors and load. Changes no
  /// state but the solver's caches (the next tick's round-off may differ in the last digits).
  /// @throws InputError when positions_mm has not one entry per node.
  PotentialProbe probe_potential(const std::vector<Vec3>& positions_mm, bool with_hessian = true);

  /// Chooses CHOLMOD's fill-reducing ordering and factorisation kind (defaults chosen by
  /// measurement, BENCHMARKS.md); redoes the symbolic analysis at the next solve. The ordering is
  /// computed once for the whole mesh (every node free, shared in the process) and each pattern
  /// takes its restriction to the free dofs.
  void set_linear_solver(Ordering ordering, Factorization kind);
  /// Nonzeros of the Cholesky factor of the last factorisation.
  double factor_nonzeros() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fras::sim
