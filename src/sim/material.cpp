#include "sim/material.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>
#include <Eigen/Dense>

#include <cmath>

namespace fras::sim {
namespace {

Mat3 cross_matrix(const Eigen::Vector3d& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Vector3d axial(const Mat3& skew) {
  return {skew(2, 1), skew(0, 2), skew(1, 0)};
}

/// Polar decomposition F = R S with det R = +1 (through the SVD, reflection moved into S).
void polar(const Mat3& F, Mat3& R, Mat3& S) {
  Eigen::JacobiSVD<Mat3> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 U = svd.matrixU();
  const Mat3 V = svd.matrixV();
  Eigen::Vector3d sigma = svd.singularValues();
  if ((U * V.transpose()).determinant() < 0.0) {
    U.col(2) *= -1.0;
    sigma(2) *= -1.0;
  }
  R = U * V.transpose();
  S = V * sigma.asDiagonal() * V.transpose();
}

Eigen::Matrix<double, 9, 1> vec(const Mat3& m) {
  return Eigen::Map<const Eigen::Matrix<double, 9, 1>>(m.data());
}

/// cof F = ∂J/∂F, J = det F.
Mat3 cofactor(const Mat3& F) {
  Mat3 cof;
  cof.col(0) = F.col(1).cross(F.col(2));
  cof.col(1) = F.col(2).cross(F.col(0));
  cof.col(2) = F.col(0).cross(F.col(1));
  return cof;
}

/// ∂²J/∂F² on vec(F): block (j, l) maps δ(column l of F) to δ(column j of cof F).
Mat9 determinant_hessian(const Mat3& F) {
  Mat9 HJ = Mat9::Zero();
  const Eigen::Vector3d c0 = F.col(0), c1 = F.col(1), c2 = F.col(2);
  HJ.block<3, 3>(0, 3) = -cross_matrix(c2);
  HJ.block<3, 3>(0, 6) = cross_matrix(c1);
  HJ.block<3, 3>(3, 6) = -cross_matrix(c0);
  HJ.block<3, 3>(3, 0) = cross_matrix(c2);
  HJ.block<3, 3>(6, 0) = -cross_matrix(c1);
  HJ.block<3, 3>(6, 3) = cross_matrix(c0);
  return HJ;
}

// Collapse barrier of the StVK variant (header): c(J) = −(J − Ĵ)² ln(J/Ĵ) for 0 < J < Ĵ, 0 beyond;
// C² at Ĵ (value, slope and curvature vanish there), +∞ as J → 0.
double collapse(double J) {
  if (J >= StVenantKirchhoff::kCollapseJ) return 0.0;
  const double r = J - StVenantKirchhoff::kCollapseJ;
  return -r * r * std::log(J / StVenantKirchhoff::kCollapseJ);
}
double collapse_d1(double J) {
  if (J >= StVenantKirchhoff::kCollapseJ) return 0.0;
  const double r = J - StVenantKirchhoff::kCollapseJ;
  return -2.0 * r * std::log(J / StVenantKirchhoff::kCollapseJ) - r * r / J;
}
double collapse_d2(double J) {
  if (J >= StVenantKirchhoff::kCollapseJ) return 0.0;
  const double q = (J - StVenantKirchhoff::kCollapseJ) / J;
  return -2.0 * std::log(J / StVenantKirchhoff::kCollapseJ) - 4.0 * q + q * q;
}

}  // namespace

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
  const Mat3 F = deformation_gradient(geometry, x);
  const double v = geometry.volume_m3;
  if (energy) *energy = v * energy_density(F);
  if (gradient) {
    const Mat3 P = stress(F);
    for (int a = 0; a < 4; ++a) gradient->segment<3>(3 * a) = v * P * geometry.grad.col(a);
  }
  if (hessian) {
    // B maps the 12 nodal coordinates to vec(F): ∂F_ij/∂x_ak = δ_ik g_a,j.
    Eigen::Matrix<double, 9, 12> B = Eigen::Matrix<double, 9, 12>::Zero();
    for (int a = 0; a < 4; ++a) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) B(i + 3 * j, 3 * a + i) = geometry.grad(j, a);
      }
    }
    *hessian = v * B.transpose() * stress_derivative(F, project) * B;
  }
}

Mat9 project_psd(const Mat9& matrix) {
  Eigen::SelfAdjointEigenSolver<Mat9> eig(matrix);
  const Eigen::Matrix<double, 9, 1> clamped = eig.eigenvalues().cwiseMax(0.0);
  return eig.eigenvectors() * clamped.asDiagonal() * eig.eigenvectors().transpose();
}

// ---- St Venant–Kirchhoff -------------------------------------------------------------------

double StVenantKirchhoff::energy_density(const Mat3& F) const {
  const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
  const double tr = E.trace();
  return lame_.mu_pa * E.squaredNorm() + 0.5 * lame_.lambda_pa * tr * tr +
         collapse_stiffness() * collapse(F.determinant());
}

Mat3 StVenantKirchhoff::stress(const Mat3& F) const {
  const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
  const Mat3 S = 2.0 * lame_.mu_pa * E + lame_.lambda_pa * E.trace() * Mat3::Identity();
  return F * S + collapse_stiffness() * collapse_d1(F.determinant()) * cofactor(F);
}

Mat9 StVenantKirchhoff::stress_derivative(const Mat3& F, bool project) const {
  // δP = δF S + F (2μ δE + λ tr(δE) I), δE = sym(Fᵀ δF); built column by column.
  const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
  const Mat3 S = 2.0 * lame_.mu_pa * E + lame_.lambda_pa * E.trace() * Mat3::Identity();
  Mat9 C;
  for (int c = 0; c < 9; ++c) {
    Mat3 dF = Mat3::Zero();
    dF(c % 3, c / 3) = 1.0;
    const Mat3 dE = 0.5 * (F.transpose() * dF + dF.transpose() * F);
    const Mat3 dP = dF * S + F * (2.0 * lame_.mu_pa * dE + lame_.lambda_pa * dE.trace() * Mat3::Identity());
    C.col(c) = vec(dP);
  }
  C += collapse_hessian(F, false);
  return project ? project_psd(C) : C;
}

Mat9 StVenantKirchhoff::collapse_hessian(const Mat3& F, bool project) const {
  const double J = F.determinant();
  if (J >= kCollapseJ) return Mat9::Zero();
  const Eigen::Matrix<double, 9, 1> g = vec(cofactor(F));
  const Mat9 H =
      collapse_stiffness() * (collapse_d2(J) * g * g.transpose() + collapse_d1(J) * determinant_hessian(F));
  return project ? project_psd(H) : H;
}

void StVenantKirchhoff::element(const TetGeometry& geometry, const TetPositions& x, double* energy,
                                Vec12* gradient, Mat12* hessian, bool project) const {
  const double mu = lame_.mu_pa, lambda = lame_.lambda_pa, v = geometry.volume_m3;
  const Mat3 F = deformation_gradient(geometry, x);
  const Mat3 C = F.transpose() * F;
  const Mat3 E = 0.5 * (C - Mat3::Identity());
  const double trE = E.trace();
  const Mat3 S = 2.0 * mu * E + lambda * trE * Mat3::Identity();
  const double J = F.determinant();
  const bool collapsing = J < kCollapseJ;
  if (energy)
    *energy = v * (mu * E.squaredNorm() + 0.5 * lambda * trE * trE + collapse_stiffness() * collapse(J));
  if (!gradient && !hessian) return;
  Mat3 P = F * S;
  if (collapsing) P += collapse_stiffness() * collapse_d1(J) * cofactor(F);
  const Eigen::Matrix<double, 3, 4> h = F * geometry.grad;  // h_a = F g_a
  if (gradient) {
    const Eigen::Matrix<double, 3, 4> f = P * geometry.grad;
    for (int a = 0; a < 4; ++a) gradient->segment<3>(3 * a) = v * f.col(a);
  }
  if (!hessian) return;
  if (project) {
    Eigen::SelfAdjointEigenSolver<Mat3> eig;
    eig.computeDirect(S);
    if (eig.eigenvalues().minCoeff() < 0.0 || collapsing) {
      // Compressed (S not PSD): the exact Hessian may be indefinite. Clamp the eigenvalues of
      // the exact 9×9 ∂P/∂F (the nearest PSD tangent in the Frobenius norm); the cheaper S₊
      // substitution in the geometric term alone is a much poorer model there and left Newton
      // converging linearly (30 iterations) on large lifts next to an AP.
      Eigen::Matrix<double, 9, 12> B = Eigen::Matrix<double, 9, 12>::Zero();
      for (int a = 0; a < 4; ++a) {
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) B(i + 3 * j, 3 * a + i) = geometry.grad(j, a);
        }
      }
      *hessian = v * B.transpose() * stress_derivative(F, true) * B;
      return;
    }
  }
  // K_ab = V [ (g_aᵀ S g_b) I + λ h_a h_bᵀ + μ ((g_a·g_b) F Fᵀ + h_b h_aᵀ) ]  (derivation in the
  // header: second variation of Ψ along δx_a = e_i, δx_b = e_k). Written entry by entry into
  // both triangles: the Eigen block expressions took ~6× longer (bench/sim, issue 3).
  const Mat3 FFt = F * F.transpose();
  const Eigen::Matrix<double, 4, 4> gSg = geometry.grad.transpose() * S * geometry.grad;
  const Eigen::Matrix<double, 4, 4> gg = geometry.grad.transpose() * geometry.grad;
  Mat12& K = *hessian;
  for (int a = 0; a < 4; ++a) {
    for (int b = a; b < 4; ++b) {
      const double geometric = v * gSg(a, b), stretch = v * mu * gg(a, b);
      for (int k = 0; k < 3; ++k) {
        const double lambda_hbk = v * lambda * h(k, b), mu_hak = v * mu * h(k, a);
        for (int i = 0; i < 3; ++i) {
          double entry = lambda_hbk * h(i, a) + mu_hak * h(i, b) + stretch * FFt(i, k);
          if (i == k) entry += geometric;
          K(3 * a + i, 3 * b + k) = entry;
          K(3 * b + k, 3 * a + i) = entry;
        }
      }
    }
  }
  if (collapsing) {
    // Rare (only nearly collapsed elements): the barrier's 9×9 Hessian through B (Material::element).
    Eigen::Matrix<double, 9, 12> B = Eigen::Matrix<double, 9, 12>::Zero();
    for (int a = 0; a < 4; ++a) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) B(i + 3 * j, 3 * a + i) = geometry.grad(j, a);
      }
    }
    *hessian += v * B.transpose() * collapse_hessian(F, project) * B;
  }
}

// ---- Stable Neo-Hookean --------------------------------------------------------------------

double StableNeoHookean::energy_density(const Mat3& F) const {
  const double lambda = lame_.lambda_pa + lame_.mu_pa, alpha = 1.0 + lame_.mu_pa / lambda;
  const double J = F.determinant();
  // The constant λ'/2 (1 − α)² makes Ψ(I) = 0; it does not change P.
  return 0.5 * lame_.mu_pa * (F.squaredNorm() - 3.0) +
         0.5 * lambda * ((J - alpha) * (J - alpha) - (1.0 - alpha) * (1.0 - alpha));
}

Mat3 StableNeoHookean::stress(const Mat3& F) const {
  const double lambda = lame_.lambda_pa + lame_.mu_pa, alpha = 1.0 + lame_.mu_pa / lambda;
  return lame_.mu_pa * F + lambda * (F.determinant() - alpha) * cofactor(F);
}

Mat9 StableNeoHookean::stress_derivative(const Mat3& F, bool project) const {
  const double lambda = lame_.lambda_pa + lame_.mu_pa, alpha = 1.0 + lame_.mu_pa / lambda;
  const Mat3 cof = cofactor(F);
  const Eigen::Matrix<double, 9, 1> g = vec(cof);
  const Mat9 HJ = determinant_hessian(F);
  const Mat9 C =
      lame_.mu_pa * Mat9::Identity() + lambda * g * g.transpose() + lambda * (F.determinant() - alpha) * HJ;
  return project ? project_psd(C) : C;
}

// ---- Corotated linear ----------------------------------------------------------------------

double CorotatedLinear::energy_density(const Mat3& F) const {
  Mat3 R, S;
  polar(F, R, S);
  const double tr = S.trace() - 3.0;
  return lame_.mu_pa * (F - R).squaredNorm() + 0.5 * lame_.lambda_pa * tr * tr;
}

Mat3 CorotatedLinear::stress(const Mat3& F) const {
  Mat3 R, S;
  polar(F, R, S);
  return 2.0 * lame_.mu_pa * (F - R) + lame_.lambda_pa * (S.trace() - 3.0) * R;
}

Mat9 CorotatedLinear::stress_derivative(const Mat3& F, bool project) const {
  Mat3 R, S;
  polar(F, R, S);
  const double trS = S.trace();
  const Mat3 A = trS * Mat3::Identity() - S;  // W S + S W = [A w]× for W = [w]×
  const Eigen::PartialPivLU<Mat3> solver(A);
  Mat9 C;
  for (int c = 0; c < 9; ++c) {
    Mat3 dF = Mat3::Zero();
    dF(c % 3, c / 3) = 1.0;
    const Mat3 RtdF = R.transpose() * dF;
    const Eigen::Vector3d w = solver.solve(axial(RtdF - RtdF.transpose()));
    const Mat3 dR = R * cross_matrix(w);
    // δP = 2μ(δF − δR) + λ (R:δF) R + λ (tr S − 3) δR   (tr(δRᵀF) = tr(WᵀS) = 0).
    const Mat3 dP = 2.0 * lame_.mu_pa * (dF - dR) + lame_.lambda_pa * RtdF.trace() * R +
                    lame_.lambda_pa * (trS - 3.0) * dR;
    C.col(c) = vec(dP);
  }
  // The exact derivative is symmetric up to round-off; symmetrise before the projection.
  C = 0.5 * (C + C.transpose()).eval();
  return project ? project_psd(C) : C;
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
