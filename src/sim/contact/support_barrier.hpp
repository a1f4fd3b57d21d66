#pragma once
/// The rigid support plane z = 0 under the tissue, as an IPC log barrier (Li et al. 2020,
/// "Incremental Potential Contact", Eq. 6) on a node's gap d = z + ε:
///   κ b(d),  b(d) = −(d − d̂)² ln(d/d̂) for d < d̂, zero beyond.
/// d̂ is IPC's default, kGapPerDiagonal of the rest mesh's bounding-box diagonal (0.156 mm on the
/// default 100 × 120 × 5 mm tissue); ε = kOffset puts the barrier's singularity just below the plane,
/// so no node ever goes below z = −ε (the line search caps every step so that d stays positive).
/// κ is set so that the barrier carries kLoadFactor × the mean bottom-node weight at d = d̂/2.
/// Resting tissue therefore floats in the contact layer, within d̂ of the plane (bottom nodes at
/// 0.10–0.14 mm on the default tissue), as IPC's contacts do. A layer as thin as ε made the
/// barrier's stiffness change by orders of magnitude as a node lifted off by a few µm, and the
/// lagged factor stopped being a good preconditioner (BENCHMARKS.md, "sim: the FE tick").

#include <algorithm>
#include <cmath>

namespace fras::sim {

struct SupportBarrier {
  static constexpr double kGapPerDiagonal = 1e-3;  ///< d̂ / rest bounding-box diagonal (IPC's default)
  static constexpr double kOffset = 5e-6;          ///< ε, m
  static constexpr double kLoadFactor = 10.0;      ///< κ: this × the mean bottom-node load at d̂/2

  double gap = 0.0;        ///< d̂, m: the width of the layer in which contact acts
  double offset = 0.0;     ///< ε, m: how far below z = 0 the singularity d = 0 lies
  double stiffness = 0.0;  ///< κ, N/m (b is in m²)

  /// The barrier of a tissue whose rest bounding box has diagonal `diagonal_mm`, each bottom node
  /// carrying `node_load_n`.
  static SupportBarrier for_tissue(double diagonal_mm, double node_load_n) {
    SupportBarrier b;
    b.gap = std::max(kGapPerDiagonal * diagonal_mm * 1e-3, 2.0 * kOffset);
    b.offset = kOffset;
    b.stiffness = kLoadFactor * node_load_n / std::abs(b.d1(0.5 * b.gap));
    return b;
  }

  double distance(double z) const { return z + offset; }
  bool active(double d) const { return d < gap; }
  /// b(d) and its first two derivatives (unscaled by κ).
  double energy(double d) const { return -(d - gap) * (d - gap) * std::log(d / gap); }
  double d1(double d) const { return -2.0 * (d - gap) * std::log(d / gap) - (d - gap) * (d - gap) / d; }
  double d2(double d) const {
    const double r = (d - gap) / d;
    return -2.0 * std::log(d / gap) - 4.0 * r + r * r;
  }
};

}  // namespace fras::sim
