#include "console/server.hpp"

#include "console_fixture.hpp"
#include "core/errors.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <future>
#include <string>
#include <vector>

namespace fras::console {
namespace {

using namespace std::chrono_literals;

class Server : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::start_episode(console_);
    WebFiles files;
    files["/"] = {"text/html; charset=utf-8", "<html>console</html>"};
    server_ = std::make_unique<ConsoleServer>(console_, ListenAddress{"127.0.0.1", 0}, token_, files);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(10, 0);
  }
  void TearDown() override { server_->stop(0ms); }
  httplib::Result control(const std::string& body, const std::string& token) {
    httplib::Headers headers;
    if (!token.empty()) headers.emplace("Authorization", "Bearer " + token);
    return client_->Post("/api/control", headers, body, "application/json");
  }

  Console console_{ConsoleOptions{.pace = 0}};
  std::string token_ = make_token();
  std::unique_ptr<ConsoleServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(Server, ServesTheStateAndThePageOnAFreePort) {
  EXPECT_GT(server_->port(), 0);
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/?token=" + token_);
  const auto state = client_->Get("/api/state");
  ASSERT_TRUE(state);
  EXPECT_EQ(state->status, 200);
  EXPECT_EQ(nlohmann::json::parse(state->body)["plan"]["trigger"], "initial plan");
  EXPECT_EQ(state->get_header_value("Cache-Control"), "no-store");
  const auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->body, "<html>console</html>");
}

TEST_F(Server, ARequestNamingAnotherHostIs403) {
  const auto rebound =
      client_->Get("/api/state", {{"Host", "evil.example:" + std::to_string(server_->port())}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
  EXPECT_NE(nlohmann::json::parse(rebound->body)["error"].get<std::string>().find("Host header"),
            std::string::npos);
  const auto stream =
      client_->Get("/api/events", {{"Host", "evil.example:" + std::to_string(server_->port())}});
  ASSERT_TRUE(stream);
  EXPECT_EQ(stream->status, 403);
  const auto control =
      client_->Post("/api/control", {{"Host", "evil.example"}, {"Authorization", "Bearer " + token_}},
                    R"({"command":"pause"})", "application/json");
  ASSERT_TRUE(control);
  EXPECT_EQ(control->status, 403);
  EXPECT_FALSE(nlohmann::json::parse(client_->Get("/api/state")->body)["paused"].get<bool>());
}

TEST_F(Server, ControlChecksTheTokenAndTheBody) {
  auto r = control(R"({"command":"pause"})", "");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = control(R"({"command":"pause"})", "not-the-token");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  r = control(R"({"command": )", token_);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_TRUE(nlohmann::json::parse(r->body).contains("error"));
  EXPECT_FALSE(nlohmann::json::parse(client_->Get("/api/state")->body)["paused"].get<bool>());
  r = control(R"({"command":"pause"})", token_);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_TRUE(nlohmann::json::parse(client_->Get("/api/state")->body)["paused"].get<bool>());
}

TEST_F(Server, StreamDeliversTheEpisodeAndEndsWithIt) {
  std::string received;
  auto stream = std::async(std::launch::async, [&] {
    httplib::Client reader("127.0.0.1", server_->port());
    reader.set_read_timeout(10, 0);
    return reader.Get("/api/events", [&](const char* data, std::size_t size) {
      received.append(data, size);
      return true;
    });
  });
  for (int k = 1; k <= 20; ++k) console_.on_tick(testing::tick(k));
  console_.on_end(framework::EpisodeResult{});
  ASSERT_EQ(stream.wait_for(10s), std::future_status::ready) << "the stream did not end with the episode";
  const auto result = stream.get();
  ASSERT_TRUE(result);
  EXPECT_EQ(result->get_header_value("Content-Type"), "text/event-stream");
  EXPECT_NE(received.find("\"tick\":20"), std::string::npos);
  EXPECT_NE(received.find("\"type\":\"end\""), std::string::npos);
}

TEST_F(Server, OneStreamTooManyIs503) {
  std::vector<std::future<httplib::Result>> streams;
  std::vector<std::unique_ptr<httplib::Client>> readers;
  for (int k = 0; k < kMaxStreams; ++k) {
    readers.push_back(std::make_unique<httplib::Client>("127.0.0.1", server_->port()));
    streams.push_back(std::async(std::launch::async, [reader = readers.back().get()] {
      return reader->Get("/api/events", [](const char*, std::size_t) { return true; });
    }));
  }
  for (int wait = 0; wait < 500 && server_->streams() < kMaxStreams; ++wait)
    std::this_thread::sleep_for(10ms);
  ASSERT_EQ(server_->streams(), kMaxStreams);
  const auto extra = client_->Get("/api/events");
  ASSERT_TRUE(extra);
  EXPECT_EQ(extra->status, 503);
  // Control still gets through while every stream is open.
  const auto r = control(R"({"command":"pause"})", token_);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  console_.on_end(framework::EpisodeResult{});
  for (auto& s : streams) EXPECT_EQ(s.wait_for(10s), std::future_status::ready);
}

TEST_F(Server, APageThatStopsReadingDoesNotHoldTheLoop) {
  // A page that asks for the stream and then never reads: its socket buffers fill up.
  const int stalled = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(stalled, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(server_->port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(stalled, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  const std::string request =
      "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(server_->port()) + "\r\n\r\n";
  ASSERT_EQ(::send(stalled, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  for (int wait = 0; wait < 500 && server_->streams() < 1; ++wait) std::this_thread::sleep_for(10ms);
  ASSERT_EQ(server_->streams(), 1);
  // ~8 MB of ticks, far more than the socket buffers hold: the loop's calls must all return.
  auto loop = std::async(std::launch::async, [&] {
    for (int k = 1; k <= 20000; ++k) console_.on_tick(testing::tick(k));
    return true;
  });
  EXPECT_EQ(loop.wait_for(30s), std::future_status::ready) << "the loop waited for a page that does not read";
  EXPECT_EQ(nlohmann::json::parse(client_->Get("/api/state")->body)["tick"], 20000)
      << "the server still answers";
  ::close(stalled);
  loop.wait();
}

TEST(ListenAddress, ParsesPortHostAndRejectsGarbage) {
  EXPECT_EQ(parse_listen_address("8080", "--monitor").port, 8080);
  EXPECT_EQ(parse_listen_address("8080", "--monitor").host, "127.0.0.1");
  const ListenAddress any = parse_listen_address("0.0.0.0:0", "--monitor");
  EXPECT_EQ(any.host, "0.0.0.0");
  EXPECT_EQ(any.port, 0);
  EXPECT_EQ(parse_listen_address("[::1]:9000", "--monitor").host, "::1");
  for (const char* bad : {"", "http", "80a", "70000", "-1", ":80", "[::1]"})
    EXPECT_THROW(parse_listen_address(bad, "--monitor"), InputError) << bad;
}

}  // namespace
}  // namespace fras::console
