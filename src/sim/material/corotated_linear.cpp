// The corotated linear law (material.hpp documents it).

#include "sim/material/lane_helpers.hpp"
#include "sim/material/material.hpp"
#include "sim/material/tensor_helpers.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace fras::sim {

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

// ---- Corotated element routines (the header's closed forms) -------------------------------
//
// Written once for T = double (element_at) and T = Lanes (the four-lane kernels; the helpers are
// inlined into the x86-64-v3 clones). 3 × 3 matrices are column-major arrays (m[i + 3j] = M_ij),
// symmetric ones (00, 11, 22, 01, 02, 12), shape gradients g[3a + j] = (g_a)_j.

namespace {

[[gnu::always_inline]] inline void lane_sqrt(double& out, const double& in) {
  out = std::sqrt(in);
}
[[gnu::always_inline]] inline void lane_sqrt(Lanes& out, const Lanes& in) {
  for (int t = 0; t < kLanes; ++t) out[t] = std::sqrt(in[t]);
}
/// Whether d ≤ bound on every lane with J > 0 (the others' results are not used).
[[gnu::always_inline]] inline bool below(const double& d, const double& J, double bound) {
  return !(J > 0.0) || d <= bound;
}
[[gnu::always_inline]] inline bool below(const Lanes& d, const Lanes& J, double bound) {
  for (int t = 0; t < kLanes; ++t) {
    if (J[t] > 0.0 && !(d[t] <= bound)) return false;
  }
  return true;
}

/// |ΔX|² of a Newton polar step below which the iterate is R to round-off: the step's error is
/// ~|ΔX|, so the quadratic convergence leaves ~|ΔX|² / (2σ_min) ≈ 1e-16 / (2σ_min).
constexpr double kPolarConverged = 1e-16;
/// |ΔX|² below which the steps are unscaled (ζ → 1 there; Higham 1986 §3).
constexpr double kPolarUnscaled = 1e-4;

/// Column j of cof X = (column j + 1) × (column j + 2).
template <class T>
[[gnu::always_inline]] inline void cofactor_of(const T (&x)[9], T (&c)[9]) {
  for (int j = 0; j < 3; ++j) {
    const int p = 3 * ((j + 1) % 3), q = 3 * ((j + 2) % 3);
    c[3 * j] = x[p + 1] * x[q + 2] - x[p + 2] * x[q + 1];
    c[3 * j + 1] = x[p + 2] * x[q] - x[p] * x[q + 2];
    c[3 * j + 2] = x[p] * x[q + 1] - x[p + 1] * x[q];
  }
}

/// The rotation R of F = R S by the scaled Newton iteration (header) on every lane with J > 0;
/// false unless all of them converged within kPolarIterations.
template <class T>
[[gnu::always_inline]] inline bool polar_rotation(const T (&f)[9], const T& J, T (&r)[9]) {
  for (int k = 0; k < 9; ++k) r[k] = f[k];
  bool scaled = true;
  for (int iteration = 0; iteration < CorotatedLinear::kPolarIterations; ++iteration) {
    T c[9];
    cofactor_of(r, c);
    const T inv_det = 1.0 / (r[0] * c[0] + r[1] * c[1] + r[2] * c[2]);
    T y[9];  // X⁻ᵀ = cof X / det X
    for (int k = 0; k < 9; ++k) y[k] = c[k] * inv_det;
    T next[9];
    if (scaled) {
      T xx = r[0] * r[0], yy = y[0] * y[0];
      for (int k = 1; k < 9; ++k) {
        xx += r[k] * r[k];
        yy += y[k] * y[k];
      }
      T zeta = yy / xx;  // → (|X⁻¹| / |X|)^½
      lane_sqrt(zeta, zeta);
      lane_sqrt(zeta, zeta);
      const T half_zeta = 0.5 * zeta, half_inverse = 0.5 / zeta;
      for (int k = 0; k < 9; ++k) next[k] = half_zeta * r[k] + half_inverse * y[k];
    } else {
      for (int k = 0; k < 9; ++k) next[k] = 0.5 * (r[k] + y[k]);
    }
    T step = (next[0] - r[0]) * (next[0] - r[0]);
    for (int k = 1; k < 9; ++k) step += (next[k] - r[k]) * (next[k] - r[k]);
    for (int k = 0; k < 9; ++k) r[k] = next[k];
    if (below(step, J, kPolarConverged)) return true;
    scaled = !below(step, J, kPolarUnscaled);
  }
  return false;
}

/// Energy density and (with `P`) first Piola–Kirchhoff stress without the collapse barrier:
/// Ψ = μ |F − R|² + λ/2 (R:F − 3)², P = 2μ (F − R) + λ (R:F − 3) R.
template <class T>
[[gnu::always_inline]] inline void corotated_stress(const T (&f)[9], const T (&r)[9], double mu,
                                                    double lambda, T& psi, T* P) {
  T rf = r[0] * f[0], ff = (f[0] - r[0]) * (f[0] - r[0]);
  for (int k = 1; k < 9; ++k) {
    rf += r[k] * f[k];
    ff += (f[k] - r[k]) * (f[k] - r[k]);
  }
  const T tr = rf - 3.0;
  psi = mu * ff + 0.5 * lambda * tr * tr;
  if (P == nullptr) return;
  const T lambda_tr = lambda * tr;
  for (int k = 0; k < 9; ++k) P[k] = 2.0 * mu * (f[k] - r[k]) + lambda_tr * r[k];
}

/// S = sym(RᵀF) (symmetric storage), tr S and A = tr(S) I − S.
template <class T>
[[gnu::always_inline]] inline void stretch_of(const T (&f)[9], const T (&r)[9], T& trS, T (&a)[6]) {
  T m[9];  // RᵀF: (RᵀF)_jl = (column j of R) · (column l of F)
  for (int l = 0; l < 3; ++l) {
    for (int j = 0; j < 3; ++j)
      m[j + 3 * l] = r[3 * j] * f[3 * l] + r[3 * j + 1] * f[3 * l + 1] + r[3 * j + 2] * f[3 * l + 2];
  }
  trS = m[0] + m[4] + m[8];
  a[0] = m[4] + m[8];
  a[1] = m[0] + m[8];
  a[2] = m[0] + m[4];
  a[3] = -0.5 * (m[3] + m[1]);
  a[4] = -0.5 * (m[6] + m[2]);
  a[5] = -0.5 * (m[7] + m[5]);
}

/// The exact G = c A⁻¹, c = λ(tr S − 3) − 2μ (symmetric storage).
template <class T>
[[gnu::always_inline]] inline void exact_twist(const T& trS, const T (&a)[6], double mu, double lambda,
                                               T (&G)[6]) {
  // adj A (A symmetric).
  const T b00 = a[1] * a[2] - a[5] * a[5], b11 = a[0] * a[2] - a[4] * a[4], b22 = a[0] * a[1] - a[3] * a[3];
  const T b01 = a[4] * a[5] - a[3] * a[2], b02 = a[3] * a[5] - a[4] * a[1], b12 = a[3] * a[4] - a[0] * a[5];
  const T scale = (lambda * (trS - 3.0) - 2.0 * mu) / (a[0] * b00 + a[3] * b01 + a[4] * b02);
  G[0] = scale * b00;
  G[1] = scale * b11;
  G[2] = scale * b22;
  G[3] = scale * b01;
  G[4] = scale * b02;
  G[5] = scale * b12;
}

/// The element Hessian's node-pair blocks (header: K_ab = V [2μ (g_a·g_b) I + λ (R g_a)(R g_b)ᵀ +
/// N_aᵀ G N_b]), block p at out[9p + i + 3k] = K_ab(i, k); no collapse barrier.
template <class T, class Store>
[[gnu::always_inline]] inline void corotated_blocks(const T (&r)[9], const T (&g)[12], const T& volume,
                                                    double mu, double lambda, const T (&G)[6],
                                                    const Store& store_entry) {
  T rg[12], n[4][9], z[4][9];
  for (int a = 0; a < 4; ++a) {
    const T g0 = g[3 * a], g1 = g[3 * a + 1], g2 = g[3 * a + 2];
    for (int i = 0; i < 3; ++i) rg[3 * a + i] = r[i] * g0 + r[i + 3] * g1 + r[i + 6] * g2;
    for (int k = 0; k < 3; ++k) {
      // Column k of N_a = g_a × (row k of R).
      const T p0 = r[k], p1 = r[k + 3], p2 = r[k + 6];
      n[a][3 * k] = g1 * p2 - g2 * p1;
      n[a][3 * k + 1] = g2 * p0 - g0 * p2;
      n[a][3 * k + 2] = g0 * p1 - g1 * p0;
    }
    for (int k = 0; k < 3; ++k) {
      const T m0 = n[a][3 * k], m1 = n[a][3 * k + 1], m2 = n[a][3 * k + 2];
      z[a][3 * k] = G[0] * m0 + G[3] * m1 + G[4] * m2;
      z[a][3 * k + 1] = G[3] * m0 + G[1] * m1 + G[5] * m2;
      z[a][3 * k + 2] = G[4] * m0 + G[5] * m1 + G[2] * m2;
    }
  }
  const T vl = volume * lambda, v2m = volume * (2.0 * mu);
  for (int pair = 0; pair < kNodePairs; ++pair) {
    const int a = kNodePair[static_cast<std::size_t>(pair)][0],
              b = kNodePair[static_cast<std::size_t>(pair)][1];
    const T stretch = v2m * (g[3 * a] * g[3 * b] + g[3 * a + 1] * g[3 * b + 1] + g[3 * a + 2] * g[3 * b + 2]);
    for (int k = 0; k < 3; ++k) {
      const T lambda_rgbk = vl * rg[3 * b + k];
      for (int i = 0; i < 3; ++i) {
        T entry = lambda_rgbk * rg[3 * a + i] +
                  volume * (n[a][3 * i] * z[b][3 * k] + n[a][3 * i + 1] * z[b][3 * k + 1] +
                            n[a][3 * i + 2] * z[b][3 * k + 2]);
        if (i == k) entry += stretch;
        store_entry(9 * pair + i + 3 * k, entry);
      }
    }
  }
}

/// F, J, the energy and gradient (no collapse barrier) of all lanes; false if some lane's polar
/// iteration did not converge.
__attribute__((target_clones("arch=x86-64-v3", "default"))) bool corotated_lanes(TetLanes& lanes, double mu,
                                                                                 double lambda,
                                                                                 bool want_gradient) {
  const LaneGeometry& geometry = *lanes.geometry;
  Lanes g[12], f[9], J, r[9], volume, psi, P[9];
  load_grad(g, geometry);
  lanes_deformation(lanes, g, f);
  load(J, lanes.J);
  if (!polar_rotation(f, J, r)) return false;
  load(volume, geometry.volume);
  corotated_stress(f, r, mu, lambda, psi, want_gradient ? P : nullptr);
  store(lanes.energy, volume * psi);
  if (!want_gradient) return true;
  for (int a = 0; a < 4; ++a) {
    for (int i = 0; i < 3; ++i) {
      store(lanes.gradient[3 * a + i],
            volume * (P[i] * g[3 * a] + P[i + 3] * g[3 * a + 1] + P[i + 6] * g[3 * a + 2]));
    }
  }
  return true;
}

/// The exact element Hessian without the collapse barrier of all lanes; false if some lane's polar
/// iteration did not converge.
__attribute__((target_clones("arch=x86-64-v3", "default"))) bool corotated_hessian_lanes(HessianLanes& lanes,
                                                                                         double mu,
                                                                                         double lambda) {
  Lanes g[12], f[9], J, r[9], volume, trS, a[6], G[6];
  load_grad(g, lanes.geometry);
  for (int k = 0; k < 9; ++k) load(f[k], lanes.f[k]);
  J = f[0] * (f[4] * f[8] - f[5] * f[7]) - f[3] * (f[1] * f[8] - f[2] * f[7]) +
      f[6] * (f[1] * f[5] - f[2] * f[4]);
  if (!polar_rotation(f, J, r)) return false;
  load(volume, lanes.geometry.volume);
  stretch_of(f, r, trS, a);
  exact_twist(trS, a, mu, lambda, G);
  corotated_blocks(r, g, volume, mu, lambda, G,
                   [&](int entry, const Lanes& value) { store(lanes.k[entry], value); });
  return true;
}

/// R of F through the SVD (polar()), for an F whose Newton iteration did not converge.
void svd_rotation(const Mat3& F, double (&r)[9]) {
  Mat3 R, S;
  polar(F, R, S);
  for (int k = 0; k < 9; ++k) r[k] = R.data()[k];
}

}  // namespace

void CorotatedLinear::element(const TetGeometry& geometry, const TetPositions& x, double* energy,
                              Vec12* gradient, Mat12* hessian, bool project) const {
  element_at(geometry, deformation_gradient(geometry, x), energy, gradient, hessian, project);
}

void CorotatedLinear::element_at(const TetGeometry& geometry, const Mat3& F, double* energy, Vec12* gradient,
                                 Mat12* hessian, bool project) const {
  const double J = F.determinant();
  const bool collapsing = J < StVenantKirchhoff::kCollapseJ;
  // Inverted (results undefined), or the projection of a Hessian with the collapse barrier (rare):
  // the generic routine, whose 9 × 9 clamp covers the barrier's part.
  if (!(J > 0.0) || (hessian && project && collapsing)) {
    Material::element_at(geometry, F, energy, gradient, hessian, project);
    return;
  }
  const double mu = lame_.mu_pa, lambda = lame_.lambda_pa, v = geometry.volume_m3;
  double f[9], r[9], g[12];
  for (int k = 0; k < 9; ++k) f[k] = F.data()[k];
  for (int k = 0; k < 12; ++k) g[k] = geometry.grad.data()[k];
  if (!polar_rotation(f, J, r)) svd_rotation(F, r);
  if (energy || gradient) {
    double psi = 0.0, P[9];
    corotated_stress(f, r, mu, lambda, psi, gradient ? P : nullptr);
    if (energy) *energy = v * (psi + (collapsing ? collapse_stiffness(lame_) * collapse(J) : 0.0));
    if (gradient) {
      if (collapsing) {
        const Mat3 cof = cofactor(F);
        const double scale = collapse_stiffness(lame_) * collapse_d1(J);
        for (int k = 0; k < 9; ++k) P[k] += scale * cof.data()[k];
      }
      for (int a = 0; a < 4; ++a) {
        for (int i = 0; i < 3; ++i)
          (*gradient)(3 * a + i) = v * (P[i] * g[3 * a] + P[i + 3] * g[3 * a + 1] + P[i + 6] * g[3 * a + 2]);
      }
    }
  }
  if (!hessian) return;
  double trS = 0.0, a[6], G[6];
  stretch_of(f, r, trS, a);
  if (project) {
    // G's eigenvalues c/α_i clamped at −μ (header).
    Mat3 A;
    A << a[0], a[3], a[4], a[3], a[1], a[5], a[4], a[5], a[2];
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(A);
    const double c = lambda * (trS - 3.0) - 2.0 * mu;
    const Eigen::Vector3d clamped = (c * eig.eigenvalues().cwiseInverse()).cwiseMax(-mu);
    const Mat3 Gm = eig.eigenvectors() * clamped.asDiagonal() * eig.eigenvectors().transpose();
    G[0] = Gm(0, 0);
    G[1] = Gm(1, 1);
    G[2] = Gm(2, 2);
    G[3] = 0.5 * (Gm(0, 1) + Gm(1, 0));
    G[4] = 0.5 * (Gm(0, 2) + Gm(2, 0));
    G[5] = 0.5 * (Gm(1, 2) + Gm(2, 1));
  } else {
    exact_twist(trS, a, mu, lambda, G);
  }
  corotated_blocks(r, g, v, mu, lambda, G, [&](int entry, double value) {
    const int p = entry / 9, i = entry % 3, k = entry % 9 / 3;
    const int row = 3 * kNodePair[static_cast<std::size_t>(p)][0] + i,
              col = 3 * kNodePair[static_cast<std::size_t>(p)][1] + k;
    (*hessian)(row, col) = value;
    (*hessian)(col, row) = value;
  });
  if (collapsing) {
    // Rare (only nearly collapsed elements): the barrier's 9×9 Hessian through B.
    const Eigen::Matrix<double, 9, 12> B = strain_operator(geometry);
    *hessian += v * B.transpose() * collapse_hessian(F, lame_, false) * B;
  }
}

void CorotatedLinear::element_lanes(TetLanes& lanes, bool want_gradient) const {
  if (corotated_lanes(lanes, lame_.mu_pa, lame_.lambda_pa, want_gradient)) {
    add_collapse_lanes(lanes, lame_, want_gradient);
    return;
  }
  // Some lane's polar iteration did not converge: each lane from element_at (with its SVD).
  Material::element_lanes(lanes, want_gradient);
}

void CorotatedLinear::hessian_lanes(HessianLanes& lanes) const {
  const bool converged = corotated_hessian_lanes(lanes, lame_.mu_pa, lame_.lambda_pa);
  for (int t = 0; t < kLanes; ++t) {
    const Mat3 F = lane_f(lanes.f, t);
    if (converged && F.determinant() >= StVenantKirchhoff::kCollapseJ) continue;
    // Nearly collapsed (rare) or not converged: the whole Hessian from element_at.
    Mat12 hessian;
    element_at(lanes.geometry.tet(t), F, nullptr, nullptr, &hessian, false);
    for (int k = 0; k < kPairEntries; ++k) lanes.k[k][t] = pair_entry(hessian, k);
  }
}

}  // namespace fras::sim
