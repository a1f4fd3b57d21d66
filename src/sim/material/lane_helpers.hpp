#pragma once
/// The four-lane helpers shared by the materials' lane kernels (material.cpp,
/// st_venant_kirchhoff.cpp, corotated_linear.cpp): the lanes as one vector, loads and stores, F and det F of
/// every lane. Private to src/sim/material.

#include "sim/material/material.hpp"
#include "sim/material/tensor_helpers.hpp"

#include <cstring>

namespace fras::sim {
namespace {

Mat3 lane_f(const double (&f)[9][kLanes], int t) {
  Mat3 F;
  for (int k = 0; k < 9; ++k) F.data()[k] = f[k][t];
  return F;
}

// The lanes as one vector (GCC/Clang vector extension; SSE2 pairs on baseline x86-64, one AVX2
// register in the x86-64-v3 clones of the kernels, into which the helpers are inlined).
using Lanes = double __attribute__((vector_size(8 * kLanes)));
// By reference: a vector passed by value would change the ABI between the clones.
[[gnu::always_inline]] inline void load(Lanes& v, const double* p) {
  std::memcpy(&v, p, sizeof v);
}
[[gnu::always_inline]] inline void store(double* p, const Lanes& v) {
  std::memcpy(p, &v, sizeof v);
}

/// F = Σ_a x_a g_aᵀ of every lane (g: the lanes' shape gradients), also written to lanes.f, and
/// det F to lanes.J.
[[gnu::always_inline]] inline void lanes_deformation(TetLanes& lanes, const Lanes (&g)[12], Lanes (&f)[9]) {
  Lanes x[12];
  for (int k = 0; k < 12; ++k) load(x[k], lanes.x[k]);
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      f[i + 3 * j] = x[i] * g[j] + x[3 + i] * g[3 + j] + x[6 + i] * g[6 + j] + x[9 + i] * g[9 + j];
      store(lanes.f[i + 3 * j], f[i + 3 * j]);
    }
  }
  store(lanes.J, f[0] * (f[4] * f[8] - f[5] * f[7]) - f[3] * (f[1] * f[8] - f[2] * f[7]) +
                     f[6] * (f[1] * f[5] - f[2] * f[4]));
}

[[gnu::always_inline]] inline void load_grad(Lanes (&g)[12], const LaneGeometry& geometry) {
  for (int k = 0; k < 12; ++k) load(g[k], geometry.grad[k]);
}

/// The collapse barrier κ_c c(J) (StVenantKirchhoff's doc) added to the energy and (with
/// `want_gradient`) the gradient κ_c c'(J) V cof(F) g_a of the lanes with 0 < J < Ĵ (rare).
inline void add_collapse_lanes(TetLanes& lanes, const Lame& lame, bool want_gradient) {
  for (int t = 0; t < kLanes; ++t) {
    const double J = lanes.J[t];
    if (!(J > 0.0) || J >= StVenantKirchhoff::kCollapseJ) continue;
    const double v = lanes.geometry->volume[t];
    lanes.energy[t] += v * collapse_stiffness(lame) * collapse(J);
    if (!want_gradient) continue;
    const Mat3 cof = cofactor(lane_f(lanes.f, t));
    const double scale = v * collapse_stiffness(lame) * collapse_d1(J);
    for (int a = 0; a < 4; ++a) {
      for (int i = 0; i < 3; ++i) {
        double sum = 0.0;
        for (int j = 0; j < 3; ++j) sum += cof(i, j) * lanes.geometry->grad[3 * a + j][t];
        lanes.gradient[3 * a + i][t] += scale * sum;
      }
    }
  }
}

}  // namespace
}  // namespace fras::sim
