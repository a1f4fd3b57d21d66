#pragma once
/// The Newton matrix on the free dofs of a tetrahedral mesh, A + diag(nodal): A couples every pair
/// of free dofs whose nodes share a tet. The free dofs of a node are consecutive and such a pair of
/// nodes couples all 9 of their dof pairs, so A's values are stored by 3 × 3 node blocks (9 per
/// block, column-major in the block) and a product reads one row index per 9 entries. Block column
/// J (free node) holds its blocks with rows I < J, then its diagonal block (of which only the upper
/// entries are used). The pattern is also kept as the upper triangle in compressed columns, what
/// SparseCholesky analyses and factorises (gather_csc).

#include <array>
#include <cstddef>
#include <vector>

namespace fras::sim {

class NodeBlockMatrix {
 public:
  /// The pattern of `tets` (node indices) on the free dofs: free_index[3 node + k] is the dof's free
  /// index or −1 (a Dirichlet dof); a node's three dofs are free or Dirichlet together, its free dofs
  /// consecutive, nodes in ascending order.
  void build(const std::vector<std::array<int, 4>>& tets, const std::vector<int>& free_index, int free_dofs);

  int size() const { return size_; }  ///< free dofs
  std::size_t value_count() const { return 9 * block_row_.size(); }
  /// The slot in the block values of entry (p, q), p ≤ q (both in the pattern).
  int slot(int p, int q) const;
  const std::vector<int>& col_ptr() const { return col_ptr_; }      ///< upper CSC pattern
  const std::vector<int>& row_index() const { return row_index_; }  ///< upper CSC pattern

  /// y = (A + diag(nodal) + shift I) v, A given by its block values `a`.
  void multiply(const std::vector<double>& a, const std::vector<double>& nodal, const std::vector<double>& v,
                double shift, std::vector<double>& y) const;
  /// Entry (p, p) of A + diag(nodal).
  double diagonal(const std::vector<double>& a, const std::vector<double>& nodal, std::size_t p) const {
    return a[static_cast<std::size_t>(diag_slot_[p])] + nodal[p];
  }
  /// A + diag(nodal) + shift I in the order of the CSC pattern (each column's diagonal entry is its
  /// last), and its diagonal.
  void gather_csc(const std::vector<double>& a, const std::vector<double>& nodal, double shift,
                  std::vector<double>& csc, std::vector<double>& diagonal) const;

 private:
  int size_ = 0;
  std::vector<int> col_ptr_, row_index_;
  std::vector<int> block_ptr_, block_row_;  // per free node J: blocks block_ptr_[J] .. block_ptr_[J + 1] − 1
  std::vector<int> csc_slot_;               // CSC entry k → its slot in the block values
  std::vector<int> diag_slot_;              // per free dof, its slot
};

}  // namespace fras::sim
