// The FE tissue simulation: patch test, small-strain cantilever, static balance, grasp forces
// near and far from APs, support contact, robustness and outputs.

#include "sim/simulation.hpp"
#include "core/errors.hpp"
#include "sim/material/material.hpp"
#include "sim/mesh/mesh.hpp"
#include "sim/mesh/mesh_io.hpp"
#include "sim/vtk_series.hpp"
#include "sim_test_support.hpp"
#include "test_temp.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

namespace fras::sim {
namespace {

using test_support::lowest_z_mm;
using test_support::small_config;

namespace fs = std::filesystem;

constexpr double kSupportTolerance_mm = 0.01;  // no node below z = 0 by more than this

/// Lifts `arm` from `tip` by `height_mm` in 1 mm ticks; returns the last tick.
TickResult lift(TissueSimulation& s, Arm arm, const Vec3& tip, double height_mm) {
  std::array<Vec3, 2> tips{tip, tip};
  TickResult r;
  for (int k = 1; k <= static_cast<int>(height_mm); ++k) {
    tips[static_cast<std::size_t>(arm_index(arm))] = tip + Vec3(0, 0, k);
    r = s.step(tips);
    EXPECT_GE(lowest_z_mm(s), -kSupportTolerance_mm) << "tick " << s.tick();
  }
  return r;
}

TEST(PatchTest, AffineDeformationGivesUniformStressAndZeroInteriorResidual) {
  TissueConfig t;
  t.size_mm = {20.0, 20.0, 10.0};
  t.layers = 2;
  const TetMesh mesh = make_box_mesh(t);
  Mat3 A;
  A << 1.10, 0.05, -0.02, 0.03, 0.95, 0.04, -0.01, 0.02, 1.05;
  const auto material = make_material(MaterialModel::stvk, lame_from_young(3e3, 0.45));
  std::vector<Eigen::Vector3d> force(mesh.rest_mm.size(), Eigen::Vector3d::Zero());
  const Mat3 expected = material->stress(A);
  for (const auto& tet : mesh.tets) {
    TetPositions rest, x;
    for (int a = 0; a < 4; ++a) {
      rest.col(a) = mesh.rest_mm[tet[a]] * 1e-3;
      x.col(a) = A * rest.col(a);
    }
    const TetGeometry g = tet_geometry(rest);
    EXPECT_LE((material->stress(deformation_gradient(g, x)) - expected).norm(), 1e-9 * expected.norm());
    Vec12 gradient;
    material->element(g, x, nullptr, &gradient, nullptr, false);
    for (int a = 0; a < 4; ++a) force[tet[a]] += gradient.segment<3>(3 * a);
  }
  double boundary_max = 0.0;
  for (std::size_t i = 0; i < mesh.rest_mm.size(); ++i) {
    const Vec3& p = mesh.rest_mm[i];
    const bool interior =
        std::abs(p.x()) < 10 - 1e-9 && std::abs(p.y()) < 10 - 1e-9 && p.z() > 1e-9 && p.z() < 10 - 1e-9;
    if (interior) {
      EXPECT_LE(force[i].norm(), 1e-12) << "interior node " << i;
    } else {
      boundary_max = std::max(boundary_max, force[i].norm());
    }
  }
  EXPECT_GT(boundary_max, 1e-6);  // the boundary carries the traction
}

TEST(StaticBalance, SupportAndApReactionsSumToTheWeight) {
  const Config c = small_config();
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-10, -10, 0), 5.0}, {Vec3(12, 8, 0), 5.0}});
  ASSERT_FALSE(s.attachment_nodes().empty());
  const TickResult r = s.step({Vec3::Zero(), Vec3::Zero()});
  ASSERT_TRUE(r.solved);
  double support = 0.0, aps = 0.0;
  for (const auto& f : s.support_forces_n()) support += f.z();
  for (int v : s.attachment_nodes()) aps += s.reaction_forces_n()[v].z();
  const double weight = 1000.0 * 9.81 * 40e-3 * 40e-3 * 5e-3;
  EXPECT_NEAR(s.weight_n(), weight, 1e-12);
  EXPECT_NEAR(support + aps, weight, 0.005 * weight) << "support " << support << " N, APs " << aps << " N";
  EXPECT_GT(support, 0.5 * weight);  // most of it rests on the support
  EXPECT_GE(lowest_z_mm(s), -kSupportTolerance_mm);
}

TEST(StaticBalance, RestingTissueLiesInTheContactLayer) {
  // The support barrier acts within d̂ = 1e-3 of the rest bounding-box diagonal of the plane
  // (simulation.hpp): resting tissue floats in that layer, never below z = −5 µm.
  Config c;
  c.solver.threads = 1;
  const TetMesh mesh = make_box_mesh(c.tissue);
  const double gap_mm = 1e-3 * std::sqrt(100.0 * 100.0 + 120.0 * 120.0 + 5.0 * 5.0);
  TissueSimulation s(c, mesh, {{Vec3(-35, -45, 0), 5.0}, {Vec3(35, 45, 0), 5.0}});
  ASSERT_TRUE(s.step({Vec3::Zero(), Vec3::Zero()}).solved);
  const auto p = s.positions_mm();
  double low = 1e300, high = -1e300;
  for (int v : mesh.bottom_nodes) {
    if (std::find(s.attachment_nodes().begin(), s.attachment_nodes().end(), v) != s.attachment_nodes().end())
      continue;
    low = std::min(low, p[static_cast<std::size_t>(v)].z());
    high = std::max(high, p[static_cast<std::size_t>(v)].z());
  }
  EXPECT_GE(low, -0.005);
  EXPECT_LT(high, gap_mm);
  EXPECT_GT(high, 0.0) << "the barrier carries the tissue above the plane";
}

TEST(StaticBalance, SettlingWithoutAttachmentsDoesNotSlide) {
  // Without APs or a grasp, sliding and turning on the frictionless support cost no energy; the
  // tissue compresses under its weight (~1.6 %) and spreads by Poisson (~0.4 mm at the edges) but
  // does not move as a whole. Inexact Newton steps used to slide it 8–16 mm (solver-dependent).
  Config c;
  c.solver.threads = 1;
  const TetMesh mesh = make_box_mesh(c.tissue);
  TissueSimulation s(c, mesh, {});
  ASSERT_TRUE(s.step({Vec3::Zero(), Vec3::Zero()}).solved);
  const auto p = s.positions_mm();
  double spread = 0.0, centre = 1e300;
  for (std::size_t v = 0; v < p.size(); ++v) {
    const Vec3& rest = mesh.rest_mm[v];
    const double moved = std::hypot(p[v].x() - rest.x(), p[v].y() - rest.y());
    spread = std::max(spread, moved);
    if (std::hypot(rest.x(), rest.y()) < 1e-9) centre = std::min(centre, moved);
  }
  EXPECT_LT(centre, 0.01) << "the node columns at the centre, in-plane, mm";
  EXPECT_LT(spread, 1.0) << "the largest in-plane displacement, mm";
}

TEST(Prepare, SettlesAndAnalysesAGraspAheadOfTheStepWithTheSameResult) {
  // prepare() moves work ahead of step() without changing what step() computes: the rest state
  // before the first tick, the new pattern's analysis after a grasp.
  const Config c = small_config(40.0, 40.0);
  const std::array<Vec3, 2> rest{Vec3(0, 0, 40), Vec3(0, 0, 40)};
  const std::array<Vec3, 2> lift{Vec3(0, 0, 8), Vec3(0, 0, 40)};
  TissueSimulation plain(c, make_box_mesh(c.tissue), {});
  TissueSimulation prepared(c, make_box_mesh(c.tissue), {});
  ASSERT_TRUE(plain.step(rest).solved);
  prepared.prepare();
  EXPECT_EQ(prepared.tick(), 0);  // the settle is not a tick
  EXPECT_EQ(prepared.positions_mm(), plain.positions_mm());
  EXPECT_EQ(prepared.step(rest).newton_iterations, 0);  // nothing left to solve
  ASSERT_GT(plain.grasp(Arm::psm1, Vec3(0, 0, 5)), 0);
  ASSERT_GT(prepared.grasp(Arm::psm1, Vec3(0, 0, 5)), 0);
  const double before = prepared.factor_nonzeros();
  prepared.prepare();
  EXPECT_NE(prepared.factor_nonzeros(), before);  // the grasped dofs left the factor
  const TickResult a = plain.step(lift);
  const TickResult b = prepared.step(lift);
  ASSERT_TRUE(a.solved && b.solved);
  EXPECT_EQ(prepared.positions_mm(), plain.positions_mm());
  EXPECT_EQ(b.tool_force_n[0], a.tool_force_n[0]);
}

TEST(StaticBalance, HangingFromOneGraspToolForceEqualsTheWeight) {
  Config c = small_config(20.0, 20.0);
  c.tissue.support = false;
  TissueSimulation s(c, make_box_mesh(c.tissue), {});
  ASSERT_GT(s.grasp(Arm::psm2, Vec3(0, 0, 5)), 0);
  const TickResult r = s.step({Vec3(0, 0, 5), Vec3(0, 0, 5)});
  ASSERT_TRUE(r.solved);
  const double weight = s.weight_n();
  EXPECT_NEAR(r.tool_force_n[1], weight, 0.005 * weight);
  EXPECT_NEAR(r.tool_force_vec_n[1].z(), weight, 0.005 * weight);  // pulls up
  EXPECT_EQ(r.tool_force_n[0], 0.0);
  EXPECT_LT(lowest_z_mm(s), -0.3);  // the unsupported 3 kPa sheet hangs (0.8 mm at its corners)
}

/// The sheet of HangingFromOneGraspToolForceEqualsTheWeight with `material`: the tool force over
/// the weight, and the lowest point (mm).
std::pair<double, double> hanging_sheet(MaterialModel material) {
  Config c = small_config(20.0, 20.0);
  c.tissue.support = false;
  c.tissue.material = material;
  TissueSimulation s(c, make_box_mesh(c.tissue), {});
  EXPECT_GT(s.grasp(Arm::psm2, Vec3(0, 0, 5)), 0);
  const TickResult r = s.step({Vec3(0, 0, 5), Vec3(0, 0, 5)});
  EXPECT_TRUE(r.solved);
  return {r.tool_force_n[1] / s.weight_n(), lowest_z_mm(s)};
}

/// Every material through the solver (the material tests check their kernels): the hanging sheet
/// carries its weight and sags as StVK does (the same E and ν) to within 5 %: its strains are small
/// but for the few elements under the point grasp, where the laws differ at second order (measured:
/// Neo-Hookean 3.3 %, corotated 2.1 % more sag than StVK's 0.80 mm); a wrong modulus would move it
/// by tens of per cent. The lift next to an AP stretches the elements at the disc's edge past
/// σ = 3.2, where corotated elasticity (like StVK) has no uninverted equilibrium without the collapse
/// barrier (material.hpp).
class MaterialSolve : public ::testing::TestWithParam<MaterialModel> {};

TEST_P(MaterialSolve, HangingSheetCarriesItsWeightAndSagsLikeStvk) {
  const auto [ratio, low] = hanging_sheet(GetParam());
  const auto [stvk_ratio, stvk_low] = hanging_sheet(MaterialModel::stvk);
  EXPECT_NEAR(ratio, 1.0, 0.005);
  EXPECT_NEAR(stvk_ratio, 1.0, 0.005);
  EXPECT_LT(low, -0.3);
  EXPECT_NEAR(low, stvk_low, 0.05 * std::abs(stvk_low))
      << "lowest point " << low << " mm against StVK's " << stvk_low << " mm";
}

TEST_P(MaterialSolve, LiftNextToAnApIsSolvedAboveTheSupport) {
  Config c = small_config();
  c.tissue.material = GetParam();
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-10, 0, 0), 5.0}});
  s.step({Vec3::Zero(), Vec3::Zero()});
  ASSERT_GT(s.grasp(Arm::psm1, Vec3(0, 0, 5)), 0);
  double previous = 0.0;
  for (int k = 1; k <= 12; ++k) {
    const TickResult r = s.step({Vec3(0, 0, 5 + k), Vec3::Zero()});
    ASSERT_TRUE(r.solved) << "lift " << k << " mm";
    EXPECT_GT(r.tool_force_n[0], previous) << "lift " << k << " mm";  // the AP holds the flap down
    previous = r.tool_force_n[0];
    EXPECT_GE(lowest_z_mm(s), -kSupportTolerance_mm);
  }
}

INSTANTIATE_TEST_SUITE_P(AllMaterials, MaterialSolve,
                         ::testing::Values(MaterialModel::stvk, MaterialModel::neo_hookean,
                                           MaterialModel::corotated));

/// Implicit Euler (solver.dynamic): the sheet let go flat from a grasp first accelerates (the tool
/// carries less than its weight), then swings and, damped by the scheme, settles to the static
/// force and shape. Δt = 2 ms against the sheet's ~60 ms period (ω ≈ √(g / 0.8 mm)): the fall in
/// the first step (g Δt² = 0.04 mm) is small beside the 0.8 mm sag, and the swing decays by ~2 %
/// per step.
TEST(Dynamics, HangingSheetFallsThenSettlesToItsWeight) {
  Config c = small_config(20.0, 20.0);
  c.tissue.support = false;
  c.solver.dynamic = true;
  c.solver.dt_s = 0.002;
  TissueSimulation s(c, make_box_mesh(c.tissue), {});
  ASSERT_GT(s.grasp(Arm::psm2, Vec3(0, 0, 5)), 0);
  const double weight = s.weight_n();
  std::vector<double> force;
  for (int k = 0; k < 300; ++k) {
    const TickResult r = s.step({Vec3(0, 0, 5), Vec3(0, 0, 5)});
    ASSERT_TRUE(r.solved) << "step " << k;
    force.push_back(r.tool_force_n[1]);
  }
  EXPECT_LT(force.front(), 0.5 * weight) << "the first step should still be falling";
  EXPECT_GT(*std::max_element(force.begin(), force.end()), 1.0 * weight) << "the swing overshoots";
  EXPECT_NEAR(force.back(), weight, 0.01 * weight);
  const auto [static_ratio, static_low] = hanging_sheet(MaterialModel::stvk);
  EXPECT_NEAR(lowest_z_mm(s), static_low, 0.02 * std::abs(static_low));
}

TEST(Grasp, CapturesNodesWithinTheRadiusAndFollowsTheTip) {
  const Config c = small_config();
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-15, -15, 0), 5.0}});
  s.step({Vec3::Zero(), Vec3::Zero()});
  const int captured = s.grasp(Arm::psm1, Vec3(0, 0, 5));
  EXPECT_EQ(captured, 7);  // the node under the tip, its 4 top neighbours, 1 below, 1 at the bottom
  const std::vector<Vec3> before = s.positions_mm();
  const TickResult r = s.step({Vec3(1, 2, 8), Vec3::Zero()});
  ASSERT_TRUE(r.solved);
  for (int v : s.grasped_nodes(Arm::psm1)) {
    EXPECT_LE((s.position_mm(v) - before[v] - Vec3(1, 2, 3)).norm(), 1e-9);
  }
  EXPECT_GT(r.tool_force_n[0], 0.0);
  EXPECT_GT(r.tool_force_vec_n[0].z(), 0.0);
}

TEST(Grasp, CapturingNoNodeIsReportedNotAnError) {
  const Config c = small_config();
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-15, -15, 0), 5.0}});
  s.step({Vec3::Zero(), Vec3::Zero()});
  EXPECT_EQ(s.grasp(Arm::psm2, Vec3(0, 0, 40)), 0);
  EXPECT_FALSE(s.grasping(Arm::psm2));
  const TickResult r = s.step({Vec3::Zero(), Vec3(0, 0, 45)});
  EXPECT_EQ(r.tool_force_n[1], 0.0);
}

TEST(Grasp, ReleaseLetsTheTissueFallBack) {
  const Config c = small_config();
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-15, -15, 0), 5.0}});
  s.step({Vec3::Zero(), Vec3::Zero()});
  ASSERT_GT(s.grasp(Arm::psm1, Vec3(5, 5, 5)), 0);
  lift(s, Arm::psm1, Vec3(5, 5, 5), 5);
  double high = 0.0;
  for (const auto& p : s.positions_mm()) high = std::max(high, p.z());
  EXPECT_GT(high, 9.0);
  s.release(Arm::psm1);
  const TickResult r = s.step({Vec3(5, 5, 10), Vec3::Zero()});
  EXPECT_TRUE(r.solved);
  EXPECT_EQ(r.tool_force_n[0], 0.0);
  high = 0.0;
  for (const auto& p : s.positions_mm()) high = std::max(high, p.z());
  EXPECT_LT(high, 5.1);
  EXPECT_GE(lowest_z_mm(s), -kSupportTolerance_mm);
}

TEST(Step, UnchangedTickReturnsThePreviousSolutionAtOnce) {
  const Config c = small_config();
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-15, -15, 0), 5.0}});
  s.step({Vec3::Zero(), Vec3::Zero()});
  s.grasp(Arm::psm1, Vec3(0, 0, 5));
  const TickResult moved = s.step({Vec3(0, 0, 7), Vec3::Zero()});
  const TickResult still = s.step({Vec3(0, 0, 7), Vec3(3, 3, 3)});  // psm2 holds nothing
  EXPECT_TRUE(moved.solved);
  EXPECT_FALSE(still.solved);
  EXPECT_EQ(still.newton_iterations, 0);
  EXPECT_EQ(still.tool_force_n[0], moved.tool_force_n[0]);
  EXPECT_FALSE(s.last_result().solved);
}

TEST(Step, MidLiftTicksConvergeInAFewNewtonIterations) {
  // The solver's quality, not its speed: on the bench's lift (1 mm per tick, centre grasp, APs
  // far away) inexact Newton with the lagged factor, PCG and the lazily assembled Hessian takes
  // ~4 iterations and ~0.4 factorisations per tick. A Newton matrix that is not (close to) the
  // Hessian, or a preconditioner that is not its factor, shows here as many more.
  Config c;
  c.solver.threads = 1;
  TissueSimulation s(c, make_box_mesh(c.tissue),
                     {{Vec3(-35, -45, 0), 5.0}, {Vec3(35, 45, 0), 5.0}, {Vec3(-35, 45, 0), 5.0}});
  s.step({Vec3(0, 0, 5), Vec3(0, 0, 5)});
  ASSERT_GT(s.grasp(Arm::psm1, Vec3(0, 0, 5)), 0);
  int iterations = 0, factorizations = 0, ticks = 0;
  for (int h = 1; h <= 15; ++h) {
    const TickResult r = s.step({Vec3(0, 0, 5 + h), Vec3(0, 0, 5)});
    ASSERT_TRUE(r.solved) << "lift " << h << " mm";
    EXPECT_EQ(r.halvings, 0) << "lift " << h << " mm";
    if (h <= 5) continue;  // the first ticks build the predictor's history
    iterations += r.newton_iterations;
    factorizations += r.factorizations;
    ++ticks;
  }
  EXPECT_LE(iterations, 5 * ticks);
  EXPECT_LE(factorizations, ticks);
}

TEST(Step, LargeIncrementIsHalvedOrFailsNamingTheTick) {
  // A 35 mm sideways jump of the grasp in one tick (elements are 5 mm) inverts elements next to
  // the grasped nodes, even with the free nodes following the grasp by the linearised response (a
  // jump of up to ~28 mm solves whole), unless the increment is split.
  Config c = small_config();
  c.solver.max_halvings = 0;
  TissueSimulation strict(c, make_box_mesh(c.tissue), {{Vec3(-15, -15, 0), 5.0}});
  strict.step({Vec3::Zero(), Vec3::Zero()});
  strict.grasp(Arm::psm1, Vec3(5, 5, 5));
  try {
    strict.step({Vec3(40, 5, 5), Vec3::Zero()});
    FAIL() << "a 35 mm jump without halving should fail";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("tick 2"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(strict.positions_mm()[0].allFinite());  // the state is restored, not NaN
  c.solver.max_halvings = 8;
  TissueSimulation halving(c, make_box_mesh(c.tissue), {{Vec3(-15, -15, 0), 5.0}});
  halving.step({Vec3::Zero(), Vec3::Zero()});
  halving.grasp(Arm::psm1, Vec3(5, 5, 5));
  const TickResult r = halving.step({Vec3(40, 5, 5), Vec3::Zero()});
  EXPECT_TRUE(r.solved);
  EXPECT_GT(r.halvings, 0);
  EXPECT_TRUE(std::isfinite(r.tool_force_n[0]));
  EXPECT_GE(lowest_z_mm(halving), -kSupportTolerance_mm);
}

TEST(Step, MshAndVtuMeshesGiveTheSameResult) {
  const Config c = small_config();
  const TetMesh box = make_box_mesh(c.tissue);
  const fs::path dir = fras::test::temp_path("fras_sim_test");
  fs::create_directories(dir);
  write_msh(box, dir / "tissue.msh", true);
  write_vtu(box, dir / "tissue.vtu");
  std::array<double, 2> force{};
  std::array<std::vector<Vec3>, 2> positions;
  int k = 0;
  for (const char* file : {"tissue.msh", "tissue.vtu"}) {
    TissueSimulation s(c, read_mesh(dir / file), {{Vec3(-15, -15, 0), 5.0}});
    s.step({Vec3::Zero(), Vec3::Zero()});
    s.grasp(Arm::psm1, Vec3(5, 0, 5));
    force[k] = lift(s, Arm::psm1, Vec3(5, 0, 5), 4).tool_force_n[0];
    positions[k++] = s.positions_mm();
  }
  EXPECT_GT(force[0], 0.0);
  EXPECT_NEAR(force[0], force[1], 1e-9 * force[0]);
  for (std::size_t i = 0; i < positions[0].size(); ++i)
    EXPECT_LE((positions[0][i] - positions[1][i]).norm(), 1e-9);
}

TEST(Step, ThreadedAssemblyMatchesSingleThreaded) {
  Config c = small_config();
  std::array<double, 2> force{};
  for (int threads : {1, 2}) {
    c.solver.threads = threads;
    TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-15, -15, 0), 5.0}});
    s.step({Vec3::Zero(), Vec3::Zero()});
    s.grasp(Arm::psm1, Vec3(5, 0, 5));
    force[static_cast<std::size_t>(threads - 1)] = lift(s, Arm::psm1, Vec3(5, 0, 5), 3).tool_force_n[0];
  }
  EXPECT_NEAR(force[0], force[1], 1e-6 * force[0]);
}

TEST(Observe, FillsTheTissueObservation) {
  const Config c = small_config();
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-15, -15, 0), 4.0}});
  s.step({Vec3::Zero(), Vec3::Zero()});
  s.grasp(Arm::psm2, Vec3(0, 0, 5));
  const TickResult r = s.step({Vec3::Zero(), Vec3(0, 0, 7)});
  const TissueObservation o = s.observe(Vec3(10, 10, 0));
  EXPECT_EQ(o.top_points_mm.size(), s.top_nodes().size());
  EXPECT_EQ(o.rest_top_points_mm.size(), s.top_nodes().size());
  EXPECT_EQ(o.tissue_points_mm.size(), s.rest_positions_mm().size());
  ASSERT_EQ(o.attachment_points_mm.size(), 1u);
  EXPECT_EQ(o.attachment_radius_mm, 4.0);
  EXPECT_EQ(o.roi_mm, Vec3(10, 10, 0));
  EXPECT_EQ(o.tool_force_n[1], r.tool_force_n[1]);
  EXPECT_EQ(o.max_node_force_n, r.max_node_force_n);
  EXPECT_EQ(o.grasped_nodes[1], static_cast<int>(s.grasped_nodes(Arm::psm2).size()));
  EXPECT_DOUBLE_EQ(o.x_min_mm, -20.0);
  EXPECT_DOUBLE_EQ(o.y_max_mm, 20.0);
}

TEST(VtkSeries, WritesOneVtuPerTickAndAPvdListingThem) {
  const Config c = small_config(20.0, 20.0);
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-5, -5, 0), 5.0}});
  const fs::path dir = fras::test::temp_path("fras_sim_vtk_test");
  fs::remove_all(dir);
  VtkSeriesWriter writer(dir);
  s.step({Vec3::Zero(), Vec3::Zero()});
  writer.write(s, 0.0);
  s.grasp(Arm::psm1, Vec3(5, 5, 5));
  s.step({Vec3(5, 5, 6), Vec3::Zero()});
  const fs::path second = writer.write(s, 0.05);
  EXPECT_TRUE(fs::exists(dir / "tissue_00000.vtu"));
  EXPECT_TRUE(fs::exists(second));
  std::ifstream pvd(writer.pvd_path());
  const std::string text((std::istreambuf_iterator<char>(pvd)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("tissue_00001.vtu"), std::string::npos);
  std::ifstream vtu(second);
  const std::string body((std::istreambuf_iterator<char>(vtu)), std::istreambuf_iterator<char>());
  for (const char* field : {"displacement_mm", "reaction_force_N", "support_force_N", "node_kind"}) {
    EXPECT_NE(body.find(field), std::string::npos) << field;
  }
  // The series is itself a readable tetrahedral mesh.
  EXPECT_EQ(read_mesh(second).tet_count(), s.mesh().tet_count());
}

// ---- heavy physics (skipped under ASan) ------------------------------------------------------

TEST(GraspForceSlow, NearAnApIsMuchLargerThanFarFromEveryAp) {
  // Default tissue and mesh. One AP disc at (−30, −40); the near grasp is 10 mm from the disc
  // edge (15 mm from its centre), the far grasp 60 mm or more from every disc. Compared at
  // 20 mm lift; the near grasp then goes on to 50 mm (the nolimit scenario's pull),
  // which must converge at every tick: StVK's lateral collapse under the strip's large stretch
  // is stopped by the collapse barrier (material.hpp).
  Config c;
  c.solver.threads = 1;
  const std::vector<AttachmentDisc> discs{{Vec3(-30, -40, 0), 5.0}, {Vec3(40, 50, 0), 5.0}};
  std::array<double, 2> force{};
  const std::array<Vec3, 2> grasps{Vec3(-15, -40, 5), Vec3(30, -15, 5)};
  for (std::size_t k = 0; k < 2; ++k) {
    for (const auto& d : discs) {
      const double gap =
          std::hypot(grasps[k].x() - d.centre_mm.x(), grasps[k].y() - d.centre_mm.y()) - d.radius_mm;
      EXPECT_GE(gap, k == 0 ? 10.0 - 1e-9 : 60.0);
    }
    TissueSimulation s(c, make_box_mesh(c.tissue), discs);
    s.step({Vec3::Zero(), Vec3::Zero()});
    ASSERT_GT(s.grasp(Arm::psm1, grasps[k]), 0);
    const TickResult r = lift(s, Arm::psm1, grasps[k], 20);
    EXPECT_LE(r.residual, c.solver.tolerance * 100.0);
    force[k] = r.tool_force_n[0];
    if (k == 0) {
      std::array<Vec3, 2> tips{grasps[k], grasps[k]};
      double previous = force[k];
      for (int h = 21; h <= 50; ++h) {
        tips[0] = grasps[k] + Vec3(0, 0, h);
        const TickResult t = s.step(tips);  // throws SimulationError if no equilibrium
        ASSERT_TRUE(t.solved);
        EXPECT_GT(t.tool_force_n[0], previous) << h << " mm";  // stiffening, monotone
        previous = t.tool_force_n[0];
        EXPECT_GE(lowest_z_mm(s), -kSupportTolerance_mm) << h << " mm";
      }
      std::printf("[ figures  ] near-AP tool force at 50 mm lift: %.3f N\n", previous);
    }
  }
  std::printf(
      "[ figures  ] tool force at 20 mm lift: %.4f N near an AP, %.4f N far from APs (weight 0.5886 N)\n",
      force[0], force[1]);
  EXPECT_GT(force[0], 5.0 * force[1]);
}

TEST(CantileverSlow, GravitySagMatchesEulerBernoulliWithinFivePercent) {
  // Strip L × b × h = 100 × 5 × 5 mm, E = 100 MPa (small strain: tip sag ≈ 0.6 % of L), ν = 0.3,
  // clamped at x = −50 mm, no support. Mesh: 0.5 mm cells (200 × 10 × 10), 6 Kuhn tets each =
  // 120 000 tets, 24 321 nodes (linear tets lock in bending: 1 mm cells give 15 % too little sag).
  // Euler–Bernoulli: δ = q L⁴ / (8 E I), q = ρ g b h, I = b h³ / 12.
  Config c;
  c.solver.threads = 1;
  c.tissue.size_mm = {100.0, 5.0, 5.0};
  c.tissue.element_mm = 0.5;
  c.tissue.layers = 10;
  c.tissue.young_modulus_kpa = 1e5;
  c.tissue.poisson_ratio = 0.3;
  c.tissue.support = false;
  const TetMesh mesh = make_box_mesh(c.tissue);
  std::vector<int> clamped, tip;
  for (int i = 0; i < mesh.node_count(); ++i) {
    if (mesh.rest_mm[i].x() < -50.0 + 1e-9) clamped.push_back(i);
    if (mesh.rest_mm[i].x() > 50.0 - 1e-9) tip.push_back(i);
  }
  TissueSimulation s(c, mesh, {});
  s.fix_nodes(clamped);
  ASSERT_TRUE(s.step({Vec3::Zero(), Vec3::Zero()}).solved);
  double sag_mm = 0.0;
  for (int v : tip) sag_mm -= (s.position_mm(v) - mesh.rest_mm[v]).z() / static_cast<double>(tip.size());
  const double L = 0.1, b = 5e-3, h = 5e-3, E = 1e8;
  const double expected_mm =
      1e3 * (1000.0 * 9.81 * b * h) * std::pow(L, 4) / (8.0 * E * b * h * h * h / 12.0);
  std::printf("[ figures  ] cantilever tip sag %.5f mm, Euler-Bernoulli %.5f mm (ratio %.4f)\n", sag_mm,
              expected_mm, sag_mm / expected_mm);
  EXPECT_NEAR(sag_mm, expected_mm, 0.05 * expected_mm);
  // The clamp carries the whole weight.
  double clamp = 0.0;
  for (int v : clamped) clamp += s.reaction_forces_n()[v].z();
  EXPECT_NEAR(clamp, s.weight_n(), 1e-6 * s.weight_n());
}

}  // namespace
}  // namespace fras::sim
