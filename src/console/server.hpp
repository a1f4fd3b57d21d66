#pragma once
/// The console's HTTP server (cpp-httplib): the page, the API of api.hpp, and the event stream as
/// Server-Sent Events. It serves in threads of its own; the episode's loop never waits for it (a
/// page that reads slowly or not at all only delays its own stream).

#include "console/api.hpp"
#include "console/console.hpp"

#include <chrono>
#include <memory>
#include <string>

namespace fras::console {

/// Where the console listens: `--monitor [HOST:]PORT`.
struct ListenAddress {
  std::string host = "127.0.0.1";  ///< loopback unless asked otherwise
  int port = 0;                    ///< 0 = a free port
};
/// Parses "PORT", "HOST:PORT" or "[IPv6]:PORT". @throws InputError naming `option` and the form expected.
ListenAddress parse_listen_address(const std::string& text, const std::string& option);

/// Pages streamed at once; one more gets 503 (each stream holds one of the server's threads, and
/// control requests must always find one free).
inline constexpr int kMaxStreams = 4;

class ConsoleServer {
 public:
  /// Binds the address and starts serving `console`.
  /// @throws InputError when the address cannot be bound.
  ConsoleServer(Console& console, const ListenAddress& address, std::string token, WebFiles files);
  ~ConsoleServer();
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  /// The port bound (the free one chosen for port 0).
  int port() const;
  /// http://HOST:PORT/?token=TOKEN, the line the supervisor opens.
  std::string url() const;
  /// Gives the pages up to `drain` to receive the rest of the stream (the end of the episode),
  /// then stops serving and joins the server's threads. Idempotent.
  void stop(std::chrono::milliseconds drain = std::chrono::milliseconds(1000));
  /// Streams open now.
  int streams() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fras::console
