#include "sim/assembly/incremental_potential.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fras::sim {

IncrementalPotential::IncrementalPotential(ElementAssembly elements, NodalTerms terms, double force_scale_n)
    : elements_(std::move(elements)), terms_(std::move(terms)), force_scale_(force_scale_n) {
  gradient_ = Eigen::VectorXd::Zero(terms_.mass.size() * 3);
}

void IncrementalPotential::build_pattern(const std::vector<std::array<int, 4>>& tets) {
  const auto n = static_cast<int>(terms_.mass.size());
  free_index_.assign(static_cast<std::size_t>(3 * n), -1);
  free_dofs_.clear();
  for (int i = 0; i < n; ++i) {
    if (terms_.dirichlet(i)) continue;
    for (int k = 0; k < 3; ++k) {
      free_index_[static_cast<std::size_t>(3 * i + k)] = static_cast<int>(free_dofs_.size());
      free_dofs_.push_back(3 * i + k);
    }
  }
  matrix_.build(tets, free_index_, static_cast<int>(free_dofs_.size()));
  elements_.set_pattern(matrix_, free_index_);
  nodal_.assign(free_dofs_.size(), 0.0);
}

void IncrementalPotential::dirichlet_load(const Eigen::VectorXd& at, const Eigen::VectorXd& d,
                                          std::vector<double>& load) const {
  load.assign(free_dofs_.size(), 0.0);
  elements_.add_dirichlet_coupling(at, d, free_index_, load);
  for (double& v : load) v = -v;
}

double IncrementalPotential::free_residual() const {
  double sum = 0.0;
  for (int dof : free_dofs_) sum += gradient_(dof) * gradient_(dof);
  return std::sqrt(sum) / std::max(force_scale_, 1e-300);
}

bool IncrementalPotential::evaluate(const Eigen::VectorXd& at, bool want_gradient, bool want_hessian,
                                    bool project, bool lag_elements, double& energy) {
  if (!elements_.evaluate(at, want_gradient, want_hessian, project, lag_elements, energy, gradient_))
    return false;
  return add_nodal_terms(at, want_gradient, want_hessian, energy);
}

/// Gravity m g z (every node), then on the free nodes the regularisation (Hessian only), the
/// support barrier (false where a node reached its singularity), inertia; then the springs.
bool IncrementalPotential::add_nodal_terms(const Eigen::VectorXd& at, bool want_gradient, bool want_hessian,
                                           double& energy) {
  const NodalTerms& t = terms_;
  const auto n = static_cast<int>(t.mass.size());
  const auto diagonal = [&](int dof) -> double& {
    return nodal_[static_cast<std::size_t>(free_index_[static_cast<std::size_t>(dof)])];
  };
  if (want_hessian) std::fill(nodal_.begin(), nodal_.end(), 0.0);
  for (int i = 0; i < n; ++i) {
    const double z = at(3 * i + 2);
    energy += t.mass(i) * t.gravity * t.gravity_scale * z;
    if (want_gradient) gradient_(3 * i + 2) += t.mass(i) * t.gravity * t.gravity_scale;
    if (t.dirichlet(i)) continue;
    if (want_hessian) {
      for (int k = 0; k < 3; ++k) diagonal(3 * i + k) += t.mass(i) * t.regularisation;
    }
    if (t.barrier_acts(i)) {
      const double d = t.barrier.distance(z);
      if (d <= 0.0) return false;
      if (t.barrier.active(d)) {
        energy += t.barrier.stiffness * t.barrier.energy(d);
        if (want_gradient) gradient_(3 * i + 2) += t.barrier.stiffness * t.barrier.d1(d);
        if (want_hessian) diagonal(3 * i + 2) += t.barrier.stiffness * t.barrier.d2(d);
      }
    }
    if (t.inertia) {
      const double w = 0.5 * t.mass(i) * t.inertia_weight;
      const Eigen::Vector3d dx = at.segment<3>(3 * i) - t.inertia_target.segment<3>(3 * i);
      energy += w * dx.squaredNorm();
      if (want_gradient) gradient_.segment<3>(3 * i) += 2.0 * w * dx;
      if (want_hessian) {
        for (int k = 0; k < 3; ++k) diagonal(3 * i + k) += 2.0 * w;
      }
    }
  }
  for (const NodeSpring& spring : t.springs) {
    const Eigen::Vector3d dx = at.segment<3>(3 * spring.node) - spring.anchor_m;
    energy += 0.5 * spring.stiffness_n_m * dx.squaredNorm();
    if (want_gradient) gradient_.segment<3>(3 * spring.node) += spring.stiffness_n_m * dx;
    if (want_hessian) {
      for (int k = 0; k < 3; ++k) diagonal(3 * spring.node + k) += spring.stiffness_n_m;
    }
  }
  return std::isfinite(energy);
}

double IncrementalPotential::step_cap(const Eigen::VectorXd& x, const std::vector<double>& step) const {
  // Never reach the barrier's singularity d = 0: move at most 90 % of the way there.
  double cap = std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < free_dofs_.size(); ++p) {
    const int dof = free_dofs_[p];
    const double s = step[p];
    if (dof % 3 == 2 && s < 0.0 && terms_.barrier_acts(dof / 3))
      cap = std::min(cap, 0.9 * terms_.barrier.distance(x(dof)) / -s);
  }
  return cap;
}

/// With no Dirichlet node, quasi-statically on the frictionless support, sliding and turning in the
/// plane cost nothing: x and y translation and rotation about the vertical axis are exact
/// symmetries of the energy (elastic, gravity, barrier), so the net in-plane force and torque
/// vanish and an exact Newton step of the regularised Hessian (the mass metric) has no
/// mass-weighted component along them. An inexact one (PCG to η, a lagged factor) has, and the line
/// search cannot see it, the energy being flat that way: a tissue settling under gravity without
/// APs slid 8–16 mm and turned. Removed from every step, that component cannot accumulate; the
/// step's descent, g · step, is unchanged (g has none of it).
void IncrementalPotential::project_step(const Eigen::VectorXd& x, std::vector<double>& step) const {
  const NodalTerms& t = terms_;
  const auto n = static_cast<int>(t.mass.size());
  const Eigen::VectorXd& mass = t.mass;
  if (t.inertia || !t.support || !t.springs.empty() || free_dofs_.size() != static_cast<std::size_t>(3 * n))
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
    return step[static_cast<std::size_t>(free_index_[static_cast<std::size_t>(dof)])];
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

}  // namespace fras::sim
