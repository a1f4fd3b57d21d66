#include "console/server.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cctype>
#include <charconv>
#include <thread>

namespace fras::console {

namespace {

Request to_request(const httplib::Request& in) {
  Request out;
  out.method = in.method;
  out.path = in.path;
  for (const auto& [name, value] : in.params) out.query.emplace(name, value);
  for (const auto& [name, value] : in.headers) {
    std::string lower = name;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    out.headers.emplace(lower, value);
  }
  out.body = in.body;
  return out;
}

void set_common_headers(httplib::Response& res) {
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_header("Content-Security-Policy",
                 "default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'");
}

}  // namespace

ListenAddress parse_listen_address(const std::string& text, const std::string& option) {
  ListenAddress address;
  std::string port = text;
  if (!text.empty() && text.front() == '[') {
    const std::size_t close = text.find("]:");
    if (close == std::string::npos)
      throw InputError(fmt::format("{} {}: expected [HOST:]PORT, e.g. 8080 or 127.0.0.1:8080", option, text));
    address.host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else if (const std::size_t colon = text.rfind(':'); colon != std::string::npos) {
    address.host = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  int value = -1;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc() || end != port.data() + port.size() || value < 0 || value > 65535 ||
      address.host.empty())
    throw InputError(fmt::format(
        "{} {}: expected [HOST:]PORT with PORT 0…65535 (0 = a free port), e.g. 8080 or 127.0.0.1:8080",
        option, text));
  address.port = value;
  return address;
}

struct ConsoleServer::Impl {
  Console& console;
  std::string host;
  std::string token;
  WebFiles files;
  httplib::Server server;
  std::thread thread;
  int port = 0;
  std::atomic<int> streams{0};
  bool stopped = false;

  Impl(Console& m, std::string h, std::string t, WebFiles f)
      : console(m), host(std::move(h)), token(std::move(t)), files(std::move(f)) {}

  void serve(const httplib::Request& req, httplib::Response& res) {
    set_common_headers(res);
    const Request request = to_request(req);
    if (!host_allowed(request, host, port)) {
      res.status = 403;
      res.set_content(nlohmann::json{{"error",
                                      "the Host header does not name this console: open it by IP address "
                                      "or localhost (a re-bound DNS name is refused)"}}
                          .dump(),
                      "application/json");
      return;
    }
    if (req.path == "/api/events") return stream(req, res);
    const Response out = handle_request(request, console, token, files);
    res.status = out.status;
    res.set_content(out.body, out.content_type.c_str());
  }

  void stream(const httplib::Request& req, httplib::Response& res) {
    if (req.method != "GET") {
      res.status = 405;
      res.set_content(nlohmann::json{{"error", "GET /api/events"}}.dump(), "application/json");
      return;
    }
    if (streams.fetch_add(1) >= kMaxStreams) {
      streams.fetch_sub(1);
      res.status = 503;
      res.set_content(nlohmann::json{{"error", fmt::format("at most {} pages can follow the episode at once",
                                                           kMaxStreams)}}
                          .dump(),
                      "application/json");
      return;
    }
    res.set_header("X-Accel-Buffering", "no");
    auto cursor = std::make_shared<StreamCursor>();
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, cursor](std::size_t /*offset*/, httplib::DataSink& sink) {
          const Console::StreamChunk chunk = console.next_events(*cursor, std::chrono::milliseconds(1000));
          // An idle stream sends a comment line each second, so that a page that went away is noticed.
          const std::string text =
              chunk.text.empty() && !chunk.finished ? std::string(": idle\n\n") : chunk.text;
          if (!text.empty() && !sink.write(text.data(), text.size())) return false;
          if (chunk.finished) sink.done();
          return true;
        },
        [this](bool /*success*/) { streams.fetch_sub(1); });
  }
};

ConsoleServer::ConsoleServer(Console& console, const ListenAddress& address, std::string token,
                             WebFiles files)
    : impl_(std::make_unique<Impl>(console, address.host, std::move(token), std::move(files))) {
  httplib::Server& server = impl_->server;
  // Streams hold a thread each (kMaxStreams); the rest serve the page and control requests.
  server.new_task_queue = [] { return new httplib::ThreadPool(kMaxStreams + 6); };
  server.set_keep_alive_timeout(2);
  server.set_payload_max_length(64 * 1024);
  server.set_read_timeout(5, 0);
  server.set_write_timeout(5, 0);
  auto handler = [impl = impl_.get()](const httplib::Request& req, httplib::Response& res) {
    impl->serve(req, res);
  };
  server.Get(R"(.*)", handler);
  server.Post(R"(.*)", handler);
  server.Put(R"(.*)", handler);
  server.Delete(R"(.*)", handler);
  server.Patch(R"(.*)", handler);
  server.Options(R"(.*)", handler);
  server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr e) {
    std::string what = "internal error";
    try {
      if (e) std::rethrow_exception(e);
    } catch (const std::exception& error) {
      what = error.what();
    } catch (...) {
    }
    res.status = 500;
    res.set_content(nlohmann::json{{"error", what}}.dump(), "application/json");
  });
  if (address.port == 0) {
    impl_->port = server.bind_to_any_port(address.host);
  } else {
    impl_->port = server.bind_to_port(address.host, address.port) ? address.port : -1;
  }
  if (impl_->port < 0)
    throw InputError(fmt::format("--monitor {}:{}: cannot listen there (address not local, or port in use)",
                                 address.host, address.port));
  impl_->thread = std::thread([impl = impl_.get()] { impl->server.listen_after_bind(); });
}

ConsoleServer::~ConsoleServer() {
  stop(std::chrono::milliseconds(0));
}

int ConsoleServer::port() const {
  return impl_->port;
}

std::string ConsoleServer::url() const {
  const std::string host = impl_->host.find(':') != std::string::npos ? "[" + impl_->host + "]" : impl_->host;
  return fmt::format("http://{}:{}/?token={}", host, impl_->port, impl_->token);
}

int ConsoleServer::streams() const {
  return impl_->streams.load();
}

void ConsoleServer::stop(std::chrono::milliseconds drain) {
  if (impl_->stopped) return;
  impl_->stopped = true;
  const auto deadline = std::chrono::steady_clock::now() + drain;
  while (impl_->streams.load() > 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  impl_->console.shut_down();
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace fras::console
