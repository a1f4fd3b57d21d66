#pragma once
/// The FRAS loop of the paper's Fig. 2 as one episode: situation awareness → task reasoner →
/// motion control → simulated PSMs → FE tissue simulation → situation awareness.

#include "core/config.hpp"
#include "framework/episode.hpp"
#include "framework/trace.hpp"

#include <cstdint>
#include <string>

namespace fras::framework {

struct EpisodeOptions {
  ScenarioKind scenario = ScenarioKind::standard;
  std::uint64_t seed = 1;
  std::string vtk_dir;                  ///< "" = no VTU/PVD output
  EpisodeObserver* observer = nullptr;  ///< trace, recorder; may be null
  double max_episode_s = 600.0;         ///< simulated-time safety stop
};

/// Runs one episode of `options.scenario` on the environment of `options.seed`.
/// The result is a function of (config, scenario, seed) only.
/// @throws InputError for a bad config, mesh or environment; a simulation failure inside the
///         episode ends it with a "safe stop" reason instead.
EpisodeResult run_episode(const Config& config, const EpisodeOptions& options);

}  // namespace fras::framework
