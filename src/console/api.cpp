#include "console/api.hpp"

#include "core/data_dir.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <sstream>

namespace fras::console {

namespace {

/// The JSON text of `j`. Error messages echo part of the request (its path, its command), which
/// need not be UTF-8 and may be cut inside a character: such bytes become U+FFFD instead of making
/// dump() throw (found by fuzz_console; the server answered 500 instead of the 404 it documents).
std::string json_text(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Response error(int status, const std::string& message) {
  return {status, "application/json", json_text(nlohmann::json{{"error", message}})};
}

std::string read_file(const std::filesystem::path& path, const std::string& installed_by) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(
        fmt::format("{}: not found (the console's page needs it; {})", path.string(), installed_by));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Constant-time comparison: the time taken does not tell how many leading characters match (the
/// length is no secret: always 32 digits).
bool same_secret(const std::string& given, const std::string& secret) {
  if (given.size() != secret.size()) return false;
  unsigned char difference = 0;
  for (std::size_t k = 0; k < given.size(); ++k)
    difference |= static_cast<unsigned char>(given[k] ^ secret[k]);
  return difference == 0;
}

bool is_ipv6(const std::string& host) {
  std::array<unsigned char, 16> address{};
  return inet_pton(AF_INET6, host.c_str(), address.data()) == 1;
}

bool is_ip_literal(const std::string& host) {
  std::array<unsigned char, 16> address{};
  return inet_pton(AF_INET, host.c_str(), address.data()) == 1 || is_ipv6(host);
}

std::string lower_case(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

}  // namespace

bool host_allowed(const Request& request, const std::string& bound_host, int port) {
  const auto header = request.headers.find("host");
  if (header == request.headers.end()) return true;
  const std::string& value = header->second;
  std::string host;
  std::string port_text;
  if (!value.empty() && value.front() == '[') {  // [v6]:port
    const std::size_t close = value.find(']');
    if (close == std::string::npos) return false;
    host = value.substr(1, close - 1);
    if (close + 1 < value.size()) {
      if (value[close + 1] != ':') return false;
      port_text = value.substr(close + 2);
    }
    if (!is_ipv6(host)) return false;
  } else {
    const std::size_t colon = value.find(':');
    host = value.substr(0, colon);
    if (colon != std::string::npos) port_text = value.substr(colon + 1);
  }
  int given_port = 80;
  if (!port_text.empty()) {
    if (port_text.size() > 5 || !std::all_of(port_text.begin(), port_text.end(),
                                             [](unsigned char c) { return std::isdigit(c) != 0; }))
      return false;
    given_port = std::stoi(port_text);
  }
  if (given_port != port) return false;
  host = lower_case(host);
  return is_ip_literal(host) || host == "localhost" || host == lower_case(bound_host);
}

namespace {

/// The MIME type of a file of the page by its extension; nullopt: not a file the page uses.
std::optional<std::string> content_type(const std::filesystem::path& file) {
  static const std::map<std::string, std::string> types = {{".html", "text/html; charset=utf-8"},
                                                           {".js", "text/javascript; charset=utf-8"},
                                                           {".mjs", "text/javascript; charset=utf-8"},
                                                           {".css", "text/css; charset=utf-8"},
                                                           {".json", "application/json"},
                                                           {".svg", "image/svg+xml"},
                                                           {".png", "image/png"},
                                                           {".txt", "text/plain; charset=utf-8"}};
  if (const auto it = types.find(file.extension().string()); it != types.end()) return it->second;
  return std::nullopt;
}

}  // namespace

WebFiles load_web_files(const std::string& web_dir, const std::string& three_dir) {
  const std::string ours = "it is in the web/ folder of the fras source";
  const std::string debian = "Debian's libjs-three installs it: bash scripts/setup.sh";
  WebFiles files;
  const std::filesystem::path web(web_dir), three(three_dir);
  files["/"] = {"text/html; charset=utf-8", read_file(web / "index.html", ours)};
  // Every file under web/ at its path (the page's ES modules import each other by relative path);
  // a module script needs a JavaScript MIME type, so a file of a type not listed is not served.
  std::error_code error;
  for (std::filesystem::recursive_directory_iterator it(web, error), end; !error && it != end;
       it.increment(error)) {
    if (!it->is_regular_file()) continue;
    const std::optional<std::string> type = content_type(it->path());
    if (!type) continue;
    files["/" + std::filesystem::relative(it->path(), web).generic_string()] = {*type,
                                                                                read_file(it->path(), ours)};
  }
  files["/vendor/three.min.js"] = {"text/javascript; charset=utf-8",
                                   read_file(three / "build/three.min.js", debian)};
  files["/vendor/OrbitControls.js"] = {"text/javascript; charset=utf-8",
                                       read_file(three / "examples/js/controls/OrbitControls.js", debian)};
  return files;
}

std::string default_web_dir() {
  if (const char* dir = std::getenv("FRAS_WEB_DIR")) return dir;
  if (const auto dir = find_data_dir("web", "index.html")) return dir->string();
  return FRAS_WEB_INSTALL_DIR;
}

std::string default_three_dir() {
  if (const char* dir = std::getenv("FRAS_THREE_DIR")) return dir;
  return "/usr/share/javascript/three";
}

bool authorized(const Request& request, const std::string& token) {
  if (token.empty()) return false;
  if (const auto it = request.headers.find("authorization"); it != request.headers.end()) {
    const std::string prefix = "Bearer ";
    if (it->second.compare(0, prefix.size(), prefix) == 0 &&
        same_secret(it->second.substr(prefix.size()), token))
      return true;
  }
  if (const auto it = request.query.find("token"); it != request.query.end())
    return same_secret(it->second, token);
  return false;
}

Response handle_request(const Request& request, Console& console, const std::string& token,
                        const WebFiles& files) {
  const bool get = request.method == "GET" || request.method == "HEAD";
  if (request.path == "/api/state") {
    if (!get) return error(405, "GET /api/state");
    return {200, "application/json", console.state_json()};
  }
  if (request.path == "/api/mesh") {
    if (!get) return error(405, "GET /api/mesh");
    return {200, "application/json", console.mesh_json()};
  }
  if (request.path == "/api/control") {
    if (request.method != "POST") return error(405, "POST /api/control with {\"command\": ...}");
    if (!authorized(request, token))
      return error(403,
                   "a control request needs the run's token (Authorization: Bearer TOKEN or ?token=TOKEN)");
    if (request.body.size() > kMaxControlBodyBytes)
      return error(400, fmt::format("request body of {} bytes, expected at most {}", request.body.size(),
                                    kMaxControlBodyBytes));
    nlohmann::json body;
    try {
      body = nlohmann::json::parse(request.body);
    } catch (const nlohmann::json::exception&) {
      return error(400,
                   "the body is not JSON: expected {\"command\": \"pause\"|\"resume\"|\"step\"|\"abort\"|"
                   "\"approve\"|\"reject\"}");
    }
    if (!body.is_object() || !body.contains("command") || !body["command"].is_string())
      return error(400,
                   "expected {\"command\": \"pause\"|\"resume\"|\"step\"|\"abort\"|\"approve\"|\"reject\"}");
    const CommandResult result = console.command(body["command"].get<std::string>());
    if (result.status != 200) return error(result.status, result.message);
    return {200, "application/json",
            json_text(nlohmann::json{{"ok", true},
                                     {"message", result.message},
                                     {"state", nlohmann::json::parse(console.state_json())}})};
  }
  if (request.path.rfind("/api/", 0) == 0)
    return error(404, fmt::format("no such endpoint: {}", request.path.substr(0, 80)));
  if (const auto it = files.find(request.path); it != files.end()) {
    if (!get) return error(405, "the page is read with GET");
    return {200, it->second.content_type, it->second.body};
  }
  return error(404, fmt::format("not found: {}", request.path.substr(0, 80)));
}

std::string make_token() {
  std::random_device os;  // /dev/urandom (getrandom) on Linux
  std::string token;
  for (int k = 0; k < 4; ++k) token += fmt::format("{:08x}", static_cast<std::uint32_t>(os()));
  return token;
}

}  // namespace fras::console
