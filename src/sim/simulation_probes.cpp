// What benches and tests use to look inside the tissue simulation: the factorisation timer
// (sim_bench), the incremental potential's energy, gradient and Hessian at given positions (the
// finite-difference tests) and the linear solver's switches (ordering, factorisation kind).

#include "core/errors.hpp"
#include "sim/simulation.hpp"
#include "sim/simulation_impl.hpp"

#include <fmt/format.h>

#include <vector>

namespace fras::sim {

double TissueSimulation::time_factorization_ms(FactorizationTimer timer) {
  auto& s = *impl_;
  if (s.pattern_dirty) s.build_pattern();
  double energy = 0.0;
  if (!s.potential->evaluate(s.x, true, true, true, false, energy))
    throw SimulationError("time_factorization_ms: invalid state");
  // One untimed factorisation first: the ticks factorise in single precision and never write the
  // double factor, so the first cholmod_factorize after them would time faulting its pages in.
  const bool with_cholmod = timer == FactorizationTimer::cholmod;
  s.newton->factorize(*s.potential, 0.0, with_cholmod);
  const double start = now_ms();
  // The timed factor replaces the lagged one that newton() would precondition with next (both
  // timers fill the same factor).
  NewtonState& state = s.newton->state();
  state.factor_valid = s.newton->factorize(*s.potential, 0.0, with_cholmod);
  state.factor_projected = true;
  state.factor_shift = 0.0;
  const double elapsed = now_ms() - start;
  if (!state.factor_valid) throw SimulationError("time_factorization_ms: matrix not positive definite");
  return elapsed;
}

PotentialProbe TissueSimulation::probe_potential(const std::vector<Vec3>& positions_mm, bool with_hessian) {
  auto& s = *impl_;
  if (positions_mm.size() != static_cast<std::size_t>(s.n))
    throw InputError(fmt::format("probe_potential: expected {} positions, got {}", s.n, positions_mm.size()));
  if (s.pattern_dirty) s.build_pattern();
  Eigen::VectorXd at(3 * s.n);
  for (int i = 0; i < s.n; ++i) at.segment<3>(3 * i) = positions_mm[static_cast<std::size_t>(i)] * kMm;
  IncrementalPotential& potential = *s.potential;
  potential.elements().invalidate_hessians();  // every element Hessian exact at `at`
  PotentialProbe probe;
  probe.valid = potential.evaluate(at, true, with_hessian, false, false, probe.energy_j);
  if (!probe.valid) return probe;
  probe.gradient_n = potential.gradient();
  probe.free_dofs = potential.free_dofs();
  const std::size_t nf = probe.free_dofs.size();
  probe.regularisation_n_m.resize(static_cast<Eigen::Index>(nf));
  for (std::size_t p = 0; p < nf; ++p)
    probe.regularisation_n_m(static_cast<Eigen::Index>(p)) =
        potential.terms().mass(probe.free_dofs[p] / 3) * potential.terms().regularisation;
  if (!with_hessian) return probe;
  probe.free_hessian_n_m.resize(static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(nf));
  std::vector<double> unit(nf, 0.0), column(nf, 0.0);
  for (std::size_t q = 0; q < nf; ++q) {
    unit[q] = 1.0;
    potential.multiply(unit, 0.0, column);
    unit[q] = 0.0;
    for (std::size_t p = 0; p < nf; ++p)
      probe.free_hessian_n_m(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(q)) = column[p];
  }
  return probe;
}

void TissueSimulation::set_linear_solver(Ordering ordering, Factorization kind) {
  impl_->newton->set_linear_solver(ordering, kind);
  impl_->ordering = ordering;
  impl_->factorization = kind;
  impl_->mesh_ordering.reset();
  impl_->pattern_dirty = true;
}

double TissueSimulation::factor_nonzeros() const {
  return impl_->newton->factor_nonzeros();
}

}  // namespace fras::sim
