// What the materials share (material.hpp): Lamé parameters from E and ν, the tetrahedron's rest geometry,
// the generic element routines a law inherits, the PSD projection and the factory of the
// configured law; each law is in its own file (st_venant_kirchhoff.cpp, stable_neo_hookean.cpp,
// corotated_linear.cpp).

#include "sim/material/material.hpp"

#include "core/errors.hpp"
#include "sim/material/lane_helpers.hpp"
#include "sim/material/tensor_helpers.hpp"

#include <fmt/format.h>
#include <Eigen/Dense>

#include <cmath>
#include <cstring>

namespace fras::sim {

Lame lame_from_young(double young_pa, double poisson_ratio) {
  if (!(young_pa > 0.0))
    throw InputError(fmt::format("tissue.young_modulus_kpa: expected > 0, got {}", young_pa / 1e3));
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5)) {
    throw InputError(fmt::format("tissue.poisson_ratio: expected in (-1, 0.5), got {}", poisson_ratio));
  }
  return {young_pa / (2.0 * (1.0 + poisson_ratio)),
          young_pa * poisson_ratio / ((1.0 + poisson_ratio) * (1.0 - 2.0 * poisson_ratio))};
}

TetGeometry tet_geometry(const TetPositions& rest) {
  Mat3 dm;
  dm << rest.col(1) - rest.col(0), rest.col(2) - rest.col(0), rest.col(3) - rest.col(0);
  const Mat3 inv = dm.inverse();
  TetGeometry g;
  // F = Ds Dm⁻¹ = Σ_{a≥1} (x_a − x_0) (row a−1 of Dm⁻¹): g_a = that row, g_0 = −Σ g_a.
  for (int a = 1; a < 4; ++a) g.grad.col(a) = inv.row(a - 1).transpose();
  g.grad.col(0) = -(g.grad.col(1) + g.grad.col(2) + g.grad.col(3));
  g.volume_m3 = dm.determinant() / 6.0;
  return g;
}

void Material::element(const TetGeometry& geometry, const TetPositions& x, double* energy, Vec12* gradient,
                       Mat12* hessian, bool project) const {
  Material::element_at(geometry, deformation_gradient(geometry, x), energy, gradient, hessian, project);
}

void Material::element_at(const TetGeometry& geometry, const Mat3& F, double* energy, Vec12* gradient,
                          Mat12* hessian, bool project) const {
  const double v = geometry.volume_m3;
  if (energy) *energy = v * energy_density(F);
  if (gradient) {
    const Mat3 P = stress(F);
    for (int a = 0; a < 4; ++a) gradient->segment<3>(3 * a) = v * P * geometry.grad.col(a);
  }
  if (hessian) {
    const Eigen::Matrix<double, 9, 12> B = strain_operator(geometry);
    *hessian = v * B.transpose() * stress_derivative(F, project) * B;
  }
}

void Material::element_lanes(TetLanes& lanes, bool want_gradient) const {
  Lanes g[12], f[9];
  load_grad(g, *lanes.geometry);
  lanes_deformation(lanes, g, f);
  for (int t = 0; t < kLanes; ++t) {
    if (!(lanes.J[t] > 0.0)) continue;
    Vec12 gradient;
    element_at(lanes.geometry->tet(t), lane_f(lanes.f, t), &lanes.energy[t],
               want_gradient ? &gradient : nullptr, nullptr, false);
    if (want_gradient) {
      for (int k = 0; k < 12; ++k) lanes.gradient[k][t] = gradient(k);
    }
  }
}

void Material::hessian_lanes(HessianLanes& lanes) const {
  for (int t = 0; t < kLanes; ++t) {
    Mat12 hessian;
    element_at(lanes.geometry.tet(t), lane_f(lanes.f, t), nullptr, nullptr, &hessian, false);
    for (int k = 0; k < kPairEntries; ++k) lanes.k[k][t] = pair_entry(hessian, k);
  }
}

Mat9 project_psd(const Mat9& matrix) {
  Eigen::SelfAdjointEigenSolver<Mat9> eig(matrix);
  const Eigen::Matrix<double, 9, 1> clamped = eig.eigenvalues().cwiseMax(0.0);
  return eig.eigenvectors() * clamped.asDiagonal() * eig.eigenvectors().transpose();
}

std::unique_ptr<Material> make_material(MaterialModel model, Lame lame) {
  switch (model) {
    case MaterialModel::stvk: return std::make_unique<StVenantKirchhoff>(lame);
    case MaterialModel::neo_hookean: return std::make_unique<StableNeoHookean>(lame);
    case MaterialModel::corotated: return std::make_unique<CorotatedLinear>(lame);
  }
  throw InputError("tissue.material: unknown material model");
}

}  // namespace fras::sim
