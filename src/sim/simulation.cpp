#include "sim/simulation.hpp"

#include "core/errors.hpp"

#include <Eigen/Geometry>
#include "sim/material.hpp"
#include "sim/sparse_cholesky.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <thread>

namespace fras::sim {
namespace {

constexpr double kMm = 1e-3;                     // m per mm
constexpr double kBarrierGapPerDiagonal = 1e-3;  // d̂ / rest bounding-box diagonal (IPC's default)
constexpr double kBarrierOffset = 5e-6;          // ε, m: no node goes below z = −5 µm
constexpr double kArmijo = 1e-4;
constexpr double kMinStep = 1e-10;
// Secondary convergence test (IPC-style Newton step test, Li et al. 2020 §4): within
// kFloorFactor × solver.tolerance of the force tolerance, a full Newton step that moves no free
// node by more than kStepTolerance also ends the solve. 0.1 µm is 2 % of the barrier offset ε
// and 1e-5 of an element; 100 × 1e-6 of the weight is 6e-5 N on the default tissue, far below
// any force the episode acts on. Needed because the support barrier (stiffness up to ~1e3 N/m
// near its singularity against ~10 N/m of the 3 kPa tissue and the 1e-6 N/m regularisation)
// puts the attainable residual at ~1e-6 of the weight in some states: ticks used to fail at
// 1.01e-6 after all halvings.
constexpr double kFloorFactor = 100.0;
constexpr double kStepTolerance = 1e-7;  // m
// Between refactorisations the Newton step solves the current Hessian by conjugate gradients
// preconditioned with the lagged factor (the old chord step is PCG's first iterate, scaled): one
// triangular solve costs ~1/20 of a numeric factorisation on both bench meshes, so a few
// iterations buy a near-Newton step without a factorisation (measured, BENCHMARKS.md issue 3).
// The preconditioner solves use a bfloat16 copy of the factor (SparseCholesky::solve_approximate):
// memory-bound, they take less than half the time of double ones at no extra PCG iterations; PCG's
// products and vectors, and the residual, stay in double precision.
// kPcgTolerance: the forcing term η of inexact Newton (Eisenstat & Walker 1996); even exact
// Newton steps cut the residual only 3–7× per iteration on the lift (tent and contact
// nonlinearity), so η = 0.1 costs no iterations and 1e-3 needed 2× the solves. A PCG stopped at
// kPcgMaxIterations within kPcgAccept is still taken (its solves are not wasted) and the factor
// renewed at the next iterate, as after a PCG that needed more than kPcgRefactorIterations (the
// factor is stale: a fresh one costs less than the solves it saves; 4 since the preconditioner
// follows the barrier, see kNodalDrop: 322 PCG iterations and 6 factorisations over the bench's 30
// default-mesh ticks against 385 and 5 at 6, 4.5 against 4.8 ms per tick); worse, or negative
// curvature, refactorises at once. The convergence test itself (solver.tolerance) is unchanged.
constexpr double kPcgTolerance = 0.1;
constexpr int kPcgMaxIterations = 12;
constexpr double kPcgAccept = 0.5;
constexpr int kPcgRefactorIterations = 4;
// The factorisations are in single precision (SparseCholesky::factorize, Precision::single: 3.3
// against 5.2 ms on the default mesh, 22 against 38 ms on the fine one), so the step right after
// one is PCG too, preconditioned by that fresh factor, to kFreshPcgTolerance: 2 iterations on the
// bench's lifts (31 over 16 fresh steps in 30 default-mesh ticks), with the same Newton iterations
// as the double factor's direct solve it replaces (121; 1e-5 took 4 iterations, no fewer Newton
// ones). Should PCG not get there (negative curvature, or kFreshPcgMaxIterations), the factor's
// direct solve is taken, with a float factor's accuracy. No double copy of the factor is made on
// the way (on the fine mesh converting the float factor for solve() took ~8 ms).
constexpr double kFreshPcgTolerance = 1e-3;
constexpr int kFreshPcgMaxIterations = 50;
// Nodes lifting off the support lose the barrier's stiffness (near the support up to ~100× the
// elastic one) within a tick or two; the lagged factor still has it, so the preconditioned matrix
// has an eigenvalue well below 1 per such node, which PCG pays for in iterations and, through
// kPcgRefactorIterations, in refactorisations: with the nodal terms of the current state in an
// otherwise lagged factor, PCG took 390 instead of 521 iterations and 4 instead of 11
// factorisations over the bench's 30 default-mesh ticks, with the elastic Hessian of the current
// state and the lagged nodal terms 562 and 8 (probes). Each lagged PCG therefore preconditions with
// the factored matrix whose diagonal is lowered to the current nodal terms where they fell by more
// than kNodalDrop of that diagonal (SparseCholesky::set_diagonal_change, exact by Woodbury), the
// kMaxNodalDrops largest relative falls: 385 iterations and 5 factorisations (kPcgRefactorIterations
// 6), tool forces within the solver's tolerance of before. Following the terms that rose (nodes
// settling onto the support) too changed nothing (521 and 11); falls above 0.03 gave 370 and 5, the
// 128 largest 440 and 4 (BENCHMARKS.md).
constexpr double kNodalDrop = 0.1;
constexpr int kMaxNodalDrops = 64;
// With a shifted or projected factor, the factor is also renewed while the residual falls by less
// than this per step (the exact Hessian is retried at every refactorisation; kept at the 0.25
// measured for the chord steps before PCG, for robustness on hard ticks next to APs).
constexpr double kLagRate = 0.25;
constexpr double kMaxExpansion = 64.0;  // longest step, in projected-Newton steps, see newton()
// AMD or METIS, whichever fills less: equal on the default mesh (AMD kept), METIS 8 % faster per
// tick on the fine one (BENCHMARKS.md).
constexpr Ordering kDefaultOrdering = Ordering::least_fill;
constexpr Factorization kDefaultFactorization = Factorization::automatic;
constexpr double kRegularisation = 1.0;  // s⁻², see assemble()
// Lazy exact Hessian (Newton with a slightly inexact Jacobian): an element whose deformation
// gradient moved by at most kHessianReuse (each entry) since its Hessian was last computed keeps
// that Hessian in the assembled matrix. The Hessian of every material here is smooth in F, so the
// reused entries are off by ~1e-3 relative, two orders under the PCG forcing term kPcgTolerance;
// the gradient, the energy and the convergence test are always exact. On the bench's lift 65 %
// (default mesh) and 67 % (fine) of the element Hessians are reused, Newton iterations per tick
// unchanged (3.9, 3.5); at 3e-3 the fine mesh took 3.75, at 1e-2 the default 4.0 (BENCHMARKS.md).
// Elements compressed below kHessianReuseMinJ (the collapse barrier's range and beyond) are
// always recomputed; the per-thread sums are rebuilt from zero every kHessianRebuild assemblies
// and after every pattern change, so round-off from the incremental updates cannot accumulate.
// At the first iterate of a tick (the predictor's state, where the lift has moved nearly every
// element past kHessianReuse) the element Hessians are all kept from the last solve and only the
// nodal terms renewed (assemble's lag_elements): the first step is limited by the nonlinearity
// anyway (BENCHMARKS.md), and the next iterate recomputes what moved. On the bench's lift 117 →
// 120 Newton iterations over 30 default-mesh ticks, but 5 700 fewer element Hessians per tick;
// a whole `fras run --scenario nolimit --seed 1` 10.65 → 10.19 G instructions.
// Dynamic relaxation (TissueSimulation::Impl::relax), the fallback where quasi-static Newton stalls
// even at the smallest increment: the first pseudo-time step kRelaxFirstDt puts m/Δt² at ~1 % of the
// 3 kPa tissue's nodal stiffness on the default mesh (a free fall of g Δt² ≈ 1 mm per step); Δt
// doubles after each converged step up to kRelaxMaxDt, where the inertia term (1e-4 of the
// regularisation) no longer changes the step, and halves after a failed one down to kRelaxMinDt.
// kRelaxMaxSteps bounds the work of one relaxation; a moving tool's remaining increment is relaxed in
// kRelaxSubsteps equal parts.
constexpr double kRelaxFirstDt = 1e-2;  // s
constexpr double kRelaxMaxDt = 100.0;   // s
constexpr double kRelaxMinDt = 1e-5;    // s
constexpr int kRelaxMaxSteps = 200;
constexpr int kRelaxSubsteps = 8;
constexpr double kHessianReuse = 1e-3;
constexpr double kHessianReuseMinJ = 0.5;
constexpr int kHessianRebuild = 100;

/// What holds a node: nothing, an AP, or an arm's grasp (fixed as a Dirichlet node, or by a spring:
/// TissueSimulation::Impl::fixed, springs).
enum NodeKind : std::uint8_t { kFree = 0, kAttached = 1, kGraspPsm1 = 2, kGraspPsm2 = 3 };

/// A zero-length spring holding a free node toward an anchor: energy k/2 |x − anchor|².
struct NodeSpring {
  int node = 0;
  double stiffness_n_m = 0.0;
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  ///< grasp: anchor − tip at grasp time
  Eigen::Vector3d anchor_m = Eigen::Vector3d::Zero();  ///< x̄: the rest position (AP), tip + offset (grasp)
};

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The support plane's IPC barrier (Li et al. 2020, Eq. 6) on the gap d = z + ε of a node:
// b(d) = −(d − d̂)² ln(d/d̂) for d < d̂, zero beyond, with its first two derivatives.
struct SupportBarrier {
  double gap = 0.0;     // d̂, m: the width of the layer in which contact acts
  double offset = 0.0;  // ε, m: how far below z = 0 the singularity d = 0 lies

  double distance(double z) const { return z + offset; }
  bool active(double d) const { return d < gap; }
  double energy(double d) const { return -(d - gap) * (d - gap) * std::log(d / gap); }
  double d1(double d) const { return -2.0 * (d - gap) * std::log(d / gap) - (d - gap) * (d - gap) / d; }
  double d2(double d) const {
    const double r = (d - gap) / d;
    return -2.0 * std::log(d / gap) - 4.0 * r + r * r;
  }
};

/// y = (A + diag(nodal) + shift I) v for the symmetric matrix A of `blocks` free nodes stored by
/// 3 × 3 node blocks (TissueSimulation::Impl::build_pattern): each off-diagonal block A_IJ adds
/// A_IJ v_J to y_I and A_IJᵀ v_I to y_J; the diagonal block is read from its upper entries. An
/// x86-64-v3 clone (FMA).
__attribute__((target_clones("arch=x86-64-v3", "default"))) void block_multiply(
    int blocks, const int* block_ptr, const int* block_row, const double* a, const double* nodal,
    const double* v, double shift, double* y) {
  for (int q = 0; q < 3 * blocks; ++q) y[q] = (nodal[q] + shift) * v[q];
  for (int J = 0; J < blocks; ++J) {
    const double v0 = v[3 * J], v1 = v[3 * J + 1], v2 = v[3 * J + 2];
    double t0 = 0.0, t1 = 0.0, t2 = 0.0;  // Σ_I A_IJᵀ v_I
    const int diagonal = block_ptr[J + 1] - 1;
    for (int k = block_ptr[J]; k < diagonal; ++k) {
      const double* b = a + 9 * static_cast<std::ptrdiff_t>(k);
      const std::ptrdiff_t I = 3 * static_cast<std::ptrdiff_t>(block_row[k]);
      const double u0 = v[I], u1 = v[I + 1], u2 = v[I + 2];
      y[I] += b[0] * v0 + b[3] * v1 + b[6] * v2;
      y[I + 1] += b[1] * v0 + b[4] * v1 + b[7] * v2;
      y[I + 2] += b[2] * v0 + b[5] * v1 + b[8] * v2;
      t0 += b[0] * u0 + b[1] * u1 + b[2] * u2;
      t1 += b[3] * u0 + b[4] * u1 + b[5] * u2;
      t2 += b[6] * u0 + b[7] * u1 + b[8] * u2;
    }
    const double* d =
        a + 9 * static_cast<std::ptrdiff_t>(diagonal);  // upper: d[0], d[3], d[4], d[6], d[7], d[8]
    y[3 * J] += d[0] * v0 + d[3] * v1 + d[6] * v2 + t0;
    y[3 * J + 1] += d[3] * v0 + d[4] * v1 + d[7] * v2 + t1;
    y[3 * J + 2] += d[6] * v0 + d[7] * v1 + d[8] * v2 + t2;
  }
}

}  // namespace

struct TissueSimulation::Impl {
  TissueConfig tissue;
  SolverConfig solver;
  GraspConfig grasp_config;
  AttachmentConfig attachment_config;
  TetMesh mesh;
  std::vector<AttachmentDisc> discs;
  std::unique_ptr<Material> material;

  int n = 0;                                // nodes
  std::vector<LaneGeometry> lane_geometry;  // per tet: tet e is lane e mod kLanes of group e / kLanes
  Eigen::VectorXd x;                        // current positions, m, 3n
  Eigen::VectorXd rest;                     // rest positions, m
  Eigen::VectorXd mass;                     // lumped nodal mass, kg
  double weight = 0.0;                      // N
  double gravity = 0.0;                     // m/s²
  SupportBarrier barrier;                   // the support plane's barrier, see the header
  double kappa = 0.0;                       // barrier stiffness, N/m
  bool support = true;

  std::vector<std::uint8_t> kind;   // NodeKind: what holds the node
  std::vector<std::uint8_t> fixed;  // 1: a Dirichlet node (not a Newton unknown)
  std::vector<int> ap_nodes;
  std::vector<int> ap_group;        // per node, its AP disc (fix_nodes(): discs.size()); −1: none
  bool has_fixed_nodes = false;     // fix_nodes() was used
  bool spring_attachments = false;  // attachments.model = spring  // Spring-held nodes (attachments.model /
                                    // grasp.model = spring): the AP springs, then per arm its
  // grasp's (spring_arm: −1 AP, else the arm).
  std::vector<NodeSpring> springs;
  std::vector<int> spring_arm;
  std::array<std::vector<int>, 2> grasped;
  std::array<std::vector<Eigen::Vector3d>, 2> grasp_offset;  // m
  std::array<Eigen::Vector3d, 2> grasp_tip{Eigen::Vector3d::Zero(),
                                           Eigen::Vector3d::Zero()};  // m, last solved

  // Newton system on the free dofs. Its pattern is the upper triangle in CSC (col_ptr, row_index:
  // what CHOLMOD analyses and factorises, entries gathered by csc_slot); its values are stored by
  // 3 × 3 node blocks (`values`, 9 per block, column-major in the block): the free dofs of a node
  // are consecutive and every pair of nodes sharing a tet couples all 9 of their dof pairs, so the
  // PCG product reads one row index per 9 entries. Block column J (free node) holds its blocks
  // with rows I < J, then its diagonal block (of which only the upper entries are used).
  bool pattern_dirty = true;
  bool factor_valid = false;      // the factor holds a definite matrix of the current pattern
  bool factor_projected = false;  // ... of the per-element projected Hessian (else the exact one)
  double factor_shift = 0.0;      // ... plus this τ on the diagonal (N/m), see newton()
  int pcg_iterations = 0;         // of the last pcg_solve
  long pcg_total = 0;             // of all
  std::vector<double> pcg_residual, pcg_preconditioned, pcg_direction, pcg_product;  // PCG work
  // The nodal terms and the diagonal of the last factorised matrix, and the falls since (kNodalDrop).
  std::vector<double> factored_nodal, factored_diagonal;
  std::vector<std::pair<double, int>> nodal_drops;
  std::vector<int> drop_rows;
  std::vector<double> drop_sizes;
  long factorizations = 0;
  double gravity_scale = 1.0;  // < 1 only while a zero-increment settle is ramped
  bool need_solve = true;
  int pattern_version = 0;
  std::vector<int> free_index;  // per dof, −1 if Dirichlet
  std::vector<int> free_dofs;   // free dof → global dof
  std::vector<int> col_ptr, row_index;
  std::vector<int> block_ptr, block_row;  // per free node J: blocks block_ptr[J] .. block_ptr[J + 1] − 1
  std::vector<int> csc_slot;              // CSC entry k → its slot in `values`
  std::vector<double> csc_values;         // `values` in CSC order, for CHOLMOD
  // Per tet and node pair p (kNodePair), the first slot in `values` of the node block its block of
  // the element Hessian adds to (−1: a Dirichlet node), and whether it adds transposed (its first
  // node is the block's column).
  std::vector<int> pair_slot;
  std::vector<std::uint8_t> pair_transposed;
  std::vector<int> diag_pos;  // per free dof, its slot in `values`
  std::vector<double> values;
  // The matrix is *elastic + diag(nodal): the element sums (`values`, or with one thread and the
  // lazy exact Hessian its running sums hessian_sum[0] themselves, not copied) plus the nodal
  // terms (regularisation, support barrier, inertia) on the diagonal, per free dof.
  const std::vector<double>* elastic = &values;
  std::vector<double> nodal;
  std::unique_ptr<SparseCholesky> cholesky =
      std::make_unique<SparseCholesky>(kDefaultOrdering, kDefaultFactorization);

  // Threads: each has its own gradient and matrix values, summed after the element loop.
  int threads = 1;
  std::unique_ptr<tbb::task_arena> arena;
  std::vector<std::vector<double>> thread_values;
  // Exact Hessian reuse (see kHessianReuse): per scatter entry the value its element last added,
  // per tet the F it was computed at, per thread the sum of its elements' entries.
  std::vector<double> element_entries;
  std::vector<Mat3> element_f;
  std::vector<std::vector<double>> hessian_sum;
  bool hessian_cache_valid = false;
  int hessian_cache_uses = 0;  // lazy assemblies since the sums were last rebuilt from zero
  // The deformation of the positions the elements were last evaluated at (deformation_at): per
  // tet group its F, det F and elastic energy. A Hessian-only assembly at those positions (the next
  // Newton iterate is the line search's accepted trial, and the first one the predictor's checked
  // state) takes them instead of evaluating every element again; any other positions miss.
  std::vector<LaneDeformation> deformation;
  Eigen::VectorXd deformation_at;
  bool deformation_valid = false;
  std::vector<Eigen::VectorXd> thread_gradient;
  std::vector<double> thread_energy;
  std::vector<char> thread_valid;

  // Predictor and dynamics.
  Eigen::VectorXd last_dx;  // change of x over the last solved tick
  Eigen::Matrix<double, 6, 1> last_tool_increment = Eigen::Matrix<double, 6, 1>::Zero();
  int last_pattern_version = -1;
  Eigen::VectorXd previous_dx;  // change of x over the tick before, when it had the same increment
  bool previous_dx_valid = false;
  Eigen::VectorXd velocity;        // m/s (dynamic)
  Eigen::VectorXd inertia_target;  // x̃ (dynamic)
  double inertia_weight = 0.0;     // 1/Δt² of the current sub-step (dynamic)
  bool relaxing = false;           // relax() is running: the inertia term acts in a quasi-static tick

  bool stalled = false;         // the last newton() ran out of iterations from a valid state
  double state_energy = 0.0;    // J, of the state evaluate_state() last accepted
  Eigen::VectorXd gradient;     // 3n, ∂E/∂x at the last assembly, N
  std::vector<Vec3> reactions;  // N
  std::vector<Vec3> rest_mm;
  RestBounds bounds;  // of rest_mm
  TickResult result;
  int tick = 0;

  Impl(const TissueConfig& tissue_config, const SolverConfig& solver_config,
       const GraspConfig& grasp_settings, const AttachmentConfig& attachment_settings, TetMesh tet_mesh,
       std::vector<AttachmentDisc> attachment_discs)
      : tissue(tissue_config),
        solver(solver_config),
        grasp_config(grasp_settings),
        attachment_config(attachment_settings),
        mesh(std::move(tet_mesh)),
        discs(std::move(attachment_discs)) {
    validate_mesh(mesh);
    if (!(tissue.density_kg_m3 > 0.0)) throw InputError("tissue.density_kg_m3: expected > 0");
    if (!(tissue.gravity_m_s2 >= 0.0)) throw InputError("tissue.gravity_m_s2: expected >= 0");
    if (!(solver.tolerance > 0.0)) throw InputError("solver.tolerance: expected > 0");
    if (solver.max_newton_iterations < 1) throw InputError("solver.max_newton_iterations: expected >= 1");
    if (solver.max_halvings < 0) throw InputError("solver.max_halvings: expected >= 0");
    if (solver.dynamic && !(solver.dt_s > 0.0)) throw InputError("solver.dt_s: expected > 0");
    if (attachment_config.model == AttachmentModel::spring && !(attachment_config.spring_stiffness_n_m > 0.0))
      throw InputError("attachments.spring_stiffness_n_m: expected > 0");
    if (grasp_config.model == GraspModel::spring && !(grasp_config.spring_stiffness_n_m > 0.0))
      throw InputError("grasp.spring_stiffness_n_m: expected > 0");
    material =
        make_material(tissue.material, lame_from_young(tissue.young_modulus_kpa * 1e3, tissue.poisson_ratio));
    n = mesh.node_count();
    rest_mm = mesh.rest_mm;
    rest.resize(3 * n);
    for (int i = 0; i < n; ++i) rest.segment<3>(3 * i) = mesh.rest_mm[static_cast<std::size_t>(i)] * kMm;
    x = rest;
    mass = Eigen::VectorXd::Zero(n);
    const std::size_t ntets = mesh.tets.size();
    lane_geometry.resize((ntets + kLanes - 1) / kLanes);
    for (std::size_t e = 0; e < ntets; ++e) {
      const auto& tet = mesh.tets[e];
      TetPositions p;
      for (int a = 0; a < 4; ++a) p.col(a) = rest.segment<3>(3 * tet[static_cast<std::size_t>(a)]);
      const TetGeometry g = tet_geometry(p);
      for (int v : tet) mass(v) += 0.25 * tissue.density_kg_m3 * g.volume_m3;
      lane_geometry[e / kLanes].set(static_cast<int>(e % kLanes), g);
    }
    // The last group's spare lanes repeat its last tet (validate_mesh: at least one tet).
    const int used = static_cast<int>((ntets - 1) % kLanes) + 1;
    for (int l = used; l < kLanes; ++l) lane_geometry.back().set(l, lane_geometry.back().tet(used - 1));
    gravity = tissue.gravity_m_s2;
    weight = mass.sum() * gravity;
    support = tissue.support;
    // d̂ from the rest bounding box (IPC's default), κ so that the barrier force κ|b'(d̂/2)|
    // carries 10× the mean bottom-node weight.
    bounds = rest_bounds(mesh);
    barrier.gap = std::max(kBarrierGapPerDiagonal * (bounds.high_mm - bounds.low_mm).norm() * kMm,
                           2.0 * kBarrierOffset);
    barrier.offset = kBarrierOffset;
    const double bottom = static_cast<double>(std::max<std::size_t>(1, mesh.bottom_nodes.size()));
    const double load = std::max(weight, mass.sum() * 9.81) / bottom;
    kappa = 10.0 * load / std::abs(barrier.d1(0.5 * barrier.gap));

    attach_discs();
    threads = solver.threads > 0 ? solver.threads
                                 : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::max(1, std::min(threads, static_cast<int>(mesh.tets.size() / 256) + 1));
    if (threads > 1) arena = std::make_unique<tbb::task_arena>(threads);
    set_blas_threads(solver.threads > 0 ? solver.threads : threads);
    thread_values.resize(static_cast<std::size_t>(threads));
    hessian_sum.resize(static_cast<std::size_t>(threads));
    element_f.assign(mesh.tets.size(), Mat3::Zero());
    deformation.resize(lane_geometry.size());
    thread_gradient.assign(static_cast<std::size_t>(threads), Eigen::VectorXd::Zero(3 * n));
    thread_energy.assign(static_cast<std::size_t>(threads), 0.0);
    thread_valid.assign(static_cast<std::size_t>(threads), 1);
    gradient = Eigen::VectorXd::Zero(3 * n);
    last_dx = Eigen::VectorXd::Zero(3 * n);
    velocity = Eigen::VectorXd::Zero(3 * n);
    inertia_target = x;
    reactions.assign(static_cast<std::size_t>(n), Vec3::Zero());
  }

  /// Marks the nodes each AP disc holds (attachments.model): the bottom-surface nodes inside it
  /// (x–y distance to the centre ≤ radius), fixed or spring-held, or every node inside it, fixed.
  void attach_discs() {
    kind.assign(static_cast<std::size_t>(n), kFree);
    fixed.assign(static_cast<std::size_t>(n), 0);
    ap_group.assign(static_cast<std::size_t>(n), -1);
    std::vector<int> all_nodes;
    if (attachment_config.model == AttachmentModel::through) {
      all_nodes.resize(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) all_nodes[static_cast<std::size_t>(i)] = i;
    }
    const std::vector<int>& candidates =
        attachment_config.model == AttachmentModel::through ? all_nodes : mesh.bottom_nodes;
    std::vector<int> disc_nodes(discs.size(), 0);
    for (int v : candidates) {
      const Vec3& p = mesh.rest_mm[static_cast<std::size_t>(v)];
      for (std::size_t d = 0; d < discs.size(); ++d) {
        const auto& disc = discs[d];
        if (std::hypot(p.x() - disc.centre_mm.x(), p.y() - disc.centre_mm.y()) <=
            disc.radius_mm * (1.0 + 1e-12)) {
          kind[static_cast<std::size_t>(v)] = kAttached;
          ap_group[static_cast<std::size_t>(v)] = static_cast<int>(d);
          ++disc_nodes[d];
          ap_nodes.push_back(v);
          break;
        }
      }
    }
    if (attachment_config.model != AttachmentModel::spring) {
      for (int v : ap_nodes) fixed[static_cast<std::size_t>(v)] = 1;
      return;
    }
    spring_attachments = true;
    // A disc's stiffness is shared equally by its nodes (AttachmentConfig::spring_stiffness_n_m).
    for (int v : ap_nodes) {
      NodeSpring spring;
      spring.node = v;
      spring.stiffness_n_m = attachment_config.spring_stiffness_n_m /
                             disc_nodes[static_cast<std::size_t>(ap_group[static_cast<std::size_t>(v)])];
      spring.anchor_m = rest.segment<3>(3 * v);
      springs.push_back(spring);
      spring_arm.push_back(-1);
    }
  }

  bool dirichlet(int node) const { return fixed[static_cast<std::size_t>(node)] != 0; }
  /// Whether the support's barrier acts on a free node: unless an AP's spring holds it (a spring-held
  /// AP node is glued to the plane as a fixed one is: only its spring holds it).
  bool barrier_acts(int free_node) const {
    return support && !(spring_attachments && kind[static_cast<std::size_t>(free_node)] == kAttached);
  }
  bool in_contact(int node) const { return !dirichlet(node) && barrier_acts(node); }

  /// Removes the springs for which drop(spring, its arm or −1) holds.
  template <typename Predicate>
  void remove_springs(const Predicate& drop) {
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

  void build_pattern() {
    free_index.assign(static_cast<std::size_t>(3 * n), -1);
    free_dofs.clear();
    for (int i = 0; i < n; ++i) {
      if (dirichlet(i)) continue;
      for (int k = 0; k < 3; ++k) {
        free_index[static_cast<std::size_t>(3 * i + k)] = static_cast<int>(free_dofs.size());
        free_dofs.push_back(3 * i + k);
      }
    }
    const int nf = static_cast<int>(free_dofs.size());
    std::vector<std::vector<int>> columns(static_cast<std::size_t>(nf));
    for (int p = 0; p < nf; ++p) columns[static_cast<std::size_t>(p)].push_back(p);
    const auto local_free = [&](const std::array<int, 4>& tet, int local) {
      return free_index[static_cast<std::size_t>(3 * tet[static_cast<std::size_t>(local / 3)] + local % 3)];
    };
    for (const auto& tet : mesh.tets) {
      for (int a = 0; a < 12; ++a) {
        const int p = local_free(tet, a);
        if (p < 0) continue;
        for (int b = 0; b < 12; ++b) {
          const int q = local_free(tet, b);
          if (q >= p) columns[static_cast<std::size_t>(q)].push_back(p);
        }
      }
    }
    col_ptr.assign(static_cast<std::size_t>(nf + 1), 0);
    row_index.clear();
    for (int q = 0; q < nf; ++q) {
      auto& rows = columns[static_cast<std::size_t>(q)];
      std::sort(rows.begin(), rows.end());
      rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
      row_index.insert(row_index.end(), rows.begin(), rows.end());
      col_ptr[static_cast<std::size_t>(q + 1)] = static_cast<int>(row_index.size());
    }
    // Node blocks: block column J lists the free nodes I ≤ J that share a tet with it, sorted
    // (so the diagonal block is last).
    const int nodes_free = nf / 3;
    std::vector<std::vector<int>> block_columns(static_cast<std::size_t>(nodes_free));
    for (int q = 0; q < nf; q += 3) {
      auto& blocks = block_columns[static_cast<std::size_t>(q / 3)];
      for (int k = col_ptr[static_cast<std::size_t>(q + 2)]; k < col_ptr[static_cast<std::size_t>(q + 3)];
           ++k)
        blocks.push_back(row_index[static_cast<std::size_t>(k)] / 3);
      blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
    }
    block_ptr.assign(static_cast<std::size_t>(nodes_free + 1), 0);
    block_row.clear();
    for (int J = 0; J < nodes_free; ++J) {
      const auto& blocks = block_columns[static_cast<std::size_t>(J)];
      block_row.insert(block_row.end(), blocks.begin(), blocks.end());
      block_ptr[static_cast<std::size_t>(J + 1)] = static_cast<int>(block_row.size());
    }
    // The slot of entry (p, q), p ≤ q: block (p / 3, q / 3), entry (p mod 3, q mod 3) in it.
    const auto position = [&](int p, int q) {
      const auto begin = block_row.begin() + block_ptr[static_cast<std::size_t>(q / 3)];
      const auto end = block_row.begin() + block_ptr[static_cast<std::size_t>(q / 3 + 1)];
      const auto block = static_cast<int>(std::lower_bound(begin, end, p / 3) - block_row.begin());
      return 9 * block + p % 3 + 3 * (q % 3);
    };
    csc_slot.resize(row_index.size());
    for (int q = 0; q < nf; ++q) {
      for (int k = col_ptr[static_cast<std::size_t>(q)]; k < col_ptr[static_cast<std::size_t>(q + 1)]; ++k)
        csc_slot[static_cast<std::size_t>(k)] = position(row_index[static_cast<std::size_t>(k)], q);
    }
    csc_values.assign(row_index.size(), 0.0);
    pair_slot.assign(kNodePairs * mesh.tets.size(), -1);
    pair_transposed.assign(kNodePairs * mesh.tets.size(), 0);
    for (std::size_t e = 0; e < mesh.tets.size(); ++e) {
      for (int pair = 0; pair < kNodePairs; ++pair) {
        const int p = local_free(mesh.tets[e], 3 * kNodePair[static_cast<std::size_t>(pair)][0]);
        const int q = local_free(mesh.tets[e], 3 * kNodePair[static_cast<std::size_t>(pair)][1]);
        if (p < 0 || q < 0) continue;
        pair_slot[kNodePairs * e + static_cast<std::size_t>(pair)] = position(std::min(p, q), std::max(p, q));
        pair_transposed[kNodePairs * e + static_cast<std::size_t>(pair)] = p > q ? 1 : 0;
      }
    }
    diag_pos.resize(static_cast<std::size_t>(nf));
    for (int p = 0; p < nf; ++p) diag_pos[static_cast<std::size_t>(p)] = position(p, p);
    values.assign(9 * block_row.size(), 0.0);
    elastic = &values;
    nodal.assign(static_cast<std::size_t>(nf), 0.0);
    for (auto& v : thread_values) v.assign(values.size(), 0.0);
    for (auto& v : hessian_sum) v.assign(values.size(), 0.0);
    element_entries.assign(kPairEntries * mesh.tets.size(), 0.0);
    hessian_cache_valid = false;
    if (nf > 0) cholesky->analyze(nf, col_ptr, row_index);
    factor_valid = false;
    pattern_dirty = false;
    ++pattern_version;
  }

  /// Energy (J), gradient over all dofs (N) and the Hessian on the free dofs (*elastic + diag(nodal)):
  /// projected per element, or the exact one, assembled lazily (kHessianReuse; with lag_elements
  /// every element Hessian of the running sums is kept, the collapsing ones excepted). Returns false
  /// (and stops early) if an element is inverted or a free node reached the support barrier's
  /// singularity.
  bool assemble(const Eigen::VectorXd& at, bool want_gradient, bool want_hessian, double& energy,
                bool project_hessian = true, bool lag_elements = false) {
    const auto ntets = static_cast<std::ptrdiff_t>(mesh.tets.size());
    // The exact Hessian is assembled lazily (kHessianReuse); the projected one in full.
    const bool lazy = want_hessian && !project_hessian;
    if (lazy && (!hessian_cache_valid || hessian_cache_uses >= kHessianRebuild)) {
      for (auto& v : hessian_sum) std::fill(v.begin(), v.end(), 0.0);
      std::fill(element_entries.begin(), element_entries.end(), 0.0);
      hessian_cache_valid = false;
      hessian_cache_uses = 0;
    }
    const bool reuse_allowed = lazy && hessian_cache_valid;
    // F, det F and the energy of `at` known from the last evaluation (see `deformation`)?
    const bool known = !want_gradient && deformation_valid && deformation_at.size() == at.size() &&
                       std::memcmp(deformation_at.data(), at.data(),
                                   static_cast<std::size_t>(at.size()) * sizeof(double)) == 0;
    if (!known) deformation_valid = false;
    // Tets in groups of kLanes (lane_geometry): F, energy and gradient for a whole group at once
    // (Material::element_lanes), then per tet the checks, the scatter and any Hessian.
    const auto groups = static_cast<std::ptrdiff_t>(lane_geometry.size());
    const auto body = [&](int t) {
      const std::ptrdiff_t begin = groups * t / threads, end = groups * (t + 1) / threads;
      double local_energy = 0.0;
      Eigen::VectorXd& g = t == 0 ? gradient : thread_gradient[static_cast<std::size_t>(t)];
      std::vector<double>& h = lazy     ? hessian_sum[static_cast<std::size_t>(t)]
                               : t == 0 ? values
                                        : thread_values[static_cast<std::size_t>(t)];
      if (want_gradient) g.setZero();
      if (want_hessian && !lazy) std::fill(h.begin(), h.end(), 0.0);
      Mat12 element_hessian;
      TetLanes lanes;
      // The exact Hessians to recompute (lazy), kLanes at a time (Material::hessian_lanes).
      HessianLanes pending;
      std::array<std::ptrdiff_t, kLanes> pending_tets{};
      int pending_count = 0;
      // Adds the element Hessian (entry_of(m): entry m of its node-pair blocks) to the node blocks;
      // lazily, replaces what the element added before (element_entries) instead.
      const auto scatter = [&](std::ptrdiff_t e, const auto& entry_of) {
        static constexpr std::array<int, 9> kTranspose = {0, 3, 6, 1, 4, 7, 2, 5, 8};
        for (int pair = 0; pair < kNodePairs; ++pair) {
          const auto index = kNodePairs * static_cast<std::size_t>(e) + static_cast<std::size_t>(pair);
          const int slot = pair_slot[index];
          if (slot < 0) continue;
          double* block = h.data() + slot;
          double* added = element_entries.data() + 9 * index;
          const bool transposed = pair_transposed[index] != 0;
          for (int r = 0; r < 9; ++r) {
            const double entry =
                entry_of(9 * pair + (transposed ? kTranspose[static_cast<std::size_t>(r)] : r));
            block[r] += lazy ? entry - added[r] : entry;
            if (lazy) added[r] = entry;
          }
        }
      };
      const auto flush_pending = [&] {
        // Spare lanes repeat the first pending tet (their Hessians are not used).
        for (int l = pending_count; l < kLanes; ++l) {
          pending.geometry.set(l, pending.geometry.tet(0));
          for (int k = 0; k < 9; ++k) pending.f[k][l] = pending.f[k][0];
        }
        material->hessian_lanes(pending);
        for (int l = 0; l < pending_count; ++l)
          scatter(pending_tets[static_cast<std::size_t>(l)], [&](int k) { return pending.k[k][l]; });
        pending_count = 0;
      };
      for (std::ptrdiff_t group = begin; group < end; ++group) {
        const std::ptrdiff_t first = group * kLanes;
        const int count = static_cast<int>(std::min<std::ptrdiff_t>(kLanes, ntets - first));
        lanes.geometry = &lane_geometry[static_cast<std::size_t>(group)];
        LaneDeformation& known_deformation = deformation[static_cast<std::size_t>(group)];
        // F, det F and the energy: those cached of `at`, or computed here (and cached).
        const LaneDeformation& d = known ? known_deformation : static_cast<const LaneDeformation&>(lanes);
        if (!known) {
          for (int l = 0; l < kLanes; ++l) {
            // The last group's spare lanes repeat its last tet (their results are not used).
            const auto& tet = mesh.tets[static_cast<std::size_t>(first + std::min(l, count - 1))];
            for (int a = 0; a < 4; ++a) {
              const double* node = at.data() + 3 * tet[static_cast<std::size_t>(a)];
              for (int i = 0; i < 3; ++i) lanes.x[3 * a + i][l] = node[i];
            }
          }
          material->element_lanes(lanes, want_gradient);
          known_deformation = lanes;
        }
        for (int l = 0; l < count; ++l) {
          const std::ptrdiff_t e = first + l;
          const auto& tet = mesh.tets[static_cast<std::size_t>(e)];
          // Inverted or degenerate: det F = det(x_a − x_0) / det(X_a − X_0), the rest volume > 0.
          const double J = d.J[l];
          if (!(J > 0.0)) {
            // The pending tets' F is already cached: their Hessians must be too (kHessianReuse).
            if (pending_count > 0) flush_pending();
            thread_valid[static_cast<std::size_t>(t)] = 0;
            return;
          }
          local_energy += d.energy[l];
          if (want_gradient) {
            for (int a = 0; a < 4; ++a) {
              double* node = g.data() + 3 * tet[static_cast<std::size_t>(a)];
              for (int i = 0; i < 3; ++i) node[i] += lanes.gradient[3 * a + i][l];
            }
          }
          if (!want_hessian) continue;
          Mat3 f;
          for (int k = 0; k < 9; ++k) f.data()[k] = d.f[k][l];
          if (!lazy) {
            material->element_at(lanes.geometry->tet(l), f, nullptr, nullptr, &element_hessian,
                                 project_hessian);
            scatter(e, [&](int m) { return pair_entry(element_hessian, m); });
            continue;
          }
          Mat3& cached = element_f[static_cast<std::size_t>(e)];
          if (reuse_allowed && J > kHessianReuseMinJ &&
              (lag_elements || (f - cached).cwiseAbs().maxCoeff() <= kHessianReuse))
            continue;
          cached = f;
          pending.geometry.set(pending_count, lanes.geometry->tet(l));
          for (int k = 0; k < 9; ++k) pending.f[k][pending_count] = d.f[k][l];
          pending_tets[static_cast<std::size_t>(pending_count)] = e;
          if (++pending_count == kLanes) flush_pending();
        }
      }
      if (pending_count > 0) flush_pending();
      thread_energy[static_cast<std::size_t>(t)] = local_energy;
      thread_valid[static_cast<std::size_t>(t)] = 1;
    };
    if (threads == 1) {
      body(0);
    } else {
      arena->execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, threads, 1),
            [&](const tbb::blocked_range<int>& r) {
              for (int t = r.begin(); t < r.end(); ++t) body(t);
            },
            tbb::simple_partitioner());
      });
    }
    for (int t = 0; t < threads; ++t) {
      if (!thread_valid[static_cast<std::size_t>(t)]) return false;
    }
    if (!known) {
      deformation_at = at;
      deformation_valid = true;
    }
    energy = 0.0;
    for (int t = 0; t < threads; ++t) energy += thread_energy[static_cast<std::size_t>(t)];
    if (want_hessian) elastic = lazy && threads == 1 ? &hessian_sum[0] : &values;
    if (lazy) {
      hessian_cache_valid = true;
      ++hessian_cache_uses;
      if (threads > 1) {
        values = hessian_sum[0];
        for (int t = 1; t < threads; ++t) {
          const auto& h = hessian_sum[static_cast<std::size_t>(t)];
          for (std::size_t i = 0; i < values.size(); ++i) values[i] += h[i];
        }
      }
    }
    for (int t = 1; t < threads; ++t) {
      if (want_gradient) gradient += thread_gradient[static_cast<std::size_t>(t)];
      if (want_hessian && !lazy) {
        const auto& h = thread_values[static_cast<std::size_t>(t)];
        for (std::size_t i = 0; i < values.size(); ++i) values[i] += h[i];
      }
    }
    // Nodal terms: gravity m g z, the support barrier (free nodes), inertia (dynamic, relaxing).
    const bool inertia = solver.dynamic || relaxing;
    if (want_hessian) std::fill(nodal.begin(), nodal.end(), 0.0);
    for (int i = 0; i < n; ++i) {
      const double z = at(3 * i + 2);
      energy += mass(i) * gravity * gravity_scale * z;
      if (want_gradient) gradient(3 * i + 2) += mass(i) * gravity * gravity_scale;
      if (dirichlet(i)) continue;
      if (want_hessian) {
        // Hessian-only regularisation m_i · 1 s⁻² (a pseudo-inertia of Δt = 1 s, ~1e-6 of the
        // elastic stiffness): keeps the Newton matrix definite when the tissue can slide on the
        // frictionless support without APs. It changes the search direction, not the
        // equilibrium (the gradient is untouched).
        for (int k = 0; k < 3; ++k)
          nodal[static_cast<std::size_t>(free_index[static_cast<std::size_t>(3 * i + k)])] +=
              mass(i) * kRegularisation;
      }
      if (barrier_acts(i)) {
        const double d = barrier.distance(z);
        if (d <= 0.0) return false;
        if (barrier.active(d)) {
          energy += kappa * barrier.energy(d);
          if (want_gradient) gradient(3 * i + 2) += kappa * barrier.d1(d);
          if (want_hessian)
            nodal[static_cast<std::size_t>(free_index[static_cast<std::size_t>(3 * i + 2)])] +=
                kappa * barrier.d2(d);
        }
      }
      if (inertia) {
        const double w = 0.5 * mass(i) * inertia_weight;
        const Eigen::Vector3d dx = at.segment<3>(3 * i) - inertia_target.segment<3>(3 * i);
        energy += w * dx.squaredNorm();
        if (want_gradient) gradient.segment<3>(3 * i) += 2.0 * w * dx;
        if (want_hessian) {
          for (int k = 0; k < 3; ++k)
            nodal[static_cast<std::size_t>(free_index[static_cast<std::size_t>(3 * i + k)])] += 2.0 * w;
        }
      }
    }
    // Zero-length springs k/2 |x − x̄|² (spring-held AP and grasped nodes, all free).
    for (const NodeSpring& spring : springs) {
      const Eigen::Vector3d dx = at.segment<3>(3 * spring.node) - spring.anchor_m;
      energy += 0.5 * spring.stiffness_n_m * dx.squaredNorm();
      if (want_gradient) gradient.segment<3>(3 * spring.node) += spring.stiffness_n_m * dx;
      if (want_hessian) {
        for (int k = 0; k < 3; ++k)
          nodal[static_cast<std::size_t>(free_index[static_cast<std::size_t>(3 * spring.node + k)])] +=
              spring.stiffness_n_m;
      }
    }
    return std::isfinite(energy);
  }

  /// y = (A + shift I) v for the matrix A (*elastic + diag(nodal)).
  void multiply(const std::vector<double>& v, double shift, std::vector<double>& y) const {
    block_multiply(static_cast<int>(block_ptr.size()) - 1, block_ptr.data(), block_row.data(),
                   elastic->data(), nodal.data(), v.data(), shift, y.data());
  }

  /// Entry (p, p) of the matrix.
  double diagonal_entry(std::size_t p) const {
    return (*elastic)[static_cast<std::size_t>(diag_pos[p])] + nodal[p];
  }

  /// Numeric factorisation of the matrix + shift I, gathered into CSC order for CHOLMOD (each
  /// column's diagonal entry is its last); by cholmod_factorize itself when `with_cholmod`.
  bool factorize_values(double shift = 0.0, bool with_cholmod = false) {
    const std::vector<double>& a = *elastic;
    for (std::size_t k = 0; k < csc_slot.size(); ++k)
      csc_values[k] = a[static_cast<std::size_t>(csc_slot[k])];
    factored_diagonal.resize(nodal.size());
    for (std::size_t p = 0; p < nodal.size(); ++p) {
      double& diagonal = csc_values[static_cast<std::size_t>(col_ptr[p + 1] - 1)];
      diagonal += nodal[p] + shift;
      factored_diagonal[p] = diagonal;
    }
    factored_nodal = nodal;
    return with_cholmod ? cholesky->factorize_with_cholmod(csc_values)
                        : cholesky->factorize(csc_values, Precision::single);
  }

  /// With no Dirichlet node, quasi-statically on the frictionless support, sliding and turning in the
  /// plane cost nothing: x and y translation and rotation about the vertical axis are exact
  /// symmetries of the energy (elastic, gravity, barrier), so the net in-plane force and torque
  /// vanish and an exact Newton step of the regularised Hessian (kRegularisation: the mass metric) has
  /// no mass-weighted component along them. An inexact one (PCG to η, a lagged factor) has, and the
  /// line search cannot see it, the energy being flat that way: a tissue settling under gravity
  /// without APs slid 8–16 mm and turned, and whether `fras sim`'s grasp caught 6 or 8 nodes depended
  /// on the solver's round-off (measured). Removed from every step, that component cannot accumulate;
  /// the step's descent, g · step, is unchanged (g has none of it).
  void remove_rigid_slide(std::vector<double>& step) const {
    if (solver.dynamic || relaxing || !support || !springs.empty() ||
        free_dofs.size() != static_cast<std::size_t>(3 * n))
      return;
    double total = 0.0, cx = 0.0, cy = 0.0;
    for (int i = 0; i < n; ++i) {
      total += mass(i);
      cx += mass(i) * x(3 * i);
      cy += mass(i) * x(3 * i + 1);
    }
    if (!(total > 0.0)) return;
    cx /= total;
    cy /= total;
    // Components along the M-orthogonal modes: translations, and the rotation (−ry, rx) about the
    // mass centroid.
    double tx = 0.0, ty = 0.0, turn = 0.0, inertia = 0.0;
    const auto at = [&](int dof) -> double& {
      return step[static_cast<std::size_t>(free_index[static_cast<std::size_t>(dof)])];
    };
    for (int i = 0; i < n; ++i) {
      const double m = mass(i), rx = x(3 * i) - cx, ry = x(3 * i + 1) - cy;
      const double sx = at(3 * i), sy = at(3 * i + 1);
      tx += m * sx;
      ty += m * sy;
      turn += m * (rx * sy - ry * sx);
      inertia += m * (rx * rx + ry * ry);
    }
    tx /= total;
    ty /= total;
    const double w = inertia > 0.0 ? turn / inertia : 0.0;
    for (int i = 0; i < n; ++i) {
      const double rx = x(3 * i) - cx, ry = x(3 * i + 1) - cy;
      at(3 * i) -= tx - w * ry;
      at(3 * i + 1) -= ty + w * rx;
    }
  }

  /// Lowers the lagged factor's diagonal to the current nodal terms where they fell (kNodalDrop).
  /// Where the lowered matrix would not be definite (an exact Hessian that only the barrier made
  /// definite) the factor stays as it is.
  void follow_nodal_drops() {
    nodal_drops.clear();
    for (std::size_t p = 0; p < nodal.size(); ++p) {
      const double fall = factored_nodal[p] - nodal[p];
      if (fall > kNodalDrop * factored_diagonal[p])
        nodal_drops.emplace_back(fall / factored_diagonal[p], static_cast<int>(p));
    }
    if (nodal_drops.size() > static_cast<std::size_t>(kMaxNodalDrops)) {
      std::nth_element(nodal_drops.begin(), nodal_drops.begin() + kMaxNodalDrops, nodal_drops.end(),
                       std::greater<>());
      nodal_drops.resize(static_cast<std::size_t>(kMaxNodalDrops));
    }
    drop_rows.clear();
    drop_sizes.clear();
    for (const auto& [relative, p] : nodal_drops) {
      drop_rows.push_back(p);
      drop_sizes.push_back(factored_nodal[static_cast<std::size_t>(p)] - nodal[static_cast<std::size_t>(p)]);
    }
    cholesky->set_diagonal_change(drop_rows, drop_sizes);
  }

  /// Solves (A + factor_shift I) step = rhs for the matrix A (see multiply()) by conjugate gradients
  /// preconditioned with the current (lagged) factor (Nocedal & Wright, Alg. 5.3), stopping at
  /// kPcgTolerance or after kPcgMaxIterations. Every iterate is a descent direction while the
  /// curvature along the search directions stays positive (Steihaug 1983).
  /// @returns the linear residual reached relative to |rhs|; +∞ on non-positive curvature.
  double pcg_solve(const std::vector<double>& rhs, std::vector<double>& step,
                   double tolerance = kPcgTolerance, int max_iterations = kPcgMaxIterations) {
    const std::size_t nf = free_dofs.size();
    auto& r = pcg_residual;
    auto& z = pcg_preconditioned;
    auto& d = pcg_direction;
    auto& ad = pcg_product;
    r = rhs;
    ad.resize(nf);
    std::fill(step.begin(), step.end(), 0.0);
    double rhs_norm = 0.0;
    for (double b : rhs) rhs_norm += b * b;
    if (!(rhs_norm > 0.0)) return 0.0;
    cholesky->solve_approximate(r, z);
    d = z;
    double rz = 0.0;
    for (std::size_t p = 0; p < nf; ++p) rz += r[p] * z[p];
    double r_norm = rhs_norm;
    pcg_iterations = 0;
    for (int k = 0; k < max_iterations; ++k) {
      ++pcg_iterations;
      ++pcg_total;
      multiply(d, factor_shift, ad);
      double curvature = 0.0;
      for (std::size_t p = 0; p < nf; ++p) curvature += d[p] * ad[p];
      if (!(curvature > 0.0)) return std::numeric_limits<double>::infinity();
      const double alpha = rz / curvature;
      r_norm = 0.0;
      for (std::size_t p = 0; p < nf; ++p) {
        step[p] += alpha * d[p];
        r[p] -= alpha * ad[p];
        r_norm += r[p] * r[p];
      }
      if (r_norm <= tolerance * tolerance * rhs_norm || k + 1 == max_iterations) break;
      cholesky->solve_approximate(r, z);
      double rz_next = 0.0;
      for (std::size_t p = 0; p < nf; ++p) rz_next += r[p] * z[p];
      const double beta = rz_next / rz;
      rz = rz_next;
      for (std::size_t p = 0; p < nf; ++p) d[p] = z[p] + beta * d[p];
    }
    return std::sqrt(r_norm / rhs_norm);
  }

  double free_residual() const {
    double sum = 0.0;
    for (int dof : free_dofs) sum += gradient(dof) * gradient(dof);
    return std::sqrt(sum) / std::max(weight, 1e-300);
  }

  /// Newton from the current x (Dirichlet nodes already at their targets). The factorisation
  /// is kept between iterations and ticks; meanwhile each step solves the current Hessian (exact,
  /// or exact + τ I for a shifted factor) by PCG with the lagged factor as preconditioner (see
  /// kPcgTolerance). A projected factor gives chord steps (its Hessian costs a 9×9
  /// eigendecomposition per compressed element, about one factorisation per assembly). The
  /// Hessian is refactorised at the current iterate when PCG fails or was slow, when the residual
  /// did not fall (for a shifted or projected factor: fell less than kLagRate), or when a lagged
  /// step fails the line search.
  ///
  /// Hessian: the exact one is tried first at every refactorisation (where Cholesky succeeds
  /// Newton keeps its quadratic convergence); where it is indefinite, the per-element projected
  /// one is used for that step and the exact one is tried again one refactorisation later (at
  /// most one failed factorisation per two). Sticking to the projected Hessian for the rest of
  /// the solve after one failure left large lifts next to an AP converging linearly (30
  /// iterations at a 0.8 rate) until the iteration limit.
  ///
  /// Convergence (see kStepTolerance): residual ≤ solver.tolerance, or, once the residual is
  /// within kFloorFactor of it, a full Newton step from a fresh factorisation that moves no free
  /// node by more than kStepTolerance (the residual is then at its round-off floor).
  ///
  /// Starts from the energy and gradient that evaluate_state(x) left (step() checks every start).
  bool newton(int& iterations, double& residual) {
    stalled = false;
    const int nf = static_cast<int>(free_dofs.size());
    std::vector<double> rhs(static_cast<std::size_t>(nf)), step(static_cast<std::size_t>(nf));
    Eigen::VectorXd trial(3 * n), expanded(3 * n);
    std::vector<double> diagonal;
    double energy = state_energy;
    bool refactor = !factor_valid;
    bool refactor_next = false;  // a truncated PCG step was taken: refactorise at the next iterate
    bool exact = !factor_projected && factor_shift == 0.0;  // the current factor is of the exact Hessian
    bool skip_exact = false;  // the exact Hessian failed at the last refactorisation
    double previous_residual = std::numeric_limits<double>::infinity();
    // `energy` and `gradient` already hold x's: evaluate_state(x) at the start, later the line
    // search at the step it took.
    bool gradient_at_x = true;
    for (int it = 0;; ++it) {
      if (!gradient_at_x) {
        if (!assemble(x, true, refactor, energy, skip_exact)) return false;
      } else if (refactor && !assemble(x, false, true, energy, skip_exact)) {
        return false;
      }
      gradient_at_x = false;
      residual = free_residual();
      if (!std::isfinite(residual)) return false;
      if (residual <= solver.tolerance || nf == 0) return true;
      if (it >= solver.max_newton_iterations) {
        stalled = true;  // a valid state of lower energy than the start: worth resuming from
        return false;
      }
      for (int p = 0; p < nf; ++p)
        rhs[static_cast<std::size_t>(p)] = -gradient(free_dofs[static_cast<std::size_t>(p)]);
      // The Hessian in `values` at x: −1 none yet, 0 exact, 1 projected.
      int assembled = refactor ? static_cast<int>(skip_exact) : -1;
      // A slow fall keeps the old rule where a fresh factorisation changes the step: a shifted or
      // projected factor (the exact Hessian is retried at every refactorisation). With an exact
      // factor PCG already solves the current exact Hessian, so only a residual that did not fall
      // at all renews it (which also reaches the floor test, that needs a fresh factor).
      if (!refactor && residual > kLagRate * previous_residual && (!exact || residual >= previous_residual))
        refactor = true;
      if (!refactor && factor_projected) {
        cholesky->solve(rhs, step);
      } else if (!refactor) {
        // Hessian only: the gradient of this x is already in `gradient`.
        // At a tick's first iterate the element Hessians are lagged (see kHessianReuse).
        if (!assemble(x, false, true, energy, false, it == 0)) return false;
        assembled = 0;
        // Short of the tolerance the step is kept if it got within kPcgAccept (a descent
        // direction that reduced the model residual: the solves are not wasted) and the factor
        // is renewed at the next iterate; a worse one is replaced by a fresh factorisation now.
        follow_nodal_drops();
        const double reached = pcg_solve(rhs, step);
        if (reached > kPcgAccept)
          refactor = true;
        else if (reached > kPcgTolerance || pcg_iterations > kPcgRefactorIterations)
          refactor_next = true;
      }
      if (refactor) {
        if (assembled != static_cast<int>(skip_exact) && !assemble(x, false, true, energy, skip_exact))
          return false;
        exact = !skip_exact;
        factor_valid = factorize_values();
        ++factorizations;
        factor_projected = skip_exact;
        factor_shift = 0.0;
        if (!factor_valid && exact) {
          exact = false;
          // Indefinite: first the exact Hessian shifted by τ I (Levenberg–Marquardt; Nocedal &
          // Wright §3.4), τ from 1e-4 of the mean diagonal up by 100× per try. Unlike the
          // per-element projection it keeps the small curvature of a developing buckle, so the
          // step follows it instead of creeping (0.001 mm per iteration seen).
          // The median, not the mean: the support barrier's diagonal is ~100× the elastic one.
          diagonal.resize(diag_pos.size());
          for (std::size_t k = 0; k < diag_pos.size(); ++k) diagonal[k] = diagonal_entry(k);
          std::nth_element(diagonal.begin(),
                           diagonal.begin() + static_cast<std::ptrdiff_t>(diagonal.size() / 2),
                           diagonal.end());
          const double median = diagonal[diagonal.size() / 2];
          double applied = 0.0;
          for (double tau = 1e-4 * median; tau <= 1.01 * median && !factor_valid; tau *= 100.0) {
            applied = tau;
            factor_valid = factorize_values(applied);
            ++factorizations;
          }
          factor_shift = applied;
        }
        bool projected = skip_exact;
        if (!factor_valid && !skip_exact) {
          projected = true;
          if (!assemble(x, true, true, energy, true)) return false;
          factor_valid = factorize_values();
          ++factorizations;
          factor_projected = true;
          factor_shift = 0.0;
        }
        skip_exact = projected && !skip_exact;
        if (!factor_valid) return false;
        // The step of a fresh factorisation (single precision, see kFreshPcgTolerance).
        if (!(pcg_solve(rhs, step, kFreshPcgTolerance, kFreshPcgMaxIterations) <= kFreshPcgTolerance))
          cholesky->solve(rhs, step);
      }
      remove_rigid_slide(step);
      ++iterations;
      double descent = 0.0, alpha_cap = std::numeric_limits<double>::infinity(), step_max = 0.0;
      for (int p = 0; p < nf; ++p) {
        const int dof = free_dofs[static_cast<std::size_t>(p)];
        const double s = step[static_cast<std::size_t>(p)];
        if (!std::isfinite(s)) return false;
        descent += gradient(dof) * s;
        step_max = std::max(step_max, std::abs(s));
        // Never reach the barrier's singularity d = 0: move at most 90 % of the way there.
        if (dof % 3 == 2 && s < 0.0 && barrier_acts(dof / 3))
          alpha_cap = std::min(alpha_cap, 0.9 * barrier.distance(x(dof)) / -s);
      }
      double alpha = std::min(1.0, alpha_cap);
      const bool at_floor =
          refactor && residual <= kFloorFactor * solver.tolerance && step_max <= kStepTolerance;
      if (descent >= 0.0 && !refactor) {
        // A lagged step that is no descent direction (round-off in PCG): retry with a fresh factor.
        refactor = true;
        refactor_next = false;
        previous_residual = std::numeric_limits<double>::infinity();
        gradient_at_x = true;  // x did not move
        continue;
      }
      if (descent >= 0.0) return at_floor;  // the factor is of a definite matrix: round-off only
      const double slack = 1e-13 * (std::abs(energy) + weight * 1e-3);
      const double min_step = refactor ? kMinStep : 1e-3;  // a poor lagged step: refactor instead
      bool accepted = false, expanded_step = false;
      double trial_energy = 0.0;
      while (alpha >= min_step) {
        trial = x;
        for (int p = 0; p < nf; ++p)
          trial(free_dofs[static_cast<std::size_t>(p)]) += alpha * step[static_cast<std::size_t>(p)];
        // With the gradient: a step taken needs it at the top of the next iteration anyway.
        const bool evaluated = assemble(trial, true, false, trial_energy);
        if (evaluated && trial_energy <= energy + kArmijo * alpha * descent + slack) {
          accepted = true;
          break;
        }
        // Near convergence the energy decrease drowns in round-off; then a step that lowers the
        // free-node residual is accepted instead.
        if (evaluated && -alpha * descent < 1e-10 * (std::abs(energy) + weight * 1e-3) &&
            free_residual() < residual) {
          accepted = true;
          break;
        }
        alpha *= 0.5;
      }
      if (!accepted) {
        // A stalled line search at the round-off floor is convergence, not failure.
        if (at_floor) return true;
        if (refactor) return false;
        refactor = true;  // retry this iterate with a fresh Hessian
        refactor_next = false;
        previous_residual = std::numeric_limits<double>::infinity();
        continue;
      }
      if (alpha == 1.0 && !exact) {
        // The projected Hessian overestimates the curvature where the exact one is indefinite
        // (compressed, buckling regions) and then walks a long descent path in short steps
        // (seen: 0.05 mm per iteration for 30 iterations at 27 mm lift next to an AP). While
        // doubling the step keeps lowering the energy, take the longer step.
        double best_energy = trial_energy;
        for (double longer = 2.0; longer <= kMaxExpansion && longer <= alpha_cap; longer *= 2.0) {
          expanded = x;
          for (int p = 0; p < nf; ++p)
            expanded(free_dofs[static_cast<std::size_t>(p)]) += longer * step[static_cast<std::size_t>(p)];
          double expanded_energy = 0.0;
          if (!assemble(expanded, false, false, expanded_energy) || !(expanded_energy < best_energy)) break;
          best_energy = expanded_energy;
          trial.swap(expanded);
          alpha = longer;
          expanded_step = true;
        }
      }
      x.swap(trial);
      gradient_at_x = !expanded_step;
      if (gradient_at_x) energy = trial_energy;
      if (at_floor && alpha == 1.0) {
        // Converged on the step: the gradient at the new x is the reported residual.
        if (!gradient_at_x && !assemble(x, true, false, energy)) return false;
        residual = free_residual();
        return std::isfinite(residual) && residual <= kFloorFactor * solver.tolerance;
      }
      previous_residual = residual;
      refactor = refactor_next;
      refactor_next = false;
    }
  }

  /// Puts the fixed nodes at their targets for tool tips `tips_m` and the grasp springs' anchors
  /// at theirs.
  void set_dirichlet_targets(const std::array<Eigen::Vector3d, 2>& tips_m) {
    for (int arm = 0; arm < 2; ++arm) {
      const auto& nodes = grasped[static_cast<std::size_t>(arm)];
      if (grasp_config.model != GraspModel::rigid) continue;
      for (std::size_t k = 0; k < nodes.size(); ++k) {
        x.segment<3>(3 * nodes[k]) =
            tips_m[static_cast<std::size_t>(arm)] + grasp_offset[static_cast<std::size_t>(arm)][k];
      }
    }
    for (std::size_t k = 0; k < springs.size(); ++k) {
      if (spring_arm[k] >= 0)
        springs[k].anchor_m = tips_m[static_cast<std::size_t>(spring_arm[k])] + springs[k].offset_m;
    }
    for (int v : ap_nodes) {
      if (dirichlet(v)) x.segment<3>(3 * v) = rest.segment<3>(3 * v);
    }
  }

  /// The fallback of step(): from the converged state at `fraction` of the tick's load (x), the rest
  /// of it by dynamic relaxation (relax), in kRelaxSubsteps parts of a tool increment, or in one for
  /// gravity alone (a settling tick ramps gravity, not the tools). A part that fails is halved, down
  /// to 2^−max_halvings of the tick. Leaves x at the tick's equilibrium, or as it was if that fails.
  bool relax_remaining(double fraction, const std::array<Eigen::Vector3d, 2>& tip_start,
                       const std::array<Eigen::Vector3d, 2>& target, bool moved, int& iterations,
                       double& residual) {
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
      gravity_scale = moved ? 1.0 : next;
      if (evaluate_state(x) && relax(iterations, residual)) {
        fraction = next;
        continue;
      }
      x = before;
      part *= 0.5;
      if (part < min_part) {
        x = x_start;
        return false;
      }
    }
    return true;
  }

  /// Whether anything holds the tissue against gravity in a quasi-static solve: the support, a fixed
  /// node or a spring.
  bool held() const {
    return support || !springs.empty() || std::find(fixed.begin(), fixed.end(), 1) != fixed.end();
  }

  /// Dynamic relaxation from the current x (valid, the loads and Dirichlet targets set): pseudo-time
  /// steps of implicit Euler, each from rest, x_{k+1} = argmin E(x) + Σ_i m_i/(2Δt²)|x_i − x_k,i|²
  /// (the kinetic energy is removed after every step, as kinetic damping does). Each step is a
  /// proximal-point step: it lowers E and its Newton matrix is definite for a small enough Δt, so the
  /// iteration walks into a stable equilibrium where Newton on E alone stalls (a tissue falling or
  /// swinging far, a buckle). Δt as kRelaxFirstDt says. Ends when E's own free-node residual is
  /// within the tolerance, or within kFloorFactor of it with a step that moved no node by more
  /// than kStepTolerance (Newton's floor test).
  bool relax(int& iterations, double& residual) {
    double dt = kRelaxFirstDt;
    Eigen::VectorXd start;
    bool done = false;
    for (int k = 0; k < kRelaxMaxSteps && dt >= kRelaxMinDt && !done; ++k) {
      start = x;
      relaxing = true;
      inertia_target = x;
      inertia_weight = 1.0 / (dt * dt);
      double step_residual = 0.0;
      const bool valid_start = evaluate_state(x);
      const bool converged = valid_start && newton(iterations, step_residual);
      const bool lowered = converged || (valid_start && stalled);  // a stalled Newton still lowered E
      relaxing = false;
      if (!lowered || !evaluate_state(x)) {
        x = start;
        dt *= 0.5;
        continue;
      }
      residual = free_residual();
      const double moved = (x - start).lpNorm<Eigen::Infinity>();
      done = residual <= solver.tolerance ||
             (residual <= kFloorFactor * solver.tolerance && moved <= kStepTolerance);
      dt = converged ? std::min(2.0 * dt, kRelaxMaxDt) : 0.5 * dt;
    }
    relaxing = false;
    if (!done) return false;
    return evaluate_state(x);  // `gradient` is E's own again (compute_reactions)
  }

  /// Whether `at` is a valid state (no inverted element, no free node at the support barrier's
  /// singularity); if so its energy is in state_energy and its gradient in `gradient`.
  bool evaluate_state(const Eigen::VectorXd& at) { return assemble(at, true, false, state_energy); }

  void compute_reactions() {
    // At equilibrium the free-node gradient vanishes; at a Dirichlet node the constraint must
    // supply r = ∂E/∂x_i to balance it (r is the force on the tissue; DESIGN.md: the negated
    // residual). Σ_i r_i = total weight when nothing else holds the tissue.
    // A spring-held node's reaction is its spring's force on it, −k (x − x̄).
    result.tool_force_vec_n = {Vec3::Zero(), Vec3::Zero()};
    result.max_node_force_n = 0.0;
    result.max_ap_force_n = 0.0;
    result.ap_reaction_vec_n.assign(discs.size() + (has_fixed_nodes ? 1 : 0), Vec3::Zero());
    for (int i = 0; i < n; ++i)
      reactions[static_cast<std::size_t>(i)] = dirichlet(i) ? Vec3(gradient.segment<3>(3 * i)) : Vec3::Zero();
    for (const NodeSpring& spring : springs) {
      reactions[static_cast<std::size_t>(spring.node)] =
          -spring.stiffness_n_m * (x.segment<3>(3 * spring.node) - spring.anchor_m);
    }
    for (int i = 0; i < n; ++i) {
      const std::uint8_t k = kind[static_cast<std::size_t>(i)];
      const Vec3& r = reactions[static_cast<std::size_t>(i)];
      if (k == kFree) continue;
      if (k == kAttached)
        result.ap_reaction_vec_n[static_cast<std::size_t>(ap_group[static_cast<std::size_t>(i)])] += r;
      const double magnitude = r.norm();
      result.max_node_force_n = std::max(result.max_node_force_n, magnitude);
      if (k == kAttached) result.max_ap_force_n = std::max(result.max_ap_force_n, magnitude);
      if (k == kGraspPsm1) result.tool_force_vec_n[0] += r;
      if (k == kGraspPsm2) result.tool_force_vec_n[1] += r;
    }
    for (int arm = 0; arm < 2; ++arm) {
      result.tool_force_n[static_cast<std::size_t>(arm)] =
          result.tool_force_vec_n[static_cast<std::size_t>(arm)].norm();
    }
    result.ap_reaction_n = 0.0;
    for (std::size_t d = 0; d < discs.size(); ++d)
      result.ap_reaction_n = std::max(result.ap_reaction_n, result.ap_reaction_vec_n[d].norm());
  }
};

TissueSimulation::TissueSimulation(const TissueConfig& tissue, const SolverConfig& solver,
                                   const GraspConfig& grasp, const AttachmentConfig& attachment, TetMesh mesh,
                                   std::vector<AttachmentDisc> attachments)
    : impl_(std::make_unique<Impl>(tissue, solver, grasp, attachment, std::move(mesh),
                                   std::move(attachments))) {}

TissueSimulation::TissueSimulation(const Config& config, TetMesh mesh,
                                   std::vector<AttachmentDisc> attachments)
    : TissueSimulation(config.tissue, config.solver, config.grasp, config.attachments, std::move(mesh),
                       std::move(attachments)) {}

TissueSimulation::~TissueSimulation() = default;
TissueSimulation::TissueSimulation(TissueSimulation&&) noexcept = default;
TissueSimulation& TissueSimulation::operator=(TissueSimulation&&) noexcept = default;

int TissueSimulation::grasp(Arm arm, const Vec3& tip_mm) {
  if (!tip_mm.allFinite())
    throw InputError(fmt::format("grasp({}): the tool tip is not finite", arm_name(arm)));
  release(arm);
  auto& s = *impl_;
  const auto a = static_cast<std::size_t>(arm_index(arm));
  const Eigen::Vector3d tip = tip_mm * kMm;
  // 2 % slack: on a mesh whose spacing equals the capture radius, the neighbours of the node
  // under the tip sit at exactly the radius at rest and a few hundredths of a mm further once
  // the tissue has settled under gravity; they count as captured.
  const double radius = s.grasp_config.capture_radius_mm * kMm * 1.02;
  const bool rigid = s.grasp_config.model == GraspModel::rigid;
  for (int i = 0; i < s.n; ++i) {
    if (s.kind[static_cast<std::size_t>(i)] != kFree) continue;
    const Eigen::Vector3d offset = s.x.segment<3>(3 * i) - tip;
    if (offset.norm() <= radius) {
      s.grasped[a].push_back(i);
      s.grasp_offset[a].push_back(offset);
      s.kind[static_cast<std::size_t>(i)] = arm == Arm::psm1 ? kGraspPsm1 : kGraspPsm2;
      if (rigid) s.fixed[static_cast<std::size_t>(i)] = 1;
    }
  }
  if (!rigid) {
    // The grasp's stiffness is shared equally by its nodes (GraspConfig::spring_stiffness_n_m).
    for (std::size_t k = 0; k < s.grasped[a].size(); ++k) {
      NodeSpring spring;
      spring.node = s.grasped[a][k];
      spring.stiffness_n_m = s.grasp_config.spring_stiffness_n_m / static_cast<double>(s.grasped[a].size());
      spring.offset_m = s.grasp_offset[a][k];
      spring.anchor_m = tip + spring.offset_m;
      s.springs.push_back(spring);
      s.spring_arm.push_back(static_cast<int>(a));
    }
  }
  s.grasp_tip[a] = tip;
  if (!s.grasped[a].empty()) {
    s.pattern_dirty = true;
    s.need_solve = true;
  }
  return static_cast<int>(s.grasped[a].size());
}

void TissueSimulation::fix_nodes(const std::vector<int>& nodes) {
  auto& s = *impl_;
  for (int v : nodes) {
    if (v < 0 || v >= s.n) throw InputError(fmt::format("fix_nodes: node {} out of range [0, {})", v, s.n));
    if (s.kind[static_cast<std::size_t>(v)] == kAttached && s.dirichlet(v)) continue;
    if (s.kind[static_cast<std::size_t>(v)] != kFree && s.kind[static_cast<std::size_t>(v)] != kAttached) {
      throw InputError(fmt::format("fix_nodes: node {} is held by a grasp", v));
    }
    if (s.kind[static_cast<std::size_t>(v)] == kFree) {
      s.kind[static_cast<std::size_t>(v)] = kAttached;
      s.ap_nodes.push_back(v);
      s.ap_group[static_cast<std::size_t>(v)] = static_cast<int>(s.discs.size());
      s.has_fixed_nodes = true;
    } else {
      s.remove_springs([v](const NodeSpring& spring, int) { return spring.node == v; });
    }
    s.fixed[static_cast<std::size_t>(v)] = 1;
    s.x.segment<3>(3 * v) = s.rest.segment<3>(3 * v);
  }
  s.pattern_dirty = true;
  s.need_solve = true;
}

void TissueSimulation::release(Arm arm) {
  auto& s = *impl_;
  const auto a = static_cast<std::size_t>(arm_index(arm));
  if (s.grasped[a].empty()) return;
  for (int v : s.grasped[a]) {
    s.kind[static_cast<std::size_t>(v)] = kFree;
    s.fixed[static_cast<std::size_t>(v)] = 0;
  }
  s.remove_springs([a](const NodeSpring&, int holder) { return holder == static_cast<int>(a); });
  s.grasped[a].clear();
  s.grasp_offset[a].clear();
  s.pattern_dirty = true;
  s.need_solve = true;
}

TickResult TissueSimulation::step(const std::array<Vec3, 2>& tip_mm) {
  auto& s = *impl_;
  const double start_ms = now_ms();
  ++s.tick;
  std::array<Eigen::Vector3d, 2> target{s.grasp_tip[0], s.grasp_tip[1]};
  Eigen::Matrix<double, 6, 1> increment = Eigen::Matrix<double, 6, 1>::Zero();
  bool moved = false;
  for (int arm = 0; arm < 2; ++arm) {
    const auto a = static_cast<std::size_t>(arm);
    if (!tip_mm[a].allFinite())
      throw InputError(fmt::format("tick {}: tool tip of {} is not finite", s.tick, arm_name(kArms[a])));
    if (s.grasped[a].empty()) continue;
    target[a] = tip_mm[a] * kMm;
    increment.segment<3>(3 * arm) = target[a] - s.grasp_tip[a];
    if (increment.segment<3>(3 * arm).norm() > 1e-12) moved = true;
  }
  if (!moved && !s.need_solve && !s.solver.dynamic) {
    TickResult unchanged = s.result;
    unchanged.newton_iterations = 0;
    unchanged.factorizations = 0;
    unchanged.pcg_iterations = 0;
    unchanged.halvings = 0;
    unchanged.solved = false;
    unchanged.wall_ms = now_ms() - start_ms;
    s.result = unchanged;
    return unchanged;
  }
  if (!s.solver.dynamic && !s.held()) {
    throw InputError(fmt::format(
        "tick {}: no equilibrium: nothing holds the tissue against gravity (tissue.support is false, no "
        "attachment point, nothing grasped); set tissue.support: true, attachments.fraction > 0, or grasp it "
        "first",
        s.tick));
  }
  if (s.pattern_dirty) s.build_pattern();

  const Eigen::VectorXd x_tick_start = s.x;
  const std::array<Eigen::Vector3d, 2> tip_start{s.grasp_tip[0], s.grasp_tip[1]};
  TickResult out;
  const long factorizations_start = s.factorizations, pcg_start = s.pcg_total;
  double fraction = 0.0, h = 1.0, residual = 0.0;
  Eigen::VectorXd resume;  // empty unless the last try stalled (see below)
  int depth = 0;
  while (fraction < 1.0) {
    const double next = std::min(1.0, fraction + h);
    std::array<Eigen::Vector3d, 2> tips;
    for (int arm = 0; arm < 2; ++arm) {
      const auto a = static_cast<std::size_t>(arm);
      tips[a] = tip_start[a] + next * (target[a] - tip_start[a]);
    }
    const Eigen::VectorXd x_before = s.x;
    if (s.solver.dynamic) {
      const double dt = s.solver.dt_s * (next - fraction);
      s.inertia_target = s.x + dt * s.velocity;
      s.inertia_weight = 1.0 / (dt * dt);
    }
    // Linear predictor along the previous tick's solution change, scaled by the increments.
    bool predicted = false;
    if (depth == 0 && next == 1.0 && s.last_pattern_version == s.pattern_version && !s.solver.dynamic) {
      const double denominator = s.last_tool_increment.squaredNorm();
      if (denominator > 0.0) {
        const double scale = increment.dot(s.last_tool_increment) / denominator;
        if (scale > 0.0 && (increment - scale * s.last_tool_increment).norm() <= 1e-6 * increment.norm()) {
          s.x += scale * s.last_dx;
          // Second order when the tick before moved the tools by the same increment: x(t) along
          // the lift is smooth, so x_{n+1} ≈ x_n + Δx_n + (Δx_n − Δx_{n−1}).
          if (s.previous_dx_valid && std::abs(scale - 1.0) <= 1e-6) s.x += s.last_dx - s.previous_dx;
          predicted = true;
        }
      }
    }
    // A retry after a solve that ran out of iterations resumes from where it stopped: a valid
    // state of lower energy (a released tissue falling back tens of mm, or a buckle growing,
    // needs more iterations, not a smaller increment).
    const bool resumed = resume.size() > 0;
    if (resumed) {
      s.x = resume;
      resume.resize(0);
    }
    s.set_dirichlet_targets(tips);
    // With no tool increment (settling under gravity), the halvings ramp gravity instead.
    s.gravity_scale = moved ? 1.0 : next;
    bool ok = true;
    if (!s.evaluate_state(s.x)) {
      if (predicted || resumed) {
        s.x = x_before;
        s.set_dirichlet_targets(tips);
      }
      ok = s.evaluate_state(s.x);
    }
    const bool solved_from_valid = ok;
    if (ok) ok = s.newton(out.newton_iterations, residual);
    if (ok) {
      if (s.solver.dynamic) s.velocity = (s.x - x_before) / (s.solver.dt_s * (next - fraction));
      fraction = next;
      continue;
    }
    if (solved_from_valid && s.stalled) resume = s.x;
    s.x = x_before;
    ++depth;
    ++out.halvings;
    h *= 0.5;
    if (depth > s.solver.max_halvings && !s.solver.dynamic &&
        s.relax_remaining(fraction, tip_start, target, moved, out.newton_iterations, residual)) {
      fraction = 1.0;
      break;
    }
    if (depth > s.solver.max_halvings) {
      s.x = x_tick_start;
      s.set_dirichlet_targets(tip_start);
      s.gravity_scale = 1.0;
      throw SimulationError(
          fmt::format("tick {}: no equilibrium after {} halvings of the tool increment ({:.3g} mm) and "
                      "dynamic relaxation (last residual {:.3g} of the weight, tolerance {:.3g})",
                      s.tick, s.solver.max_halvings, increment.norm() / kMm, residual, s.solver.tolerance));
    }
  }
  s.gravity_scale = 1.0;
  const bool same_increment = s.last_pattern_version == s.pattern_version && out.halvings == 0 &&
                              (increment - s.last_tool_increment).norm() <= 1e-6 * increment.norm();
  s.previous_dx_valid = same_increment && increment.norm() > 0.0;
  if (s.previous_dx_valid) s.previous_dx.swap(s.last_dx);
  s.last_dx = s.x - x_tick_start;
  s.last_tool_increment = increment;
  s.last_pattern_version = out.halvings == 0 ? s.pattern_version : -1;
  s.grasp_tip = target;
  s.need_solve = false;
  s.result = out;
  s.compute_reactions();
  s.result.residual = residual;
  s.result.solved = true;
  s.result.newton_iterations = out.newton_iterations;
  s.result.halvings = out.halvings;
  s.result.factorizations = static_cast<int>(s.factorizations - factorizations_start);
  s.result.pcg_iterations = static_cast<int>(s.pcg_total - pcg_start);
  s.result.wall_ms = now_ms() - start_ms;
  return s.result;
}

const TickResult& TissueSimulation::last_result() const {
  return impl_->result;
}

std::vector<Vec3> TissueSimulation::positions_mm() const {
  std::vector<Vec3> out(static_cast<std::size_t>(impl_->n));
  for (int i = 0; i < impl_->n; ++i) out[static_cast<std::size_t>(i)] = impl_->x.segment<3>(3 * i) / kMm;
  return out;
}

Vec3 TissueSimulation::position_mm(int node) const {
  return impl_->x.segment<3>(3 * node) / kMm;
}
const std::vector<Vec3>& TissueSimulation::rest_positions_mm() const {
  return impl_->rest_mm;
}
const TetMesh& TissueSimulation::mesh() const {
  return impl_->mesh;
}
const std::vector<int>& TissueSimulation::top_nodes() const {
  return impl_->mesh.top_nodes;
}
const std::vector<int>& TissueSimulation::attachment_nodes() const {
  return impl_->ap_nodes;
}
const std::vector<AttachmentDisc>& TissueSimulation::attachments() const {
  return impl_->discs;
}
const std::vector<int>& TissueSimulation::grasped_nodes(Arm arm) const {
  return impl_->grasped[static_cast<std::size_t>(arm_index(arm))];
}
bool TissueSimulation::grasping(Arm arm) const {
  return !grasped_nodes(arm).empty();
}
const std::vector<Vec3>& TissueSimulation::reaction_forces_n() const {
  return impl_->reactions;
}
double TissueSimulation::weight_n() const {
  return impl_->weight;
}
int TissueSimulation::tick() const {
  return impl_->tick;
}
int TissueSimulation::free_dofs() const {
  int count = 0;
  for (std::uint8_t f : impl_->fixed) count += f == 0 ? 3 : 0;
  return count;
}

std::vector<Vec3> TissueSimulation::support_forces_n() const {
  const auto& s = *impl_;
  std::vector<Vec3> out(static_cast<std::size_t>(s.n), Vec3::Zero());
  if (!s.support) return out;
  for (int i = 0; i < s.n; ++i) {
    if (!s.in_contact(i)) continue;
    const double d = s.barrier.distance(s.x(3 * i + 2));
    if (s.barrier.active(d)) out[static_cast<std::size_t>(i)].z() = -s.kappa * s.barrier.d1(d);
  }
  return out;
}

TissueObservation TissueSimulation::observe(const Vec3& roi_mm) const {
  const auto& s = *impl_;
  TissueObservation o;
  o.tissue_points_mm = positions_mm();
  for (int v : s.mesh.top_nodes) {
    o.top_points_mm.push_back(o.tissue_points_mm[static_cast<std::size_t>(v)]);
    o.rest_top_points_mm.push_back(s.rest_mm[static_cast<std::size_t>(v)]);
  }
  for (const auto& disc : s.discs) o.attachment_points_mm.push_back(disc.centre_mm);
  if (!s.discs.empty()) o.attachment_radius_mm = s.discs.front().radius_mm;
  o.roi_mm = roi_mm;
  o.tool_force_n = s.result.tool_force_n;
  o.max_node_force_n = s.result.max_node_force_n;
  o.ap_reaction_n = s.result.ap_reaction_n;
  for (int arm = 0; arm < 2; ++arm) {
    o.grasped_nodes[static_cast<std::size_t>(arm)] =
        static_cast<int>(s.grasped[static_cast<std::size_t>(arm)].size());
  }
  o.x_min_mm = s.bounds.low_mm.x();
  o.x_max_mm = s.bounds.high_mm.x();
  o.y_min_mm = s.bounds.low_mm.y();
  o.y_max_mm = s.bounds.high_mm.y();
  return o;
}

double TissueSimulation::time_factorization_ms(FactorizationTimer timer) {
  auto& s = *impl_;
  if (s.pattern_dirty) s.build_pattern();
  double energy = 0.0;
  if (!s.assemble(s.x, true, true, energy)) throw SimulationError("time_factorization_ms: invalid state");
  // One untimed factorisation first: the ticks factorise in single precision and never write the
  // double factor, so the first cholmod_factorize after them faults its 6.7 MB in (28 against 9 ms
  // on the default mesh, measured on the 2-core VM).
  const bool with_cholmod = timer == FactorizationTimer::cholmod;
  s.factorize_values(0.0, with_cholmod);
  const double start = now_ms();
  // The timed factor replaces the lagged one that newton() would precondition with next (both
  // timers fill the same factor).
  s.factor_valid = s.factorize_values(0.0, with_cholmod);
  s.factor_projected = true;
  s.factor_shift = 0.0;
  const double elapsed = now_ms() - start;
  if (!s.factor_valid) throw SimulationError("time_factorization_ms: matrix not positive definite");
  return elapsed;
}

PotentialProbe TissueSimulation::probe_potential(const std::vector<Vec3>& positions_mm, bool with_hessian) {
  auto& s = *impl_;
  if (positions_mm.size() != static_cast<std::size_t>(s.n))
    throw InputError(fmt::format("probe_potential: expected {} positions, got {}", s.n, positions_mm.size()));
  if (s.pattern_dirty) s.build_pattern();
  Eigen::VectorXd at(3 * s.n);
  for (int i = 0; i < s.n; ++i) at.segment<3>(3 * i) = positions_mm[static_cast<std::size_t>(i)] * kMm;
  s.hessian_cache_valid = false;  // every element Hessian exact at `at`
  PotentialProbe probe;
  probe.valid = s.assemble(at, true, with_hessian, probe.energy_j, false);
  if (!probe.valid) return probe;
  probe.gradient_n = s.gradient;
  probe.free_dofs = s.free_dofs;
  const std::size_t nf = s.free_dofs.size();
  probe.regularisation_n_m.resize(static_cast<Eigen::Index>(nf));
  for (std::size_t p = 0; p < nf; ++p)
    probe.regularisation_n_m(static_cast<Eigen::Index>(p)) = s.mass(s.free_dofs[p] / 3) * kRegularisation;
  if (!with_hessian) return probe;
  probe.free_hessian_n_m.resize(static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(nf));
  std::vector<double> unit(nf, 0.0), column(nf, 0.0);
  for (std::size_t q = 0; q < nf; ++q) {
    unit[q] = 1.0;
    s.multiply(unit, 0.0, column);
    unit[q] = 0.0;
    for (std::size_t p = 0; p < nf; ++p)
      probe.free_hessian_n_m(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(q)) = column[p];
  }
  return probe;
}

void TissueSimulation::set_linear_solver(Ordering ordering, Factorization kind) {
  impl_->cholesky = std::make_unique<SparseCholesky>(ordering, kind);
  impl_->pattern_dirty = true;
}

double TissueSimulation::factor_nonzeros() const {
  return impl_->cholesky->factor_nonzeros();
}

}  // namespace fras::sim
