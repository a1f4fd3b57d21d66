#include "sim/linalg/sparse_cholesky.hpp"
#include "sim/linalg/sparse_cholesky_impl.hpp"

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
/// time, so omp_set_num_threads cannot lower it). Their spinning worker threads took a large share
/// of a tick's CPU (BENCHMARKS.md, "Figures behind code choices") for loops of a few thousand
/// entries. We parallelise across episodes and assemble with TBB, so CHOLMOD runs on the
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

}  // namespace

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
  // factorisation by about a quarter on both bench meshes, wider still was slower (BENCHMARKS.md).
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

void SparseCholesky::analyze(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_index,
                             const std::vector<int>* ordering) {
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
  if (ordering) {
    if (ordering->size() != static_cast<std::size_t>(n))
      throw SimulationError("CHOLMOD: the given ordering does not match the matrix");
    const int methods = c.nmethods, chosen = c.method[0].ordering;
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_GIVEN;
    impl_->factor = cholmod_analyze_p(impl_->matrix, const_cast<int*>(ordering->data()), nullptr, 0, &c);
    c.nmethods = methods;
    c.method[0].ordering = chosen;
  } else {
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

std::vector<int> SparseCholesky::permutation() const {
  if (!impl_->factor) return {};
  const int* perm = static_cast<const int*>(impl_->factor->Perm);
  return std::vector<int>(perm, perm + impl_->factor->n);
}

double SparseCholesky::factor_nonzeros() const {
  return impl_->common.lnz;
}

void set_blas_threads(int threads) {
  openblas_set_num_threads(std::max(1, threads));
}

}  // namespace fras::sim
