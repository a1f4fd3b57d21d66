#pragma once
/// Tensor helpers shared by the material laws (material.cpp and one file per law): polar
/// decomposition, cofactor and determinant derivatives, vec(), and the collapse barrier of
/// StVenantKirchhoff's doc. Private to src/sim/material.

#include "sim/material/material.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace fras::sim {

inline Mat3 cross_matrix(const Eigen::Vector3d& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

inline Eigen::Vector3d axial(const Mat3& skew) {
  return {skew(2, 1), skew(0, 2), skew(1, 0)};
}

/// Polar decomposition F = R S with det R = +1 (through the SVD, reflection moved into S).
inline void polar(const Mat3& F, Mat3& R, Mat3& S) {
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

inline Eigen::Matrix<double, 9, 1> vec(const Mat3& m) {
  return Eigen::Map<const Eigen::Matrix<double, 9, 1>>(m.data());
}

/// B (9×12) maps the 12 nodal coordinates to vec(F): ∂F_ij/∂x_ak = δ_ik g_a,j.
inline Eigen::Matrix<double, 9, 12> strain_operator(const TetGeometry& geometry) {
  Eigen::Matrix<double, 9, 12> B = Eigen::Matrix<double, 9, 12>::Zero();
  for (int a = 0; a < 4; ++a) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) B(i + 3 * j, 3 * a + i) = geometry.grad(j, a);
    }
  }
  return B;
}

/// cof F = ∂J/∂F, J = det F.
inline Mat3 cofactor(const Mat3& F) {
  Mat3 cof;
  cof.col(0) = F.col(1).cross(F.col(2));
  cof.col(1) = F.col(2).cross(F.col(0));
  cof.col(2) = F.col(0).cross(F.col(1));
  return cof;
}

/// ∂²J/∂F² on vec(F): block (j, l) maps δ(column l of F) to δ(column j of cof F).
inline Mat9 determinant_hessian(const Mat3& F) {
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

// Collapse barrier of StVK and corotated elasticity (header): c(J) = −(J − Ĵ)² ln(J/Ĵ) for 0 < J < Ĵ, 0
// beyond; C² at Ĵ (value, slope and curvature vanish there), +∞ as J → 0.
inline double collapse(double J) {
  if (J >= StVenantKirchhoff::kCollapseJ) return 0.0;
  const double r = J - StVenantKirchhoff::kCollapseJ;
  return -r * r * std::log(J / StVenantKirchhoff::kCollapseJ);
}
inline double collapse_d1(double J) {
  if (J >= StVenantKirchhoff::kCollapseJ) return 0.0;
  const double r = J - StVenantKirchhoff::kCollapseJ;
  return -2.0 * r * std::log(J / StVenantKirchhoff::kCollapseJ) - r * r / J;
}
inline double collapse_d2(double J) {
  if (J >= StVenantKirchhoff::kCollapseJ) return 0.0;
  const double q = (J - StVenantKirchhoff::kCollapseJ) / J;
  return -2.0 * std::log(J / StVenantKirchhoff::kCollapseJ) - 4.0 * q + q * q;
}

/// κ_c = λ + μ, the collapse barrier's stiffness.
inline double collapse_stiffness(const Lame& lame) {
  return lame.lambda_pa + lame.mu_pa;
}

/// κ_c ∂²c(J)/∂F² on vec(F) (zero for J ≥ Ĵ), optionally PSD-projected.
inline Mat9 collapse_hessian(const Mat3& F, const Lame& lame, bool project) {
  const double J = F.determinant();
  if (J >= StVenantKirchhoff::kCollapseJ) return Mat9::Zero();
  const Eigen::Matrix<double, 9, 1> g = vec(cofactor(F));
  const Mat9 H = collapse_stiffness(lame) *
                 (collapse_d2(J) * g * g.transpose() + collapse_d1(J) * determinant_hessian(F));
  return project ? project_psd(H) : H;
}

}  // namespace fras::sim
