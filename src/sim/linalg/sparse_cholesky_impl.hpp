#pragma once
/// SparseCholesky's state, shared by its two source files: the factorisation
/// (sparse_cholesky.cpp) and the bfloat16 preconditioner solves with their diagonal change
/// (approximate_solve.cpp). Private to src/sim/linalg.

#include "sim/linalg/sparse_cholesky.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace fras::sim {

/// bfloat16: the upper half of a float (its 8-bit exponent, 8 bits of significand; unit round-off
/// 2⁻⁸), the preconditioner's storage (SparseCholesky::solve_approximate).
using Bf16 = std::uint16_t;

/// The arrays of CHOLMOD's supernodal factor, typed: supernode s has columns super[s] ..
/// super[s + 1] − 1, rows rows[pi[s]] .. rows[pi[s + 1] − 1] (its own columns first) and its
/// column-major block at x + px[s]; perm is the fill-reducing permutation.
struct Supernodes {
  int nsuper;
  const int *super, *pi, *px, *rows, *perm;
};

inline Supernodes supernodes(const cholmod_factor& L) {
  return {static_cast<int>(L.nsuper),    static_cast<const int*>(L.super), static_cast<const int*>(L.pi),
          static_cast<const int*>(L.px), static_cast<const int*>(L.s),     static_cast<const int*>(L.Perm)};
}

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

}  // namespace fras::sim
