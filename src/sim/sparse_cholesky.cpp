#include "sim/sparse_cholesky.hpp"

#include "core/errors.hpp"

#include <cblas.h>
#include <cholmod.h>
#include <fmt/format.h>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <vector>

extern "C" void openblas_set_num_threads(int threads);
extern "C" void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
extern "C" void spotrf_(const char* uplo, const int* n, float* a, const int* lda, int* info);

namespace fras::sim {
namespace {

/// Debian's CHOLMOD 3 (SuiteSparse 5.12) is built with OpenMP and opens `num_threads(4)` parallel
/// regions in the supernodal numeric factorisation (CHOLMOD_OMP_NUM_THREADS, fixed at compile
/// time, so omp_set_num_threads cannot lower it). On the 2-core box their spinning worker threads
/// took ~40 % of the CPU of a tick (perf: libgomp spin + kernel futex/yield) for loops of a few
/// thousand entries. We parallelise across episodes and assemble with TBB, so CHOLMOD runs on the
/// calling thread: max-active-levels 0 makes every OpenMP region inactive (1 thread). Looked up
/// at run time: the symbol exists only when libgomp is loaded (i.e. CHOLMOD uses OpenMP). An
/// inactive region still costs a team start and a futex wake: the ticks' numeric factorisation
/// is our own (SparseCholesky::factorize), cholmod_factorize stays the reference and the
/// simplicial path.
void disable_openmp_regions() {
  static std::once_flag once;
  std::call_once(once, [] {
    using SetLevels = void (*)(int);
    if (void* symbol = dlsym(RTLD_DEFAULT, "omp_set_max_active_levels")) {
      reinterpret_cast<SetLevels>(symbol)(0);
    }
  });
}

using Floats = float __attribute__((vector_size(32)));  // 8 floats
constexpr int kFloats = 8;

/// bfloat16: the upper half of a float (its 8-bit exponent, 8 bits of significand; unit round-off
/// 2⁻⁸), the preconditioner's storage (SparseCholesky::solve_approximate). A conversion to float
/// is a 16-bit shift.
using Bf16 = std::uint16_t;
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

/// A pivot below −kIndefinitePivot × its diagonal entry of A means an indefinite matrix in any
/// precision: for a definite one, rounding moves a pivot by ~n ε A_jj at most (the squares of the
/// factor's row sum to A_jj), 2e-5 in float for the few hundred updates a column gets here.
constexpr double kIndefinitePivot = 1e-3;

/// The four BLAS / LAPACK calls of the numeric factorisation (column-major, lower triangle), in
/// double or single precision.
template <class Real>
struct Blas;

template <>
struct Blas<double> {
  /// C = A Aᵀ (lower triangle), A n × k.
  static void syrk(int n, int k, const double* a, int lda, double* c, int ldc) {
    cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, n, k, 1.0, a, lda, 0.0, c, ldc);
  }
  /// C = A Bᵀ, A m × k, B n × k.
  static void gemm(int m, int n, int k, const double* a, int lda, const double* b, int ldb, double* c,
                   int ldc) {
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, m, n, k, 1.0, a, lda, b, ldb, 0.0, c, ldc);
  }
  /// A = L Lᵀ in place; LAPACK's info (0, or the column that is not positive definite, from 1).
  static int potrf(int n, double* a, int lda) {
    int info = 0;
    dpotrf_("L", &n, a, &lda, &info);
    return info;
  }
  /// B = B L⁻ᵀ, B m × n.
  static void trsm(int m, int n, const double* l, int ldl, double* b, int ldb) {
    cblas_dtrsm(CblasColMajor, CblasRight, CblasLower, CblasTrans, CblasNonUnit, m, n, 1.0, l, ldl, b, ldb);
  }
};

template <>
struct Blas<float> {
  static void syrk(int n, int k, const float* a, int lda, float* c, int ldc) {
    cblas_ssyrk(CblasColMajor, CblasLower, CblasNoTrans, n, k, 1.0f, a, lda, 0.0f, c, ldc);
  }
  static void gemm(int m, int n, int k, const float* a, int lda, const float* b, int ldb, float* c, int ldc) {
    cblas_sgemm(CblasColMajor, CblasNoTrans, CblasTrans, m, n, k, 1.0f, a, lda, b, ldb, 0.0f, c, ldc);
  }
  static int potrf(int n, float* a, int lda) {
    int info = 0;
    spotrf_("L", &n, a, &lda, &info);
    return info;
  }
  static void trsm(int m, int n, const float* l, int ldl, float* b, int ldb) {
    cblas_strsm(CblasColMajor, CblasRight, CblasLower, CblasTrans, CblasNonUnit, m, n, 1.0f, l, ldl, b, ldb);
  }
};

/// The arrays of CHOLMOD's supernodal factor, typed: supernode s has columns super[s] ..
/// super[s + 1] − 1, rows rows[pi[s]] .. rows[pi[s + 1] − 1] (its own columns first) and its
/// column-major block at x + px[s]; perm is the fill-reducing permutation.
struct Supernodes {
  int nsuper;
  const int *super, *pi, *px, *rows, *perm;
};

Supernodes supernodes(const cholmod_factor& L) {
  return {static_cast<int>(L.nsuper),    static_cast<const int*>(L.super), static_cast<const int*>(L.pi),
          static_cast<const int*>(L.px), static_cast<const int*>(L.s),     static_cast<const int*>(L.Perm)};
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

struct SparseCholesky::Impl {
  cholmod_common common{};
  cholmod_sparse* matrix = nullptr;
  cholmod_factor* factor = nullptr;
  cholmod_dense* rhs = nullptr;
  cholmod_dense* solution = nullptr;
  cholmod_dense* work_y = nullptr;
  cholmod_dense* work_e = nullptr;
  // solve_approximate(): the supernodal values of `factor` in bfloat16 (round_supernode), valid
  // while approximate_current.
  std::vector<Bf16> approximate_values;
  std::vector<float> approximate_x, approximate_work;
  bool approximate_current = false;
  // set_diagonal_change(): per column slot (a matrix row whose diagonal changed) w = L̃⁻¹ e (L̃ the
  // bfloat16 factor, e that row's unit vector in the permuted order), nonzero only on the
  // supernodes from the row's to the root: their column segments, concatenated. Valid for the
  // current copy (cleared with it), so a slot is computed once per factorisation.
  struct ChangeColumn {
    std::vector<int> path;    // supernodes, ascending
    std::vector<int> offset;  // of each one's segment in values
    std::vector<float> values;
  };
  std::vector<ChangeColumn> change_columns;
  std::vector<int> change_slot;                  // matrix row → its slot, or −1
  std::vector<std::vector<double>> change_gram;  // wₐ · w_b for b ≤ a (NaN: not yet computed)
  std::vector<int> change_active;                // the slots of the change applied now
  std::vector<double> change_factor;             // Cholesky factor of C (k × k, row-major, lower)
  std::vector<double> change_u;
  std::vector<float> change_scratch;  // zero between uses (n)
  std::vector<int> inverse_perm;      // matrix row → its position in the permuted order

  // numeric(): the supernodal factorisation on CHOLMOD's symbolic factor, see factorize().
  // Per supernode (entries value_ptr[S] .. value_ptr[S + 1] − 1), the matrix entries (index in
  // the upper CSC) that go into its block and their place in L->x.
  std::vector<int> value_ptr, value_source;
  std::vector<std::size_t> value_slot;
  std::vector<int> column_super;  // permuted column → its supernode
  std::vector<int> head, next, row_position, row_map;
  std::vector<int> relative;   // one descendant's rows: their positions in S's block
  std::vector<double> update;  // one descendant's update of a supernode
  bool own_numeric = false;
  // A single-precision factorisation (factorize(…, Precision::single)) is held in single_values
  // (L->x's layout) and update_single; L->x then holds it too only once solve() converted it.
  std::vector<float> single_values, update_single;
  bool single_factor = false;  // the current factor is single_values
  bool double_current = true;  // L->x holds the current factor
  // numeric(): the supernode's diagonal entries of A, and whether its last breakdown was at a pivot
  // below −kIndefinitePivot × its entry of A (see factorize()).
  std::vector<double> diagonal;
  bool clearly_indefinite = false;

  void prepare_numeric();
  template <class Real>
  bool numeric(const double* values, Real* lx, Real* c);
  void make_approximate();
  void forward_step(int sn, float* y);
  int change_column(int row);
  double gram(int a, int b);
  void apply_change(float* y);

  /// A new factor: its bfloat16 copy and any diagonal change belong to the old one.
  void invalidate_approximate() {
    approximate_current = false;
    change_columns.clear();
    change_gram.clear();
    change_active.clear();
    std::fill(change_slot.begin(), change_slot.end(), -1);
  }

  void release_matrix() {
    invalidate_approximate();  // the copy belongs to the factor freed here
    if (factor) cholmod_free_factor(&factor, &common);
    if (matrix) cholmod_free_sparse(&matrix, &common);
    if (rhs) cholmod_free_dense(&rhs, &common);
    if (solution) cholmod_free_dense(&solution, &common);
    if (work_y) cholmod_free_dense(&work_y, &common);
    if (work_e) cholmod_free_dense(&work_e, &common);
  }
};

SparseCholesky::SparseCholesky(Ordering ordering, Factorization kind) : impl_(std::make_unique<Impl>()) {
  disable_openmp_regions();
  cholmod_start(&impl_->common);
  auto& c = impl_->common;
  c.print = 0;
  c.nmethods = 1;
  c.postorder = 1;
  switch (ordering) {
    case Ordering::amd: c.method[0].ordering = CHOLMOD_AMD; break;
    case Ordering::metis: c.method[0].ordering = CHOLMOD_METIS; break;
    case Ordering::nesdis: c.method[0].ordering = CHOLMOD_NESDIS; break;
    case Ordering::natural: c.method[0].ordering = CHOLMOD_NATURAL; break;
    case Ordering::least_fill:
      c.nmethods = 2;
      c.method[0].ordering = CHOLMOD_AMD;
      c.method[1].ordering = CHOLMOD_METIS;
      break;
  }
  // Relaxed supernodal amalgamation: merge adjacent supernodes of up to 16 columns always, up to 64
  // while under 80 % explicit zeros, up to 160 under 10 % (CHOLMOD's defaults: 4, 16, 48). The
  // Newton matrix has 3 × 3 node blocks and the tissue is a thin plate, so the default supernodes
  // are narrow and the dense BLAS kernels run on small blocks; the wider ones cut a numeric
  // factorisation by a quarter on both bench meshes (default 9.7 → 7.3 ms, fine 58 → 50 ms with
  // AMD; measured, BENCHMARKS.md). Wider (32, 128, 256) was slower again on the default mesh.
  c.nrelax[0] = 16;
  c.nrelax[1] = 64;
  c.nrelax[2] = 160;
  c.supernodal = kind == Factorization::simplicial   ? CHOLMOD_SIMPLICIAL
                 : kind == Factorization::supernodal ? CHOLMOD_SUPERNODAL
                                                     : CHOLMOD_AUTO;
  c.final_ll = 1;  // keep LLᵀ (no conversion to LDLᵀ after a supernodal factorisation)
}

SparseCholesky::~SparseCholesky() {
  impl_->release_matrix();
  cholmod_finish(&impl_->common);
}

void SparseCholesky::analyze(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_index) {
  auto& c = impl_->common;
  impl_->release_matrix();
  n_ = n;
  const auto nnz = static_cast<std::size_t>(col_ptr.back());
  impl_->matrix = cholmod_allocate_sparse(static_cast<std::size_t>(n), static_cast<std::size_t>(n), nnz, 1, 1,
                                          1, CHOLMOD_REAL, &c);
  if (!impl_->matrix) throw SimulationError("CHOLMOD: out of memory allocating the Newton matrix");
  std::memcpy(impl_->matrix->p, col_ptr.data(), col_ptr.size() * sizeof(int));
  std::memcpy(impl_->matrix->i, row_index.data(), nnz * sizeof(int));
  std::fill_n(static_cast<double*>(impl_->matrix->x), nnz, 0.0);
  {
    // One analysis at a time in the process: METIS (through CHOLMOD) draws from a process-wide
    // random state that it seeds at each call, so concurrent orderings (the episodes of a
    // campaign) changed each other's permutations and the results in the last bits. Analyses are
    // rare (a grasp, a release), so the lock costs nothing measurable.
    static std::mutex analysis;
    const std::lock_guard<std::mutex> lock(analysis);
    impl_->factor = cholmod_analyze(impl_->matrix, &c);
  }
  if (!impl_->factor || c.status < CHOLMOD_OK) throw SimulationError("CHOLMOD: symbolic analysis failed");
  impl_->rhs = cholmod_zeros(static_cast<std::size_t>(n), 1, CHOLMOD_REAL, &c);
  impl_->prepare_numeric();
}

void SparseCholesky::Impl::prepare_numeric() {
  own_numeric = false;
  cholmod_factor& L = *factor;
  if (!L.is_super) return;
  // Numeric supernodal LLᵀ storage (L->x, xsize entries), which factorize() fills itself.
  if (!cholmod_change_factor(CHOLMOD_REAL, 1, 1, 1, 1, &L, &common) || !L.x || L.xtype != CHOLMOD_REAL)
    throw SimulationError("CHOLMOD: out of memory allocating the factor");
  const auto n = static_cast<int>(L.n);
  const auto [nsuper, super, pi, px, rows, perm] = supernodes(L);
  column_super.resize(static_cast<std::size_t>(n));
  std::size_t max_rows = 0, max_cols = 0;
  for (int sn = 0; sn < nsuper; ++sn) {
    for (int k = super[sn]; k < super[sn + 1]; ++k) column_super[static_cast<std::size_t>(k)] = sn;
    max_rows = std::max(max_rows, static_cast<std::size_t>(pi[sn + 1] - pi[sn]));
    max_cols = std::max(max_cols, static_cast<std::size_t>(super[sn + 1] - super[sn]));
  }
  inverse_perm.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) inverse_perm[static_cast<std::size_t>(perm[k])] = k;
  change_slot.assign(static_cast<std::size_t>(n), -1);
  change_scratch.assign(static_cast<std::size_t>(n), 0.0f);
  // Entry (i, j), i ≤ j, of A is entry (r, c) = (max, min) of the permuted lower triangle: column
  // c of its supernode, at the position of row r in the supernode's sorted row list.
  const int* col_ptr = static_cast<const int*>(matrix->p);
  const int* row_index = static_cast<const int*>(matrix->i);
  const auto entries = static_cast<std::size_t>(col_ptr[n]);
  std::vector<int> entry_super(entries);
  std::vector<std::size_t> entry_slot(entries);
  for (int j = 0; j < n; ++j) {
    for (int k = col_ptr[j]; k < col_ptr[j + 1]; ++k) {
      const int a = inverse_perm[static_cast<std::size_t>(row_index[k])],
                b = inverse_perm[static_cast<std::size_t>(j)];
      const int r = std::max(a, b), col = std::min(a, b);
      const int sn = column_super[static_cast<std::size_t>(col)];
      const int* first = rows + pi[sn];
      const int* last = rows + pi[sn + 1];
      const int* at = std::lower_bound(first, last, r);
      if (at == last || *at != r) throw SimulationError("CHOLMOD: an entry of A outside the symbolic factor");
      entry_super[static_cast<std::size_t>(k)] = sn;
      entry_slot[static_cast<std::size_t>(k)] =
          static_cast<std::size_t>(px[sn]) +
          static_cast<std::size_t>(col - super[sn]) * static_cast<std::size_t>(pi[sn + 1] - pi[sn]) +
          static_cast<std::size_t>(at - first);
    }
  }
  value_ptr.assign(static_cast<std::size_t>(nsuper) + 1, 0);
  for (int sn : entry_super) ++value_ptr[static_cast<std::size_t>(sn) + 1];
  for (int sn = 0; sn < nsuper; ++sn)
    value_ptr[static_cast<std::size_t>(sn) + 1] += value_ptr[static_cast<std::size_t>(sn)];
  value_source.resize(entries);
  value_slot.resize(entries);
  std::vector<int> fill(value_ptr.begin(), value_ptr.end() - 1);
  for (std::size_t k = 0; k < entries; ++k) {
    const auto to = static_cast<std::size_t>(fill[static_cast<std::size_t>(entry_super[k])]++);
    value_source[to] = static_cast<int>(k);
    value_slot[to] = entry_slot[k];
  }
  head.assign(static_cast<std::size_t>(nsuper), -1);
  next.assign(static_cast<std::size_t>(nsuper), -1);
  row_position.assign(static_cast<std::size_t>(nsuper), 0);
  row_map.assign(static_cast<std::size_t>(n), 0);
  relative.resize(max_rows);
  update.resize(max_rows * max_cols);
  update_single.resize(max_rows * max_cols);
  diagonal.resize(max_cols);
  single_values.resize(L.xsize);
  single_factor = false;
  double_current = true;
  own_numeric = true;
}

// Left-looking supernodal Cholesky (Ng & Peyton 1993; CHOLMOD's own algorithm) on CHOLMOD's
// symbolic factor: each supernode S, in order, gathers its columns of A (into its zeroed block),
// subtracts the update L_D L_Dᵀ of every earlier supernode D with rows in S's columns (one dsyrk
// and one dgemm, then a scatter by S's row map), then is factorised (dpotrf on its diagonal
// block, dtrsm below). The descendants of S wait in a linked list (head/next), each moved on to
// the next supernode its remaining rows reach.
template <class Real>
bool SparseCholesky::Impl::numeric(const double* values, Real* lx, Real* c) {
  cholmod_factor& L = *factor;
  const auto [nsuper, super, pi, px, rows, perm] = supernodes(L);
  std::fill(head.begin(), head.end(), -1);
  for (int sn = 0; sn < nsuper; ++sn) {
    const int k1 = super[sn], k2 = super[sn + 1], ncol = k2 - k1, nrow = pi[sn + 1] - pi[sn];
    Real* block = lx + px[sn];
    // S's block of A, gathered here rather than for all of L first: it stays in cache for the updates.
    std::fill_n(block, static_cast<std::size_t>(nrow) * static_cast<std::size_t>(ncol), Real(0));
    for (int k = value_ptr[static_cast<std::size_t>(sn)]; k < value_ptr[static_cast<std::size_t>(sn) + 1];
         ++k)
      lx[value_slot[static_cast<std::size_t>(k)]] =
          static_cast<Real>(values[value_source[static_cast<std::size_t>(k)]]);
    for (int k = 0; k < ncol; ++k)
      diagonal[static_cast<std::size_t>(k)] =
          static_cast<double>(block[k + static_cast<std::ptrdiff_t>(k) * nrow]);
    for (int i = 0; i < nrow; ++i) row_map[static_cast<std::size_t>(rows[pi[sn] + i])] = i;
    for (int d = head[static_cast<std::size_t>(sn)]; d >= 0;) {
      const int following = next[static_cast<std::size_t>(d)];
      const int ndcol = super[d + 1] - super[d], ndrow = pi[d + 1] - pi[d];
      const int p = row_position[static_cast<std::size_t>(d)];
      const int* drows = rows + pi[d] + p;
      int ndrow1 = 0;  // D's rows in S's columns, then ndrow2 − ndrow1 below them
      while (p + ndrow1 < ndrow && drows[ndrow1] < k2) ++ndrow1;
      const int ndrow2 = ndrow - p;
      const Real* dblock = lx + px[d] + p;  // rows p.. of D, leading dimension ndrow
      // C = L_D(p:, :) L_D(p : p + ndrow1, :)ᵀ, ndrow2 × ndrow1 (its upper triangle unused).
      Blas<Real>::syrk(ndrow1, ndcol, dblock, ndrow, c, ndrow2);
      if (ndrow2 > ndrow1)
        Blas<Real>::gemm(ndrow2 - ndrow1, ndrow1, ndcol, dblock + ndrow1, ndrow, dblock, ndrow, c + ndrow1,
                         ndrow2);
      int* at = relative.data();
      for (int i = 0; i < ndrow2; ++i) at[i] = row_map[static_cast<std::size_t>(drows[i])];
      for (int j = 0; j < ndrow1; ++j) {
        Real* column = block + static_cast<std::ptrdiff_t>(drows[j] - k1) * nrow;
        const Real* cj = c + static_cast<std::ptrdiff_t>(j) * ndrow2;
        for (int i = j; i < ndrow2; ++i) column[at[i]] -= cj[i];
      }
      row_position[static_cast<std::size_t>(d)] = p + ndrow1;
      if (ndrow2 > ndrow1) {
        const int to = column_super[static_cast<std::size_t>(drows[ndrow1])];
        next[static_cast<std::size_t>(d)] = head[static_cast<std::size_t>(to)];
        head[static_cast<std::size_t>(to)] = d;
      }
      d = following;
    }
    const int info = Blas<Real>::potrf(ncol, block, nrow);
    if (info != 0) {
      // LAPACK leaves the pivot it rejected on the diagonal (the entries after it hold partial
      // Schur complements, which only overestimate their pivots).
      const int k = info - 1;
      clearly_indefinite = static_cast<double>(block[k + static_cast<std::ptrdiff_t>(k) * nrow]) <
                           -kIndefinitePivot * std::abs(diagonal[static_cast<std::size_t>(k)]);
      L.minor = static_cast<std::size_t>(k1 + k);
      return false;
    }
    if (nrow > ncol) {
      Blas<Real>::trsm(nrow - ncol, ncol, block, nrow, block + ncol, nrow);
      row_position[static_cast<std::size_t>(sn)] = ncol;
      const int to = column_super[static_cast<std::size_t>(rows[pi[sn] + ncol])];
      next[static_cast<std::size_t>(sn)] = head[static_cast<std::size_t>(to)];
      head[static_cast<std::size_t>(to)] = sn;
    }
  }
  L.minor = L.n;
  return true;
}

bool SparseCholesky::analyzed() const {
  return impl_->factor != nullptr;
}

bool SparseCholesky::factorize(const std::vector<double>& values, Precision precision) {
  Impl& m = *impl_;
  m.invalidate_approximate();
  if (!m.own_numeric) return factorize_with_cholmod(values);
  if (precision == Precision::single &&
      m.numeric(values.data(), m.single_values.data(), m.update_single.data())) {
    m.single_factor = true;
    m.double_current = false;
    return true;
  }
  // A breakdown in single precision (a definite but ill-conditioned matrix, or an indefinite one):
  // double precision decides, unless the pivot float rejected is clearly negative.
  if (precision == Precision::single && m.clearly_indefinite) return false;
  m.single_factor = false;
  m.double_current = true;
  return m.numeric(values.data(), static_cast<double*>(m.factor->x), m.update.data());
}

bool SparseCholesky::factorize_with_cholmod(const std::vector<double>& values) {
  auto& c = impl_->common;
  std::memcpy(impl_->matrix->x, values.data(), values.size() * sizeof(double));
  c.quick_return_if_not_posdef = 1;
  const int ok = cholmod_factorize(impl_->matrix, impl_->factor, &c);
  impl_->invalidate_approximate();
  impl_->single_factor = false;
  impl_->double_current = true;
  return ok && c.status == CHOLMOD_OK;
}

void SparseCholesky::solve(const std::vector<double>& b, std::vector<double>& x) {
  auto& c = impl_->common;
  if (!impl_->double_current) {
    std::copy(impl_->single_values.begin(), impl_->single_values.end(),
              static_cast<double*>(impl_->factor->x));
    impl_->double_current = true;
  }
  std::memcpy(impl_->rhs->x, b.data(), static_cast<std::size_t>(n_) * sizeof(double));
  // cholmod_solve2 reuses the solution and workspace buffers between calls.
  if (!cholmod_solve2(CHOLMOD_A, impl_->factor, impl_->rhs, nullptr, &impl_->solution, nullptr,
                      &impl_->work_y, &impl_->work_e, &c)) {
    throw SimulationError("CHOLMOD: triangular solve failed");
  }
  x.resize(static_cast<std::size_t>(n_));
  std::memcpy(x.data(), impl_->solution->x, static_cast<std::size_t>(n_) * sizeof(double));
}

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

double SparseCholesky::factor_nonzeros() const {
  return impl_->common.lnz;
}

void set_blas_threads(int threads) {
  openblas_set_num_threads(std::max(1, threads));
}

}  // namespace fras::sim
