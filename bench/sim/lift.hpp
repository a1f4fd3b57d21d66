#pragma once
/// The lift that bench/sim measures (sim_bench, sim_ticks): default tissue at `element_mm`,
/// solver.threads = 1, three APs well away from the grasp (the campaign's typical far-from-AP
/// pull), the top surface grasped at the centre and lifted to 10 mm in 1 mm ticks; the ticks
/// measured continue from there.

#include "sim/mesh/mesh.hpp"
#include "sim/simulation.hpp"

namespace fras::bench {

constexpr double kMidLiftMm = 5.0;  // lifted to 5 + kMidLiftMm mm before measuring
constexpr double kLiftStartMm = 5.0 + kMidLiftMm;

inline sim::TissueSimulation lifted(double element_mm, sim::Ordering ordering = sim::Ordering::least_fill,
                                    sim::Factorization kind = sim::Factorization::automatic,
                                    MaterialModel material = MaterialModel::stvk) {
  Config c;
  c.tissue.element_mm = element_mm;
  c.tissue.material = material;
  c.solver.threads = 1;
  sim::TissueSimulation s(c, sim::make_box_mesh(c.tissue),
                          {{Vec3(-35, -45, 0), 5}, {Vec3(35, 45, 0), 5}, {Vec3(-35, 45, 0), 5}});
  s.set_linear_solver(ordering, kind);
  s.step({Vec3(0, 0, 5), Vec3(0, 0, 5)});
  s.grasp(Arm::psm1, Vec3(0, 0, 5));
  for (int h = 1; h <= static_cast<int>(kMidLiftMm); ++h) s.step({Vec3(0, 0, 5 + h), Vec3(0, 0, 5)});
  return s;
}

}  // namespace fras::bench
