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
#include <mutex>
#include <string>
#include <thread>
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
                                                      boost::beast::flat_buffer already_read,
                                                      ConnectionSlot) {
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
  auto& with_upgrades = serve(loopback_server_options(),
                              [&](boost::beast::tcp_stream, Request, boost::beast::flat_buffer,
                                  ConnectionSlot) { ++upgrades; });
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

// Bytes the kernel may hold between the server and a client whose receive
// buffer is 64 KiB: the server's send buffer at its largest (tcp_wmem), the
// client's window, and slack for the frames in flight.
std::size_t kernel_buffer_bytes() {
  std::ifstream wmem("/proc/sys/net/ipv4/tcp_wmem");
  std::size_t low = 0, initial = 0, most = 4 * 1024 * 1024;
  wmem >> low >> initial >> most;
  return most + 256 * 1024;
}

// True once `raw` holds a whole chunked response (its last chunk and the end).
bool whole_chunked_response(const std::string& raw) {
  return raw.size() >= 5 && raw.compare(raw.size() - 5, 5, "0\r\n\r\n") == 0;
}

// Feeds all of `raw` to `parser`: whether it made one whole message of it.
bool parse_whole(http::response_parser<http::string_body>& parser, const std::string& raw) {
  boost::beast::error_code error;
  std::size_t used = 0;
  while (used < raw.size() && !parser.is_done()) {
    const auto n = parser.put(boost::asio::buffer(raw.data() + used, raw.size() - used), error);
    if (error == http::error::need_more) break;
    if (error) return false;
    used += n;
  }
  return parser.is_done() && used == raw.size();
}

// A body of 48 pieces of 1 MiB: the server asks its source for piece i only
// once the client has taken all but what kernel buffers and a piece or two
// hold. A server that read the body whole first would ask for all 48 before
// the client had a byte.
TEST(HttpServerStreaming, AStreamedBodyIsReadFromItsSourceOnlyAsTheClientTakesIt) {
  constexpr std::size_t piece_bytes = 1024 * 1024;
  constexpr int pieces = 48;
  std::atomic<std::size_t> client_received{0};
  std::mutex mutex;
  std::vector<std::size_t> received_at_call;
  HttpServer server(loopback_server_options(), [&](const Request& request) {
    Response head(http::status::ok, request.version());
    head.keep_alive(request.keep_alive());
    auto calls = std::make_shared<int>(0);
    return Reply(std::move(head), [&, calls](std::string& out) {
      {
        std::lock_guard lock(mutex);
        received_at_call.push_back(client_received.load());
      }
      out.assign(piece_bytes, char('a' + *calls % 26));
      return ++*calls < pieces;
    });
  });
  server.start();
  LoopbackConnection connection(server.port(), 64 * 1024);
  connection.write("GET /big HTTP/1.1\r\nHost: x\r\n\r\n");
  std::string raw;
  while (!whole_chunked_response(raw)) {
    const auto n = connection.read_raw(raw);
    ASSERT_GT(n, 0u) << "closed or stalled after " << raw.size() << " bytes";
    client_received += n;
  }

  // The framing is chunked and the body is every piece in order.
  http::response_parser<http::string_body> parser;
  parser.body_limit(2 * pieces * piece_bytes);
  ASSERT_TRUE(parse_whole(parser, raw));
  EXPECT_TRUE(parser.get().chunked());
  const auto& body = parser.get().body();
  ASSERT_EQ(body.size(), pieces * piece_bytes);
  EXPECT_EQ(body[0], 'a');
  EXPECT_EQ(body[47 * piece_bytes], char('a' + 47 % 26));

  std::lock_guard lock(mutex);
  ASSERT_EQ(received_at_call.size(), std::size_t(pieces));
  const std::size_t slack = kernel_buffer_bytes() + 2 * piece_bytes;
  for (std::size_t i = 0; i < received_at_call.size(); ++i)
    EXPECT_GE(received_at_call[i] + slack, i * piece_bytes)
        << "piece " << i << " was read with only " << received_at_call[i]
        << " bytes taken by the client";
}

// An HTTP/1.0 client gets the streamed body as it is, ended by the close.
TEST(HttpServerStreaming, AnHttp10ClientGetsTheStreamedBodyEndedByTheClose) {
  HttpServer server(loopback_server_options(), [](const Request& request) {
    Response head(http::status::ok, request.version());
    auto calls = std::make_shared<int>(0);
    return Reply(std::move(head), [calls](std::string& out) {
      out += "piece " + std::to_string((*calls)++) + ";";
      return *calls < 3;
    });
  });
  server.start();
  LoopbackConnection connection(server.port());
  connection.write("GET /small HTTP/1.0\r\n\r\n");
  std::string raw;
  while (connection.read_raw(raw) > 0) {
  }
  EXPECT_THAT(raw, ::testing::StartsWith("HTTP/1.0 200"));
  EXPECT_THAT(raw, ::testing::EndsWith("\r\n\r\npiece 0;piece 1;piece 2;"));
  EXPECT_THAT(raw, ::testing::Not(::testing::HasSubstr("chunked")));
}

// A source that throws ends the connection before the last chunk.
TEST(HttpServerStreaming, ASourceThatFailsMidwayLeavesTheClientATruncatedResponse) {
  HttpServer server(loopback_server_options(), [](const Request& request) {
    Response head(http::status::ok, request.version());
    auto calls = std::make_shared<int>(0);
    return Reply(std::move(head), [calls](std::string& out) -> bool {
      if ((*calls)++ == 2) throw std::runtime_error("the run was deleted");
      out += "rows\n";
      return true;
    });
  });
  server.start();
  LoopbackConnection connection(server.port());
  connection.write("GET /t HTTP/1.1\r\nHost: x\r\n\r\n");
  std::string raw;
  while (connection.read_raw(raw) > 0) {
  }
  EXPECT_THAT(raw, ::testing::HasSubstr("rows\n"));
  EXPECT_FALSE(whole_chunked_response(raw)) << raw;
  http::response_parser<http::string_body> parser;
  EXPECT_FALSE(parse_whole(parser, raw));
}

// 16 pipelined requests for 2 MiB each, with max_queued_bytes 1 MiB: the next
// request is read only once the client has taken the replies before it. A
// server bounded by max_pipelined (8) alone would answer 8 before a byte left.
TEST(HttpServerStreaming, PipelinedRepliesWaitingToBeSentStayWithinMaxQueuedBytes) {
  constexpr std::size_t reply_bytes = 2 * 1024 * 1024;
  constexpr int requests = 16;
  std::atomic<std::size_t> client_received{0};
  std::mutex mutex;
  std::vector<std::size_t> received_at_call;
  auto options = loopback_server_options();
  options.max_queued_bytes = 1024 * 1024;
  HttpServer server(options, [&](const Request& request) {
    {
      std::lock_guard lock(mutex);
      received_at_call.push_back(client_received.load());
    }
    Response response(http::status::ok, request.version());
    response.body().assign(reply_bytes, 'x');
    response.keep_alive(true);
    response.prepare_payload();
    return response;
  });
  server.start();
  LoopbackConnection connection(server.port(), 64 * 1024);
  std::string pipelined;
  for (int i = 0; i < requests; ++i) pipelined += "GET /r HTTP/1.1\r\nHost: x\r\n\r\n";
  connection.write(pipelined);
  std::string raw;
  const std::size_t total_body = requests * reply_bytes;
  while (client_received.load() < total_body) {
    const auto n = connection.read_raw(raw);
    ASSERT_GT(n, 0u);
    client_received += n;
    raw.clear();
  }
  std::lock_guard lock(mutex);
  ASSERT_EQ(received_at_call.size(), std::size_t(requests));
  const std::size_t slack = kernel_buffer_bytes() + reply_bytes;
  for (std::size_t i = 0; i < received_at_call.size(); ++i)
    EXPECT_GE(received_at_call[i] + slack, i * reply_bytes)
        << "request " << i << " was answered with only " << received_at_call[i]
        << " bytes taken by the client";
}

// Waits (bounded) until `server` counts `n` open connections.
bool open_connections_reach(const HttpServer& server, std::size_t n) {
  for (const auto give_up = Clock::now() + std::chrono::seconds(10); Clock::now() < give_up;) {
    if (server.open_connections() == n) return true;
    std::this_thread::yield();
  }
  return false;
}

// max_connections 2: a third connection is answered 503 (problem+json, with
// Retry-After) and closed; a WebSocket keeps its connection's place until it
// ends; a place given back is taken by the next connection.
TEST(HttpServerConnections, PastMaxConnectionsAConnectionIsAnswered503UntilOneCloses) {
  EchoHandler echo;
  std::vector<ConnectionSlot> held_by_websockets;
  std::mutex mutex;
  auto options = loopback_server_options();
  options.max_connections = 2;
  HttpServer server(
      options, echo.handler(),
      [&](boost::beast::tcp_stream, Request, boost::beast::flat_buffer, ConnectionSlot slot) {
        std::lock_guard lock(mutex);
        held_by_websockets.push_back(std::move(slot));
      });
  server.start();
  auto first = std::make_unique<LoopbackConnection>(server.port());
  first->write("GET /one HTTP/1.1\r\nHost: x\r\n\r\n");
  ASSERT_TRUE(first->read_response());
  {
    // An upgrade: its stream is dropped by the handler, but the slot is kept.
    LoopbackConnection upgraded(server.port());
    upgraded.write(websocket_upgrade_request(server.port(), "/ws"));
    ASSERT_TRUE(open_connections_reach(server, 2));
  }

  LoopbackConnection third(server.port());
  third.write("GET /three HTTP/1.1\r\nHost: x\r\n\r\n");
  const auto refused = third.read_response();
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->result(), http::status::service_unavailable);
  EXPECT_EQ((*refused)[http::field::retry_after], "1");
  EXPECT_EQ((*refused)[http::field::content_type], "application/problem+json");
  EXPECT_THAT(refused->body(), ::testing::HasSubstr("--max-connections"));
  EXPECT_TRUE(third.closed_by_server());
  EXPECT_EQ(echo.requests(), 1);

  // The WebSocket's place comes back when its session lets go of the slot.
  {
    std::lock_guard lock(mutex);
    held_by_websockets.clear();
  }
  ASSERT_TRUE(open_connections_reach(server, 1));
  LoopbackConnection fourth(server.port());
  fourth.write("GET /four HTTP/1.1\r\nHost: x\r\n\r\n");
  const auto served = fourth.read_response();
  ASSERT_TRUE(served);
  EXPECT_EQ(served->body(), "GET /four ");

  // And a closed HTTP connection's.
  first.reset();
  ASSERT_TRUE(open_connections_reach(server, 1));
}

}  // namespace
}  // namespace endoswarm::service::testing
