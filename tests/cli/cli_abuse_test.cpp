// Abuse over the wire against a real `endoswarm serve` child (issue 8):
// oversized headers and bodies sent in full get their 431/413 (no reset race),
// slowloris connections that stall or trickle are closed after --read-timeout-s
// while other clients are served, and raw path-traversal targets never leave the
// web root.
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "cli/server_process.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::test {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using namespace std::chrono_literals;

struct RawConnection {
  net::io_context io;
  beast::tcp_stream stream{io};
  explicit RawConnection(unsigned short port) {
    stream.expires_after(30s);
    stream.connect({net::ip::make_address("127.0.0.1"), port});
  }
  void send(const std::string& bytes) { net::write(stream, net::buffer(bytes)); }
  http::response<http::string_body> read_response() {
    beast::flat_buffer buffer;
    http::response<http::string_body> response;
    http::read(stream, buffer, response);
    return response;
  }
  /// Reads until the server closes (or the 30 s guard expires); the error seen.
  beast::error_code read_until_closed() {
    char scratch[4096];
    beast::error_code error;
    while (!error) stream.read_some(net::buffer(scratch), error);
    return error;
  }
};

// Sends the whole oversized request, as a naive client would, and still gets the
// answer: the server reads and discards the rest before closing.
TEST(Abuse, OversizedHeadersAndBodiesSentInFullGetTheirAnswer) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1", "--web-root", ""},
                       dir.file("log"));
  {
    RawConnection connection(server.server_port());
    connection.send("GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Padding: " +
                    std::string(64 * 1024, 'a') + "\r\n\r\n");
    const auto response = connection.read_response();
    EXPECT_EQ(response.result_int(), 431u);
    EXPECT_EQ(response[http::field::content_type], "application/problem+json");
    EXPECT_FALSE(response.keep_alive());
  }
  {
    // Many small header fields add up the same way.
    std::string head = "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    for (int i = 0; i < 2000; ++i) head += "X-" + std::to_string(i) + ": v\r\n";
    RawConnection connection(server.server_port());
    connection.send(head + "\r\n");
    EXPECT_EQ(connection.read_response().result_int(), 431u);
  }
  {
    const std::string body(2 << 20, ' ');
    RawConnection connection(server.server_port());
    connection.send(
        "POST /api/experiments HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
        "Content-Length: " +
        std::to_string(body.size()) + "\r\n\r\n" + body);
    EXPECT_EQ(connection.read_response().result_int(), 413u);
  }
  EXPECT_EQ(server.get("/api/health").status, 200);
  EXPECT_EQ(server.get("/api/experiments").json()["experiments"].size(), 0u);
}

TEST(Abuse, SlowlorisConnectionsAreClosedAndOthersAreServed) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1", "--web-root", "",
                        "--read-timeout-s", "1", "--http-threads", "2"},
                       dir.file("log"));
  // Twenty connections that send part of a request line and headers, then stall.
  std::vector<std::unique_ptr<RawConnection>> stalled;
  for (int i = 0; i < 20; ++i) {
    stalled.push_back(std::make_unique<RawConnection>(server.server_port()));
    stalled.back()->send("GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ");
  }
  // Meanwhile everyone else is served, on fresh connections.
  for (int i = 0; i < 20; ++i) EXPECT_EQ(server.get("/api/health").status, 200);
  // Each stalled connection is closed by the server (end of stream), not by the
  // client's own 30 s guard.
  for (auto& connection : stalled) EXPECT_EQ(connection->read_until_closed(), net::error::eof);

  // A trickle of one header byte every 50 ms keeps no connection open: the
  // timeout covers the whole request, not the gap between bytes.
  RawConnection trickle(server.server_port());
  trickle.send("GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Trickle: ");
  int sent = 0;
  beast::error_code error;
  for (; sent < 600 && !error; ++sent) {  // at most 30 s of trickling
    net::write(trickle.stream, net::buffer("a", 1), error);
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_TRUE(error) << "still open after " << sent << " bytes";
  std::printf("[ measure  ] trickling connection closed after %d bytes at 20 bytes/s\n", sent);
  EXPECT_EQ(server.get("/api/health").status, 200);
}

TEST(Abuse, RawPathTraversalTargetsNeverLeaveTheWebRoot) {
  TempDir dir;
  const std::string secret = "never-serve-this-7d3a";
  std::filesystem::create_directories(dir.file("web/assets"));
  std::ofstream(dir.file("web/index.html")) << "<h1>endoswarm</h1>";
  std::ofstream(dir.file("web/assets/app.js")) << "console.log(1)";
  std::ofstream(dir.file("secret.txt")) << secret;
  std::filesystem::create_symlink(dir.file("secret.txt"), dir.file("web/link.txt"));
  ServerProcess server(
      {"--db", dir.file("db.sqlite"), "--workers", "1", "--web-root", dir.file("web")},
      dir.file("log"));
  const std::vector<std::string> targets = {
      "/../secret.txt",
      "/assets/../../secret.txt",
      "/%2e%2e/secret.txt",
      "/%2E%2E%2Fsecret.txt",
      "/..%2fsecret.txt",
      "/assets/..%5c..%5csecret.txt",
      "/.%2e/.%2e/secret.txt",
      "/%252e%252e/secret.txt",
      "/link.txt",
      std::string("//").append(dir.file("secret.txt")),  // (append: GCC 12's -Wrestrict
      std::string("/").append(dir.file("secret.txt")),   // misfires on "literal" + string)
      "/assets/app.js%00.html",
      "/..;/secret.txt",
      "http://127.0.0.1/../secret.txt",
      "*",
  };
  for (const auto& target : targets) {
    SCOPED_TRACE(target);
    RawConnection connection(server.server_port());
    connection.send("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    beast::flat_buffer buffer;
    http::response<http::string_body> response;
    beast::error_code error;
    http::read(connection.stream, buffer, response, error);
    // Every target is a well-formed request line: each gets an answer.
    ASSERT_FALSE(error) << error.message();
    EXPECT_GE(response.result_int(), 400u);
    EXPECT_EQ(response.body().find(secret), std::string::npos);
  }
  EXPECT_EQ(server.get("/assets/app.js").body, "console.log(1)");
}

}  // namespace
}  // namespace endoswarm::test
