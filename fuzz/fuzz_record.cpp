// libFuzzer target: the reader of episode records (framework::read_record: the run.jsonl of
// fras run --record that fras monitor --replay serves) and the console's replay of what it read
// (console::Console::replay, then /api/state, /api/mesh and the event stream). Bad input must be
// an InputError of the reader; a record it accepts must replay: the state and the mesh are JSON,
// the stream carries every line of the record and finishes, and control is refused (409).

#include "console/console.hpp"
#include "core/errors.hpp"
#include "framework/record.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<std::string> lines;
  try {
    lines = fras::framework::read_record(in, "fuzz.jsonl");
  } catch (const fras::InputError&) {
    return 0;
  }
  if (lines.empty()) std::abort();
  const std::size_t count = lines.size();
  const std::unique_ptr<fras::console::Console> replay = fras::console::Console::replay(std::move(lines));
  const nlohmann::json state = nlohmann::json::parse(replay->state_json());
  if (!state.is_object() || state["mode"] != "replay" || state["ended"] != true) std::abort();
  if (!nlohmann::json::parse(replay->mesh_json()).is_object()) std::abort();
  fras::console::StreamCursor cursor;
  for (int chunks = 0;; ++chunks) {
    const fras::console::Console::StreamChunk chunk =
        replay->next_events(cursor, std::chrono::milliseconds(0));
    if (chunk.finished) break;
    if (chunk.text.empty() || chunks > 1000000) std::abort();  // a replay's stream always moves on
  }
  if (cursor.next_event != count) std::abort();
  if (replay->command("pause").status != 409) std::abort();
  return 0;
}
