#include "framework/scenario.hpp"

#include "core/errors.hpp"

#include <gtest/gtest.h>

namespace fras::framework {
namespace {

TEST(Scenario, ParseAndConfig) {
  EXPECT_EQ(parse_scenario("nolimit"), ScenarioKind::nolimit);
  EXPECT_THROW(parse_scenario("fast"), InputError);
  const Config base;
  EXPECT_TRUE(scenario_config(base, ScenarioKind::ignore_aps).reasoner.ignore_aps_first_grasp);
  EXPECT_DOUBLE_EQ(scenario_config(base, ScenarioKind::nolimit).force.limit_n, 0.0);
  EXPECT_DOUBLE_EQ(scenario_config(base, ScenarioKind::standard).force.limit_n, 0.5);
}

TEST(Environment, SameSeedSameEnvironment) {
  const Config config;
  const Environment a = make_environment(config, 42), b = make_environment(config, 42);
  ASSERT_EQ(a.attachments.size(), b.attachments.size());
  EXPECT_EQ(a.roi_mm, b.roi_mm);
  for (std::size_t k = 0; k < a.attachments.size(); ++k) {
    EXPECT_EQ(a.attachments[k].centre_mm, b.attachments[k].centre_mm);
  }
  EXPECT_NE(make_environment(config, 43).roi_mm, a.roi_mm);
}

TEST(Environment, FractionOfBlocksHoldOneDiscInsideTheBlock) {
  Config config;
  config.attachments.fraction = 0.3;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const Environment env = make_environment(config, seed);
    ASSERT_EQ(env.attachments.size(), 15u);  // round(0.3 · 49)
    for (std::size_t k = 0; k < env.attachments.size(); ++k) {
      const AttachmentPatch& p = env.attachments[k];
      if (k > 0) {
        EXPECT_NE(p.block, env.attachments[k - 1].block) << "one disc per block";
      }
      const double bx = 100.0 / 7, by = 120.0 / 7;
      const double x0 = -50.0 + (p.block.i - 1) * bx, y0 = -60.0 + (p.block.j - 1) * by;
      EXPECT_GE(p.centre_mm.x() - p.radius_mm, x0 - 1e-9);
      EXPECT_LE(p.centre_mm.x() + p.radius_mm, x0 + bx + 1e-9);
      EXPECT_GE(p.centre_mm.y() - p.radius_mm, y0 - 1e-9);
      EXPECT_LE(p.centre_mm.y() + p.radius_mm, y0 + by + 1e-9);
      EXPECT_DOUBLE_EQ(p.centre_mm.z(), 0.0);
    }
  }
}

TEST(Environment, RoiInsideMarginAndOutsideEveryDisc) {
  Config config;
  config.attachments.fraction = 0.7;
  config.roi.attachment_clearance_mm = 0;  // the literal reading: just outside every disc
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const Environment env = make_environment(config, seed);
    EXPECT_GE(env.roi_mm.x(), -50.0 + 15.0);
    EXPECT_LE(env.roi_mm.x(), 50.0 - 15.0);
    EXPECT_GE(env.roi_mm.y(), -60.0 + 15.0);
    EXPECT_LE(env.roi_mm.y(), 60.0 - 15.0);
    EXPECT_DOUBLE_EQ(env.roi_mm.z(), 0.0);
    for (const AttachmentPatch& p : env.attachments) {
      EXPECT_GT((env.roi_mm - p.centre_mm).head<2>().norm(), p.radius_mm);
    }
  }
}

TEST(Environment, RoiKeepsItsVisibilityNeighbourhoodFreeOfAttachedTissue) {
  Config config;  // f = 0.3, clearance = the P_close radius (10 mm)
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const Environment env = make_environment(config, seed);
    ASSERT_EQ(env.attachments.size(), 15u);
    for (const AttachmentPatch& p : env.attachments) {
      EXPECT_GE((env.roi_mm - p.centre_mm).head<2>().norm() - p.radius_mm, 10.0) << "seed " << seed;
    }
  }
}

TEST(Environment, ImpossibleClearanceIsAnInputError) {
  Config config;
  config.attachments.fraction = 1.0;  // a disc in every block
  config.roi.attachment_clearance_mm = 30;
  EXPECT_THROW(make_environment(config, 1), InputError);
}

TEST(Environment, DiscLargerThanABlockIsAnInputErrorNamingTheKey) {
  Config config;
  config.awareness.grid = 30;  // blocks of 3.33 × 4 mm: a 5 mm disc does not fit
  try {
    make_environment(config, 3);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("attachments.patch_radius_mm"), std::string::npos) << e.what();
  }
  config.attachments.patch_radius_mm = 100.0 / 30 / 2;
  const Environment env = make_environment(config, 3);
  ASSERT_FALSE(env.attachments.empty());
  EXPECT_NEAR(env.attachments.front().radius_mm, 100.0 / 30 / 2, 1e-12);
}

TEST(Environment, NoFractionNoDiscs) {
  Config config;
  config.attachments.fraction = 0.0;
  EXPECT_TRUE(make_environment(config, 1).attachments.empty());
}

}  // namespace
}  // namespace fras::framework
