// HttpServer over loopback: pipelined keep-alive requests answered in order,
// Connection: close, 413 and 431 answers, the read timeout, WebSocket upgrades
// on /ws handed over with the bytes read past them, and stop_accepting.
#include "service/http_server.hpp"

#include <gmock/gmock.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "loopback_test_support.hpp"

namespace endoswarm::service::testing {
namespace {

using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

// Answers "METHOD target body" and counts what it answered.
class EchoHandler {
 public:
  RequestHandler handler() {
    return [this](const Request& request) {
      ++requests_;
      Response response(http::status::ok, request.version());
      response.body() = std::string(request.method_string()) + " " + std::string(request.target()) +
                        " " + request.body();
      response.keep_alive(request.keep_alive());
      response.prepare_payload();
      return response;
    };
  }
  int requests() const { return requests_.load(); }

 private:
  std::atomic<int> requests_{0};
};

class HttpServerTest : public ::testing::Test {
 protected:
  /// A started server answering with `echo` (and handing upgrades to `upgrade`).
  HttpServer& serve(HttpServerOptions options = loopback_server_options(),
                    UpgradeHandler upgrade = {}) {
    servers_.push_back(
        std::make_unique<HttpServer>(std::move(options), echo.handler(), std::move(upgrade)));
    servers_.back()->start();
    return *servers_.back();
  }

  EchoHandler echo;

 private:
  std::vector<std::unique_ptr<HttpServer>> servers_;
};

// What an upgrade handler was handed.
struct HandedOver {
  std::string target;
  std::string already_read;
};

TEST_F(HttpServerTest, AnswersPipelinedRequestsInOrderOnOneConnection) {
  auto& server = serve();
  ASSERT_NE(server.port(), 0);
  LoopbackConnection connection(server.port());
  connection.write(
      "GET /first HTTP/1.1\r\nHost: x\r\n\r\n"
      "POST /second HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\nhello"
      "GET /third?q=1 HTTP/1.1\r\nHost: x\r\n\r\n");
  for (const char* expected : {"GET /first ", "POST /second hello", "GET /third?q=1 "}) {
    const auto response = connection.read_response();
    ASSERT_TRUE(response) << expected;
    EXPECT_EQ(response->result_int(), 200);
    EXPECT_EQ(response->body(), expected);
    EXPECT_TRUE(response->keep_alive());
  }
  EXPECT_EQ(echo.requests(), 3);
}

TEST_F(HttpServerTest, ConnectionCloseIsAnsweredThenClosed) {
  auto& server = serve();
  LoopbackConnection connection(server.port());
  connection.write("GET /bye HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  const auto response = connection.read_response();
  ASSERT_TRUE(response);
  EXPECT_EQ(response->body(), "GET /bye ");
  EXPECT_FALSE(response->keep_alive());
  EXPECT_TRUE(connection.closed_by_server());
}

TEST_F(HttpServerTest, ABodyOverTheLimitIsAnswered413WithoutReachingTheHandler) {
  auto& server = serve();
  LoopbackConnection connection(server.port());
  connection.write("POST /api/experiments HTTP/1.1\r\nHost: x\r\nContent-Length: " +
                   std::to_string(max_body_bytes + 1) + "\r\n\r\n");
  const auto response = connection.read_response();
  ASSERT_TRUE(response);
  EXPECT_EQ(response->result_int(), 413);
  EXPECT_EQ((*response)[http::field::content_type], "application/problem+json");
  const auto problem = nlohmann::json::parse(response->body());
  EXPECT_EQ(problem["status"], 413);
  EXPECT_EQ(problem["instance"], "/api/experiments");
  EXPECT_THAT(problem["detail"].get<std::string>(), HasSubstr("1048576 bytes"));
  EXPECT_FALSE(response->keep_alive());
  EXPECT_TRUE(connection.closed_by_server());
  EXPECT_EQ(echo.requests(), 0);
}

TEST_F(HttpServerTest, HeadersOverTheLimitAreAnswered431) {
  auto& server = serve();
  LoopbackConnection connection(server.port());
  connection.write("GET / HTTP/1.1\r\nHost: x\r\nX-Padding: " + std::string(max_header_bytes, 'a') +
                   "\r\n\r\n");
  const auto response = connection.read_response();
  ASSERT_TRUE(response);
  EXPECT_EQ(response->result_int(), 431);
  EXPECT_THAT(response->body(), HasSubstr("16384 bytes"));
  EXPECT_TRUE(connection.closed_by_server());
  EXPECT_EQ(echo.requests(), 0);
}

// The malformed requests of the http fuzz target's corpus
// (tests/fuzz/corpus/http/malformed-<status>-<case>.txt), each sent over its own
// connection as raw bytes: each is answered with its status as problem+json
// (RFC 9112: 400 for a malformed message, 505 for another HTTP version, 501 for
// a transfer coding other than chunked), then the server closes the connection;
// none reaches the handler.
TEST_F(HttpServerTest, EveryMalformedRequestOfTheCorpusIsAnsweredWithItsStatusThenClosed) {
  auto& server = serve();
  const std::filesystem::path corpus =
      std::filesystem::path(ENDOSWARM_SOURCE_DIR) / "tests/fuzz/corpus/http";
  std::map<int, int> answered;
  int cases = 0;
  for (const auto& entry : std::filesystem::directory_iterator(corpus)) {
    const auto name = entry.path().filename().string();
    if (name.rfind("malformed-", 0) != 0) continue;
    ++cases;
    const int expected = std::stoi(name.substr(10, 3));
    std::ifstream file(entry.path(), std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(file), {}};
    SCOPED_TRACE(name);
    LoopbackConnection connection(server.port());
    connection.write(bytes);
    connection.finish_sending();
    const auto response = connection.read_response();
    ASSERT_TRUE(response) << "closed without an answer";
    EXPECT_EQ(response->result_int(), expected) << response->body();
    EXPECT_EQ((*response)[http::field::content_type], "application/problem+json");
    const auto problem = nlohmann::json::parse(response->body());
    EXPECT_EQ(problem["status"], expected);
    EXPECT_FALSE(problem["detail"].get<std::string>().empty());
    EXPECT_FALSE(response->keep_alive());
    EXPECT_TRUE(connection.closed_by_server());
    if (int(response->result_int()) == expected) ++answered[expected];
  }
  // Every case of issue 22 point 8 is in the corpus (a file lost is a failure).
  EXPECT_EQ(cases, 22);
  EXPECT_EQ(answered[400], 18);
  EXPECT_EQ(answered[505], 2);
  EXPECT_EQ(answered[501], 2);
  EXPECT_EQ(echo.requests(), 0);
  // The server still serves.
  LoopbackConnection after(server.port());
  after.write("GET /after HTTP/1.1\r\nHost: x\r\n\r\n");
  const auto fine = after.read_response();
  ASSERT_TRUE(fine);
  EXPECT_EQ(fine->result_int(), 200);
}

TEST_F(HttpServerTest, AnUnfinishedRequestIsDroppedAfterTheReadTimeout) {
  auto options = loopback_server_options();
  options.read_timeout = std::chrono::milliseconds(100);
  auto& server = serve(options);
  LoopbackConnection connection(server.port());
  const auto sent = Clock::now();
  connection.write("GET /slow HTTP/1.1\r\nHost: x\r\n");
  EXPECT_TRUE(connection.closed_by_server(std::chrono::milliseconds(5000)));
  EXPECT_GE(Clock::now() - sent, std::chrono::milliseconds(90));
  EXPECT_EQ(echo.requests(), 0);
}

// The bytes behind the upgrade request (a client's first frame) go with it.
TEST_F(HttpServerTest, AWebSocketUpgradeOnWsIsHandedOverWithTheBytesReadPastIt) {
  std::promise<HandedOver> handed_over;
  auto& server = serve(loopback_server_options(), [&](boost::beast::tcp_stream, Request request,
                                                      boost::beast::flat_buffer already_read) {
    handed_over.set_value(
        {std::string(request.target()), boost::beast::buffers_to_string(already_read.data())});
  });
  LoopbackConnection connection(server.port());
  connection.write(websocket_upgrade_request(server.port(), "/ws?token=t") + "first frame bytes");
  auto future = handed_over.get_future();
  ASSERT_EQ(future.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  const auto upgrade = future.get();
  EXPECT_EQ(upgrade.target, "/ws?token=t");
  EXPECT_EQ(upgrade.already_read, "first frame bytes");
  EXPECT_EQ(echo.requests(), 0);
}

TEST_F(HttpServerTest, AnUpgradeElsewhereOrWithoutAnUpgradeHandlerGoesToTheRequestHandler) {
  std::atomic<int> upgrades{0};
  auto& with_upgrades =
      serve(loopback_server_options(),
            [&](boost::beast::tcp_stream, Request, boost::beast::flat_buffer) { ++upgrades; });
  auto& without_upgrades = serve();
  LoopbackConnection elsewhere(with_upgrades.port()), unhandled(without_upgrades.port());
  elsewhere.write(websocket_upgrade_request(with_upgrades.port(), "/other"));
  unhandled.write(websocket_upgrade_request(without_upgrades.port(), "/ws"));
  const auto elsewhere_response = elsewhere.read_response();
  const auto unhandled_response = unhandled.read_response();
  ASSERT_TRUE(elsewhere_response && unhandled_response);
  EXPECT_EQ(elsewhere_response->body(), "GET /other ");
  EXPECT_EQ(unhandled_response->body(), "GET /ws ");
  EXPECT_EQ(upgrades.load(), 0);
  EXPECT_EQ(echo.requests(), 2);
}

TEST_F(HttpServerTest, StopAcceptingRefusesNewConnectionsButServesOpenOnes) {
  auto& server = serve();
  LoopbackConnection open(server.port());
  // Served before, to be sure the server accepted it.
  open.write("GET /before HTTP/1.1\r\nHost: x\r\n\r\n");
  ASSERT_TRUE(open.read_response());
  server.stop_accepting();
  // The acceptor closes on its strand: connecting is refused from then on.
  bool refused = false;
  for (const auto give_up = Clock::now() + std::chrono::seconds(5);
       !refused && Clock::now() < give_up;) {
    try {
      LoopbackConnection late(server.port());
    } catch (const boost::system::system_error& error) {
      refused = error.code() == boost::asio::error::connection_refused;
    }
  }
  EXPECT_TRUE(refused);
  open.write("GET /after HTTP/1.1\r\nHost: x\r\n\r\n");
  const auto response = open.read_response();
  ASSERT_TRUE(response);
  EXPECT_EQ(response->body(), "GET /after ");
}

}  // namespace
}  // namespace endoswarm::service::testing
