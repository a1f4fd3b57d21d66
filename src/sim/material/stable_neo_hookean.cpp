// The Stable Neo-Hookean law (material.hpp documents it).

#include "sim/material/material.hpp"
#include "sim/material/tensor_helpers.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace fras::sim {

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

}  // namespace fras::sim
