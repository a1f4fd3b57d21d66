#include "sim/simulation.hpp"

#include "core/errors.hpp"
#include "sim/material/material.hpp"
#include "sim/simulation_impl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

namespace fras::sim {
namespace {

// AMD or METIS, whichever fills less (AMD on the default mesh, METIS on the fine one).
constexpr Ordering kDefaultOrdering = Ordering::least_fill;
constexpr Factorization kDefaultFactorization = Factorization::automatic;

void validate(const TissueConfig& tissue, const SolverConfig& solver, const GraspConfig& grasp,
              const AttachmentConfig& attachment) {
  if (!(tissue.density_kg_m3 > 0.0)) throw InputError("tissue.density_kg_m3: expected > 0");
  if (!(tissue.gravity_m_s2 >= 0.0)) throw InputError("tissue.gravity_m_s2: expected >= 0");
  if (!(solver.tolerance > 0.0)) throw InputError("solver.tolerance: expected > 0");
  if (solver.max_newton_iterations < 1) throw InputError("solver.max_newton_iterations: expected >= 1");
  if (solver.max_halvings < 0) throw InputError("solver.max_halvings: expected >= 0");
  if (solver.dynamic && !(solver.dt_s > 0.0)) throw InputError("solver.dt_s: expected > 0");
  if (attachment.model == AttachmentModel::spring && !(attachment.spring_stiffness_n_m > 0.0))
    throw InputError("attachments.spring_stiffness_n_m: expected > 0");
  if (grasp.model == GraspModel::spring && !(grasp.spring_stiffness_n_m > 0.0))
    throw InputError("grasp.spring_stiffness_n_m: expected > 0");
}

/// The fill-reducing ordering (new → old) of the Newton matrix of `mesh` with every node free, by
/// `ordering`: computed once per mesh and linear solver in the process (a campaign's episodes share
/// it) and restricted to each pattern's free dofs (build_pattern). Eliminating a subset of the
/// nodes in the induced order fills no more than the whole ordering does there, and the held nodes
/// (APs, grasps) are a few dozen of ~1 600, so the restricted ordering fills about as little as
/// one computed for the pattern (BENCHMARKS.md), without an AMD and a METIS run per grasp and
/// release.
std::shared_ptr<const std::vector<int>> whole_mesh_ordering(const TetMesh& mesh, Ordering ordering,
                                                            Factorization kind) {
  struct Entry {
    std::vector<std::array<int, 4>> tets;
    int nodes = 0;
    Ordering ordering;
    Factorization kind;
    std::shared_ptr<const std::vector<int>> permutation;
  };
  static std::mutex guard;
  static std::vector<Entry> cache;  // the most recent last
  constexpr std::size_t kCached = 4;
  const std::lock_guard<std::mutex> lock(guard);
  for (const Entry& e : cache) {
    if (e.nodes == mesh.node_count() && e.ordering == ordering && e.kind == kind && e.tets == mesh.tets)
      return e.permutation;
  }
  const int dofs = 3 * mesh.node_count();
  std::vector<int> all(static_cast<std::size_t>(dofs));
  for (int d = 0; d < dofs; ++d) all[static_cast<std::size_t>(d)] = d;
  NodeBlockMatrix whole;
  whole.build(mesh.tets, all, dofs);
  SparseCholesky analysis(ordering, kind);
  analysis.analyze(whole.size(), whole.col_ptr(), whole.row_index());
  if (cache.size() == kCached) cache.erase(cache.begin());
  cache.push_back({mesh.tets, mesh.node_count(), ordering, kind,
                   std::make_shared<const std::vector<int>>(analysis.permutation())});
  return cache.back().permutation;
}

/// Assembly threads: solver.threads, or all cores; at most one per 256 tets.
int assembly_threads(const SolverConfig& solver, const TetMesh& mesh) {
  int threads = solver.threads > 0 ? solver.threads
                                   : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, std::min(threads, static_cast<int>(mesh.tets.size() / 256) + 1));
}

}  // namespace

TissueSimulation::Impl::Impl(const TissueConfig& tissue_config, const SolverConfig& solver_config,
                             const GraspConfig& grasp_settings, const AttachmentConfig& attachment_settings,
                             TetMesh tet_mesh, std::vector<AttachmentDisc> attachment_discs)
    : tissue(tissue_config),
      solver(solver_config),
      grasp_config(grasp_settings),
      attachment_config(attachment_settings),
      mesh(std::move(tet_mesh)),
      discs(std::move(attachment_discs)) {
  validate_mesh(mesh);
  validate(tissue, solver, grasp_config, attachment_config);
  auto material =
      make_material(tissue.material, lame_from_young(tissue.young_modulus_kpa * 1e3, tissue.poisson_ratio));
  n = mesh.node_count();
  rest_mm = mesh.rest_mm;
  rest.resize(3 * n);
  for (int i = 0; i < n; ++i) rest.segment<3>(3 * i) = mesh.rest_mm[static_cast<std::size_t>(i)] * kMm;
  x = rest;
  const int threads = assembly_threads(solver, mesh);
  NodalTerms terms;
  ElementAssembly elements(mesh, rest, std::move(material), tissue.density_kg_m3, threads, terms.mass);
  terms.gravity = tissue.gravity_m_s2;
  weight = terms.mass.sum() * terms.gravity;
  terms.support = tissue.support;
  terms.inertia = solver.dynamic;
  terms.inertia_target = x;
  bounds = rest_bounds(mesh);
  const double bottom = static_cast<double>(std::max<std::size_t>(1, mesh.bottom_nodes.size()));
  const double load = std::max(weight, terms.mass.sum() * 9.81) / bottom;
  terms.barrier = SupportBarrier::for_tissue((bounds.high_mm - bounds.low_mm).norm(), load);
  potential = std::make_unique<IncrementalPotential>(std::move(elements), std::move(terms), weight);
  NewtonSettings settings;
  settings.tolerance = solver.tolerance;
  settings.max_iterations = solver.max_newton_iterations;
  ordering = kDefaultOrdering;
  factorization = kDefaultFactorization;
  newton = std::make_unique<NewtonSolver>(settings, ordering, factorization);
  attach_discs();
  set_blas_threads(solver.threads > 0 ? solver.threads : threads);
  last_dx = Eigen::VectorXd::Zero(3 * n);
  velocity = Eigen::VectorXd::Zero(3 * n);
  reactions.assign(static_cast<std::size_t>(n), Vec3::Zero());
}

/// Marks the nodes each AP disc holds (attachments.model): the bottom-surface nodes inside it (x–y
/// distance to the centre ≤ radius), fixed or spring-held, or every node inside it, fixed. A disc's
/// spring stiffness is shared equally by its nodes (AttachmentConfig::spring_stiffness_n_m).
void TissueSimulation::Impl::attach_discs() {
  NodalTerms& t = terms();
  kind.assign(static_cast<std::size_t>(n), kFree);
  t.fixed.assign(static_cast<std::size_t>(n), 0);
  t.attached.assign(static_cast<std::size_t>(n), 0);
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
        t.attached[static_cast<std::size_t>(v)] = 1;
        ap_group[static_cast<std::size_t>(v)] = static_cast<int>(d);
        ++disc_nodes[d];
        ap_nodes.push_back(v);
        break;
      }
    }
  }
  if (attachment_config.model != AttachmentModel::spring) {
    for (int v : ap_nodes) t.fixed[static_cast<std::size_t>(v)] = 1;
    return;
  }
  t.spring_attachments = true;
  for (int v : ap_nodes) {
    NodeSpring spring;
    spring.node = v;
    spring.stiffness_n_m = attachment_config.spring_stiffness_n_m /
                           disc_nodes[static_cast<std::size_t>(ap_group[static_cast<std::size_t>(v)])];
    spring.anchor_m = rest.segment<3>(3 * v);
    t.springs.push_back(spring);
    spring_arm.push_back(-1);
  }
}

void TissueSimulation::Impl::build_pattern() {
  potential->build_pattern(mesh.tets);
  if (!mesh_ordering) mesh_ordering = whole_mesh_ordering(mesh, ordering, factorization);
  const std::vector<int>& free_index = potential->free_index();
  std::vector<int> free_ordering;
  free_ordering.reserve(static_cast<std::size_t>(potential->matrix().size()));
  for (int dof : *mesh_ordering) {
    if (free_index[static_cast<std::size_t>(dof)] >= 0)
      free_ordering.push_back(free_index[static_cast<std::size_t>(dof)]);
  }
  newton->analyze(potential->matrix(), &free_ordering);
  pattern_dirty = false;
  ++pattern_version;
}

/// Puts the fixed nodes at their targets for tool tips `tips_m` and the grasp springs' anchors at
/// theirs.
void TissueSimulation::Impl::set_dirichlet_targets(const std::array<Eigen::Vector3d, 2>& tips_m) {
  for (int arm = 0; arm < 2; ++arm) {
    const auto& nodes = grasped[static_cast<std::size_t>(arm)];
    if (grasp_config.model != GraspModel::rigid) continue;
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      x.segment<3>(3 * nodes[k]) =
          tips_m[static_cast<std::size_t>(arm)] + grasp_offset[static_cast<std::size_t>(arm)][k];
    }
  }
  auto& springs = terms().springs;
  for (std::size_t k = 0; k < springs.size(); ++k) {
    if (spring_arm[k] >= 0)
      springs[k].anchor_m = tips_m[static_cast<std::size_t>(spring_arm[k])] + springs[k].offset_m;
  }
  for (int v : ap_nodes) {
    if (dirichlet(v)) x.segment<3>(3 * v) = rest.segment<3>(3 * v);
  }
}

/// Whether anything holds the tissue against gravity in a quasi-static solve: the support, a fixed
/// node or a spring.
bool TissueSimulation::Impl::held() const {
  const NodalTerms& t = terms();
  return t.support || !t.springs.empty() || std::find(t.fixed.begin(), t.fixed.end(), 1) != t.fixed.end();
}

/// At equilibrium the free-node gradient vanishes; at a Dirichlet node the constraint must supply
/// r = ∂E/∂x_i to balance it (r is the force on the tissue; docs/architecture.md, "Simulation": the negated
/// residual); a spring-held node's reaction is its spring's force on it, −k (x − x̄). Σ_i r_i = total weight
/// when nothing else holds the tissue.
void TissueSimulation::Impl::compute_reactions() {
  const Eigen::VectorXd& gradient = potential->gradient();
  result.tool_force_vec_n = {Vec3::Zero(), Vec3::Zero()};
  result.max_node_force_n = 0.0;
  result.max_ap_force_n = 0.0;
  result.ap_reaction_vec_n.assign(discs.size() + (has_fixed_nodes ? 1 : 0), Vec3::Zero());
  for (int i = 0; i < n; ++i)
    reactions[static_cast<std::size_t>(i)] = dirichlet(i) ? Vec3(gradient.segment<3>(3 * i)) : Vec3::Zero();
  for (const NodeSpring& spring : terms().springs) {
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

namespace {
/// Refuses meshes beyond tissue.max_nodes, which would run for minutes per tick (an input that looks like a
/// hang).
TetMesh within_size(TetMesh mesh, const TissueConfig& tissue) {
  if (mesh.node_count() > tissue.max_nodes) {
    throw InputError(fmt::format("{}: {} nodes, more than tissue.max_nodes = {}", mesh.source,
                                 mesh.node_count(), tissue.max_nodes));
  }
  return mesh;
}
}  // namespace

TissueSimulation::TissueSimulation(const TissueConfig& tissue, const SolverConfig& solver,
                                   const GraspConfig& grasp, const AttachmentConfig& attachment, TetMesh mesh,
                                   std::vector<AttachmentDisc> attachments)
    : impl_(std::make_unique<Impl>(tissue, solver, grasp, attachment, within_size(std::move(mesh), tissue),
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
  // 2 % slack: on a mesh whose spacing equals the capture radius, the neighbours of the node under
  // the tip sit at exactly the radius at rest and a few hundredths of a mm further once the tissue
  // has settled under gravity; they count as captured.
  const double radius = s.grasp_config.capture_radius_mm * kMm * 1.02;
  const bool rigid = s.grasp_config.model == GraspModel::rigid;
  for (int i = 0; i < s.n; ++i) {
    if (s.kind[static_cast<std::size_t>(i)] != kFree) continue;
    const Eigen::Vector3d offset = s.x.segment<3>(3 * i) - tip;
    if (offset.norm() <= radius) {
      s.grasped[a].push_back(i);
      s.grasp_offset[a].push_back(offset);
      s.kind[static_cast<std::size_t>(i)] = arm == Arm::psm1 ? kGraspPsm1 : kGraspPsm2;
      if (rigid) s.terms().fixed[static_cast<std::size_t>(i)] = 1;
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
      s.terms().springs.push_back(spring);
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
    const auto k = static_cast<std::size_t>(v);
    if (s.kind[k] == kAttached && s.dirichlet(v)) continue;
    if (s.kind[k] != kFree && s.kind[k] != kAttached)
      throw InputError(fmt::format("fix_nodes: node {} is held by a grasp", v));
    if (s.kind[k] == kFree) {
      s.kind[k] = kAttached;
      s.terms().attached[k] = 1;
      s.ap_nodes.push_back(v);
      s.ap_group[k] = static_cast<int>(s.discs.size());
      s.has_fixed_nodes = true;
    } else {
      s.remove_springs([v](const NodeSpring& spring, int) { return spring.node == v; });
    }
    s.terms().fixed[k] = 1;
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
    s.terms().fixed[static_cast<std::size_t>(v)] = 0;
  }
  s.remove_springs([a](const NodeSpring&, int holder) { return holder == static_cast<int>(a); });
  s.grasped[a].clear();
  s.grasp_offset[a].clear();
  s.pattern_dirty = true;
  s.need_solve = true;
}

TickResult TissueSimulation::step(const std::array<Vec3, 2>& tip_mm) {
  return impl_->step(tip_mm);
}

void TissueSimulation::prepare() {
  Impl& s = *impl_;
  const bool settle =
      s.tick == 0 && s.need_solve && !s.solver.dynamic && s.grasped[0].empty() && s.grasped[1].empty();
  if (settle) {
    s.step({Vec3::Zero(), Vec3::Zero()});  // nothing grasped: the tool tips do not enter the solve
    --s.tick;
  }
  if (s.pattern_dirty) s.build_pattern();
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
  for (std::uint8_t f : impl_->terms().fixed) count += f == 0 ? 3 : 0;
  return count;
}

std::vector<Vec3> TissueSimulation::support_forces_n() const {
  const auto& s = *impl_;
  std::vector<Vec3> out(static_cast<std::size_t>(s.n), Vec3::Zero());
  const SupportBarrier& barrier = s.terms().barrier;
  if (!s.terms().support) return out;
  for (int i = 0; i < s.n; ++i) {
    if (!s.in_contact(i)) continue;
    const double d = barrier.distance(s.x(3 * i + 2));
    if (barrier.active(d)) out[static_cast<std::size_t>(i)].z() = -barrier.stiffness * barrier.d1(d);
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

}  // namespace fras::sim
