// Materials: energy, gradient and Hessian against central finite differences on random
// deformations including compression, and the projection is PSD.

#include "sim/material/material.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <array>
#include <random>

namespace fras::sim {
namespace {

struct Case {
  MaterialModel model;
  const char* name;
};

class MaterialDerivatives : public ::testing::TestWithParam<Case> {};

TetPositions rest_tet() {
  TetPositions rest;
  rest << 0.0, 5e-3, 0.0, 0.0,  //
      0.0, 0.0, 5e-3, 0.0,      //
      0.0, 0.0, 0.0, 2.5e-3;
  return rest;
}

/// Deformed positions: random rotation-free affine map with stretches in [0.6, 1.4] (so
/// compression) plus a random perturbation of each node.
TetPositions random_deformation(std::mt19937& rng, const TetPositions& rest) {
  std::uniform_real_distribution<double> stretch(0.6, 1.4), shear(-0.3, 0.3), jitter(-4e-4, 4e-4);
  Mat3 A;
  A << stretch(rng), shear(rng), shear(rng), shear(rng), stretch(rng), shear(rng), shear(rng), shear(rng),
      stretch(rng);
  if (A.determinant() < 0.2) A = Mat3::Identity() * 0.8;
  TetPositions x = A * rest;
  for (int a = 0; a < 4; ++a) {
    for (int i = 0; i < 3; ++i) x(i, a) += jitter(rng);
  }
  return x;
}

/// Central differences of the element energy (→ gradient) and of its gradient (→ Hessian) at x,
/// node offsets of ±h (m).
struct CentralDifferences {
  Vec12 gradient;
  Mat12 hessian;
};
CentralDifferences central_differences(const Material& material, const TetGeometry& geometry,
                                       const TetPositions& x, double h) {
  CentralDifferences fd;
  for (int k = 0; k < 12; ++k) {
    TetPositions plus = x, minus = x;
    plus(k % 3, k / 3) += h;
    minus(k % 3, k / 3) -= h;
    double ep = 0.0, em = 0.0;
    Vec12 gp, gm;
    material.element(geometry, plus, &ep, &gp, nullptr, false);
    material.element(geometry, minus, &em, &gm, nullptr, false);
    fd.gradient(k) = (ep - em) / (2 * h);
    fd.hessian.col(k) = (gp - gm) / (2 * h);
  }
  return fd;
}

TEST_P(MaterialDerivatives, GradientAndHessianMatchCentralDifferences) {
  const auto material = make_material(GetParam().model, lame_from_young(3e3, 0.45));
  const TetPositions rest = rest_tet();
  const TetGeometry geometry = tet_geometry(rest);
  std::mt19937 rng(7);
  int compressed = 0;
  for (int trial = 0; trial < 20; ++trial) {
    TetPositions x = random_deformation(rng, rest);
    if (deformation_gradient(geometry, x).determinant() <= 0.05) continue;
    if (deformation_gradient(geometry, x).determinant() < 1.0) ++compressed;
    double energy = 0.0;
    Vec12 gradient;
    Mat12 hessian;
    material->element(geometry, x, &energy, &gradient, &hessian, false);
    const CentralDifferences fd = central_differences(*material, geometry, x, 1e-8);  // m, nodes mm apart
    EXPECT_LE((gradient - fd.gradient).norm(), 1e-6 * gradient.norm() + 1e-12)
        << GetParam().name << " trial " << trial;
    EXPECT_LE((hessian - fd.hessian).norm(), 1e-6 * hessian.norm()) << GetParam().name << " trial " << trial;
    // The generic path (V Ψ, V P g_a, Bᵀ (∂P/∂F) B) agrees with any specialised element routine.
    double generic_energy = 0.0;
    Vec12 generic_gradient;
    Mat12 generic;
    material->Material::element(geometry, x, &generic_energy, &generic_gradient, &generic, false);
    EXPECT_NEAR(energy, generic_energy, 1e-12 * std::abs(generic_energy)) << GetParam().name;
    EXPECT_LE((gradient - generic_gradient).norm(), 1e-12 * generic_gradient.norm()) << GetParam().name;
    EXPECT_LE((hessian - generic).norm(), 1e-10 * hessian.norm()) << GetParam().name;
  }
  EXPECT_GT(compressed, 3) << "the random deformations must include compression";
}

TEST_P(MaterialDerivatives, ProjectedHessianIsPositiveSemiDefinite) {
  const auto material = make_material(GetParam().model, lame_from_young(3e3, 0.45));
  const TetPositions rest = rest_tet();
  const TetGeometry geometry = tet_geometry(rest);
  std::mt19937 rng(11);
  bool some_indefinite = false;
  for (int trial = 0; trial < 30; ++trial) {
    const TetPositions x = random_deformation(rng, rest);
    if (deformation_gradient(geometry, x).determinant() <= 0.05) continue;
    Mat12 exact, projected;
    material->element(geometry, x, nullptr, nullptr, &exact, false);
    material->element(geometry, x, nullptr, nullptr, &projected, true);
    const double scale = exact.norm();
    Eigen::SelfAdjointEigenSolver<Mat12> eig_exact(exact), eig_projected(projected);
    if (eig_exact.eigenvalues().minCoeff() < -1e-9 * scale) some_indefinite = true;
    EXPECT_GE(eig_projected.eigenvalues().minCoeff(), -1e-10 * scale)
        << GetParam().name << " trial " << trial;
  }
  EXPECT_TRUE(some_indefinite) << "the test deformations should make some exact Hessians indefinite";
}

TEST_P(MaterialDerivatives, RestStateIsStressFree) {
  const auto material = make_material(GetParam().model, lame_from_young(3e3, 0.45));
  EXPECT_NEAR(material->energy_density(Mat3::Identity()), 0.0, 1e-9);
  EXPECT_LE(material->stress(Mat3::Identity()).norm(), 1e-9);
}

TEST_P(MaterialDerivatives, SmallStrainLimitIsLinearElasticity) {
  // Ψ(I + ε) → μ ε:ε + λ/2 tr(ε)² for a small symmetric ε.
  const Lame lame = lame_from_young(3e3, 0.45);
  const auto material = make_material(GetParam().model, lame);
  Mat3 eps;
  eps << 1.0, 0.3, -0.2, 0.3, -0.5, 0.4, -0.2, 0.4, 0.7;
  eps *= 1e-5;
  const double linear =
      lame.mu_pa * (eps.array() * eps.array()).sum() + 0.5 * lame.lambda_pa * eps.trace() * eps.trace();
  EXPECT_NEAR(material->energy_density(Mat3::Identity() + eps), linear, 1e-4 * linear) << GetParam().name;
}

// The four-lane kernels (the simulation's passes) give each lane what element_at gives its tet:
// four different rest shapes and deformations side by side, one lane nearly collapsed (StVK's
// barrier acts there) and, in one group, an inverted lane whose results must not leak into the
// others.
TEST_P(MaterialDerivatives, LaneKernelsAgreeWithTheElementRoutine) {
  const auto material = make_material(GetParam().model, lame_from_young(3e3, 0.45));
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> scale(0.5, 2.0);
  for (int round = 0; round < 6; ++round) {
    std::array<TetGeometry, kLanes> geometry;
    std::array<TetPositions, kLanes> x;
    LaneGeometry lanes_geometry;
    TetLanes lanes;
    lanes.geometry = &lanes_geometry;
    for (int t = 0; t < kLanes; ++t) {
      const TetPositions rest = rest_tet() * scale(rng);
      geometry[static_cast<std::size_t>(t)] = tet_geometry(rest);
      x[static_cast<std::size_t>(t)] = random_deformation(rng, rest);
      if (t == 2 && round % 2 == 0) {
        Mat3 collapse = Mat3::Identity();
        collapse.diagonal() << 2.7, 0.3, 0.15;  // J = 0.12 < Ĵ
        x[static_cast<std::size_t>(t)] = collapse * rest;
      }
      if (t == 3 && round == 5) x[static_cast<std::size_t>(t)].col(3) = x[static_cast<std::size_t>(t)].col(0);
      for (int k = 0; k < 12; ++k) {
        lanes_geometry.grad[k][t] = geometry[static_cast<std::size_t>(t)].grad(k % 3, k / 3);
        lanes.x[k][t] = x[static_cast<std::size_t>(t)](k % 3, k / 3);
      }
      lanes_geometry.volume[t] = geometry[static_cast<std::size_t>(t)].volume_m3;
    }
    material->element_lanes(lanes, true);
    HessianLanes hessian_lanes;
    hessian_lanes.geometry = lanes_geometry;
    for (int t = 0; t < kLanes; ++t) {
      for (int k = 0; k < 9; ++k) hessian_lanes.f[k][t] = lanes.f[k][t];
    }
    material->hessian_lanes(hessian_lanes);
    for (int t = 0; t < kLanes; ++t) {
      const auto& g = geometry[static_cast<std::size_t>(t)];
      const Mat3 F = deformation_gradient(g, x[static_cast<std::size_t>(t)]);
      Mat3 lane_f;
      for (int k = 0; k < 9; ++k) lane_f.data()[k] = lanes.f[k][t];
      EXPECT_LE((lane_f - F).norm(), 1e-12 * F.norm()) << GetParam().name << " lane " << t;
      EXPECT_NEAR(lanes.J[t], F.determinant(), 1e-12) << GetParam().name << " lane " << t;
      if (!(F.determinant() > 0.0)) continue;  // inverted: energy and gradient undefined
      double energy = 0.0;
      Vec12 gradient, lane_gradient;
      Mat12 hessian, lane_hessian = Mat12::Zero();
      material->element_at(g, F, &energy, &gradient, &hessian, false);
      for (int k = 0; k < 12; ++k) lane_gradient(k) = lanes.gradient[k][t];
      for (int p = 0; p < kNodePairs; ++p) {  // the node-pair blocks make up the whole matrix
        const int a = kNodePair[static_cast<std::size_t>(p)][0],
                  b = kNodePair[static_cast<std::size_t>(p)][1];
        for (int k = 0; k < 3; ++k) {
          for (int i = 0; i < 3; ++i) {
            lane_hessian(3 * a + i, 3 * b + k) = hessian_lanes.k[9 * p + i + 3 * k][t];
            lane_hessian(3 * b + k, 3 * a + i) = hessian_lanes.k[9 * p + i + 3 * k][t];
          }
        }
      }
      EXPECT_NEAR(lanes.energy[t], energy, 1e-12 * std::abs(energy)) << GetParam().name << " lane " << t;
      EXPECT_LE((lane_gradient - gradient).norm(), 1e-12 * gradient.norm())
          << GetParam().name << " lane " << t;
      EXPECT_LE((lane_hessian - hessian).norm(), 1e-12 * hessian.norm()) << GetParam().name << " lane " << t;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllMaterials, MaterialDerivatives,
                         ::testing::Values(Case{MaterialModel::stvk, "stvk"},
                                           Case{MaterialModel::neo_hookean, "neo_hookean"},
                                           Case{MaterialModel::corotated, "corotated"}),
                         [](const ::testing::TestParamInfo<Case>& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace fras::sim

namespace fras::sim {
namespace {

Mat3 principal(double s1, double s2, double s3) {
  // A fixed rotation so that the principal axes are not the coordinate axes.
  const Mat3 R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return R * Eigen::Vector3d(s1, s2, s3).asDiagonal() * R.transpose();
}

/// The element gradient and Hessian of `material` at x against central differences, and its
/// projected Hessian positive semi-definite.
void expect_derivatives_and_projection(const Material& material, const TetGeometry& geometry,
                                       const TetPositions& x) {
  double energy = 0.0;
  Vec12 gradient;
  Mat12 hessian, projected;
  material.element(geometry, x, &energy, &gradient, &hessian, false);
  material.element(geometry, x, nullptr, nullptr, &projected, true);
  const CentralDifferences fd = central_differences(material, geometry, x, 1e-9);
  EXPECT_LE((gradient - fd.gradient).norm(), 1e-6 * gradient.norm());
  EXPECT_LE((hessian - fd.hessian).norm(), 1e-6 * hessian.norm());
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat12>(projected).eigenvalues().minCoeff(),
            -1e-9 * projected.norm());
}

TEST(StVenantKirchhoffCollapse, LargeStretchHasNoUninvertedLateralEquilibriumWithoutTheBarrier) {
  // σ₁ = 2.7 (seen 10 mm from an AP at 17 mm lift): with E₁ > 1 + μ/λ the StVK energy decreases
  // monotonically as the lateral stretches shrink, over the whole range where the collapse
  // barrier is off (J ≥ Ĵ), so no uninverted equilibrium exists; the barrier then stops it.
  const Lame lame = lame_from_young(3e3, 0.45);
  StVenantKirchhoff stvk(lame);
  ASSERT_GT(0.5 * (2.7 * 2.7 - 1.0), 1.0 + lame.mu_pa / lame.lambda_pa);
  double previous = stvk.energy_density(principal(2.7, 1.0, 1.0));
  const double smallest = std::sqrt(StVenantKirchhoff::kCollapseJ / 2.7);
  for (double s = 0.98; s >= smallest; s -= 0.02) {
    const double e = stvk.energy_density(principal(2.7, s, s));
    EXPECT_LT(e, previous) << "lateral stretch " << s;
    previous = e;
  }
  EXPECT_GT(stvk.energy_density(principal(2.7, 0.03, 0.03)), previous);  // the barrier
  EXPECT_GT(stvk.energy_density(principal(2.7, 1e-3, 1e-3)), stvk.energy_density(principal(2.7, 0.03, 0.03)));
}

TEST(StVenantKirchhoffCollapse, BarrierGradientAndHessianMatchCentralDifferences) {
  const StVenantKirchhoff stvk(lame_from_young(3e3, 0.45));
  const TetPositions rest = rest_tet();
  const TetGeometry geometry = tet_geometry(rest);
  for (const Mat3& A : {principal(2.7, 0.3, 0.15), principal(1.5, 0.4, 0.2), principal(0.9, 0.5, 0.25)}) {
    const TetPositions x = A * rest;
    ASSERT_LT(A.determinant(), StVenantKirchhoff::kCollapseJ);
    double energy = 0.0;
    Vec12 gradient;
    Mat12 hessian;
    stvk.element(geometry, x, &energy, &gradient, &hessian, false);
    expect_derivatives_and_projection(stvk, geometry, x);
    double generic_energy = 0.0;
    Vec12 generic_gradient;
    Mat12 generic;
    stvk.Material::element(geometry, x, &generic_energy, &generic_gradient, &generic, false);
    EXPECT_NEAR(energy, generic_energy, 1e-12 * std::abs(generic_energy));
    EXPECT_LE((gradient - generic_gradient).norm(), 1e-12 * generic_gradient.norm());
    EXPECT_LE((hessian - generic).norm(), 1e-10 * hessian.norm());
  }
}

TEST(CorotatedCollapse, LargeStretchHasNoUninvertedLateralEquilibriumWithoutTheBarrier) {
  // Past σ₁ = 3 + 2μ/λ the corotated energy decreases monotonically as the lateral stretches
  // shrink over the whole range where the collapse barrier is off (J ≥ Ĵ); the barrier stops it.
  const Lame lame = lame_from_young(3e3, 0.45);
  const CorotatedLinear corotated(lame);
  const double s1 = 3.6;
  ASSERT_GT(s1, 3.0 + 2.0 * lame.mu_pa / lame.lambda_pa);
  double previous = corotated.energy_density(principal(s1, 1.0, 1.0));
  const double smallest = std::sqrt(StVenantKirchhoff::kCollapseJ / s1);
  for (double s = 0.98; s >= smallest; s -= 0.02) {
    const double e = corotated.energy_density(principal(s1, s, s));
    EXPECT_LT(e, previous) << "lateral stretch " << s;
    previous = e;
  }
  // The barrier (logarithmic in J) turns it back up before the element collapses.
  EXPECT_GT(corotated.energy_density(principal(s1, 1e-4, 1e-4)), previous);
}

TEST(CorotatedProjection, ClosedFormIsTheNineByNineEigenvalueClamp) {
  // The element routine clamps the twist eigenvalues in closed form (material.hpp); the generic
  // path clamps the eigenvalues of the 9 × 9 ∂P/∂F numerically: the same matrix, on deformations
  // with and without compression (where it differs from the exact Hessian).
  const CorotatedLinear corotated(lame_from_young(3e3, 0.45));
  const TetPositions rest = rest_tet();
  const TetGeometry geometry = tet_geometry(rest);
  std::mt19937 rng(31);
  int clamped = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const TetPositions x = random_deformation(rng, rest);
    if (deformation_gradient(geometry, x).determinant() <= 0.05) continue;
    Mat12 exact, projected, generic;
    corotated.element(geometry, x, nullptr, nullptr, &exact, false);
    corotated.element(geometry, x, nullptr, nullptr, &projected, true);
    corotated.Material::element(geometry, x, nullptr, nullptr, &generic, true);
    EXPECT_LE((projected - generic).norm(), 1e-9 * generic.norm()) << "trial " << trial;
    if ((projected - exact).norm() > 1e-6 * exact.norm()) ++clamped;
  }
  EXPECT_GT(clamped, 5) << "the test deformations should need the clamp";
}

TEST(CorotatedCollapse, BarrierGradientAndHessianMatchCentralDifferences) {
  const CorotatedLinear corotated(lame_from_young(3e3, 0.45));
  const TetPositions rest = rest_tet();
  const TetGeometry geometry = tet_geometry(rest);
  for (const Mat3& A : {principal(3.6, 0.2, 0.15), principal(1.5, 0.4, 0.2), principal(0.9, 0.5, 0.25)}) {
    ASSERT_LT(A.determinant(), StVenantKirchhoff::kCollapseJ);
    expect_derivatives_and_projection(corotated, geometry, A * rest);
  }
}

}  // namespace
}  // namespace fras::sim
