// The attachment and grasp models (attachments.model, grasp.model) and the AP
// reaction read-out: the physics of spring-held and through-thickness attachments and of a spring
// grasp (potential_test.cpp checks the spring terms' derivatives).

#include "sim/mesh/mesh.hpp"
#include "sim/simulation.hpp"
#include "sim_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fras::sim {
namespace {

using test_support::small_config;

/// The tool force and AP reaction of a 12 mm lift at the centre of the 40 × 40 mm tissue, next to an
/// AP disc at (−15, 0) (its nodes 5 mm or more from the grasped ones).
struct LiftNextToAp {
  double tool_force_n = 0.0;
  double ap_reaction_n = 0.0;
  int ap_nodes = 0;
};

LiftNextToAp lift_next_to_ap(AttachmentModel model, double stiffness_n_m = 1000.0) {
  Config c = small_config();
  c.attachments.model = model;
  c.attachments.spring_stiffness_n_m = stiffness_n_m;
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-15, 0, 0), 5.0}});
  s.step({Vec3::Zero(), Vec3::Zero()});
  EXPECT_GT(s.grasp(Arm::psm1, Vec3(0, 0, 5)), 0);
  TickResult r;
  for (int k = 1; k <= 12; ++k) {
    r = s.step({Vec3(0, 0, 5 + k), Vec3::Zero()});
    EXPECT_TRUE(r.solved) << "lift " << k << " mm";
  }
  EXPECT_EQ(r.ap_reaction_vec_n.size(), 1u);
  return {r.tool_force_n[0], r.ap_reaction_n, static_cast<int>(s.attachment_nodes().size())};
}

TEST(AttachmentModels, StiffSpringsApproachTheFixedNodesAndSoftOnesGive) {
  const LiftNextToAp fixed = lift_next_to_ap(AttachmentModel::bottom);
  const LiftNextToAp stiff = lift_next_to_ap(AttachmentModel::spring, 1e5);
  const LiftNextToAp stiffer = lift_next_to_ap(AttachmentModel::spring, 1e7);
  const LiftNextToAp soft = lift_next_to_ap(AttachmentModel::spring, 5.0);
  EXPECT_GT(fixed.ap_reaction_n, 0.2 * fixed.tool_force_n) << "the AP holds the flap down";
  EXPECT_LT(std::abs(stiffer.tool_force_n - fixed.tool_force_n),
            std::abs(stiff.tool_force_n - fixed.tool_force_n));
  EXPECT_NEAR(stiffer.tool_force_n, fixed.tool_force_n, 0.001 * fixed.tool_force_n);
  EXPECT_NEAR(stiffer.ap_reaction_n, fixed.ap_reaction_n, 0.001 * fixed.ap_reaction_n);
  EXPECT_LT(soft.tool_force_n, 0.9 * fixed.tool_force_n) << "a compliant AP lets the flap follow";
  EXPECT_EQ(stiff.ap_nodes, fixed.ap_nodes);
}

TEST(AttachmentModels, ThroughThicknessFixesEveryLayerAndHoldsAtLeastAsHard) {
  const LiftNextToAp bottom = lift_next_to_ap(AttachmentModel::bottom);
  const LiftNextToAp through = lift_next_to_ap(AttachmentModel::through);
  EXPECT_EQ(through.ap_nodes, 3 * bottom.ap_nodes) << "two element layers: three node layers";
  EXPECT_GT(through.tool_force_n, bottom.tool_force_n);
}

TEST(AttachmentModels, SpringApsAndSupportCarryTheWeight) {
  Config c = small_config();
  c.attachments.model = AttachmentModel::spring;
  c.attachments.spring_stiffness_n_m = 200.0;
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-10, -10, 0), 5.0}, {Vec3(12, 8, 0), 5.0}});
  const TickResult r = s.step({Vec3::Zero(), Vec3::Zero()});
  ASSERT_TRUE(r.solved);
  double support = 0.0;
  for (const auto& f : s.support_forces_n()) support += f.z();
  ASSERT_EQ(r.ap_reaction_vec_n.size(), 2u);
  const double aps = r.ap_reaction_vec_n[0].z() + r.ap_reaction_vec_n[1].z();
  EXPECT_NEAR(support + aps, s.weight_n(), 0.005 * s.weight_n());
  double nodes = 0.0;
  for (int v : s.attachment_nodes()) nodes += s.reaction_forces_n()[static_cast<std::size_t>(v)].z();
  EXPECT_NEAR(nodes, aps, 1e-12);
}

TEST(AttachmentModels, ApReactionOfAHangingTissueEqualsItsWeight) {
  // Unsupported, held by four AP discs of one node each (the 5 mm grid's nodes at (±5, ±5)):
  // together they carry the weight, a quarter each by symmetry; the springs (1000 N/m) stretch by
  // ~5 µm under it.
  Config c = small_config(20.0, 20.0);
  c.tissue.support = false;
  c.attachments.model = AttachmentModel::spring;
  TissueSimulation s(
      c, make_box_mesh(c.tissue),
      {{Vec3(-5, -5, 0), 3.0}, {Vec3(5, -5, 0), 3.0}, {Vec3(-5, 5, 0), 3.0}, {Vec3(5, 5, 0), 3.0}});
  ASSERT_EQ(s.attachment_nodes().size(), 4u);
  const TickResult r = s.step({Vec3::Zero(), Vec3::Zero()});
  ASSERT_TRUE(r.solved);
  ASSERT_EQ(r.ap_reaction_vec_n.size(), 4u);
  Vec3 total = Vec3::Zero();
  for (const Vec3& f : r.ap_reaction_vec_n) total += f;
  EXPECT_NEAR(total.z(), s.weight_n(), 0.005 * s.weight_n());
  EXPECT_NEAR(r.ap_reaction_n, 0.25 * s.weight_n(), 0.01 * s.weight_n()) << "symmetric: a quarter each";
}

/// A 20 × 20 mm sheet hanging from a grasp at its centre, unsupported: tool force / weight and the
/// lowest point (mm).
std::pair<double, double> hanging_sheet(GraspModel model, double stiffness_n_m) {
  Config c = small_config(20.0, 20.0);
  c.tissue.support = false;
  c.grasp.model = model;
  c.grasp.spring_stiffness_n_m = stiffness_n_m;
  TissueSimulation s(c, make_box_mesh(c.tissue), {});
  EXPECT_GT(s.grasp(Arm::psm2, Vec3(0, 0, 5)), 0);
  const TickResult r = s.step({Vec3(0, 0, 5), Vec3(0, 0, 5)});
  EXPECT_TRUE(r.solved);
  EXPECT_EQ(r.tool_force_n[0], 0.0);
  double low = 1e300;
  for (const auto& p : s.positions_mm()) low = std::min(low, p.z());
  return {r.tool_force_n[1] / s.weight_n(), low};
}

TEST(GraspModels, SpringGraspCarriesTheWeightAndStretchesByIt) {
  const auto [rigid_ratio, rigid_low] = hanging_sheet(GraspModel::rigid, 1.0);
  const auto [stiff_ratio, stiff_low] = hanging_sheet(GraspModel::spring, 1e5);
  const auto [soft_ratio, soft_low] = hanging_sheet(GraspModel::spring, 2.0);
  EXPECT_NEAR(stiff_ratio, 1.0, 0.005);
  EXPECT_NEAR(soft_ratio, 1.0, 0.005);
  EXPECT_NEAR(stiff_low, rigid_low, 0.01 * std::abs(rigid_low));
  // The 2 N/m grasp stretches by weight / k (0.0196 N: 9.8 mm) on top of the sheet's own sag.
  const double weight_n = 1000.0 * 9.81 * 20e-3 * 20e-3 * 5e-3;
  EXPECT_NEAR(soft_low - rigid_low, -weight_n / 2.0 * 1e3, 0.05 * weight_n / 2.0 * 1e3);
}

}  // namespace
}  // namespace fras::sim
