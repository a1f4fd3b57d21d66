// The St Venant–Kirchhoff law (material.hpp documents it).

#include "sim/material/lane_helpers.hpp"
#include "sim/material/material.hpp"
#include "sim/material/tensor_helpers.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace fras::sim {

namespace {

/// StVK's E = (FᵀF − I) / 2 as (E00, E11, E22, E01, E02, E12), tr E, and S = 2μE + λ tr(E) I
/// (column-major) of every lane.
[[gnu::always_inline]] inline void stvk_strain_stress(const Lanes (&f)[9], double mu, double lambda,
                                                      Lanes (&e)[6], Lanes& trE, Lanes (&s)[9]) {
  // C_jl = (column j of F) · (column l of F).
  const int pairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (int k = 0; k < 6; ++k) {
    const int j = pairs[k][0], l = pairs[k][1];
    e[k] = 0.5 * (f[3 * j] * f[3 * l] + f[3 * j + 1] * f[3 * l + 1] + f[3 * j + 2] * f[3 * l + 2]);
  }
  for (int k = 0; k < 3; ++k) e[k] -= 0.5;
  trE = e[0] + e[1] + e[2];
  s[0] = 2.0 * mu * e[0] + lambda * trE;
  s[4] = 2.0 * mu * e[1] + lambda * trE;
  s[8] = 2.0 * mu * e[2] + lambda * trE;
  s[1] = s[3] = 2.0 * mu * e[3];
  s[2] = s[6] = 2.0 * mu * e[4];
  s[5] = s[7] = 2.0 * mu * e[5];
}

}  // namespace

namespace {

/// StVK's F, J, elastic energy and gradient V P g_a, P = F S, on all lanes (no collapse barrier:
/// StVenantKirchhoff::element_lanes adds it on the lanes that need it).
__attribute__((target_clones("arch=x86-64-v3", "default"))) void stvk_lanes(TetLanes& lanes, double mu,
                                                                            double lambda,
                                                                            bool want_gradient) {
  const LaneGeometry& geometry = *lanes.geometry;
  Lanes g[12], f[9], e[6], trE, s[9], volume;
  load_grad(g, geometry);
  lanes_deformation(lanes, g, f);
  stvk_strain_stress(f, mu, lambda, e, trE, s);
  load(volume, geometry.volume);
  const Lanes EE = e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + 2.0 * (e[3] * e[3] + e[4] * e[4] + e[5] * e[5]);
  store(lanes.energy, volume * (mu * EE + 0.5 * lambda * trE * trE));
  if (!want_gradient) return;
  Lanes P[9];
  for (int l = 0; l < 3; ++l) {
    for (int i = 0; i < 3; ++i)
      P[i + 3 * l] = f[i] * s[3 * l] + f[i + 3] * s[3 * l + 1] + f[i + 6] * s[3 * l + 2];
  }
  for (int a = 0; a < 4; ++a) {
    for (int i = 0; i < 3; ++i) {
      store(lanes.gradient[3 * a + i],
            volume * (P[i] * g[3 * a] + P[i + 3] * g[3 * a + 1] + P[i + 6] * g[3 * a + 2]));
    }
  }
}

/// StVK's exact element Hessian without the collapse barrier on all lanes (the formula of
/// StVenantKirchhoff::element_at).
__attribute__((target_clones("arch=x86-64-v3", "default"))) void stvk_hessian_lanes(HessianLanes& lanes,
                                                                                    double mu,
                                                                                    double lambda) {
  Lanes g[12], f[9], e[6], trE, s[9], volume;
  load_grad(g, lanes.geometry);
  for (int k = 0; k < 9; ++k) load(f[k], lanes.f[k]);
  load(volume, lanes.geometry.volume);
  stvk_strain_stress(f, mu, lambda, e, trE, s);
  Lanes h[12], sg[12], fft[9];
  for (int a = 0; a < 4; ++a) {
    for (int i = 0; i < 3; ++i) {
      h[3 * a + i] = f[i] * g[3 * a] + f[i + 3] * g[3 * a + 1] + f[i + 6] * g[3 * a + 2];
      sg[3 * a + i] = s[i] * g[3 * a] + s[i + 3] * g[3 * a + 1] + s[i + 6] * g[3 * a + 2];
    }
  }
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 3; ++i) fft[i + 3 * k] = f[i] * f[k] + f[i + 3] * f[k + 3] + f[i + 6] * f[k + 6];
  }
  const Lanes vl = volume * lambda, vm = volume * mu;
  for (int pair = 0; pair < kNodePairs; ++pair) {
    const int a = kNodePair[static_cast<std::size_t>(pair)][0],
              b = kNodePair[static_cast<std::size_t>(pair)][1];
    const Lanes geometric =
        volume * (g[3 * a] * sg[3 * b] + g[3 * a + 1] * sg[3 * b + 1] + g[3 * a + 2] * sg[3 * b + 2]);
    const Lanes stretch =
        vm * (g[3 * a] * g[3 * b] + g[3 * a + 1] * g[3 * b + 1] + g[3 * a + 2] * g[3 * b + 2]);
    for (int k = 0; k < 3; ++k) {
      const Lanes lambda_hbk = vl * h[3 * b + k], mu_hak = vm * h[3 * a + k];
      for (int i = 0; i < 3; ++i) {
        Lanes entry = lambda_hbk * h[3 * a + i] + mu_hak * h[3 * b + i] + stretch * fft[i + 3 * k];
        if (i == k) entry += geometric;
        store(lanes.k[9 * pair + i + 3 * k], entry);
      }
    }
  }
}

}  // namespace

void StVenantKirchhoff::hessian_lanes(HessianLanes& lanes) const {
  stvk_hessian_lanes(lanes, lame_.mu_pa, lame_.lambda_pa);
  for (int t = 0; t < kLanes; ++t) {
    const Mat3 F = lane_f(lanes.f, t);
    if (F.determinant() >= kCollapseJ) continue;
    // Nearly collapsed (rare): the whole Hessian with the barrier's part, from element_at.
    Mat12 hessian;
    element_at(lanes.geometry.tet(t), F, nullptr, nullptr, &hessian, false);
    for (int k = 0; k < kPairEntries; ++k) lanes.k[k][t] = pair_entry(hessian, k);
  }
}

void StVenantKirchhoff::element_lanes(TetLanes& lanes, bool want_gradient) const {
  stvk_lanes(lanes, lame_.mu_pa, lame_.lambda_pa, want_gradient);
  add_collapse_lanes(lanes, lame_, want_gradient);
}

double StVenantKirchhoff::energy_density(const Mat3& F) const {
  const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
  const double tr = E.trace();
  return lame_.mu_pa * E.squaredNorm() + 0.5 * lame_.lambda_pa * tr * tr +
         collapse_stiffness(lame_) * collapse(F.determinant());
}

Mat3 StVenantKirchhoff::stress(const Mat3& F) const {
  const Mat3 E = 0.5 * (F.transpose() * F - Mat3::Identity());
  const Mat3 S = 2.0 * lame_.mu_pa * E + lame_.lambda_pa * E.trace() * Mat3::Identity();
  return F * S + collapse_stiffness(lame_) * collapse_d1(F.determinant()) * cofactor(F);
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
  C += collapse_hessian(F, lame_, false);
  return project ? project_psd(C) : C;
}

void StVenantKirchhoff::element(const TetGeometry& geometry, const TetPositions& x, double* energy,
                                Vec12* gradient, Mat12* hessian, bool project) const {
  element_at(geometry, deformation_gradient(geometry, x), energy, gradient, hessian, project);
}

namespace {

/// StVK's exact element Hessian into K (12 × 12, column-major: K(r, c) = K[r + 12 c]) from F (f,
/// column-major), the shape-function gradients g (g[j + 3 a] = (g_a)_j), S (s) and the volume v.
void stvk_hessian(const double* f, const double* g, const double* s, double v, double mu, double lambda,
                  double* K) {
  // K_ab = V [ (g_aᵀ S g_b) I + λ h_a h_bᵀ + μ ((g_a·g_b) F Fᵀ + h_b h_aᵀ) ]  (derivation in the
  // header: second variation of Ψ along δx_a = e_i, δx_b = e_k), h_a = F g_a; written entry by
  // entry into both triangles.
  double h[12], sg[12], fft[9];
  for (int a = 0; a < 4; ++a) {
    const double* ga = g + 3 * a;
    for (int i = 0; i < 3; ++i) {
      h[3 * a + i] = f[i] * ga[0] + f[i + 3] * ga[1] + f[i + 6] * ga[2];
      sg[3 * a + i] = s[i] * ga[0] + s[i + 3] * ga[1] + s[i + 6] * ga[2];
    }
  }
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 3; ++i) fft[i + 3 * k] = f[i] * f[k] + f[i + 3] * f[k + 3] + f[i + 6] * f[k + 6];
  }
  const double vl = v * lambda, vm = v * mu;
  for (int a = 0; a < 4; ++a) {
    const double* ga = g + 3 * a;
    const double* ha = h + 3 * a;
    for (int b = a; b < 4; ++b) {
      const double* gb = g + 3 * b;
      const double* hb = h + 3 * b;
      const double geometric = v * (ga[0] * sg[3 * b] + ga[1] * sg[3 * b + 1] + ga[2] * sg[3 * b + 2]);
      const double stretch = vm * (ga[0] * gb[0] + ga[1] * gb[1] + ga[2] * gb[2]);
      for (int k = 0; k < 3; ++k) {
        const double lambda_hbk = vl * hb[k], mu_hak = vm * ha[k];
        for (int i = 0; i < 3; ++i) {
          double entry = lambda_hbk * ha[i] + mu_hak * hb[i] + stretch * fft[i + 3 * k];
          if (i == k) entry += geometric;
          K[(3 * a + i) + 12 * (3 * b + k)] = entry;
          K[(3 * b + k) + 12 * (3 * a + i)] = entry;
        }
      }
    }
  }
}

}  // namespace

void StVenantKirchhoff::element_at(const TetGeometry& geometry, const Mat3& deformation, double* energy,
                                   Vec12* gradient, Mat12* hessian, bool project) const {
  // Scalar code on the entries (F column-major, f[i + 3 j] = F_ij; g[j + 3 a] = (g_a)_j): the
  // Eigen expressions of the same formulas took several times the instructions per element
  // (BENCHMARKS.md, "Figures behind code choices"), and this routine runs several times per tet and tick.
  const double mu = lame_.mu_pa, lambda = lame_.lambda_pa, v = geometry.volume_m3;
  const double* f = deformation.data();
  const double* g = geometry.grad.data();
  // C = FᵀF: C_jl = (column j of F) · (column l of F); E = (C − I) / 2, S = 2μE + λ tr(E) I.
  const auto column_dot = [f](int j, int l) {
    return f[3 * j] * f[3 * l] + f[3 * j + 1] * f[3 * l + 1] + f[3 * j + 2] * f[3 * l + 2];
  };
  const double e00 = 0.5 * (column_dot(0, 0) - 1.0), e11 = 0.5 * (column_dot(1, 1) - 1.0),
               e22 = 0.5 * (column_dot(2, 2) - 1.0);
  const double e01 = 0.5 * column_dot(0, 1), e02 = 0.5 * column_dot(0, 2), e12 = 0.5 * column_dot(1, 2);
  const double trE = e00 + e11 + e22;
  const double s[9] = {2.0 * mu * e00 + lambda * trE, 2.0 * mu * e01, 2.0 * mu * e02, 2.0 * mu * e01,
                       2.0 * mu * e11 + lambda * trE, 2.0 * mu * e12, 2.0 * mu * e02, 2.0 * mu * e12,
                       2.0 * mu * e22 + lambda * trE};
  const double J = f[0] * (f[4] * f[8] - f[5] * f[7]) - f[3] * (f[1] * f[8] - f[2] * f[7]) +
                   f[6] * (f[1] * f[5] - f[2] * f[4]);
  const bool collapsing = J < kCollapseJ;
  if (energy) {
    const double EE = e00 * e00 + e11 * e11 + e22 * e22 + 2.0 * (e01 * e01 + e02 * e02 + e12 * e12);
    *energy = v * (mu * EE + 0.5 * lambda * trE * trE +
                   (collapsing ? collapse_stiffness(lame_) * collapse(J) : 0.0));
  }
  if (gradient) {
    // P = F S (+ κ_c c'(J) cof F), gradient_a = V P g_a.
    double P[9];
    for (int l = 0; l < 3; ++l) {
      for (int i = 0; i < 3; ++i)
        P[i + 3 * l] = f[i] * s[3 * l] + f[i + 3] * s[3 * l + 1] + f[i + 6] * s[3 * l + 2];
    }
    if (collapsing) {
      const Mat3 cof = cofactor(deformation);
      const double scale = collapse_stiffness(lame_) * collapse_d1(J);
      for (int k = 0; k < 9; ++k) P[k] += scale * cof.data()[k];
    }
    double* out = gradient->data();
    for (int a = 0; a < 4; ++a) {
      const double* ga = g + 3 * a;
      for (int i = 0; i < 3; ++i) out[3 * a + i] = v * (P[i] * ga[0] + P[i + 3] * ga[1] + P[i + 6] * ga[2]);
    }
  }
  if (!hessian) return;
  if (project) {
    Eigen::SelfAdjointEigenSolver<Mat3> eig;
    eig.computeDirect(Eigen::Map<const Mat3>(s));
    if (eig.eigenvalues().minCoeff() < 0.0 || collapsing) {
      // Compressed (S not PSD): the exact Hessian may be indefinite. Clamp the eigenvalues of
      // the exact 9×9 ∂P/∂F (the nearest PSD tangent in the Frobenius norm); the cheaper S₊
      // substitution in the geometric term alone is a much poorer model there and left Newton
      // converging linearly (30 iterations) on large lifts next to an AP.
      const Eigen::Matrix<double, 9, 12> B = strain_operator(geometry);
      *hessian = v * B.transpose() * stress_derivative(deformation, true) * B;
      return;
    }
  }
  stvk_hessian(f, g, s, v, mu, lambda, hessian->data());
  if (collapsing) {
    // Rare (only nearly collapsed elements): the barrier's 9×9 Hessian through B.
    const Eigen::Matrix<double, 9, 12> B = strain_operator(geometry);
    *hessian += v * B.transpose() * collapse_hessian(deformation, lame_, project) * B;
  }
}

}  // namespace fras::sim
