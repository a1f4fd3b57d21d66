// libFuzzer target: the YAML config loader with --set overrides (core/config.hpp). The input is a
// config file, then after a NUL byte one override per line. Bad input must be an InputError;
// whatever loads must dump to YAML that loads back to the same config, and hold its physical
// parameters within the ranges that keep every episode bounded (README, "Every input ends in
// bounded time"): a value outside that loads is a finding.

#include "core/config.hpp"
#include "core/errors.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

const std::string& scratch_path() {
  // In memory (/dev/shm) where there is one: the loader reads a file.
  static const std::string path = std::string(access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") +
                                  "/fras_fuzz_config_" + std::to_string(getpid()) + ".yaml";
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  {
    std::ofstream file(scratch_path(), std::ios::binary | std::ios::trunc);
    file << input.substr(0, nul);
  }
  std::vector<std::string> overrides;
  if (nul != std::string::npos) {
    std::stringstream lines(input.substr(nul + 1));
    for (std::string line; std::getline(lines, line);) overrides.push_back(line);
  }
  fras::Config config;
  try {
    config = fras::load_config(scratch_path(), overrides);
  } catch (const fras::InputError&) {
    return 0;
  }
  const fras::TissueConfig& t = config.tissue;
  const auto within = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  bool physical = within(t.young_modulus_kpa, 0.1, 5000) && within(t.poisson_ratio, 0, 0.49) &&
                  within(t.density_kg_m3, 500, 2500) && within(t.gravity_m_s2, 0, 100) &&
                  within(config.attachments.spring_stiffness_n_m, 10, 1e6) &&
                  within(config.grasp.spring_stiffness_n_m, 10, 1e6) &&
                  config.solver.tick_budget_newton_iterations >= 1 && config.solver.tick_budget_s > 0;
  for (double side : t.size_mm) physical = physical && within(side, 1, 1000);
  if (!physical) std::abort();
  const std::string dumped = fras::dump_config(config);
  {
    std::ofstream file(scratch_path(), std::ios::binary | std::ios::trunc);
    file << dumped;
  }
  // A config that loaded must round-trip: its dump loads back to the same dump.
  if (fras::dump_config(fras::load_config(scratch_path())) != dumped) std::abort();
  return 0;
}
