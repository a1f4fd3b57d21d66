// The Stable Neo-Hookean and corotated laws (material.hpp documents them).

#include "sim/material/material.hpp"
#include "sim/material/tensor_helpers.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace fras::sim {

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
  return lame_.mu_pa * (F - R).squaredNorm() + 0.5 * lame_.lambda_pa * tr * tr +
         collapse_stiffness(lame_) * collapse(F.determinant());
}

Mat3 CorotatedLinear::stress(const Mat3& F) const {
  Mat3 R, S;
  polar(F, R, S);
  return 2.0 * lame_.mu_pa * (F - R) + lame_.lambda_pa * (S.trace() - 3.0) * R +
         collapse_stiffness(lame_) * collapse_d1(F.determinant()) * cofactor(F);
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
  C += collapse_hessian(F, lame_, false);
  return project ? project_psd(C) : C;
}

}  // namespace fras::sim
