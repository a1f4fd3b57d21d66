#include "awareness/block_grid.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace fras::awareness {
namespace {

// Border k (0…n) between cells k and k+1, computed one way everywhere so that a point placed on
// a border by the same formula lands in the higher cell.
double border(double lo, double hi, int n, int k) {
  return lo + k * (hi - lo) / n;
}

// Index 1…n of coordinate v in [lo, hi] cut into n equal half-open cells; 0 outside.
int cell_index(double v, double lo, double hi, int n) {
  if (!(v >= lo && v <= hi)) return 0;
  int index = std::clamp(static_cast<int>(std::floor((v - lo) * n / (hi - lo))) + 1, 1, n);
  // Undo rounding of the estimate against the exact borders.
  while (index < n && v >= border(lo, hi, n, index)) ++index;
  while (index > 1 && v < border(lo, hi, n, index - 1)) --index;
  return index;
}

}  // namespace

BlockGrid::BlockGrid(int n, double x_min_mm, double x_max_mm, double y_min_mm, double y_max_mm)
    : n_(n), x_min_(x_min_mm), x_max_(x_max_mm), y_min_(y_min_mm), y_max_(y_max_mm) {
  if (n < 1) throw InputError(fmt::format("awareness.grid: expected N >= 1, got {}", n));
  if (!std::isfinite(x_min_mm) || !std::isfinite(x_max_mm) || !std::isfinite(y_min_mm) ||
      !std::isfinite(y_max_mm) || x_max_mm <= x_min_mm || y_max_mm <= y_min_mm) {
    throw InputError(
        fmt::format("tissue extent: expected x_min < x_max and y_min < y_max, got x [{}, {}] y [{}, {}]",
                    x_min_mm, x_max_mm, y_min_mm, y_max_mm));
  }
}

std::optional<BlockId> BlockGrid::locate(double x_mm, double y_mm) const {
  const int i = cell_index(x_mm, x_min_, x_max_, n_);
  const int j = cell_index(y_mm, y_min_, y_max_, n_);
  if (i == 0 || j == 0) return std::nullopt;
  return BlockId{i, j};
}

double BlockGrid::x_border_mm(int k) const {
  return border(x_min_, x_max_, n_, k);
}
double BlockGrid::y_border_mm(int k) const {
  return border(y_min_, y_max_, n_, k);
}

Vec3 BlockGrid::centre(BlockId block) const {
  return Vec3(x_min_ + (block.i - 0.5) * block_width_x_mm(), y_min_ + (block.j - 0.5) * block_width_y_mm(),
              0.0);
}

}  // namespace fras::awareness
