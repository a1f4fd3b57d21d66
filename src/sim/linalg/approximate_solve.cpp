#include "core/errors.hpp"
#include "sim/linalg/sparse_cholesky_impl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

// The bfloat16 preconditioner of SparseCholesky (solve_approximate, set_diagonal_change): the
// factor's rounded copy, its triangular-solve kernels, and the Woodbury diagonal change.

namespace fras::sim {
namespace {

/// The bfloat16 helpers below convert to float with a 16-bit shift.
using Floats = float __attribute__((vector_size(32)));  // 8 floats
constexpr int kFloats = 8;

using Words = std::uint32_t __attribute__((vector_size(32)));  // 8 floats' bits

[[gnu::always_inline]] inline float to_float(Bf16 h) {
  const std::uint32_t bits = std::uint32_t{h} << 16;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

/// Rounded to nearest, ties to even (f finite; one too large for bfloat16 becomes ±∞).
[[gnu::always_inline]] inline Bf16 to_bf16(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return static_cast<Bf16>((bits + 0x7fffu + ((bits >> 16) & 1u)) >> 16);
}

[[gnu::always_inline]] inline bool finite(Bf16 h) {
  return (h & 0x7f80u) != 0x7f80u;
}

// By reference, inlined: a vector passed by value would change the ABI between the clones.
[[gnu::always_inline]] inline void load_floats(Floats& v, const float* p) {
  std::memcpy(&v, p, sizeof v);
}

/// Eight bfloat16 as floats. Written per lane: GCC 12 turns that into one vpmovzxwd and a shift in
/// the x86-64-v3 clone, but a vector extension's __builtin_convertvector into five instructions per
/// eight values (which made the bfloat16 solves slower than float ones on the default mesh).
[[gnu::always_inline]] inline void load_floats(Floats& v, const Bf16* p) {
  Words bits;
  for (int l = 0; l < kFloats; ++l) bits[l] = std::uint32_t{p[l]} << 16;
  std::memcpy(&v, &bits, sizeof v);
}

[[gnu::always_inline]] inline void store_floats(float* p, const Floats& v) {
  std::memcpy(p, &v, sizeof v);
}

[[gnu::always_inline]] inline float lane_sum(const Floats& v) {
  float s = 0.0f;
  for (int l = 0; l < kFloats; ++l) s += v[l];
  return s;
}

/// Σ a[i] b[i], i < count, eight lanes at a time.
__attribute__((target_clones("arch=x86-64-v3", "default"))) float dot_floats(const float* a, const float* b,
                                                                             int count) {
  Floats sum{};
  int i = 0;
  for (; i + kFloats <= count; i += kFloats) {
    Floats x, y;
    load_floats(x, a + i);
    load_floats(y, b + i);
    sum += x * y;
  }
  float total = lane_sum(sum);
  for (; i < count; ++i) total += a[i] * b[i];
  return total;
}

/// y[i] += t a[i], i < count.
__attribute__((target_clones("arch=x86-64-v3", "default"))) void add_floats(float t, const float* a, float* y,
                                                                            int count) {
  const Floats scale = Floats{} + t;
  int i = 0;
  for (; i + kFloats <= count; i += kFloats) {
    Floats x, o;
    load_floats(x, a + i);
    load_floats(o, y + i);
    store_floats(y + i, o + scale * x);
  }
  for (; i < count; ++i) y[i] += t * a[i];
}

/// Columns j .. j + width − 1 (width ≤ 4) of a supernode block with leading dimension nrow,
/// padded to four by repeating the last.
[[gnu::always_inline]] inline void column_group(const Bf16* l, int nrow, int j, int width,
                                                const Bf16* (&c)[4]) {
  for (int k = 0; k < 4; ++k) c[k] = l + static_cast<std::ptrdiff_t>(j + std::min(k, width - 1)) * nrow;
}

/// Rows i .. i + 7 of the four columns; with `keep`, only the lanes it sets (the others 0). The
/// lanes past a column's end read the next column, or the padding after the last supernode.
[[gnu::always_inline]] inline void load_group(const Bf16* const (&c)[4], int i, Floats& b0, Floats& b1,
                                              Floats& b2, Floats& b3) {
  load_floats(b0, c[0] + i);
  load_floats(b1, c[1] + i);
  load_floats(b2, c[2] + i);
  load_floats(b3, c[3] + i);
}

[[gnu::always_inline]] inline void load_group(const Bf16* const (&c)[4], int i, const Words& keep, Floats& b0,
                                              Floats& b1, Floats& b2, Floats& b3) {
  load_group(c, i, b0, b1, b2, b3);
  for (Floats* b : {&b0, &b1, &b2, &b3}) {
    Words bits;
    std::memcpy(&bits, b, sizeof bits);
    bits &= keep;
    std::memcpy(b, &bits, sizeof bits);
  }
}

/// keep: the lanes below `count` all bits set, the others 0.
[[gnu::always_inline]] inline void first_lanes(int count, Words& keep) {
  const Words lane = {0, 1, 2, 3, 4, 5, 6, 7};
  keep = reinterpret_cast<Words>(lane < static_cast<std::uint32_t>(count));
}

/// The supernode's forward step on w (nrow: its columns' entries, then its rows below, then
/// kFloats zeros) with its block L (nrow × ncol, column-major, leading dimension nrow), as
/// round_supernode stores it: w₁ = L₁₁⁻¹ w₁ in place, w₂ −= L₂₁ w₁. Four columns at a time: their
/// multipliers a = T⁻¹ w (T their 4 × 4 diagonal triangle, stored inverted: independent products
/// where solving with T was a chain of dependent ones), then the rows below T, eight at a time (the
/// last eight masked), so only entries on and below the diagonal are read.
__attribute__((target_clones("arch=x86-64-v3", "default"))) void supernode_forward(int nrow, int ncol,
                                                                                   const Bf16* l, float* w) {
  for (int j = 0; j < ncol; j += 4) {
    const int width = std::min(4, ncol - j);
    const Bf16* c[4];
    column_group(l, nrow, j, width, c);
    float a[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int q = 0; q < width; ++q) {
      for (int k = 0; k <= q; ++k) a[q] += to_float(c[k][j + q]) * w[j + k];
    }
    for (int q = 0; q < width; ++q) w[j + q] = a[q];
    // Spare columns of a narrow last group repeat its last column with a zero multiplier.
    const Floats v0 = Floats{} + a[0], v1 = Floats{} + a[1], v2 = Floats{} + a[2], v3 = Floats{} + a[3];
    int i = j + width;
    for (; i + kFloats <= nrow; i += kFloats) {
      Floats o, b0, b1, b2, b3;
      load_floats(o, w + i);
      load_group(c, i, b0, b1, b2, b3);
      store_floats(w + i, o - (b0 * v0 + b1 * v1 + b2 * v2 + b3 * v3));
    }
    if (i < nrow) {
      Floats o, b0, b1, b2, b3;
      load_floats(o, w + i);
      Words keep;
      first_lanes(nrow - i, keep);
      load_group(c, i, keep, b0, b1, b2, b3);
      store_floats(w + i, o - (b0 * v0 + b1 * v1 + b2 * v2 + b3 * v3));
    }
  }
}

/// The backward step on g (the supernode's entries of z₁, then x at its rows below, then kFloats
/// zeros): g₁ = L₁₁⁻ᵀ (g₁ − L₂₁ᵀ g₂) in place, four columns at a time from the last: the rows below
/// their triangle T (eight at a time, the last eight masked), then g = T⁻ᵀ (g − those products).
__attribute__((target_clones("arch=x86-64-v3", "default"))) void supernode_backward(int nrow, int ncol,
                                                                                    const Bf16* l, float* g) {
  for (int j = (ncol - 1) / 4 * 4; j >= 0; j -= 4) {
    const int width = std::min(4, ncol - j);
    const Bf16* c[4];
    column_group(l, nrow, j, width, c);
    Floats s0{}, s1{}, s2{}, s3{};
    int i = j + width;
    for (; i + kFloats <= nrow; i += kFloats) {
      Floats v, b0, b1, b2, b3;
      load_floats(v, g + i);
      load_group(c, i, b0, b1, b2, b3);
      s0 += b0 * v;
      s1 += b1 * v;
      s2 += b2 * v;
      s3 += b3 * v;
    }
    if (i < nrow) {
      Floats v, b0, b1, b2, b3;
      load_floats(v, g + i);
      Words keep;
      first_lanes(nrow - i, keep);
      load_group(c, i, keep, b0, b1, b2, b3);
      s0 += b0 * v;
      s1 += b1 * v;
      s2 += b2 * v;
      s3 += b3 * v;
    }
    float r[4];
    const float t[4] = {lane_sum(s0), lane_sum(s1), lane_sum(s2), lane_sum(s3)};
    for (int q = 0; q < width; ++q) r[q] = g[j + q] - t[q];
    for (int k = 0; k < width; ++k) {
      float sum = 0.0f;
      for (int q = k; q < width; ++q) sum += to_float(c[k][j + q]) * r[q];
      g[j + k] = sum;
    }
  }
}

/// The supernode's block of L (nrow × ncol, column-major) in bfloat16, as the solve kernels take
/// it: its entries on and below the diagonal, except that each group of four columns (j = 0, 4, …,
/// the last one narrower) has the inverse of its diagonal triangle T (rows and columns j .. j + 3,
/// lower triangular, computed in double) in place of T.
/// @returns the first column whose pivot is not positive or that has an entry beyond bfloat16's
/// range, or −1.
template <class Real>
__attribute__((target_clones("arch=x86-64-v3", "default"))) int round_supernode(int nrow, int ncol,
                                                                                const Real* l, Bf16* out) {
  const auto at = [nrow](int i, int j) { return static_cast<std::ptrdiff_t>(j) * nrow + i; };
  for (int j = 0; j < ncol; j += 4) {
    const int width = std::min(4, ncol - j);
    for (int k = 0; k < width; ++k) {
      if (!(l[at(j + k, j + k)] > Real(0))) return j + k;
    }
    // X = T⁻¹ column by column: X_kk = 1 / T_kk, X_qk = −(Σ_{k ≤ m < q} T_qm X_mk) / T_qq.
    double x[4][4] = {};
    for (int k = 0; k < width; ++k) {
      x[k][k] = 1.0 / static_cast<double>(l[at(j + k, j + k)]);
      for (int q = k + 1; q < width; ++q) {
        double sum = 0.0;
        for (int m = k; m < q; ++m) sum += static_cast<double>(l[at(j + q, j + m)]) * x[m][k];
        x[q][k] = -sum / static_cast<double>(l[at(j + q, j + q)]);
      }
    }
    for (int k = 0; k < width; ++k) {
      unsigned overflow = 0u;
      for (int q = k; q < width; ++q) {
        out[at(j + q, j + k)] = to_bf16(static_cast<float>(x[q][k]));
        overflow |= finite(out[at(j + q, j + k)]) ? 0u : 1u;
      }
      for (int i = j + width; i < nrow; ++i) {
        out[at(i, j + k)] = to_bf16(static_cast<float>(l[at(i, j + k)]));
        overflow |= finite(out[at(i, j + k)]) ? 0u : 1u;
      }
      if (overflow != 0u) return j + k;
    }
  }
  return -1;
}

}  // namespace

void SparseCholesky::Impl::make_approximate() {
  const cholmod_factor& L = *factor;
  const auto [nsuper, super, pi, px, rows, perm] = supernodes(L);
  approximate_values.resize(L.xsize + kFloats);  // the kernels' last masked loads read past L
  approximate_x.resize(L.n);
  std::size_t max_rows = 0;
  // From the current factor: the single-precision one, or CHOLMOD's L->x.
  const auto round_factor = [&](const auto* values) {
    for (int sn = 0; sn < nsuper; ++sn) {
      const int ncol = super[sn + 1] - super[sn], nrow = pi[sn + 1] - pi[sn];
      max_rows = std::max(max_rows, static_cast<std::size_t>(nrow));
      const int column = round_supernode(nrow, ncol, values + px[sn], approximate_values.data() + px[sn]);
      if (column >= 0)
        throw SimulationError(fmt::format(
            "bfloat16 factor: column {} of supernode {} has pivot {} (expected > 0) or an entry beyond "
            "bfloat16's range",
            column, sn, static_cast<double>(values[px[sn] + column * (nrow + 1)])));
    }
  };
  if (single_factor)
    round_factor(single_values.data());
  else
    round_factor(static_cast<const double*>(L.x));
  approximate_work.resize(max_rows + kFloats);
  approximate_current = true;
}

/// Supernode sn's step of the forward solve L̃ z = y (permuted order): y₁ = L̃₁₁⁻¹ y₁ at its columns,
/// y₂ −= L̃₂₁ y₁ at its rows below.
void SparseCholesky::Impl::forward_step(int sn, float* y) {
  const auto [nsuper, super, pi, px, rows, perm] = supernodes(*factor);
  const int k1 = super[sn], ncol = super[sn + 1] - k1, nrow = pi[sn + 1] - pi[sn], below = nrow - ncol;
  float* w = approximate_work.data();
  std::copy(y + k1, y + k1 + ncol, w);
  std::fill(w + ncol, w + nrow + kFloats, 0.0f);
  supernode_forward(nrow, ncol, approximate_values.data() + px[sn], w);
  std::copy(w, w + ncol, y + k1);
  const int* r = rows + pi[sn] + ncol;
  for (int i = 0; i < below; ++i) y[r[i]] += w[ncol + i];
}

/// The slot of row's column w = L̃⁻¹ e_row (permuted), computed on first use: solve_approximate's
/// forward solve restricted to the supernodes it reaches, the path from the row's supernode to the
/// root (a supernode's rows below its columns are rows of its ancestors; the first one is in its
/// parent).
int SparseCholesky::Impl::change_column(int row) {
  int& slot = change_slot[static_cast<std::size_t>(row)];
  if (slot >= 0) return slot;
  const auto [nsuper, super, pi, px, rows, perm] = supernodes(*factor);
  ChangeColumn column;
  float* y = change_scratch.data();
  const int k = inverse_perm[static_cast<std::size_t>(row)];
  y[k] = 1.0f;
  for (int sn = column_super[static_cast<std::size_t>(k)]; sn >= 0;) {
    const int k1 = super[sn], ncol = super[sn + 1] - k1, nrow = pi[sn + 1] - pi[sn];
    forward_step(sn, y);
    column.path.push_back(sn);
    column.offset.push_back(static_cast<int>(column.values.size()));
    column.values.insert(column.values.end(), y + k1, y + k1 + ncol);
    std::fill(y + k1, y + k1 + ncol, 0.0f);
    sn = nrow > ncol ? column_super[static_cast<std::size_t>(rows[pi[sn] + ncol])] : -1;
  }
  slot = static_cast<int>(change_columns.size());
  change_columns.push_back(std::move(column));
  change_gram.emplace_back(change_columns.size(), std::numeric_limits<double>::quiet_NaN());
  return slot;
}

/// wₐ · w_b over the supernodes both paths share (where they meet, up to the root), cached.
double SparseCholesky::Impl::gram(int a, int b) {
  if (b > a) std::swap(a, b);
  double& g = change_gram[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
  if (!std::isnan(g)) return g;
  const int* super = static_cast<const int*>(factor->super);
  const ChangeColumn& p = change_columns[static_cast<std::size_t>(a)];
  const ChangeColumn& q = change_columns[static_cast<std::size_t>(b)];
  double sum = 0.0;
  for (std::size_t i = 0, j = 0; i < p.path.size() && j < q.path.size();) {
    if (p.path[i] < q.path[j]) {
      ++i;
    } else if (q.path[j] < p.path[i]) {
      ++j;
    } else {
      const int sn = p.path[i];
      sum +=
          dot_floats(p.values.data() + p.offset[i], q.values.data() + q.offset[j], super[sn + 1] - super[sn]);
      ++i;
      ++j;
    }
  }
  g = sum;
  return g;
}

/// y += W C⁻¹ Wᵀ y (see set_diagonal_change), between the forward and the backward solve.
void SparseCholesky::Impl::apply_change(float* y) {
  const int* super = static_cast<const int*>(factor->super);
  const std::size_t k = change_active.size();
  const auto each_segment = [&](std::size_t i, const auto& f) {
    const ChangeColumn& c = change_columns[static_cast<std::size_t>(change_active[i])];
    for (std::size_t s = 0; s < c.path.size(); ++s) {
      const int sn = c.path[s];
      f(c.values.data() + c.offset[s], y + super[sn], super[sn + 1] - super[sn]);
    }
  };
  change_u.assign(k, 0.0);
  for (std::size_t i = 0; i < k; ++i)
    each_segment(i,
                 [&](const float* w, const float* v, int count) { change_u[i] += dot_floats(w, v, count); });
  // C t = u with C's Cholesky factor R (lower): R v = u, then Rᵀ t = v.
  const double* r = change_factor.data();
  for (std::size_t i = 0; i < k; ++i) {
    for (std::size_t j = 0; j < i; ++j) change_u[i] -= r[i * k + j] * change_u[j];
    change_u[i] /= r[i * k + i];
  }
  for (std::size_t i = k; i-- > 0;) {
    for (std::size_t j = i + 1; j < k; ++j) change_u[i] -= r[j * k + i] * change_u[j];
    change_u[i] /= r[i * k + i];
  }
  for (std::size_t i = 0; i < k; ++i) {
    const auto t = static_cast<float>(change_u[i]);
    each_segment(i, [&](const float* w, float* v, int count) { add_floats(t, w, v, count); });
  }
}

bool SparseCholesky::set_diagonal_change(const std::vector<int>& rows, const std::vector<double>& decrease) {
  Impl& m = *impl_;
  m.change_active.clear();
  if (rows.size() != decrease.size())
    throw std::invalid_argument("SparseCholesky::set_diagonal_change: expected one decrease per row");
  if (rows.empty()) return true;
  if (!m.factor || !m.factor->is_super || m.factor->xtype != CHOLMOD_REAL) return false;
  if (!m.approximate_current) m.make_approximate();
  const std::size_t k = rows.size();
  std::vector<int> active(k);
  for (std::size_t i = 0; i < k; ++i) {
    if (rows[i] < 0 || rows[i] >= n_ || !(decrease[i] > 0.0))
      throw std::invalid_argument(fmt::format(
          "SparseCholesky::set_diagonal_change: row {} (expected 0 .. {}) with decrease {} (expected > 0)",
          rows[i], n_ - 1, decrease[i]));
    active[i] = m.change_column(rows[i]);
  }
  // C = diag(1 / δ) − Wᵀ W: positive definite exactly when M − Σ δᵢ eᵢ eᵢᵀ is (Haynsworth's inertia
  // additivity on [[I, W], [Wᵀ, −diag(1 / δ)]]); its Cholesky factor, row by row.
  auto& r = m.change_factor;
  r.assign(k * k, 0.0);
  for (std::size_t i = 0; i < k; ++i) {
    for (std::size_t j = 0; j <= i; ++j) {
      double sum = (i == j ? 1.0 / decrease[i] : 0.0) - m.gram(active[i], active[j]);
      for (std::size_t q = 0; q < j; ++q) sum -= r[i * k + q] * r[j * k + q];
      if (j < i) {
        r[i * k + j] = sum / r[j * k + j];
      } else if (sum > 0.0) {
        r[i * k + i] = std::sqrt(sum);
      } else {
        return false;
      }
    }
  }
  m.change_active = std::move(active);
  return true;
}

void SparseCholesky::solve_approximate(const std::vector<double>& b, std::vector<double>& x) {
  Impl& m = *impl_;
  const cholmod_factor& L = *m.factor;
  if (!L.is_super || L.xtype != CHOLMOD_REAL) return solve(b, x);
  const auto [nsuper, super, pi, px, rows, perm] = supernodes(L);
  if (!m.approximate_current) m.make_approximate();
  float* y = m.approximate_x.data();
  float* w = m.approximate_work.data();
  const Bf16* lx = m.approximate_values.data();
  // P A Pᵀ = L Lᵀ with row k of P A Pᵀ row perm[k] of A: y = P b, L Lᵀ y' = y, x = Pᵀ y'.
  for (int k = 0; k < n_; ++k) y[k] = static_cast<float>(b[static_cast<std::size_t>(perm[k])]);
  // Supernode columns k1..k1+ncol, rows: those columns, then `below` rows listed in L.s.
  // Forward (L z = y): z₁ = L₁₁⁻¹ y₁, y₂ −= L₂₁ z₁.
  for (int sn = 0; sn < nsuper; ++sn) m.forward_step(sn, y);
  if (!m.change_active.empty()) m.apply_change(y);
  // Backward (Lᵀ x = z): x₁ = L₁₁⁻ᵀ (z₁ − L₂₁ᵀ x₂).
  for (int sn = nsuper - 1; sn >= 0; --sn) {
    const int k1 = super[sn], ncol = super[sn + 1] - k1, nrow = pi[sn + 1] - pi[sn], below = nrow - ncol;
    std::copy(y + k1, y + k1 + ncol, w);
    const int* r = rows + pi[sn] + ncol;
    for (int i = 0; i < below; ++i) w[ncol + i] = y[r[i]];
    std::fill(w + nrow, w + nrow + kFloats, 0.0f);
    supernode_backward(nrow, ncol, lx + px[sn], w);
    std::copy(w, w + ncol, y + k1);
  }
  x.resize(static_cast<std::size_t>(n_));
  for (int k = 0; k < n_; ++k) x[static_cast<std::size_t>(perm[k])] = static_cast<double>(y[k]);
}

}  // namespace fras::sim
