#pragma once
/// Hyperelastic materials for linear tetrahedra: energy density Ψ(F), first Piola–Kirchhoff
/// stress P = ∂Ψ/∂F and its derivative, and per-element energy, gradient and (optionally
/// PSD-projected) Hessian. SI units inside: F dimensionless, Ψ in J/m³, P in Pa, positions in m.

#include "core/config.hpp"

#include <Eigen/Core>

#include <array>
#include <memory>

namespace fras::sim {

using Mat3 = Eigen::Matrix3d;
/// ∂P/∂F acting on vec(F), column-major: index i + 3 j for entry (i, j).
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
/// Node positions of one tet as columns, m.
using TetPositions = Eigen::Matrix<double, 3, 4>;

/// Lamé parameters in Pa.
struct Lame {
  double mu_pa = 0.0;
  double lambda_pa = 0.0;
};

/// μ = E / (2(1+ν)), λ = Eν / ((1+ν)(1−2ν)).
/// @throws InputError unless E > 0 and −1 < ν < 0.5.
Lame lame_from_young(double young_pa, double poisson_ratio);

/// Rest geometry of a linear tet: shape-function gradients g_a (1/m, columns, Σ g_a = 0) so
/// that F = Σ_a x_a g_aᵀ, and the rest volume (m³).
struct TetGeometry {
  Eigen::Matrix<double, 3, 4> grad;
  double volume_m3 = 0.0;
};

/// @param rest rest positions (m) as columns; must be positively oriented.
TetGeometry tet_geometry(const TetPositions& rest);

/// Deformation gradient F = Σ_a x_a g_aᵀ.
inline Mat3 deformation_gradient(const TetGeometry& geometry, const TetPositions& x) {
  return x * geometry.grad.transpose();
}

/// Four tets side by side (structure of arrays, lane t = tet t) for the element kernels that
/// run on all lanes at once: the simulation's energy and gradient passes (simulation.cpp).
constexpr int kLanes = 4;
struct LaneGeometry {
  alignas(32) double grad[12][kLanes];  // (g_a)_j at 3a + j
  alignas(32) double volume[kLanes];    // m³

  TetGeometry tet(int lane) const {
    TetGeometry g;
    for (int k = 0; k < 12; ++k) g.grad(k % 3, k / 3) = grad[k][lane];
    g.volume_m3 = volume[lane];
    return g;
  }
  void set(int lane, const TetGeometry& g) {
    for (int k = 0; k < 12; ++k) grad[k][lane] = g.grad(k % 3, k / 3);
    volume[lane] = g.volume_m3;
  }
};
/// The lanes' deformation and elastic energy (the part of TetLanes' outputs that the simulation
/// keeps between passes).
struct LaneDeformation {
  alignas(32) double f[9][kLanes];  // F, F_ij at i + 3j
  alignas(32) double J[kLanes];     // det F
  alignas(32) double energy[kLanes];
};
struct TetLanes : LaneDeformation {  // out: f, J, energy
  const LaneGeometry* geometry = nullptr;
  alignas(32) double x[12][kLanes];         // in: node positions, m, (x_a)_i at 3a + i
  alignas(32) double gradient[12][kLanes];  // out (when asked for): N, 3a + i
};

/// The element Hessian by node pairs: the 10 pairs a ≤ b in the order (0,0) (0,1) (0,2) (0,3)
/// (1,1) (1,2) (1,3) (2,2) (2,3) (3,3); block p holds K_ab(i, k) = K(3a + i, 3b + k) at 9p + i + 3k
/// (the rest of the symmetric 12 × 12 matrix follows). The simulation adds block p to the Newton
/// matrix's node block of the pair as it is or transposed.
constexpr int kNodePairs = 10;
constexpr int kPairEntries = 9 * kNodePairs;
/// Node pair p's nodes (a, b), a ≤ b.
constexpr std::array<std::array<int, 2>, kNodePairs> kNodePair = {
    {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {1, 1}, {1, 2}, {1, 3}, {2, 2}, {2, 3}, {3, 3}}};
/// Entry 9p + i + 3k of the node-pair blocks of K.
inline double pair_entry(const Mat12& K, int entry) {
  const int p = entry / 9, i = entry % 3, k = entry % 9 / 3;
  return K(3 * kNodePair[static_cast<std::size_t>(p)][0] + i,
           3 * kNodePair[static_cast<std::size_t>(p)][1] + k);
}

struct HessianLanes {
  LaneGeometry geometry;                       // in
  alignas(32) double f[9][kLanes];             // in: F, F_ij at i + 3j (det F > 0)
  alignas(32) double k[kPairEntries][kLanes];  // out: the exact element Hessian by node pairs, N/m
};

class Material {
 public:
  virtual ~Material() = default;
  /// Ψ(F), J/m³.
  virtual double energy_density(const Mat3& F) const = 0;
  /// P(F) = ∂Ψ/∂F, Pa.
  virtual Mat3 stress(const Mat3& F) const = 0;
  /// ∂P/∂F (9×9, Pa); with `project`, a positive semi-definite modification.
  virtual Mat9 stress_derivative(const Mat3& F, bool project) const = 0;

  /// Element energy V Ψ (J), gradient (N, ordering 3a + i) and Hessian (N/m); any output may
  /// be null. With `project` the Hessian is positive semi-definite (projected Newton).
  virtual void element(const TetGeometry& geometry, const TetPositions& x, double* energy, Vec12* gradient,
                       Mat12* hessian, bool project) const;
  /// The same at a deformation gradient F already computed from the positions (the simulation
  /// computes it once per tet for its own tests). Material's versions are the generic ones
  /// through stress() and stress_derivative(); a material may specialise both.
  virtual void element_at(const TetGeometry& geometry, const Mat3& F, double* energy, Vec12* gradient,
                          Mat12* hessian, bool project) const;
  /// F, det F, the energy and (with `want_gradient`) the gradient of four tets. Lanes with
  /// det F ≤ 0 (inverted) get undefined energy and gradient. Material's version runs element_at
  /// on each lane.
  virtual void element_lanes(TetLanes& lanes, bool want_gradient) const;
  /// The exact (unprojected) element Hessian of four tets. Material's version runs element_at on
  /// each lane.
  virtual void hessian_lanes(HessianLanes& lanes) const;
};

/// St Venant–Kirchhoff: Ψ = μ E:E + λ/2 tr(E)², E = (FᵀF − I)/2, P = F S, S = 2μE + λ tr(E) I.
/// Projection: the Hessian splits into the geometric part tr(δF S δFᵀ) and the material part
/// 2μ δE:δE + λ tr(δE)², which is PSD, so where S ⪰ 0 the exact Hessian is PSD and is returned
/// as is (no eigendecomposition). Where S has a negative eigenvalue (compression) or the collapse
/// barrier acts, the eigenvalues of the exact 9×9 ∂P/∂F are clamped at 0 (the nearest PSD
/// tangent); the cheaper S → S₊ substitution used before was a much poorer model there.
///
/// Collapse barrier (our addition): StVK penalises tr(E), not J, so under a large
/// stretch σ₁ its energy decreases monotonically as the two other principal stretches go to 0:
/// with Ψ(σ) = μ Σ E_i² + λ/2 (Σ E_i)², E_i = (σ_i² − 1)/2, ∂Ψ/∂σ₂ = σ₂ (2μ E₂ + λ tr E) > 0 for
/// every σ₂, σ₃ ∈ (0, 1] once E₁ > 1 + μ/λ (σ₁ > 1.79 for ν = 0.45). Such an element has no
/// uninverted equilibrium (the infimum is the degenerate J = 0; a non-inverting line search then
/// stalls; seen 10 mm from an AP at 17 mm lift, σ = (2.7, 0.31, 0.009)). We add
/// κ_c c(J), c(J) = −(J − Ĵ)² ln(J/Ĵ) for J < Ĵ (the IPC barrier of Li et al. 2020, Eq. 6, on
/// the volume ratio), κ_c = λ + μ, Ĵ = kCollapseJ: the energy is exactly StVK for J ≥ Ĵ and goes
/// to +∞ as an element collapses. The projected Hessian clamps the barrier's 9×9 Hessian.
class StVenantKirchhoff final : public Material {
 public:
  /// Ĵ: volume ratio below which the collapse barrier acts (no physical tissue state is near it).
  static constexpr double kCollapseJ = 0.2;
  explicit StVenantKirchhoff(Lame lame) : lame_(lame) {}
  double energy_density(const Mat3& F) const override;
  Mat3 stress(const Mat3& F) const override;
  Mat9 stress_derivative(const Mat3& F, bool project) const override;
  void element(const TetGeometry& geometry, const TetPositions& x, double* energy, Vec12* gradient,
               Mat12* hessian, bool project) const override;
  void element_at(const TetGeometry& geometry, const Mat3& F, double* energy, Vec12* gradient, Mat12* hessian,
                  bool project) const override;
  void element_lanes(TetLanes& lanes, bool want_gradient) const override;
  void hessian_lanes(HessianLanes& lanes) const override;

 private:
  Lame lame_;
};

/// Stable Neo-Hookean (Smith, de Goes, Kim 2018, ACM TOG 37(2), Eq. 14 without the log term):
/// Ψ = μ/2 (I_C − 3) + λ'/2 (J − α)², α = 1 + μ/λ', λ' = λ + μ so that the small-strain limit
/// is linear elasticity with (μ, λ). Rest-stable, defined for inverted F. Projection: 9×9
/// eigenvalue clamp.
class StableNeoHookean final : public Material {
 public:
  explicit StableNeoHookean(Lame lame) : lame_(lame) {}
  double energy_density(const Mat3& F) const override;
  Mat3 stress(const Mat3& F) const override;
  Mat9 stress_derivative(const Mat3& F, bool project) const override;

 private:
  Lame lame_;
};

/// Corotated linear elasticity (Sifakis & Barbič 2012, "FEM simulation of 3D deformable
/// solids", §5.3): Ψ = μ |F − R|² + λ/2 tr(RᵀF − I)², F = R S the polar decomposition.
/// ∂R follows from R ᵀδF − δFᵀR = W S + S W, W = Rᵀ δR. Projection: 9×9 eigenvalue clamp.
/// With StVK's collapse barrier (κ_c c(J), see StVenantKirchhoff), for the same reason: with
/// principal stretches σ, ∂Ψ/∂σ₂ = 2μ(σ₂ − 1) + λ(Σσ − 3) > 0 for all σ₂, σ₃ ∈ (0, 1] once
/// σ₁ > 3 + 2μ/λ (3.22 for ν = 0.45), so a strongly stretched element has no uninverted
/// equilibrium: a 12 mm lift 5 mm from an AP's edge stalled at 11 mm without it (test
/// MaterialSolve.LiftNextToAnApIsSolvedAboveTheSupport).
///
/// The element routines (element_at and the lane kernels) take R from the scaled Newton
/// iteration X ← ½ (ζX + ζ⁻¹X⁻ᵀ), ζ = (|X⁻¹|/|X|)^½ (Higham 1986, "Computing the polar
/// decomposition — with applications", SIAM J. Sci. Stat. Comput. 7(4)), which converges
/// quadratically to the rotation of F for det F > 0 (a few 3 × 3 inverses; the SVD where it has
/// not converged in kPolarIterations), and write the Hessian in closed form: with
/// L δF = axial(RᵀδF − δFᵀR), δR = R [A⁻¹ L δF]×, A = tr(S) I − S, so
/// ∂P/∂F = 2μ I + λ vec(R) vec(R)ᵀ + Lᵀ G L with G = c A⁻¹, c = λ(tr S − 3) − 2μ, and the node
/// block K_ab = V [2μ (g_a·g_b) I + λ (R g_a)(R g_b)ᵀ + N_aᵀ G N_b], N_a = [g_a]× Rᵀ. As L Lᵀ = 2I,
/// vec(R) and the three twists Lᵀ v_i (v_i the eigenvectors of A, eigenvalues α_i = σ_j + σ_k)
/// are eigenvectors of ∂P/∂F with eigenvalues 2μ + 3λ and 2μ + 2c/α_i, the other five 2μ, so the
/// projection (the 9 × 9 eigenvalue clamp) is G = Σ max(c/α_i, −μ) v_i v_iᵀ.
/// stress() and stress_derivative() keep the SVD and the column-by-column derivative: the
/// reference the tests compare the element routines with.
class CorotatedLinear final : public Material {
 public:
  /// Newton polar iterations before the SVD takes over (scaled, the iteration needs ~9 even at a
  /// condition number of 1e16; a tissue element ~5).
  static constexpr int kPolarIterations = 30;
  explicit CorotatedLinear(Lame lame) : lame_(lame) {}
  double energy_density(const Mat3& F) const override;
  Mat3 stress(const Mat3& F) const override;
  Mat9 stress_derivative(const Mat3& F, bool project) const override;
  void element(const TetGeometry& geometry, const TetPositions& x, double* energy, Vec12* gradient,
               Mat12* hessian, bool project) const override;
  void element_at(const TetGeometry& geometry, const Mat3& F, double* energy, Vec12* gradient, Mat12* hessian,
                  bool project) const override;
  void element_lanes(TetLanes& lanes, bool want_gradient) const override;
  void hessian_lanes(HessianLanes& lanes) const override;

 private:
  Lame lame_;
};

std::unique_ptr<Material> make_material(MaterialModel model, Lame lame);

/// Clamps the negative eigenvalues of a symmetric 9×9 matrix to zero.
Mat9 project_psd(const Mat9& matrix);

}  // namespace fras::sim
