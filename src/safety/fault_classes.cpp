#include "safety/fault_classes.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

namespace fras::safety {
namespace {

FaultClass make(std::string name, std::string description, void (*set)(FaultConfig&)) {
  FaultClass c{std::move(name), std::move(description), {}};
  set(c.faults);
  return c;
}

}  // namespace

const std::vector<FaultClass>& fault_classes() {
  static const std::vector<FaultClass> kClasses{
      make("force_noise", "force readings with Gaussian noise, faults.force_noise_n=0.05 (10 % of ε)",
           [](FaultConfig& f) { f.force_noise_n = 0.05; }),
      make("force_bias", "force readings 0.2 N low, faults.force_bias_n=-0.2 (a drifted zero)",
           [](FaultConfig& f) { f.force_bias_n = -0.2; }),
      make("force_dropout", "30 % of the ticks bring no force sample, faults.force_dropout=0.3",
           [](FaultConfig& f) { f.force_dropout = 0.3; }),
      make("force_latency", "force readings 3 ticks (150 ms) old, faults.force_latency_ticks=3",
           [](FaultConfig& f) { f.force_latency_ticks = 3; }),
      make("force_invalid", "0.5 % of the force samples are invalid (NaN), faults.force_invalid=0.005",
           [](FaultConfig& f) { f.force_invalid = 0.005; }),
      make("kinematics_noise", "tool-tip readings with 0.5 mm noise per axis, faults.kinematics_noise_mm=0.5",
           [](FaultConfig& f) { f.kinematics_noise_mm = 0.5; }),
      make("kinematics_latency", "tool-tip readings 3 ticks old, faults.kinematics_latency_ticks=3",
           [](FaultConfig& f) { f.kinematics_latency_ticks = 3; }),
      make("grasp_slip", "the tissue slips out above 0.4 N of true tool force, faults.grasp_slip_n=0.4",
           [](FaultConfig& f) { f.grasp_slip_n = 0.4; }),
      make("deadline_miss", "30 % of the reasoner calls miss their deadline, faults.deadline_miss=0.3",
           [](FaultConfig& f) { f.deadline_miss = 0.3; }),
      make("fe_nonconvergence", "the FE solve fails on 0.5 % of the ticks, faults.fe_nonconvergence=0.005",
           [](FaultConfig& f) { f.fe_nonconvergence = 0.005; }),
      make("arm_fault", "a PSM goes to FAULT on 0.5 % of the ticks, faults.arm_fault=0.005",
           [](FaultConfig& f) { f.arm_fault = 0.005; }),
  };
  return kClasses;
}

const FaultClass& fault_class(const std::string& name) {
  std::string known;
  for (const FaultClass& c : fault_classes()) {
    if (c.name == name) return c;
    if (!known.empty()) known += ", ";
    known += c.name;
  }
  throw InputError(fmt::format("--faults {}: expected a fault class ({}), all, or a YAML file", name, known));
}

const FaultClass& fault_class_for_seed(std::uint64_t seed) {
  const auto& classes = fault_classes();
  return classes[static_cast<std::size_t>(seed % classes.size())];
}

}  // namespace fras::safety
