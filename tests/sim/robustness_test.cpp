// Every physically valid setup solves: tissue hanging from a grasp or from its
// APs without the support, by load continuation and dynamic relaxation where quasi-static Newton
// stalls; a setup without any equilibrium is an input error before any solve.

#include "core/errors.hpp"
#include "sim/mesh/mesh.hpp"
#include "sim/simulation.hpp"
#include "sim_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace fras::sim {
namespace {

using test_support::lowest_z_mm;

TEST(NoEquilibrium, NothingHoldingTheTissueIsAnInputErrorBeforeAnySolve) {
  Config c;
  c.tissue.size_mm = {20.0, 20.0, 5.0};
  c.tissue.support = false;
  c.solver.threads = 1;
  TissueSimulation s(c, make_box_mesh(c.tissue), {});
  try {
    s.step({Vec3::Zero(), Vec3::Zero()});
    FAIL() << "an unsupported, unattached, ungrasped tissue has no equilibrium";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no equilibrium"), std::string::npos) << what;
    EXPECT_NE(what.find("tissue.support"), std::string::npos) << what;
    EXPECT_NE(what.find("attachments.fraction"), std::string::npos) << what;
  }
  EXPECT_EQ(s.positions_mm(), s.rest_positions_mm()) << "nothing was solved";
  // Grasped, the same tissue hangs from the tool.
  ASSERT_GT(s.grasp(Arm::psm1, Vec3(0, 0, 5)), 0);
  EXPECT_TRUE(s.step({Vec3(0, 0, 5), Vec3::Zero()}).solved);
  // Released again, nothing holds it.
  s.release(Arm::psm1);
  EXPECT_THROW(s.step({Vec3(0, 0, 5), Vec3::Zero()}), InputError);
}

TEST(Hanging, BlockHangingFromTheGraspCarriesItsWeightThroughALift) {
  // A setup that used to fail: `fras sim --grasp 0,0 --lift 30` on a 20 × 20 × 5 mm block of 2.5 mm
  // elements, no support, no AP. Grasped at rest, it settles hanging from the tool (gravity ramped)
  // and is lifted 30 mm in 1 mm ticks; the tool carries the whole weight at every tick.
  Config c;
  c.tissue.size_mm = {20.0, 20.0, 5.0};
  c.tissue.element_mm = 2.5;
  c.tissue.support = false;
  c.solver.threads = 1;
  TissueSimulation s(c, make_box_mesh(c.tissue), {});
  ASSERT_GT(s.grasp(Arm::psm1, Vec3(0, 0, 5)), 0);
  const TickResult settled = s.step({Vec3(0, 0, 5), Vec3::Zero()});
  ASSERT_TRUE(settled.solved);
  EXPECT_NEAR(settled.tool_force_n[0], s.weight_n(), 0.01 * s.weight_n());
  const double sag_mm = lowest_z_mm(s);
  EXPECT_LT(sag_mm, -0.3) << "the corners hang below the grasp's level";
  for (int k = 1; k <= 30; ++k) {
    const TickResult r = s.step({Vec3(0, 0, 5 + k), Vec3::Zero()});
    ASSERT_TRUE(r.solved) << "lift " << k << " mm";
    EXPECT_NEAR(r.tool_force_n[0], s.weight_n(), 0.01 * s.weight_n()) << "lift " << k << " mm";
    EXPECT_NEAR(r.tool_force_vec_n[0].z(), s.weight_n(), 0.01 * s.weight_n());
  }
  EXPECT_NEAR(lowest_z_mm(s), sag_mm + 30.0, 0.01) << "a rigid lift of the hanging block";
}

TEST(Hanging, TissueHangingFromItsApsSettlesAndTheyCarryItsWeight) {
  // A 60 × 60 × 5 mm tissue without the support, held by four AP discs 15 mm in from its corners:
  // the edges and the middle sag under gravity (tens of mm: the 3 kPa sheet is soft), and the APs
  // carry the weight.
  Config c;
  c.tissue.size_mm = {60.0, 60.0, 5.0};
  c.tissue.support = false;
  c.solver.threads = 1;
  TissueSimulation s(
      c, make_box_mesh(c.tissue),
      {{Vec3(-15, -15, 0), 5.0}, {Vec3(15, -15, 0), 5.0}, {Vec3(-15, 15, 0), 5.0}, {Vec3(15, 15, 0), 5.0}});
  const TickResult r = s.step({Vec3::Zero(), Vec3::Zero()});
  ASSERT_TRUE(r.solved);
  ASSERT_EQ(r.ap_reaction_vec_n.size(), 4u);
  double carried = 0.0;
  for (const Vec3& f : r.ap_reaction_vec_n) carried += f.z();
  EXPECT_NEAR(carried, s.weight_n(), 0.01 * s.weight_n());
  EXPECT_NEAR(r.ap_reaction_n, 0.25 * s.weight_n(), 0.01 * s.weight_n()) << "symmetric: a quarter each";
  EXPECT_LT(lowest_z_mm(s), -1.0) << "the unsupported sheet sags";
  EXPECT_LE(r.residual, c.solver.tolerance * 100.0);
}

TEST(Hanging, DynamicRelaxationSettlesWhereNewtonStalls) {
  // The tissue of TissueHangingFromItsApsSettles... with gravity applied at once (no halvings) and a
  // Newton budget too small to reach the sagged state from the flat one: quasi-static Newton stalls,
  // dynamic relaxation settles it into the same equilibrium.
  const auto settle = [](int halvings, int iterations) {
    Config c;
    c.tissue.size_mm = {60.0, 60.0, 5.0};
    c.tissue.support = false;
    c.solver.threads = 1;
    c.solver.max_halvings = halvings;
    c.solver.max_newton_iterations = iterations;
    TissueSimulation s(
        c, make_box_mesh(c.tissue),
        {{Vec3(-15, -15, 0), 5.0}, {Vec3(15, -15, 0), 5.0}, {Vec3(-15, 15, 0), 5.0}, {Vec3(15, 15, 0), 5.0}});
    const TickResult r = s.step({Vec3::Zero(), Vec3::Zero()});
    EXPECT_TRUE(r.solved);
    if (halvings == 0) {
      EXPECT_EQ(r.halvings, 1) << "Newton failed; dynamic relaxation solved";
    }
    Vec3 carried = Vec3::Zero();
    for (const Vec3& f : r.ap_reaction_vec_n) carried += f;
    EXPECT_NEAR(carried.z(), s.weight_n(), 0.01 * s.weight_n());
    return lowest_z_mm(s);
  };
  const double relaxed = settle(0, 3);
  const double newton = settle(6, 30);
  EXPECT_NEAR(relaxed, newton, 0.01 * std::abs(newton)) << "the same equilibrium";
}

/// The smallest volume ratio det F over the tets of the deformed tissue.
double smallest_volume_ratio(const TissueSimulation& s) {
  const std::vector<Vec3> x = s.positions_mm();
  const std::vector<Vec3>& rest = s.rest_positions_mm();
  double smallest = 1e300;
  for (const auto& t : s.mesh().tets) {
    const double ratio = signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]) /
                         signed_volume(rest[t[0]], rest[t[1]], rest[t[2]], rest[t[3]]);
    smallest = std::min(smallest, ratio);
  }
  return smallest;
}

TEST(Slivers, ALateralMoveAtALargeStretchSolvesItsWholeIncrement) {
  // The nolimit episodes on the 3.33 mm mesh: the tool, far above its APs, moves
  // sideways. The corotated law contracts an element stretched beyond ~3 until the collapse barrier
  // holds it, so the elements at the grasp are slivers (det F ~ 1e-3); with the free nodes left
  // where they were, moving the grasped nodes by a few µm turned one over, the tick halved its
  // increment six times and failed ("no equilibrium after 6 halvings"). The free nodes now follow
  // the grasp by the linearised response, and the tick solves its whole 0.5 mm.
  Config c;
  c.tissue.size_mm = {40.0, 40.0, 5.0};
  c.tissue.element_mm = 3.33;
  c.tissue.material = MaterialModel::corotated;
  c.solver.threads = 1;
  TissueSimulation s(
      c, make_box_mesh(c.tissue),
      {{Vec3(-12, -12, 0), 5.0}, {Vec3(12, -12, 0), 5.0}, {Vec3(-12, 12, 0), 5.0}, {Vec3(12, 12, 0), 5.0}});
  ASSERT_TRUE(s.step({Vec3::Zero(), Vec3::Zero()}).solved);
  Vec3 tip(0, 0, 5);
  ASSERT_GT(s.grasp(Arm::psm1, tip), 0);
  for (int k = 0; k < 66; ++k) {
    tip.z() += 1.0;
    ASSERT_TRUE(s.step({tip, Vec3::Zero()}).solved) << "lift " << k + 1 << " mm";
  }
  ASSERT_LT(smallest_volume_ratio(s), 0.01) << "slivers at the grasp";
  for (int k = 0; k < 4; ++k) {
    tip.y() += 0.5;
    const TickResult r = s.step({tip, Vec3::Zero()});  // threw SimulationError at the third
    ASSERT_TRUE(r.solved);
    EXPECT_LE(r.halvings, 1) << "lateral " << 0.5 * (k + 1) << " mm";
    // An equilibrium: the tool, the APs and the support carry the weight.
    Vec3 carried = r.tool_force_vec_n[0];
    for (const Vec3& f : r.ap_reaction_vec_n) carried += f;
    for (const Vec3& f : s.support_forces_n()) carried += f;
    EXPECT_NEAR(carried.z(), s.weight_n(), 0.01 * s.weight_n());
    EXPECT_NEAR(carried.head<2>().norm(), 0.0, 0.01 * s.weight_n());
    EXPECT_LE(r.residual, 100.0 * c.solver.tolerance);
  }
  EXPECT_GT(smallest_volume_ratio(s), 0.0);
}

TEST(NoEquilibrium, AFailedTickReportsItsOwnFailureNotAnEarlierResidual) {
  // The tool pushed 300 mm down through the support in one tick: even its smallest part (2⁻⁶)
  // turns the elements under the grasp over, or, with the free nodes following, puts them through
  // the support. The error says so; it used to print the residual of an earlier solve ("last
  // residual 0 of the weight": the tick's initial value), below the tolerance it claimed to miss.
  Config c = test_support::small_config(20.0, 20.0);
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-5, 0, 0), 5.0}});
  ASSERT_TRUE(s.step({Vec3::Zero(), Vec3::Zero()}).solved);
  ASSERT_GT(s.grasp(Arm::psm1, Vec3(5, 0, 5)), 0);
  try {
    s.step({Vec3(5, 0, -300), Vec3::Zero()});
    FAIL() << "the tool cannot push the tissue through the rigid support";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no equilibrium after 6 halvings"), std::string::npos) << what;
    EXPECT_NE(what.find("no valid start even at the smallest increment"), std::string::npos) << what;
    EXPECT_EQ(what.find("residual"), std::string::npos) << what;
  }
}

TEST(NoEquilibrium, AFailedTickReportsTheResidualItsLastPartReached) {
  // One Newton iteration per solve: the first tick (settling under gravity) fails at every ramp of
  // gravity and in relaxation too (its steps stall, so its pseudo-time step halves away); the error
  // gives the residual the smallest part's relaxation reached, above the tolerance.
  Config c = test_support::small_config(20.0, 20.0);
  c.solver.max_newton_iterations = 1;
  TissueSimulation s(c, make_box_mesh(c.tissue), {{Vec3(-5, 0, 0), 5.0}});
  try {
    s.step({Vec3::Zero(), Vec3::Zero()});
    FAIL() << "one Newton iteration finds no equilibrium";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no equilibrium after 6 halvings of the gravity ramp"), std::string::npos) << what;
    const std::string prefix = "the smallest increment reached a residual of ";
    const std::size_t at = what.find(prefix);
    ASSERT_NE(at, std::string::npos) << what;
    EXPECT_GT(std::stod(what.substr(at + prefix.size())), c.solver.tolerance) << what;
  }
}

}  // namespace
}  // namespace fras::sim
