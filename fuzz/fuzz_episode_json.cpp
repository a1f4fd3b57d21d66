// libFuzzer target: the reader of episode JSON lines (framework::episode_from_json: campaign
// --out files and MPI gathering). Bad input must be an InputError; what reads must write back
// and read again to the same episode.

#include "core/errors.hpp"
#include "framework/episode_result.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const fras::framework::EpisodeResult r = fras::framework::episode_from_json(text);
    const std::string again = fras::framework::to_json(r, true);
    if (fras::framework::to_json(fras::framework::episode_from_json(again), true) != again) std::abort();
  } catch (const fras::InputError&) {
  }
  return 0;
}
