#pragma once
/// The N × N discretisation of the tissue's x–y extent into candidate grasp blocks (Alg. 2
/// line 13; docs/architecture.md, "Blocks"): i along x, j along y, both 1…N.

#include "core/types.hpp"

#include <optional>

namespace fras::awareness {

class BlockGrid {
 public:
  /// @param n blocks per side (≥ 1); extent in mm, tissue frame, with min < max.
  /// @throws InputError for n < 1 or an empty or non-finite extent.
  BlockGrid(int n, double x_min_mm, double x_max_mm, double y_min_mm, double y_max_mm);

  int n() const { return n_; }
  double block_width_x_mm() const { return (x_max_ - x_min_) / n_; }
  double block_width_y_mm() const { return (y_max_ - y_min_) / n_; }

  /// The block holding the x–y point. Blocks are half-open, [lo, hi) in x and in y, so a point on
  /// a border between two blocks belongs to the one with the higher index; the last column and
  /// row are closed at x_max and y_max so the whole extent is covered. nullopt outside the extent.
  std::optional<BlockId> locate(double x_mm, double y_mm) const;
  bool contains(BlockId block, double x_mm, double y_mm) const { return locate(x_mm, y_mm) == block; }

  /// Border k = 0…N between columns k and k + 1 (x) or rows (y), mm; border 0 is x_min / y_min.
  double x_border_mm(int k) const;
  double y_border_mm(int k) const;

  /// Centre of a block in x–y (z = 0), mm.
  Vec3 centre(BlockId block) const;

 private:
  int n_;
  double x_min_, x_max_, y_min_, y_max_;
};

}  // namespace fras::awareness
