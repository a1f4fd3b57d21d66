#pragma once
/// The console's HTTP API as a plain function of a request (no socket), so that tests and a fuzz
/// target can call it directly; server.cpp only moves bytes between httplib and handle_request.
///
///   GET  /                  the page (web/index.html) and its scripts, styles and three.js
///   GET  /api/state         the current tick, plan and context (Console::state_json)
///   GET  /api/mesh          the rest top surface (Console::mesh_json)
///   GET  /api/events        the live stream (Server-Sent Events; served by server.cpp)
///   POST /api/control       {"command": "pause"|"resume"|"step"|"abort"|"approve"|"reject"}
///
/// Read-only requests need no token; a control request needs the run's token, as
/// `Authorization: Bearer TOKEN` or `?token=TOKEN` (403 otherwise). Malformed requests get 400,
/// unknown paths 404, wrong methods 405; every error body is {"error": "..."}.

#include "console/console.hpp"

#include <cstddef>
#include <map>
#include <string>

namespace fras::console {

struct Request {
  std::string method{};                          ///< "GET", "POST", ...
  std::string path{};                            ///< without the query
  std::map<std::string, std::string> query{};    ///< decoded query parameters
  std::map<std::string, std::string> headers{};  ///< names in lower case
  std::string body{};
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

/// One file of the page, served from memory.
struct StaticFile {
  std::string content_type;
  std::string body;
};
/// URL path ("/", "/console.js", "/vendor/three.min.js", ...) → file.
using WebFiles = std::map<std::string, StaticFile>;

/// Loads the page's files: every file under `web_dir` of a type the page uses (HTML, JavaScript
/// modules, CSS, JSON, SVG, PNG, text; "/" is index.html), three.min.js and OrbitControls.js from
/// `three_dir` (Debian's libjs-three) as /vendor/.
/// @throws InputError naming a missing file and what installs it.
WebFiles load_web_files(const std::string& web_dir, const std::string& three_dir);
/// The folders load_web_files needs: FRAS_WEB_DIR / FRAS_THREE_DIR in the environment, else the
/// console's web/ by find_data_dir (installed next to libfras, the source tree, the configured
/// prefix) and Debian's libjs-three.
std::string default_web_dir();
std::string default_three_dir();

/// Control requests larger than this are rejected (400) before they are parsed.
inline constexpr std::size_t kMaxControlBodyBytes = 4096;

/// True when the request carries `token` (compared in constant time).
bool authorized(const Request& request, const std::string& token);

/// True when the request's Host header names this console as a browser on this machine or the
/// network would: an IP address (v4, or v6 in brackets), `localhost`, or the host it was bound to,
/// with the port it listens on (no port: 80). A page of another site whose DNS name was re-bound
/// to this machine's address sends that name instead, and is refused (DNS rebinding), so that it
/// cannot read the state nor drive the controls. A request without a Host header is not from a
/// browser and is allowed.
bool host_allowed(const Request& request, const std::string& bound_host, int port);

/// Everything but /api/events.
Response handle_request(const Request& request, Console& console, const std::string& token,
                        const WebFiles& files);

/// 32 hexadecimal digits (128 bits) from the operating system's random source.
std::string make_token();

}  // namespace fras::console
