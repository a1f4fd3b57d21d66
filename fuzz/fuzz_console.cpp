// libFuzzer target: the console's HTTP request handling (console/api.hpp, handle_request), given
// a request as the server hands it over once cpp-httplib has parsed it. The input is a request in
// HTTP's own layout: "METHOD TARGET" on the first line, "name: value" header lines up to an empty
// line, then the body; the target's path and query are percent-decoded ('+' in the query is a
// space) and header names lower-cased, as httplib and server.cpp do. Each input meets a Console
// that has just started an episode and planned once. Whatever the request: the status is one
// the API documents, a JSON body parses, an error body is {"error": "..."}, and a control request
// without the run's token is refused and changes nothing.

#include "console/api.hpp"
#include "console/console.hpp"
#include "framework/scenario.hpp"

#include <nlohmann/json.hpp>

#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

namespace {

const std::string kToken = "0123456789abcdef0123456789abcdef";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// %XX decoded to its byte (anything else kept), '+' to a space when `plus_is_space`.
std::string decode(std::string_view text, bool plus_is_space) {
  std::string out;
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (text[k] == '%' && k + 2 < text.size()) {
      const int high = hex_value(text[k + 1]), low = hex_value(text[k + 2]);
      if (high >= 0 && low >= 0) {
        out += static_cast<char>(high * 16 + low);
        k += 2;
        continue;
      }
    }
    out += plus_is_space && text[k] == '+' ? ' ' : text[k];
  }
  return out;
}

/// The next line of `text` from `at` (without "\n" or "\r\n"); `at` moves past it.
std::string_view next_line(std::string_view text, std::size_t& at) {
  const std::size_t end = std::min(text.find('\n', at), text.size());
  std::string_view line = text.substr(at, end - at);
  at = end < text.size() ? end + 1 : end;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

fras::console::Request parse_request(std::string_view text) {
  fras::console::Request request;
  std::size_t at = 0;
  const std::string_view first = next_line(text, at);
  const std::size_t space = first.find(' ');
  request.method = std::string(first.substr(0, space));
  const std::string_view target = space == std::string_view::npos ? "" : first.substr(space + 1);
  const std::size_t question = target.find('?');
  request.path = decode(target.substr(0, question), false);
  if (question != std::string_view::npos) {
    std::string_view query = target.substr(question + 1);
    while (!query.empty()) {
      const std::string_view pair = query.substr(0, query.find('&'));
      query.remove_prefix(std::min(query.size(), pair.size() + 1));
      const std::size_t equals = pair.find('=');
      request.query.emplace(decode(pair.substr(0, equals), true),
                            equals == std::string_view::npos ? "" : decode(pair.substr(equals + 1), true));
    }
  }
  while (at < text.size()) {
    const std::string_view line = next_line(text, at);
    if (line.empty()) break;
    const std::size_t colon = line.find(':');
    std::string name(line.substr(0, colon));
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    std::string_view value = colon == std::string_view::npos ? "" : line.substr(colon + 1);
    while (!value.empty() && (value.front() == ' ' || value.front() == '\t')) value.remove_prefix(1);
    request.headers.emplace(std::move(name), std::string(value));
  }
  request.body = std::string(text.substr(at));
  return request;
}

/// A Console as it is once the loop has started and planned (tests/console's fixture).
void start_episode(fras::console::Console& console) {
  fras::Config config;
  fras::framework::Environment environment;
  environment.seed = 2;
  environment.x_min_mm = -50;
  environment.x_max_mm = 50;
  environment.y_min_mm = -50;
  environment.y_max_mm = 50;
  console.on_start(config, fras::framework::ScenarioKind::standard, environment, 100, 300);
  fras::Plan plan;
  plan.status = fras::PlanStatus::found;
  fras::Action reach;
  reach.kind = fras::ActionKind::reach;
  reach.arm = fras::Arm::psm1;
  reach.block = fras::BlockId{2, 3};
  plan.actions = {reach};
  fras::Context context;
  context.grid = 1;
  context.blocks.push_back(fras::BlockFacts{});
  console.on_plan(0.0, "initial plan", context, "the ROI is hidden\n", plan);
}

/// What a request may change: the state without its wall clock, and the event log's length.
std::string changeable(const fras::console::Console& console) {
  nlohmann::json state = nlohmann::json::parse(console.state_json());
  state.erase("wall_s");
  return state.dump() + " " + std::to_string(console.event_bytes());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fras::console::WebFiles files{
      {"/", {"text/html; charset=utf-8", "<html>console</html>"}},
      {"/console.js", {"text/javascript; charset=utf-8", "// console"}}};
  const fras::console::Request request =
      parse_request(std::string_view(reinterpret_cast<const char*>(data), size));
  // A Console is started once and kept while requests leave it as it was (checked below); one that
  // a request changed is started anew, so that every input meets the same state.
  static std::unique_ptr<fras::console::Console> fresh;
  static std::string before;
  if (!fresh) {
    fresh = std::make_unique<fras::console::Console>(fras::console::ConsoleOptions{.pace = 0});
    start_episode(*fresh);
    before = changeable(*fresh);
  }
  fras::console::Console& console = *fresh;
  const fras::console::Response response = fras::console::handle_request(request, console, kToken, files);
  switch (response.status) {
    case 200:
    case 400:
    case 403:
    case 404:
    case 405:
    case 409: break;
    default: std::abort();
  }
  if (response.content_type == "application/json") {
    if (!nlohmann::json::accept(response.body)) std::abort();
    const nlohmann::json body = nlohmann::json::parse(response.body);
    if (response.status != 200 && !(body.is_object() && body.contains("error") && body["error"].is_string()))
      std::abort();
  }
  const bool control = request.path == "/api/control";
  if (control && response.status == 200 && !fras::console::authorized(request, kToken)) std::abort();
  const bool changed = changeable(console) != before;
  if (response.status != 200 && changed) std::abort();
  if (changed) fresh.reset();
  return 0;
}
