// Finite-difference checks of the global incremental potential (simulation.hpp): its gradient
// against central differences of E, and its Newton matrix against central differences of the
// gradient, with every term acting: elastic, gravity, the support barrier, AP and grasp springs,
// and implicit Euler's inertia.

#include "sim/mesh/mesh.hpp"
#include "sim/simulation.hpp"
#include "sim_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace fras::sim {
namespace {

using test_support::small_config;

/// d̂ of the 20 × 20 × 5 mm box (SupportBarrier), mm.
const double kLayerMm = 1e-3 * std::sqrt(20.0 * 20.0 * 2 + 5.0 * 5.0);

/// The rest positions moved by up to ±amplitude_mm per coordinate (seeded), the bottom nodes kept
/// inside the support's contact layer (above the barrier's singularity) so that every term acts.
std::vector<Vec3> perturbed(const TetMesh& mesh, double amplitude_mm, double layer_mm) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> x = mesh.rest_mm;
  for (Vec3& p : x) p += amplitude_mm * Vec3(u(rng), u(rng), u(rng));
  for (int v : mesh.bottom_nodes)
    x[static_cast<std::size_t>(v)].z() = layer_mm * (0.3 + 0.3 * (1.0 + u(rng)));
  return x;
}

/// Central differences of E against the gradient, and of the gradient against the Newton matrix
/// (less its Hessian-only regularisation), over every free dof; h in mm.
void expect_derivatives_match(TissueSimulation& s, const std::vector<Vec3>& x, double h_mm) {
  const PotentialProbe at = s.probe_potential(x);
  ASSERT_TRUE(at.valid);
  const auto nf = static_cast<Eigen::Index>(at.free_dofs.size());
  ASSERT_GT(nf, 0);
  const double h_m = h_mm * 1e-3;
  double gradient_scale = 0.0;
  for (int dof : at.free_dofs) gradient_scale = std::max(gradient_scale, std::abs(at.gradient_n(dof)));
  const double hessian_scale = at.free_hessian_n_m.cwiseAbs().maxCoeff();
  for (Eigen::Index q = 0; q < nf; ++q) {
    const int dof = at.free_dofs[static_cast<std::size_t>(q)];
    std::vector<Vec3> plus = x, minus = x;
    plus[static_cast<std::size_t>(dof / 3)](dof % 3) += h_mm;
    minus[static_cast<std::size_t>(dof / 3)](dof % 3) -= h_mm;
    const PotentialProbe p = s.probe_potential(plus, false), m = s.probe_potential(minus, false);
    ASSERT_TRUE(p.valid && m.valid) << "dof " << dof;
    const double fd_gradient = (p.energy_j - m.energy_j) / (2.0 * h_m);
    EXPECT_NEAR(fd_gradient, at.gradient_n(dof), 1e-6 * gradient_scale) << "gradient, dof " << dof;
    for (Eigen::Index r = 0; r < nf; ++r) {
      const int row = at.free_dofs[static_cast<std::size_t>(r)];
      const double fd = (p.gradient_n(row) - m.gradient_n(row)) / (2.0 * h_m);
      const double assembled = at.free_hessian_n_m(r, q) - (r == q ? at.regularisation_n_m(r) : 0.0);
      ASSERT_NEAR(fd, assembled, 1e-6 * hessian_scale) << "Hessian (" << row << ", " << dof << ")";
    }
  }
}

TEST(PotentialDerivatives, SpringApsAndSpringGraspMatchFiniteDifferences) {
  Config c = small_config(20.0, 20.0);
  c.attachments.model = AttachmentModel::spring;
  c.attachments.spring_stiffness_n_m = 50.0;
  c.grasp.model = GraspModel::spring;
  c.grasp.spring_stiffness_n_m = 20.0;
  const TetMesh mesh = make_box_mesh(c.tissue);
  TissueSimulation s(c, mesh, {{Vec3(-10, -10, 0), 5.0}});
  ASSERT_GT(s.grasp(Arm::psm1, Vec3(5, 5, 5)), 0);
  // The anchors follow the tip 2 mm up and 1 mm sideways, so every spring is stretched.
  s.step({Vec3(6, 5, 7), Vec3::Zero()});
  const std::vector<Vec3> x = perturbed(mesh, 0.2, kLayerMm);
  EXPECT_EQ(s.free_dofs(), 3 * mesh.node_count()) << "spring-held nodes are unknowns";
  expect_derivatives_match(s, x, 1e-6);
}

TEST(PotentialDerivatives, DefaultModelsMatchFiniteDifferences) {
  const Config c = small_config(20.0, 20.0);
  const TetMesh mesh = make_box_mesh(c.tissue);
  TissueSimulation s(c, mesh, {{Vec3(-10, -10, 0), 5.0}});
  ASSERT_GT(s.grasp(Arm::psm1, Vec3(5, 5, 5)), 0);
  expect_derivatives_match(s, perturbed(mesh, 0.2, kLayerMm), 1e-6);
}

TEST(PotentialDerivatives, InertiaOfImplicitEulerMatchesFiniteDifferences) {
  // solver.dynamic: after a step the potential has the inertia term m/(2Δt²)|x − x̃|² of the next.
  Config c = small_config(20.0, 20.0);
  c.solver.dynamic = true;
  c.solver.dt_s = 0.01;
  const TetMesh mesh = make_box_mesh(c.tissue);
  TissueSimulation s(c, mesh, {{Vec3(-10, -10, 0), 5.0}});
  ASSERT_TRUE(s.step({Vec3::Zero(), Vec3::Zero()}).solved);
  expect_derivatives_match(s, perturbed(mesh, 0.2, kLayerMm), 1e-6);
}

TEST(PotentialDerivatives, ThreadedAssemblyGivesTheSameDerivatives) {
  Config c = small_config(30.0, 30.0);
  c.tissue.element_mm = 2.5;  // 1 728 tets: two assembly threads
  const TetMesh mesh = make_box_mesh(c.tissue);
  TissueSimulation single(c, mesh, {{Vec3(-10, -10, 0), 5.0}});
  c.solver.threads = 2;
  TissueSimulation threaded(c, mesh, {{Vec3(-10, -10, 0), 5.0}});
  const double layer_mm = 1e-3 * std::sqrt(30.0 * 30.0 * 2 + 5.0 * 5.0);
  const std::vector<Vec3> x = perturbed(mesh, 0.2, layer_mm);
  const PotentialProbe a = single.probe_potential(x), b = threaded.probe_potential(x);
  ASSERT_TRUE(a.valid && b.valid);
  EXPECT_NEAR(a.energy_j, b.energy_j, 1e-12 * std::abs(a.energy_j));
  EXPECT_LE((a.gradient_n - b.gradient_n).lpNorm<Eigen::Infinity>(),
            1e-12 * a.gradient_n.lpNorm<Eigen::Infinity>());
  EXPECT_LE((a.free_hessian_n_m - b.free_hessian_n_m).lpNorm<Eigen::Infinity>(),
            1e-12 * a.free_hessian_n_m.lpNorm<Eigen::Infinity>());
}

}  // namespace
}  // namespace fras::sim
