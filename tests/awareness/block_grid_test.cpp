#include "awareness/block_grid.hpp"

#include "core/errors.hpp"

#include <gtest/gtest.h>

namespace fras::awareness {
namespace {

TEST(BlockGrid, LocatesInteriorPoints) {
  const BlockGrid grid(5, -50.0, 50.0, -60.0, 60.0);  // 20 × 24 mm blocks
  EXPECT_EQ(grid.locate(-45.0, -55.0), (BlockId{1, 1}));
  EXPECT_EQ(grid.locate(45.0, 55.0), (BlockId{5, 5}));
  EXPECT_EQ(grid.locate(1.0, -1.0), (BlockId{3, 3}));
  const Vec3 c = grid.centre({2, 4});
  EXPECT_DOUBLE_EQ(c.x(), -20.0);
  EXPECT_DOUBLE_EQ(c.y(), 24.0);
}

TEST(BlockGrid, BorderPointsBelongToTheHigherBlock) {
  const BlockGrid grid(5, -50.0, 50.0, -60.0, 60.0);
  EXPECT_EQ(grid.locate(-30.0, -36.0), (BlockId{2, 2}));  // corner shared by four blocks
  EXPECT_EQ(grid.locate(-30.0 - 1e-9, -36.0), (BlockId{1, 2}));
  EXPECT_EQ(grid.locate(0.0, 12.0), (BlockId{3, 4}));
}

TEST(BlockGrid, OuterEdgesAreInsideAndBeyondIsOutside) {
  const BlockGrid grid(5, -50.0, 50.0, -60.0, 60.0);
  EXPECT_EQ(grid.locate(-50.0, -60.0), (BlockId{1, 1}));
  EXPECT_EQ(grid.locate(50.0, 60.0), (BlockId{5, 5}));
  EXPECT_FALSE(grid.locate(50.0 + 1e-9, 0.0).has_value());
  EXPECT_FALSE(grid.locate(0.0, -60.0 - 1e-9).has_value());
}

TEST(BlockGrid, EveryBorderOfAnInexactGridIsConsistent) {
  // 100/7 and 120/7 mm are not representable: borders still land in the higher block.
  const BlockGrid grid(7, -50.0, 50.0, -60.0, 60.0);
  for (int k = 1; k < 7; ++k) {
    EXPECT_EQ(grid.locate(grid.x_border_mm(k), 0.0)->i, k + 1) << k;
    EXPECT_EQ(grid.locate(0.0, grid.y_border_mm(k))->j, k + 1) << k;
    EXPECT_EQ(grid.locate(std::nextafter(grid.x_border_mm(k), -100.0), 0.0)->i, k) << k;
  }
}

TEST(BlockGrid, RejectsBadGrids) {
  EXPECT_THROW(BlockGrid(0, -50.0, 50.0, -60.0, 60.0), InputError);
  EXPECT_THROW(BlockGrid(5, 50.0, -50.0, -60.0, 60.0), InputError);
}

}  // namespace
}  // namespace fras::awareness
