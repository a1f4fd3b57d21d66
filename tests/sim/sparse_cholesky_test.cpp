// The CHOLMOD wrapper: solves against a known solution, its own supernodal factorisation against
// cholmod_factorize, its single-precision variant with the fallback to double, the bfloat16 solve
// used as the Newton solver's preconditioner against the double one (also with a lowered diagonal,
// set_diagonal_change), and the simplicial fallback.

#include "sim/linalg/sparse_cholesky.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

namespace fras::sim {
namespace {

/// A 3-D grid operator: 7-point Laplacian plus `shift` on the diagonal, with random positive
/// off-diagonal weights so that no two columns are alike; upper triangle, compressed columns.
struct Matrix {
  int n = 0;
  std::vector<int> col_ptr, row_index;
  std::vector<double> values;

  std::vector<double> times(const std::vector<double>& v) const {
    std::vector<double> y(static_cast<std::size_t>(n), 0.0);
    for (int c = 0; c < n; ++c) {
      for (int k = col_ptr[static_cast<std::size_t>(c)]; k < col_ptr[static_cast<std::size_t>(c) + 1]; ++k) {
        const auto r = static_cast<std::size_t>(row_index[static_cast<std::size_t>(k)]);
        const double a = values[static_cast<std::size_t>(k)];
        y[r] += a * v[static_cast<std::size_t>(c)];
        if (r != static_cast<std::size_t>(c)) y[static_cast<std::size_t>(c)] += a * v[r];
      }
    }
    return y;
  }
};

Matrix grid_operator(int side, double shift, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> weight(0.5, 1.5);
  Matrix m;
  m.n = side * side * side;
  auto index = [side](int i, int j, int k) { return (k * side + j) * side + i; };
  std::vector<double> diagonal(static_cast<std::size_t>(m.n), shift);
  std::vector<std::vector<std::pair<int, double>>> upper(static_cast<std::size_t>(m.n));
  for (int k = 0; k < side; ++k) {
    for (int j = 0; j < side; ++j) {
      for (int i = 0; i < side; ++i) {
        const int c = index(i, j, k);
        for (const int r : {i > 0 ? index(i - 1, j, k) : -1, j > 0 ? index(i, j - 1, k) : -1,
                            k > 0 ? index(i, j, k - 1) : -1}) {
          if (r < 0) continue;
          const double w = weight(rng);
          upper[static_cast<std::size_t>(c)].emplace_back(r, -w);
          diagonal[static_cast<std::size_t>(c)] += w;
          diagonal[static_cast<std::size_t>(r)] += w;
        }
      }
    }
  }
  m.col_ptr.push_back(0);
  for (int c = 0; c < m.n; ++c) {
    auto& column = upper[static_cast<std::size_t>(c)];
    std::sort(column.begin(), column.end());
    for (const auto& [r, a] : column) {
      m.row_index.push_back(r);
      m.values.push_back(a);
    }
    m.row_index.push_back(c);
    m.values.push_back(diagonal[static_cast<std::size_t>(c)]);
    m.col_ptr.push_back(static_cast<int>(m.row_index.size()));
  }
  return m;
}

double relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0.0, norm = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    diff += (a[k] - b[k]) * (a[k] - b[k]);
    norm += b[k] * b[k];
  }
  return std::sqrt(diff / norm);
}

std::vector<double> random_vector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& x : v) x = normal(rng);
  return v;
}

/// A factorisation of `m` (analysed and factorised; fails the test if not definite).
std::unique_ptr<SparseCholesky> factorized(const Matrix& m, Ordering ordering, Factorization kind) {
  auto cholesky = std::make_unique<SparseCholesky>(ordering, kind);
  cholesky->analyze(m.n, m.col_ptr, m.row_index);
  EXPECT_TRUE(cholesky->factorize(m.values));
  return cholesky;
}

/// The double and the bfloat16 factor's solution of A x = b.
struct Solutions {
  std::vector<double> exact, approximate;
};
Solutions both_solves(SparseCholesky& cholesky, const std::vector<double>& b) {
  Solutions x;
  cholesky.solve(b, x.exact);
  cholesky.solve_approximate(b, x.approximate);
  return x;
}

TEST(SparseCholesky, SolvesAKnownSystem) {
  const Matrix m = grid_operator(14, 0.1, 1);
  const auto cholesky = factorized(m, Ordering::amd, Factorization::supernodal);
  const std::vector<double> expected = random_vector(m.n, 2);
  std::vector<double> x;
  cholesky->solve(m.times(expected), x);
  EXPECT_LT(relative_difference(x, expected), 1e-10);
}

TEST(SparseCholesky, ApproximateSolveAgreesToBfloat16Precision) {
  const Matrix m = grid_operator(14, 0.1, 3);
  const auto cholesky = factorized(m, Ordering::amd, Factorization::supernodal);
  const std::vector<double> b = random_vector(m.n, 4);
  const Solutions x = both_solves(*cholesky, b);
  const double difference = relative_difference(x.approximate, x.exact);
  // bfloat16 has a 3.9e-3 unit round-off and this operator a condition number of ~1e2 (measured
  // 3.1e-3; a float copy gave 1.4e-7)
  EXPECT_LT(difference, 2e-2);
  EXPECT_GT(difference, 1e-5) << "the copy should be bfloat16, not float or double";

  // A new factorisation (other values, same pattern) renews the bfloat16 copy.
  Matrix shifted = m;
  for (int c = 0; c < m.n; ++c)
    shifted.values[static_cast<std::size_t>(m.col_ptr[static_cast<std::size_t>(c) + 1] - 1)] += 5.0;
  ASSERT_TRUE(cholesky->factorize(shifted.values));
  const Solutions renewed = both_solves(*cholesky, b);
  EXPECT_LT(relative_difference(renewed.approximate, renewed.exact), 2e-2);
  EXPECT_GT(relative_difference(renewed.exact, x.exact), 1e-3) << "the shift should change the solution";
}

/// The matrix with an extra diagonal term (5 to 20, the diagonal is ~6) at every `stride`-th row,
/// as the support barrier adds to the nodes resting on it, and the rows and amounts by which
/// `lowered`, the matrix without them, falls from it.
struct Lowering {
  Matrix stiff, lowered;
  std::vector<int> rows;
  std::vector<double> decrease;
};
Lowering lowering(int side, int stride, unsigned seed) {
  Lowering l;
  l.lowered = grid_operator(side, 0.1, seed);
  l.stiff = l.lowered;
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<double> amount(5.0, 20.0);
  for (int c = 0; c < l.stiff.n; c += stride) {
    const auto diagonal = static_cast<std::size_t>(l.stiff.col_ptr[static_cast<std::size_t>(c) + 1] - 1);
    l.rows.push_back(c);
    l.decrease.push_back(amount(rng));
    l.stiff.values[diagonal] += l.decrease.back();
  }
  return l;
}

/// set_diagonal_change: the bfloat16 solve of the factored matrix with its diagonal lowered at 55
/// scattered rows (the rows' columns w reach different paths of the elimination tree, which meet
/// towards the root), to bfloat16 precision of the lowered matrix, as if it had been factorised.
TEST(SparseCholesky, DiagonalChangeSolvesTheLoweredMatrix) {
  const Lowering l = lowering(14, 50, 21);
  const auto stiff = factorized(l.stiff, Ordering::amd, Factorization::supernodal);
  const auto lowered = factorized(l.lowered, Ordering::amd, Factorization::supernodal);
  const std::vector<double> b = random_vector(l.stiff.n, 22);
  std::vector<double> expected, plain, changed;
  lowered->solve(b, expected);
  stiff->solve_approximate(b, plain);
  ASSERT_GT(relative_difference(plain, expected), 0.1) << "the change should matter";
  ASSERT_TRUE(stiff->set_diagonal_change(l.rows, l.decrease));
  stiff->solve_approximate(b, changed);
  // The bfloat16 copy's error is relative to the factored matrix, up to 4× the lowered one's
  // diagonal here: measured 6.9e-3 (a factorisation of the lowered matrix: 3.1e-3, see
  // ApproximateSolveAgreesToBfloat16Precision); uncorrected 0.28.
  EXPECT_LT(relative_difference(changed, expected), 2e-2);
  // Another change replaces it: half the rows, the factored matrix elsewhere.
  const std::vector<int> half_rows(l.rows.begin(), l.rows.begin() + 27);
  const std::vector<double> half_decrease(l.decrease.begin(), l.decrease.begin() + 27);
  ASSERT_TRUE(stiff->set_diagonal_change(half_rows, half_decrease));
  Matrix half = l.stiff;
  for (std::size_t i = 0; i < half_rows.size(); ++i)
    half.values[static_cast<std::size_t>(half.col_ptr[static_cast<std::size_t>(half_rows[i]) + 1] - 1)] -=
        half_decrease[i];
  const auto half_factor = factorized(half, Ordering::amd, Factorization::supernodal);
  std::vector<double> half_expected, half_changed;
  half_factor->solve(b, half_expected);
  stiff->solve_approximate(b, half_changed);
  EXPECT_LT(relative_difference(half_changed, half_expected), 2e-2);
  // No rows: the factored matrix again; so after a new factorisation, which drops the change.
  ASSERT_TRUE(stiff->set_diagonal_change({}, {}));
  std::vector<double> again;
  stiff->solve_approximate(b, again);
  EXPECT_EQ(again, plain);
  ASSERT_TRUE(stiff->set_diagonal_change(l.rows, l.decrease));
  ASSERT_TRUE(stiff->factorize(l.stiff.values));
  stiff->solve_approximate(b, again);
  EXPECT_EQ(again, plain);
}

/// A change that would leave the matrix indefinite is refused and not applied; bad arguments throw.
TEST(SparseCholesky, DiagonalChangeOfADefiniteMatrixIntoAnIndefiniteOneIsRefused) {
  Lowering l = lowering(10, 30, 23);
  const auto stiff = factorized(l.stiff, Ordering::amd, Factorization::supernodal);
  const std::vector<double> b = random_vector(l.stiff.n, 24);
  std::vector<double> plain, after;
  stiff->solve_approximate(b, plain);
  // Row 30's diagonal lowered past zero.
  const auto diagonal = static_cast<std::size_t>(l.stiff.col_ptr[31] - 1);
  l.decrease[1] = l.stiff.values[diagonal] + 1.0;
  EXPECT_FALSE(stiff->set_diagonal_change(l.rows, l.decrease));
  stiff->solve_approximate(b, after);
  EXPECT_EQ(after, plain);
  EXPECT_THROW(stiff->set_diagonal_change({0, 1}, {1.0}), std::invalid_argument);
  EXPECT_THROW(stiff->set_diagonal_change({0}, {-1.0}), std::invalid_argument);
  EXPECT_THROW(stiff->set_diagonal_change({l.stiff.n}, {1.0}), std::invalid_argument);
}

/// Precision::single: a float factorisation, solved to float accuracy, and its bfloat16 copy.
TEST(SparseCholesky, SingleFactorisationSolvesToFloatAccuracy) {
  const Matrix m = grid_operator(14, 0.1, 15);
  SparseCholesky cholesky(Ordering::amd, Factorization::supernodal);
  cholesky.analyze(m.n, m.col_ptr, m.row_index);
  ASSERT_TRUE(cholesky.factorize(m.values, Precision::single));
  const std::vector<double> expected = random_vector(m.n, 16);
  const std::vector<double> b = m.times(expected);
  const Solutions x = both_solves(cholesky, b);
  // float's unit round-off 6e-8 times this operator's condition number of ~1e2
  EXPECT_LT(relative_difference(x.exact, expected), 1e-5);
  EXPECT_GT(relative_difference(x.exact, expected), 1e-12) << "the factor should be float, not double";
  EXPECT_LT(relative_difference(x.approximate, expected), 2e-2);
  // A double factorisation after it replaces it.
  ASSERT_TRUE(cholesky.factorize(m.values));
  std::vector<double> full;
  cholesky.solve(b, full);
  EXPECT_LT(relative_difference(full, expected), 1e-10);
}

/// A definite matrix that float cannot factorise (pairs [[1, 1], [1, 1 + 1e-10]]: 1 + 1e-10 rounds
/// to 1 in float, so the second pivot is 0) is factorised in double instead.
TEST(SparseCholesky, SingleFactorisationFallsBackToDoubleWhereFloatBreaksDown) {
  Matrix m;
  m.n = 40;
  m.col_ptr.push_back(0);
  for (int c = 0; c < m.n; ++c) {
    if (c % 2 == 1) {
      m.row_index.push_back(c - 1);
      m.values.push_back(1.0);
    }
    m.row_index.push_back(c);
    m.values.push_back(c % 2 == 1 ? 1.0 + 1e-10 : 1.0);
    m.col_ptr.push_back(static_cast<int>(m.row_index.size()));
  }
  SparseCholesky cholesky(Ordering::amd, Factorization::supernodal);
  cholesky.analyze(m.n, m.col_ptr, m.row_index);
  ASSERT_TRUE(cholesky.factorize(m.values, Precision::single));
  const std::vector<double> expected = random_vector(m.n, 17);
  std::vector<double> x;
  cholesky.solve(m.times(expected), x);
  // condition number 4e10: double's 1e-16 leaves ~1e-6; float's factor would not exist
  EXPECT_LT(relative_difference(x, expected), 1e-4);
}

/// Indefinite stays indefinite in single precision (float breaks down, then double does).
TEST(SparseCholesky, SingleFactorisationReportsAnIndefiniteMatrix) {
  Matrix m = grid_operator(8, 0.1, 18);
  m.values[static_cast<std::size_t>(m.col_ptr[20] - 1)] = -1.0;
  SparseCholesky cholesky(Ordering::amd, Factorization::supernodal);
  cholesky.analyze(m.n, m.col_ptr, m.row_index);
  EXPECT_FALSE(cholesky.factorize(m.values, Precision::single));
}

/// factorize() is our own supernodal factorisation on CHOLMOD's symbolic factor: it must give
/// CHOLMOD's factor (the same left-looking order of updates) under either ordering.
TEST(SparseCholesky, OwnFactorisationIsCholmods) {
  const Matrix m = grid_operator(14, 0.1, 11);
  const std::vector<double> expected = random_vector(m.n, 12);
  const std::vector<double> b = m.times(expected);
  for (const Ordering ordering : {Ordering::amd, Ordering::metis}) {
    SparseCholesky cholesky(ordering, Factorization::supernodal);
    cholesky.analyze(m.n, m.col_ptr, m.row_index);
    std::vector<double> own, reference;
    ASSERT_TRUE(cholesky.factorize(m.values));
    cholesky.solve(b, own);
    ASSERT_TRUE(cholesky.factorize_with_cholmod(m.values));
    cholesky.solve(b, reference);
    EXPECT_LT(relative_difference(own, expected), 1e-10);
    EXPECT_LT(relative_difference(own, reference), 1e-13);
  }
}

TEST(SparseCholesky, IndefiniteMatrixIsReportedAndTheNextFactorisationRecovers) {
  const Matrix m = grid_operator(10, 0.1, 13);
  Matrix indefinite = m;
  // The grid Laplacian's smallest eigenvalues are ~0.1–0.3: −1 on the diagonal makes it indefinite.
  for (int c = 0; c < m.n; ++c)
    indefinite.values[static_cast<std::size_t>(m.col_ptr[static_cast<std::size_t>(c) + 1] - 1)] -= 1.0;
  SparseCholesky cholesky(Ordering::amd, Factorization::supernodal);
  cholesky.analyze(m.n, m.col_ptr, m.row_index);
  EXPECT_FALSE(cholesky.factorize(indefinite.values));
  EXPECT_FALSE(cholesky.factorize_with_cholmod(indefinite.values));
  ASSERT_TRUE(cholesky.factorize(m.values));
  const std::vector<double> expected = random_vector(m.n, 14);
  std::vector<double> x;
  cholesky.solve(m.times(expected), x);
  EXPECT_LT(relative_difference(x, expected), 1e-10);
}

TEST(SparseCholesky, ApproximateSolveOfASimplicialFactorIsTheDoubleOne) {
  const Matrix m = grid_operator(6, 0.1, 5);
  const auto cholesky = factorized(m, Ordering::amd, Factorization::simplicial);
  const Solutions x = both_solves(*cholesky, random_vector(m.n, 6));
  EXPECT_EQ(x.approximate, x.exact);
}

TEST(SparseCholesky, LeastFillKeepsTheOrderingWithFewerNonzeros) {
  const Matrix m = grid_operator(12, 0.1, 9);
  const double amd = factorized(m, Ordering::amd, Factorization::supernodal)->factor_nonzeros();
  const double metis = factorized(m, Ordering::metis, Factorization::supernodal)->factor_nonzeros();
  const double least = factorized(m, Ordering::least_fill, Factorization::supernodal)->factor_nonzeros();
  EXPECT_NE(amd, metis);
  EXPECT_EQ(least, std::min(amd, metis));
}

/// METIS draws from a process-wide random state: two threads ordering at once used to get other
/// orderings than one alone (and a campaign other results with --jobs 2 than with --jobs 1).
TEST(SparseCholesky, MetisOrderingIsTheSameWhenThreadsAnalyseAtOnce) {
  const Matrix m = grid_operator(12, 0.1, 7);
  const std::vector<double> b = random_vector(m.n, 8);
  auto solution = [&m, &b] {
    std::vector<double> x;
    factorized(m, Ordering::metis, Factorization::supernodal)->solve(b, x);
    return x;
  };
  const std::vector<double> alone = solution();
  constexpr int kRounds = 8;
  std::array<std::vector<std::vector<double>>, 2> results;
  {
    std::array<std::thread, 2> threads;
    for (std::size_t t = 0; t < threads.size(); ++t) {
      threads[t] = std::thread([&results, &solution, t] {
        for (int k = 0; k < kRounds; ++k) results[t].push_back(solution());
      });
    }
    for (std::thread& t : threads) t.join();
  }
  for (const auto& per_thread : results) {
    for (const std::vector<double>& x : per_thread) EXPECT_EQ(x, alone);
  }
}

}  // namespace
}  // namespace fras::sim
