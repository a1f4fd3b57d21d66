#pragma once
/// The named fault classes of fault campaigns (`fras campaign --faults NAME|FILE|all`): one
/// representative setting of faults.* per class, each strong enough to matter in a 50 ms loop
/// with ε = 0.5 N (EXPERIMENTS.md, fault campaigns). A FILE gives its own faults: section.

#include "core/config.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace fras::safety {

struct FaultClass {
  std::string name;         ///< as on the command line
  std::string description;  ///< the setting in words, with its --set keys
  FaultConfig faults;
};

/// Every class, in a fixed order (the order `--faults all` cycles through).
const std::vector<FaultClass>& fault_classes();
/// @throws InputError naming the known classes for an unknown name.
const FaultClass& fault_class(const std::string& name);
/// The class `--faults all` gives the episode of `seed`: seed mod the number of classes, so that
/// an episode's faults depend on its seed only.
const FaultClass& fault_class_for_seed(std::uint64_t seed);

}  // namespace fras::safety
