#include "console/api.hpp"

#include "console_fixture.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace fras::console {
namespace {

const std::string kToken = "0123456789abcdef0123456789abcdef";

class Api : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::start_episode(console_);
    files_["/"] = {"text/html; charset=utf-8", "<html>console</html>"};
  }
  Response control(const std::string& body, const std::string& bearer = kToken) {
    Request request{.method = "POST", .path = "/api/control", .body = body};
    if (!bearer.empty()) request.headers["authorization"] = "Bearer " + bearer;
    return handle_request(request, console_, kToken, files_);
  }
  Response get(const std::string& path) {
    return handle_request(Request{.method = "GET", .path = path}, console_, kToken, files_);
  }
  Console console_{ConsoleOptions{.pace = 0}};
  WebFiles files_;
};

TEST_F(Api, ReadingNeedsNoToken) {
  const Response state = get("/api/state");
  EXPECT_EQ(state.status, 200);
  EXPECT_EQ(nlohmann::json::parse(state.body)["plan"]["trigger"], "initial plan");
  EXPECT_EQ(get("/api/mesh").status, 200);
  EXPECT_EQ(get("/").body, "<html>console</html>");
}

TEST_F(Api, ControlWithoutTheTokenIs403AndChangesNothing) {
  for (const std::string& bearer : {std::string(), std::string("wrong"), kToken.substr(0, 31) + "0"}) {
    const Response r = control(R"({"command":"pause"})", bearer);
    EXPECT_EQ(r.status, 403) << bearer;
    EXPECT_TRUE(nlohmann::json::parse(r.body).contains("error"));
  }
  EXPECT_FALSE(testing::state(console_)["paused"].get<bool>());
}

TEST_F(Api, ControlWithTheTokenInTheHeaderOrTheQuery) {
  EXPECT_EQ(control(R"({"command":"pause"})").status, 200);
  EXPECT_TRUE(testing::state(console_)["paused"].get<bool>());
  Request request{.method = "POST", .path = "/api/control", .body = R"({"command":"resume"})"};
  request.query["token"] = kToken;
  const Response r = handle_request(request, console_, kToken, files_);
  EXPECT_EQ(r.status, 200);
  EXPECT_FALSE(nlohmann::json::parse(r.body)["state"]["paused"].get<bool>());
}

/// fuzz_console found that a path which is not UTF-8 (httplib decodes %FF to the byte), or a
/// command cut inside a character where the error message shortens it, made the error body's
/// dump() throw; the answer is the documented status with a JSON error.
TEST_F(Api, RequestsThatAreNotUtf8GetTheirStatusWithAJsonError) {
  for (const std::string& path : std::vector<std::string>{"/\xff\xff\xffT ", "/api/\xc3",
                                                          "/api/" + std::string(74, 'a') + "\xc3\xa9"}) {
    const Response r = get(path);
    EXPECT_EQ(r.status, 404);
    ASSERT_TRUE(nlohmann::json::accept(r.body)) << r.body;
    EXPECT_TRUE(nlohmann::json::parse(r.body)["error"].is_string());
  }
  const Response r = control(R"({"command":")" + std::string(39, 'x') + "\xc3\xa9\"}");
  EXPECT_EQ(r.status, 400);
  ASSERT_TRUE(nlohmann::json::accept(r.body)) << r.body;
  EXPECT_NE(nlohmann::json::parse(r.body)["error"].get<std::string>().find("unknown command"),
            std::string::npos);
}

TEST_F(Api, MalformedControlIs400WithAJsonError) {
  for (const std::string& body :
       {std::string("{\"command\":"), std::string("[]"), std::string("{\"cmd\":\"pause\"}"),
        std::string("{\"command\":7}"), std::string("{\"command\":\"warp\"}"), std::string(5000, ' ')}) {
    const Response r = control(body);
    EXPECT_EQ(r.status, 400) << body;
    EXPECT_TRUE(nlohmann::json::parse(r.body).contains("error")) << body;
  }
  EXPECT_FALSE(testing::state(console_)["paused"].get<bool>());
}

TEST_F(Api, WrongMethodAndUnknownPath) {
  EXPECT_EQ(get("/api/control").status, 405);
  EXPECT_EQ(handle_request(Request{.method = "POST", .path = "/api/state"}, console_, kToken, files_).status,
            405);
  EXPECT_EQ(get("/api/nothing").status, 404);
  EXPECT_EQ(get("/../etc/passwd").status, 404);
}

Request with_host(const std::string& host) {
  Request r{.method = "GET", .path = "/api/state"};
  r.headers["host"] = host;
  return r;
}

TEST(HostHeader, IpAddressesLocalhostAndTheBoundHostAtThePortAreThisConsole) {
  for (const char* host : {"127.0.0.1:8080", "localhost:8080", "LOCALHOST:8080", "[::1]:8080",
                           "192.168.1.20:8080", "console.lan:8080"})
    EXPECT_TRUE(host_allowed(with_host(host), "console.lan", 8080)) << host;
  EXPECT_TRUE(host_allowed(with_host("localhost"), "127.0.0.1", 80));
  EXPECT_TRUE(host_allowed(Request{.method = "GET", .path = "/"}, "127.0.0.1", 8080))
      << "no Host: not a browser";
}

TEST(HostHeader, AReBoundDnsNameAnotherPortOrGarbageIsRefused) {
  for (const char* host :
       {"evil.example:8080", "127.0.0.1.evil.example:8080", "localhost:8081", "localhost", "127.0.0.1:80800",
        "127.0.0.1:80a", "[::1", "[::1]x8080", "[evil]:8080", "", ":8080", "console.lan:8080"})
    EXPECT_FALSE(host_allowed(with_host(host), "127.0.0.1", 8080)) << host;
}

TEST(Token, IsThirtyTwoHexDigitsAndDiffers) {
  std::set<std::string> tokens;
  for (int k = 0; k < 8; ++k) {
    const std::string token = make_token();
    EXPECT_EQ(token.size(), 32u);
    EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos);
    tokens.insert(token);
  }
  EXPECT_EQ(tokens.size(), 8u);
}

TEST(Token, EmptyTokenAuthorizesNothing) {
  EXPECT_FALSE(authorized(Request{.headers = {{"authorization", "Bearer "}}}, ""));
}

}  // namespace
}  // namespace fras::console

namespace fras::console {
namespace {

// The page is ES modules importing each other by relative path: every file under web/ must be
// served at its path with a type the browser accepts, and every import must name a served file.
TEST(WebFiles, EveryFileOfThePageIsServedAndEveryModuleImportResolves) {
  const std::filesystem::path web = default_web_dir();
  const WebFiles files = load_web_files(web.string(), default_three_dir());
  int modules = 0, imports = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(web)) {
    if (!entry.is_regular_file()) continue;
    const std::string path = "/" + std::filesystem::relative(entry.path(), web).generic_string();
    ASSERT_TRUE(files.contains(path)) << path;
    if (entry.path().extension() != ".js") continue;
    ++modules;
    EXPECT_EQ(files.at(path).content_type, "text/javascript; charset=utf-8") << path;
    const std::string& text = files.at(path).body;
    // Every `from './x.js'` of the module (found by hand: GCC 12's std::regex trips
    // -Wmaybe-uninitialized in the sanitizer build).
    const std::string marker = "from './";
    for (std::size_t at = text.find(marker); at != std::string::npos; at = text.find(marker, at + 1)) {
      const std::size_t begin = at + marker.size();
      const std::size_t end = text.find('\'', begin);
      ASSERT_NE(end, std::string::npos) << path << ": an import without its closing quote";
      const std::string target = (std::filesystem::path(path).parent_path() / text.substr(begin, end - begin))
                                     .lexically_normal()
                                     .generic_string();
      EXPECT_TRUE(files.contains(target)) << path << " imports " << target;
      ++imports;
    }
  }
  EXPECT_GE(modules, 2);
  EXPECT_GE(imports, 1);
  EXPECT_EQ(files.at("/").body, files.at("/index.html").body);
  EXPECT_TRUE(files.at("/").body.find(R"(<script type="module" src="console.js">)") != std::string::npos);
  EXPECT_TRUE(files.contains("/vendor/three.min.js"));
}

}  // namespace
}  // namespace fras::console
