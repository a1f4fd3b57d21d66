#pragma once
/// Preconditioned conjugate gradients (Nocedal & Wright, Alg. 5.3) for the Newton step: solves
/// A x = b for a symmetric operator A (a callable y = A v) with a preconditioner (z = M⁻¹ r), from
/// x = 0, to a relative residual |b − A x| ≤ tolerance |b| or max_iterations. Every iterate is a
/// descent direction of the quadratic model while the curvature along the search directions stays
/// positive (Steihaug 1983); a non-positive one ends the solve.

#include <cmath>
#include <limits>
#include <vector>

namespace fras::sim {

class ConjugateGradients {
 public:
  /// @returns the relative residual reached (0 for b = 0; +∞ on non-positive curvature).
  template <class Multiply, class Precondition>
  double solve(const std::vector<double>& rhs, std::vector<double>& x, double tolerance, int max_iterations,
               const Multiply& multiply, const Precondition& precondition) {
    const std::size_t n = rhs.size();
    auto& r = residual_;
    auto& z = preconditioned_;
    auto& d = direction_;
    auto& ad = product_;
    r = rhs;
    ad.resize(n);
    std::fill(x.begin(), x.end(), 0.0);
    iterations_ = 0;
    double rhs_norm = 0.0;
    for (double b : rhs) rhs_norm += b * b;
    if (!(rhs_norm > 0.0)) return 0.0;
    precondition(r, z);
    d = z;
    double rz = 0.0;
    for (std::size_t p = 0; p < n; ++p) rz += r[p] * z[p];
    double r_norm = rhs_norm;
    for (int k = 0; k < max_iterations; ++k) {
      ++iterations_;
      ++total_iterations_;
      multiply(d, ad);
      double curvature = 0.0;
      for (std::size_t p = 0; p < n; ++p) curvature += d[p] * ad[p];
      if (!(curvature > 0.0)) return std::numeric_limits<double>::infinity();
      const double alpha = rz / curvature;
      r_norm = 0.0;
      for (std::size_t p = 0; p < n; ++p) {
        x[p] += alpha * d[p];
        r[p] -= alpha * ad[p];
        r_norm += r[p] * r[p];
      }
      if (r_norm <= tolerance * tolerance * rhs_norm || k + 1 == max_iterations) break;
      precondition(r, z);
      double rz_next = 0.0;
      for (std::size_t p = 0; p < n; ++p) rz_next += r[p] * z[p];
      const double beta = rz_next / rz;
      rz = rz_next;
      for (std::size_t p = 0; p < n; ++p) d[p] = z[p] + beta * d[p];
    }
    return std::sqrt(r_norm / rhs_norm);
  }

  /// Iterations of the last solve, and of all.
  int iterations() const { return iterations_; }
  long total_iterations() const { return total_iterations_; }

 private:
  std::vector<double> residual_, preconditioned_, direction_, product_;
  int iterations_ = 0;
  long total_iterations_ = 0;
};

}  // namespace fras::sim
