#include "sim/linalg/node_block_matrix.hpp"

#include <algorithm>

namespace fras::sim {
namespace {

/// y = (A + diag(nodal) + shift I) v for the symmetric matrix A of `blocks` free nodes stored by
/// 3 × 3 node blocks: each off-diagonal block A_IJ adds A_IJ v_J to y_I and A_IJᵀ v_I to y_J; the
/// diagonal block is read from its upper entries. An x86-64-v3 clone (FMA).
__attribute__((target_clones("arch=x86-64-v3", "default"))) void block_multiply(
    int blocks, const int* block_ptr, const int* block_row, const double* a, const double* nodal,
    const double* v, double shift, double* y) {
  for (int q = 0; q < 3 * blocks; ++q) y[q] = (nodal[q] + shift) * v[q];
  for (int J = 0; J < blocks; ++J) {
    const double v0 = v[3 * J], v1 = v[3 * J + 1], v2 = v[3 * J + 2];
    double t0 = 0.0, t1 = 0.0, t2 = 0.0;  // Σ_I A_IJᵀ v_I
    const int diagonal = block_ptr[J + 1] - 1;
    for (int k = block_ptr[J]; k < diagonal; ++k) {
      const double* b = a + 9 * static_cast<std::ptrdiff_t>(k);
      const std::ptrdiff_t I = 3 * static_cast<std::ptrdiff_t>(block_row[k]);
      const double u0 = v[I], u1 = v[I + 1], u2 = v[I + 2];
      y[I] += b[0] * v0 + b[3] * v1 + b[6] * v2;
      y[I + 1] += b[1] * v0 + b[4] * v1 + b[7] * v2;
      y[I + 2] += b[2] * v0 + b[5] * v1 + b[8] * v2;
      t0 += b[0] * u0 + b[1] * u1 + b[2] * u2;
      t1 += b[3] * u0 + b[4] * u1 + b[5] * u2;
      t2 += b[6] * u0 + b[7] * u1 + b[8] * u2;
    }
    const double* d =
        a + 9 * static_cast<std::ptrdiff_t>(diagonal);  // upper: d[0], d[3], d[4], d[6], d[7], d[8]
    y[3 * J] += d[0] * v0 + d[3] * v1 + d[6] * v2 + t0;
    y[3 * J + 1] += d[3] * v0 + d[4] * v1 + d[7] * v2 + t1;
    y[3 * J + 2] += d[6] * v0 + d[7] * v1 + d[8] * v2 + t2;
  }
}

}  // namespace

void NodeBlockMatrix::build(const std::vector<std::array<int, 4>>& tets, const std::vector<int>& free_index,
                            int free_dofs) {
  // By node: the free dofs of a node are consecutive and a pair of free nodes that share a tet couples
  // all 9 of their dof pairs, so the scalar pattern follows from the node blocks.
  const int nf = free_dofs;
  size_ = nf;
  const int nodes_free = nf / 3;
  const auto free_node = [&](int node) {
    const int p = free_index[static_cast<std::size_t>(3 * node)];
    return p < 0 ? -1 : p / 3;
  };
  // Per free node J, the free nodes I ≤ J that share a tet with it (duplicates included), by
  // counting then filling.
  std::vector<int> start(static_cast<std::size_t>(nodes_free + 1), 0);
  const auto for_each_pair = [&](const auto& visit) {
    for (const auto& tet : tets) {
      int f[4];
      for (int a = 0; a < 4; ++a) f[a] = free_node(tet[static_cast<std::size_t>(a)]);
      for (int a = 0; a < 4; ++a) {
        if (f[a] < 0) continue;
        for (int b = 0; b < 4; ++b) {
          if (b != a && f[b] >= 0 && f[b] < f[a]) visit(f[a], f[b]);
        }
      }
    }
  };
  for_each_pair([&](int J, int) { ++start[static_cast<std::size_t>(J + 1)]; });
  for (int J = 0; J < nodes_free; ++J)
    start[static_cast<std::size_t>(J + 1)] += start[static_cast<std::size_t>(J)];
  std::vector<int> neighbours(static_cast<std::size_t>(start.back()));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for_each_pair(
      [&](int J, int I) { neighbours[static_cast<std::size_t>(fill[static_cast<std::size_t>(J)]++)] = I; });
  // Block column J: its neighbours I < J sorted and unique, then J itself (the diagonal block last).
  block_ptr_.assign(static_cast<std::size_t>(nodes_free + 1), 0);
  block_row_.clear();
  block_row_.reserve(neighbours.size() / 2 + static_cast<std::size_t>(nodes_free));
  for (int J = 0; J < nodes_free; ++J) {
    const auto first = neighbours.begin() + start[static_cast<std::size_t>(J)];
    const auto last = neighbours.begin() + start[static_cast<std::size_t>(J + 1)];
    std::sort(first, last);
    block_row_.insert(block_row_.end(), first, std::unique(first, last));
    block_row_.push_back(J);
    block_ptr_[static_cast<std::size_t>(J + 1)] = static_cast<int>(block_row_.size());
  }
  // The upper CSC pattern: column 3J + c holds the 3 dofs of each block row I < J, then dofs 3J ..
  // 3J + c; an entry's slot is its block's, at (row mod 3, c).
  col_ptr_.assign(static_cast<std::size_t>(nf + 1), 0);
  row_index_.clear();
  csc_slot_.clear();
  diag_slot_.resize(static_cast<std::size_t>(nf));
  for (int J = 0; J < nodes_free; ++J) {
    const int diagonal = block_ptr_[static_cast<std::size_t>(J + 1)] - 1;
    for (int c = 0; c < 3; ++c) {
      for (int k = block_ptr_[static_cast<std::size_t>(J)]; k < diagonal; ++k) {
        for (int i = 0; i < 3; ++i) {
          row_index_.push_back(3 * block_row_[static_cast<std::size_t>(k)] + i);
          csc_slot_.push_back(9 * k + i + 3 * c);
        }
      }
      for (int i = 0; i <= c; ++i) {
        row_index_.push_back(3 * J + i);
        csc_slot_.push_back(9 * diagonal + i + 3 * c);
      }
      col_ptr_[static_cast<std::size_t>(3 * J + c + 1)] = static_cast<int>(row_index_.size());
      diag_slot_[static_cast<std::size_t>(3 * J + c)] = 9 * diagonal + 4 * c;
    }
  }
}

int NodeBlockMatrix::slot(int p, int q) const {
  // Block (p / 3, q / 3), entry (p mod 3, q mod 3) in it.
  const auto begin = block_row_.begin() + block_ptr_[static_cast<std::size_t>(q / 3)];
  const auto end = block_row_.begin() + block_ptr_[static_cast<std::size_t>(q / 3 + 1)];
  const auto block = static_cast<int>(std::lower_bound(begin, end, p / 3) - block_row_.begin());
  return 9 * block + p % 3 + 3 * (q % 3);
}

void NodeBlockMatrix::multiply(const std::vector<double>& a, const std::vector<double>& nodal,
                               const std::vector<double>& v, double shift, std::vector<double>& y) const {
  block_multiply(static_cast<int>(block_ptr_.size()) - 1, block_ptr_.data(), block_row_.data(), a.data(),
                 nodal.data(), v.data(), shift, y.data());
}

void NodeBlockMatrix::gather_csc(const std::vector<double>& a, const std::vector<double>& nodal, double shift,
                                 std::vector<double>& csc, std::vector<double>& diagonal) const {
  csc.resize(csc_slot_.size());
  for (std::size_t k = 0; k < csc_slot_.size(); ++k) csc[k] = a[static_cast<std::size_t>(csc_slot_[k])];
  diagonal.resize(nodal.size());
  for (std::size_t p = 0; p < nodal.size(); ++p) {
    double& entry = csc[static_cast<std::size_t>(col_ptr_[p + 1] - 1)];
    entry += nodal[p] + shift;
    diagonal[p] = entry;
  }
}

}  // namespace fras::sim
