#include "sim/assembly/element_assembly.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace fras::sim {

/// One assembly's flags and, per thread, its pending exact Hessians (Material::hessian_lanes, kLanes
/// at a time).
struct ElementAssembly::Pass {
  const Eigen::VectorXd* at = nullptr;
  Eigen::VectorXd* gradient = nullptr;  // thread 0's (the caller's)
  bool want_gradient = false, want_hessian = false, project = false, lag_elements = false;
  bool lazy = false;           // the exact Hessian, assembled lazily
  bool reuse_allowed = false;  // ... with the cached element Hessians valid
  bool known = false;          // `at` is the cached deformation's
};

namespace {

/// A thread's exact element Hessians waiting to be computed kLanes at a time.
struct Pending {
  HessianLanes lanes;
  std::array<std::ptrdiff_t, kLanes> tets{};
  int count = 0;
};

}  // namespace

ElementAssembly::ElementAssembly(const TetMesh& mesh, const Eigen::VectorXd& rest_m,
                                 std::unique_ptr<Material> material, double density_kg_m3, int threads,
                                 Eigen::VectorXd& mass)
    : mesh_(&mesh), material_(std::move(material)), threads_(threads) {
  mass = Eigen::VectorXd::Zero(mesh.node_count());
  const std::size_t ntets = mesh.tets.size();
  lane_geometry_.resize((ntets + kLanes - 1) / kLanes);
  for (std::size_t e = 0; e < ntets; ++e) {
    const auto& tet = mesh.tets[e];
    TetPositions p;
    for (int a = 0; a < 4; ++a) p.col(a) = rest_m.segment<3>(3 * tet[static_cast<std::size_t>(a)]);
    const TetGeometry g = tet_geometry(p);
    for (int v : tet) mass(v) += 0.25 * density_kg_m3 * g.volume_m3;
    lane_geometry_[e / kLanes].set(static_cast<int>(e % kLanes), g);
  }
  // The last group's spare lanes repeat its last tet (validate_mesh: at least one tet).
  const int used = static_cast<int>((ntets - 1) % kLanes) + 1;
  for (int l = used; l < kLanes; ++l) lane_geometry_.back().set(l, lane_geometry_.back().tet(used - 1));
  if (threads_ > 1) arena_ = std::make_unique<tbb::task_arena>(threads_);
  thread_values_.resize(static_cast<std::size_t>(threads_));
  hessian_sum_.resize(static_cast<std::size_t>(threads_));
  element_f_.assign(ntets, Mat3::Zero());
  deformation_.resize(lane_geometry_.size());
  thread_gradient_.assign(static_cast<std::size_t>(threads_), Eigen::VectorXd::Zero(3 * mesh.node_count()));
  thread_energy_.assign(static_cast<std::size_t>(threads_), 0.0);
  thread_valid_.assign(static_cast<std::size_t>(threads_), 1);
}

ElementAssembly::~ElementAssembly() = default;
ElementAssembly::ElementAssembly(ElementAssembly&&) noexcept = default;
ElementAssembly& ElementAssembly::operator=(ElementAssembly&&) noexcept = default;

void ElementAssembly::set_pattern(const NodeBlockMatrix& matrix, const std::vector<int>& free_index) {
  const auto& tets = mesh_->tets;
  pair_slot_.assign(kNodePairs * tets.size(), -1);
  pair_transposed_.assign(kNodePairs * tets.size(), 0);
  const auto local_free = [&](const std::array<int, 4>& tet, int local) {
    return free_index[static_cast<std::size_t>(3 * tet[static_cast<std::size_t>(local / 3)] + local % 3)];
  };
  for (std::size_t e = 0; e < tets.size(); ++e) {
    for (int pair = 0; pair < kNodePairs; ++pair) {
      const int p = local_free(tets[e], 3 * kNodePair[static_cast<std::size_t>(pair)][0]);
      const int q = local_free(tets[e], 3 * kNodePair[static_cast<std::size_t>(pair)][1]);
      if (p < 0 || q < 0) continue;
      pair_slot_[kNodePairs * e + static_cast<std::size_t>(pair)] =
          matrix.slot(std::min(p, q), std::max(p, q));
      pair_transposed_[kNodePairs * e + static_cast<std::size_t>(pair)] = p > q ? 1 : 0;
    }
  }
  values_.assign(matrix.value_count(), 0.0);
  elastic_ = &values_;
  for (auto& v : thread_values_) v.assign(values_.size(), 0.0);
  for (auto& v : hessian_sum_) v.assign(values_.size(), 0.0);
  element_entries_.assign(kPairEntries * tets.size(), 0.0);
  hessian_cache_valid_ = false;
}

bool ElementAssembly::evaluate(const Eigen::VectorXd& at, bool want_gradient, bool want_hessian, bool project,
                               bool lag_elements, double& energy, Eigen::VectorXd& gradient) {
  Pass pass;
  pass.at = &at;
  pass.gradient = &gradient;
  pass.want_gradient = want_gradient;
  pass.want_hessian = want_hessian;
  pass.project = project;
  pass.lag_elements = lag_elements;
  // The exact Hessian is assembled lazily (kHessianReuse); the projected one in full.
  pass.lazy = want_hessian && !project;
  if (pass.lazy && (!hessian_cache_valid_ || hessian_cache_uses_ >= kHessianRebuild)) {
    for (auto& v : hessian_sum_) std::fill(v.begin(), v.end(), 0.0);
    std::fill(element_entries_.begin(), element_entries_.end(), 0.0);
    hessian_cache_valid_ = false;
    hessian_cache_uses_ = 0;
  }
  pass.reuse_allowed = pass.lazy && hessian_cache_valid_;
  // F, det F and the energy of `at` known from the last evaluation?
  pass.known = !want_gradient && deformation_valid_ && deformation_at_.size() == at.size() &&
               std::memcmp(deformation_at_.data(), at.data(),
                           static_cast<std::size_t>(at.size()) * sizeof(double)) == 0;
  if (!pass.known) deformation_valid_ = false;
  if (threads_ == 1) {
    evaluate_range(0, pass);
  } else {
    arena_->execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, threads_, 1),
          [&](const tbb::blocked_range<int>& r) {
            for (int t = r.begin(); t < r.end(); ++t) evaluate_range(t, pass);
          },
          tbb::simple_partitioner());
    });
  }
  for (int t = 0; t < threads_; ++t) {
    if (!thread_valid_[static_cast<std::size_t>(t)]) return false;
  }
  if (!pass.known) {
    deformation_at_ = at;
    deformation_valid_ = true;
  }
  energy = 0.0;
  for (int t = 0; t < threads_; ++t) energy += thread_energy_[static_cast<std::size_t>(t)];
  reduce(pass, gradient);
  return true;
}

void ElementAssembly::add_dirichlet_coupling(const Eigen::VectorXd& at, const Eigen::VectorXd& d,
                                             const std::vector<int>& free_index,
                                             std::vector<double>& out) const {
  const auto& tets = mesh_->tets;
  for (std::size_t e = 0; e < tets.size(); ++e) {
    const auto& tet = tets[e];
    Vec12 local = Vec12::Zero();
    TetPositions p;
    for (std::size_t a = 0; a < 4; ++a) {
      local.segment<3>(3 * static_cast<int>(a)) = d.segment<3>(3 * tet[a]);
      p.col(static_cast<int>(a)) = at.segment<3>(3 * tet[a]);
    }
    if (local.isZero(0.0)) continue;
    Mat12 hessian;
    material_->element(lane_geometry_[e / kLanes].tet(static_cast<int>(e % kLanes)), p, nullptr, nullptr,
                       &hessian, false);
    const Vec12 y = hessian * local;
    for (int k = 0; k < 12; ++k) {
      const int f = free_index[static_cast<std::size_t>(3 * tet[static_cast<std::size_t>(k / 3)] + k % 3)];
      if (f >= 0) out[static_cast<std::size_t>(f)] += y(k);
    }
  }
}

/// The threads' sums into the caller's gradient and the matrix values.
void ElementAssembly::reduce(const Pass& pass, Eigen::VectorXd& gradient) {
  if (pass.want_hessian) elastic_ = pass.lazy && threads_ == 1 ? &hessian_sum_[0] : &values_;
  if (pass.lazy) {
    hessian_cache_valid_ = true;
    ++hessian_cache_uses_;
    if (threads_ > 1) {
      values_ = hessian_sum_[0];
      for (int t = 1; t < threads_; ++t) {
        const auto& h = hessian_sum_[static_cast<std::size_t>(t)];
        for (std::size_t i = 0; i < values_.size(); ++i) values_[i] += h[i];
      }
    }
  }
  for (int t = 1; t < threads_; ++t) {
    if (pass.want_gradient) gradient += thread_gradient_[static_cast<std::size_t>(t)];
    if (pass.want_hessian && !pass.lazy) {
      const auto& h = thread_values_[static_cast<std::size_t>(t)];
      for (std::size_t i = 0; i < values_.size(); ++i) values_[i] += h[i];
    }
  }
}

namespace {

/// Adds an element Hessian (entry_of(m): entry m of its node-pair blocks) to the node blocks `h`;
/// lazily, replaces what the element added before (`added`, its entries of element_entries)
/// instead.
template <class EntryOf>
void scatter(std::vector<double>& h, const int* pair_slot, const std::uint8_t* pair_transposed, double* added,
             bool lazy, const EntryOf& entry_of) {
  static constexpr std::array<int, 9> kTranspose = {0, 3, 6, 1, 4, 7, 2, 5, 8};
  for (int pair = 0; pair < kNodePairs; ++pair, added += 9) {
    const int slot = pair_slot[pair];
    if (slot < 0) continue;
    double* block = h.data() + slot;
    const bool transposed = pair_transposed[pair] != 0;
    for (int r = 0; r < 9; ++r) {
      const double entry = entry_of(9 * pair + (transposed ? kTranspose[static_cast<std::size_t>(r)] : r));
      block[r] += lazy ? entry - added[r] : entry;
      if (lazy) added[r] = entry;
    }
  }
}

}  // namespace

void ElementAssembly::evaluate_range(int t, Pass& pass) {
  const auto ntets = static_cast<std::ptrdiff_t>(mesh_->tets.size());
  const auto groups = static_cast<std::ptrdiff_t>(lane_geometry_.size());
  const std::ptrdiff_t begin = groups * t / threads_, end = groups * (t + 1) / threads_;
  double local_energy = 0.0;
  Eigen::VectorXd& g = t == 0 ? *pass.gradient : thread_gradient_[static_cast<std::size_t>(t)];
  std::vector<double>& h = pass.lazy ? hessian_sum_[static_cast<std::size_t>(t)]
                           : t == 0  ? values_
                                     : thread_values_[static_cast<std::size_t>(t)];
  if (pass.want_gradient) g.setZero();
  if (pass.want_hessian && !pass.lazy) std::fill(h.begin(), h.end(), 0.0);
  Mat12 element_hessian;
  TetLanes lanes;
  Pending pending;
  const auto scatter_tet = [&](std::ptrdiff_t e, const auto& entry_of) {
    const auto index = kNodePairs * static_cast<std::size_t>(e);
    scatter(h, pair_slot_.data() + index, pair_transposed_.data() + index,
            element_entries_.data() + 9 * index, pass.lazy, entry_of);
  };
  const auto flush_pending = [&] {
    // Spare lanes repeat the first pending tet (their Hessians are not used).
    for (int l = pending.count; l < kLanes; ++l) {
      pending.lanes.geometry.set(l, pending.lanes.geometry.tet(0));
      for (int k = 0; k < 9; ++k) pending.lanes.f[k][l] = pending.lanes.f[k][0];
    }
    material_->hessian_lanes(pending.lanes);
    for (int l = 0; l < pending.count; ++l)
      scatter_tet(pending.tets[static_cast<std::size_t>(l)], [&](int k) { return pending.lanes.k[k][l]; });
    pending.count = 0;
  };
  for (std::ptrdiff_t group = begin; group < end; ++group) {
    const std::ptrdiff_t first = group * kLanes;
    const int count = static_cast<int>(std::min<std::ptrdiff_t>(kLanes, ntets - first));
    lanes.geometry = &lane_geometry_[static_cast<std::size_t>(group)];
    LaneDeformation& known_deformation = deformation_[static_cast<std::size_t>(group)];
    // F, det F and the energy: those cached of `at`, or computed here (and cached).
    const LaneDeformation& d = pass.known ? known_deformation : static_cast<const LaneDeformation&>(lanes);
    if (!pass.known) {
      load_lanes(first, count, *pass.at, lanes);
      material_->element_lanes(lanes, pass.want_gradient);
      known_deformation = lanes;
    }
    for (int l = 0; l < count; ++l) {
      const std::ptrdiff_t e = first + l;
      // Inverted or degenerate: det F = det(x_a − x_0) / det(X_a − X_0), the rest volume > 0.
      const double J = d.J[l];
      if (!(J > 0.0)) {
        // The pending tets' F is already cached: their Hessians must be too (kHessianReuse).
        if (pending.count > 0) flush_pending();
        thread_valid_[static_cast<std::size_t>(t)] = 0;
        return;
      }
      local_energy += d.energy[l];
      if (pass.want_gradient) add_gradient(e, l, lanes, g);
      if (!pass.want_hessian) continue;
      Mat3 f;
      for (int k = 0; k < 9; ++k) f.data()[k] = d.f[k][l];
      if (!pass.lazy) {
        material_->element_at(lanes.geometry->tet(l), f, nullptr, nullptr, &element_hessian, pass.project);
        scatter_tet(e, [&](int m) { return pair_entry(element_hessian, m); });
        continue;
      }
      Mat3& cached = element_f_[static_cast<std::size_t>(e)];
      if (pass.reuse_allowed && J > kHessianReuseMinJ &&
          (pass.lag_elements || (f - cached).cwiseAbs().maxCoeff() <= kHessianReuse))
        continue;
      cached = f;
      pending.lanes.geometry.set(pending.count, lanes.geometry->tet(l));
      for (int k = 0; k < 9; ++k) pending.lanes.f[k][pending.count] = d.f[k][l];
      pending.tets[static_cast<std::size_t>(pending.count)] = e;
      if (++pending.count == kLanes) flush_pending();
    }
  }
  if (pending.count > 0) flush_pending();
  thread_energy_[static_cast<std::size_t>(t)] = local_energy;
  thread_valid_[static_cast<std::size_t>(t)] = 1;
}

/// The node positions of the group's tets from `at` into the lanes (the last group's spare lanes
/// repeat its last tet; their results are not used).
void ElementAssembly::load_lanes(std::ptrdiff_t first, int count, const Eigen::VectorXd& at,
                                 TetLanes& lanes) const {
  for (int l = 0; l < kLanes; ++l) {
    const auto& tet = mesh_->tets[static_cast<std::size_t>(first + std::min(l, count - 1))];
    for (int a = 0; a < 4; ++a) {
      const double* node = at.data() + 3 * tet[static_cast<std::size_t>(a)];
      for (int i = 0; i < 3; ++i) lanes.x[3 * a + i][l] = node[i];
    }
  }
}

/// Tet e's gradient (lane l of the group's lanes) into g.
void ElementAssembly::add_gradient(std::ptrdiff_t e, int l, const TetLanes& lanes, Eigen::VectorXd& g) const {
  const auto& tet = mesh_->tets[static_cast<std::size_t>(e)];
  for (int a = 0; a < 4; ++a) {
    double* node = g.data() + 3 * tet[static_cast<std::size_t>(a)];
    for (int i = 0; i < 3; ++i) node[i] += lanes.gradient[3 * a + i][l];
  }
}

}  // namespace fras::sim
