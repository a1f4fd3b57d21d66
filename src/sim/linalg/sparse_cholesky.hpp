#pragma once
/// A thin owner of a CHOLMOD (SuiteSparse) sparse Cholesky factorisation of a symmetric
/// positive-definite matrix given by its upper triangle in compressed-column form. The symbolic
/// analysis (fill-reducing ordering, elimination tree, supernodes) is done once per pattern by
/// analyze(); factorize() redoes only the numeric part (in CHOLMOD's supernodal layout, see
/// factorize()).

#include <memory>
#include <vector>

namespace fras::sim {

/// Fill-reducing orderings CHOLMOD offers (measured in bench/sim, BENCHMARKS.md). least_fill
/// computes AMD and METIS at each symbolic analysis and keeps the one with the fewer nonzeros in L
/// (CHOLMOD's choice among the methods it tried): AMD on the default mesh, METIS on the fine one.
enum class Ordering { amd, metis, nesdis, natural, least_fill };
/// Simplicial (up-looking, no BLAS) or supernodal (dense BLAS blocks) factorisation.
enum class Factorization { automatic, simplicial, supernodal };
/// The arithmetic of a (supernodal) numeric factorisation: double, or single precision where it
/// does not break down (see SparseCholesky::factorize).
enum class Precision { full, single };

class SparseCholesky {
 public:
  explicit SparseCholesky(Ordering ordering = Ordering::amd, Factorization kind = Factorization::automatic);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Symbolic analysis of the n×n pattern (upper triangle, rows sorted within each column).
  /// `col_ptr` has n + 1 entries; the arrays are copied.
  /// With `ordering` (a permutation of 0 .. n − 1, new → old) that fill-reducing ordering is used
  /// instead of computing one (CHOLMOD_GIVEN, then postordered as CHOLMOD does its own).
  void analyze(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_index,
               const std::vector<int>* ordering = nullptr);
  /// The fill-reducing permutation of the last analysis (new → old; CHOLMOD's Perm).
  std::vector<int> permutation() const;
  bool analyzed() const;

  /// Numeric factorisation with the values (same layout as row_index). For a supernodal factor
  /// it is our own left-looking supernodal factorisation (CHOLMOD's algorithm and order of
  /// updates, OpenBLAS dsyrk / dgemm / dpotrf / dtrsm per supernode) into CHOLMOD's symbolic
  /// factor, which solve() then uses as CHOLMOD's own: Debian's CHOLMOD opens an OpenMP region per
  /// supernode update, each a libgomp team start and a futex wake even when inactive, which ours
  /// does not pay (BENCHMARKS.md has the timings). A simplicial factor goes to cholmod_factorize.
  ///
  /// Precision::single factorises in float (OpenBLAS ssyrk / sgemm / spotrf / strsm; faster
  /// than double, BENCHMARKS.md "Figures behind code choices"), for a factor used as a preconditioner;
  /// solve() then has a float factor's accuracy (a relative error of ~6e-8 × cond(A)). Where float breaks
  /// down (a pivot ≤ 0 in rounding: an indefinite matrix, or a definite one with a condition number near 1e7
  /// and beyond) the matrix is factorised again in double, which decides definiteness as for Precision::full.
  /// @returns false if the matrix is not positive definite.
  bool factorize(const std::vector<double>& values, Precision precision = Precision::full);
  /// The same by cholmod_factorize (the reference factorize() is measured against).
  bool factorize_with_cholmod(const std::vector<double>& values);

  /// Solves A x = b with the last factorisation.
  void solve(const std::vector<double>& b, std::vector<double>& x);
  /// Solves A x ≈ b with a bfloat16 copy of the last (supernodal) factorisation, for a
  /// preconditioner: a quarter of the memory traffic of solve(), where the copy's relative error of
  /// ~4e-3 × cond(A) only changes how fast the iteration converges (on the bench's lifts PCG takes
  /// as many iterations as with a float copy: the lagged factor's own error dominates). The copy (L rounded,
  /// each group of four columns' diagonal 4 × 4 triangle inverted) is made at the first call after each
  /// factorize(); the triangular solves are our own kernels per supernode (four columns at a time: their
  /// inverted triangle, then a dense product with the rows below, eight rows at a time with the last eight
  /// masked, in float; x86-64-v3 clones), which read only the entries on and below the diagonal.
  /// Before them each supernode was turned into B = [L₁₁⁻¹; L₂₁ L₁₁⁻¹] by an strsm after each
  /// factorisation and applied by sgemv (strsv / strmv on the diagonal blocks were slower still at
  /// these sizes): the kernels on L need no such update and read as many entries as the products
  /// with B (BENCHMARKS.md). Falls back to solve() for a simplicial factor.
  /// @throws SimulationError when a pivot is not positive or an entry overflows bfloat16.
  void solve_approximate(const std::vector<double>& b, std::vector<double>& x);
  /// From now until the next factorisation, solve_approximate() solves with M − Σᵢ δᵢ eᵢ eᵢᵀ
  /// instead of the bfloat16 copy's M = L̃ L̃ᵀ: the factored matrix with its diagonal entry at each
  /// of `rows` lowered by `decrease` (> 0), exactly (Woodbury: M⁻¹ + L̃⁻ᵀ W C⁻¹ Wᵀ L̃⁻¹, W = L̃⁻¹ E,
  /// C = diag(1 / δ) − Wᵀ W). Each wᵢ is the forward solve of a unit vector, nonzero only on the
  /// supernodes from its row's to the root, computed once per factorisation and row; each
  /// solve then costs two passes over the k columns' entries (~600 each on the default mesh, a
  /// solve reads ~1.3 M) and a k × k triangular pair. For a preconditioner that follows a diagonal
  /// term that fell since the factorisation (the support barrier of nodes lifting off, see
  /// simulation.cpp). Empty rows remove the change.
  /// @returns false, and no change applied, where M − Σ δᵢ eᵢ eᵢᵀ is not positive definite (C is
  /// not) or the factor is simplicial.
  bool set_diagonal_change(const std::vector<int>& rows, const std::vector<double>& decrease);

  /// Nonzeros in the factor L (after factorize).
  double factor_nonzeros() const;
  int size() const { return n_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int n_ = 0;
};

/// Sets the number of OpenBLAS threads (1 inside campaigns that parallelise across episodes).
void set_blas_threads(int threads);

}  // namespace fras::sim
