#include "core/context.hpp"

#include <gtest/gtest.h>

namespace fras {
namespace {

Context two_by_two() {
  Context c;
  c.grid = 2;
  for (int j = 1; j <= 2; ++j) {
    for (int i = 1; i <= 2; ++i) {
      BlockFacts b;
      b.id = {i, j};
      b.point_mm = Vec3(30.0 * i, 40.0 * j, 5.0);
      c.blocks.push_back(b);
    }
  }
  return c;
}

TEST(Context, BlockDistanceIsRoundedEuclidean) {
  const Context c = two_by_two();
  EXPECT_EQ(block_distance_mm(c, {1, 1}, {2, 2}), 50);  // 30-40-50 triangle
  EXPECT_EQ(block_distance_mm(c, {1, 1}, {1, 1}), 0);
}

TEST(Context, ClearanceIsDistanceToNearestFixedBlockCapped) {
  Context c = two_by_two();
  EXPECT_EQ(clearance_mm(c, {1, 1}, 30), 30);  // no fixed block
  c.block({2, 1}).fixed = true;
  EXPECT_EQ(clearance_mm(c, {1, 1}, 100), 30);
  EXPECT_EQ(clearance_mm(c, {1, 2}, 100), 50);
  EXPECT_EQ(clearance_mm(c, {1, 2}, 20), 20);
}

TEST(Context, AspRenderingListsFacts) {
  Context c = two_by_two();
  c.block({2, 1}).fixed = true;
  c.block({1, 2}).above_roi = true;
  c.block({1, 1}).reachable_by = Arm::psm2;
  c.arms[0].closed_gripper = true;
  c.arms[0].at = BlockId{2, 2};
  const std::string asp = context_to_asp(c, 30);
  for (const char* atom : {"grid(2).", "fixed(b(2,1)).", "above_roi(b(1,2)).", "reachable(psm2,b(1,1)).",
                           "closed_gripper(psm1).", "at(psm1,b(2,2)).", "block_point(b(2,2),60,80,5).",
                           "roi_distance(b(2,2),30).", "clearance(b(1,2),30)."}) {
    EXPECT_NE(asp.find(atom), std::string::npos) << atom << "\n" << asp;
  }
  EXPECT_EQ(asp.find("visible_roi"), std::string::npos);
}

}  // namespace
}  // namespace fras
