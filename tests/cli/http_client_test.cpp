// The CLI's HTTP client (server/cli/http_client.cpp) against a real one-shot
// Boost.Beast server on 127.0.0.1: what it sends, the status and body it
// returns (errors too), its timeout; and its URL and token parsing.
#include "cli/http_client.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <thread>

#include "cli/commands.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::cli {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

// Accepts one connection on an ephemeral loopback port, reads one request and
// answers it with `status` and `body`, or (`answer` false) never answers and
// waits for the client to hang up; gives up after `deadline` in any case.
class OneRequestServer {
 public:
  OneRequestServer(http::status status, std::string body, bool answer = true)
      : acceptor_(io_, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0)),
        port_(acceptor_.local_endpoint().port()),
        thread_([this, status, body = std::move(body), answer] { serve(status, body, answer); }) {}
  ~OneRequestServer() { finish(); }

  HttpUrl url() const { return {"127.0.0.1", std::to_string(port_)}; }
  /// The request received (waits for the server to finish).
  const http::request<http::string_body>& request() {
    finish();
    return request_;
  }

 private:
  static constexpr auto deadline = std::chrono::seconds(10);

  void finish() {
    if (thread_.joinable()) thread_.join();
  }
  void serve(http::status status, const std::string& body, bool answer) {
    std::optional<beast::tcp_stream> stream;
    beast::flat_buffer buffer;
    http::response<http::string_body> response(status, 11);
    response.set(http::field::content_type, "application/json");
    response.body() = body;
    response.prepare_payload();
    char byte = 0;
    acceptor_.async_accept([&](beast::error_code ec, tcp::socket socket) {
      if (ec) return;
      stream.emplace(std::move(socket));
      stream->expires_after(deadline);
      http::async_read(*stream, buffer, request_, [&](beast::error_code ec, std::size_t) {
        if (ec) return;
        if (!answer)  // hold the connection until the client hangs up
          return stream->async_read_some(net::buffer(&byte, 1),
                                         [](beast::error_code, std::size_t) {});
        http::async_write(*stream, response, [&](beast::error_code, std::size_t) {
          beast::error_code ignored;
          stream->socket().shutdown(tcp::socket::shutdown_send, ignored);
        });
      });
    });
    io_.run_for(deadline);
  }

  net::io_context io_;
  tcp::acceptor acceptor_;
  unsigned short port_;
  http::request<http::string_body> request_;
  std::thread thread_;  // last: starts once the acceptor listens
};

TEST(HttpClient, SendsTheMethodTargetTokenAndJsonBody) {
  OneRequestServer server(http::status::created, R"({"id":7})");
  const HttpAnswer a =
      http_call(server.url(), "POST", "/api/v1/experiments?dry=1", R"({"robots":3})", "s3cret", 5);
  EXPECT_EQ(a.status, 201);
  EXPECT_EQ(a.body, R"({"id":7})");
  const auto& r = server.request();
  EXPECT_EQ(r.method(), http::verb::post);
  EXPECT_EQ(r.target(), "/api/v1/experiments?dry=1");
  EXPECT_EQ(r[http::field::authorization], "Bearer s3cret");
  EXPECT_EQ(r[http::field::content_type], "application/json");
  EXPECT_EQ(r[http::field::host], "127.0.0.1");
  EXPECT_EQ(r[http::field::user_agent], "endoswarm-cli");
  EXPECT_EQ(r.body(), R"({"robots":3})");
}

TEST(HttpClient, AGetWithoutTokenOrBodySendsNeither) {
  OneRequestServer server(http::status::ok, "{}");
  EXPECT_EQ(http_call(server.url(), "GET", "/healthz", "", "", 5).status, 200);
  const auto& r = server.request();
  EXPECT_EQ(r.method(), http::verb::get);
  EXPECT_EQ(r.count(http::field::authorization), 0u);
  EXPECT_EQ(r.count(http::field::content_type), 0u);
  EXPECT_TRUE(r.body().empty());
}

TEST(HttpClient, ErrorStatusesComeBackWithTheirBody) {
  for (const auto status : {http::status::not_found, http::status::unauthorized,
                            http::status::service_unavailable}) {
    const std::string body = R"({"error":")" + std::string(http::obsolete_reason(status)) + "\"}";
    OneRequestServer server(status, body);
    const HttpAnswer a = http_call(server.url(), "DELETE", "/api/v1/runs/1", "", "", 5);
    EXPECT_EQ(a.status, static_cast<int>(status));
    EXPECT_EQ(a.body, body);
  }
}

TEST(HttpClient, ALargeBodyArrivesWhole) {
  std::string body(3 << 20, 'x');  // 3 MiB, many reads
  for (std::size_t i = 0; i < body.size(); i += 4096) body[i] = static_cast<char>('a' + i % 26);
  OneRequestServer server(http::status::ok, body);
  EXPECT_EQ(http_call(server.url(), "GET", "/big", "", "", 5).body, body);
}

TEST(HttpClient, NoAnswerWithinTheTimeoutThrows) {
  OneRequestServer server(http::status::ok, "", false);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_ANY_THROW(http_call(server.url(), "GET", "/slow", "", "", 0.2));
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(waited_s, 0.15);
  EXPECT_LT(waited_s, 2.0);
}

TEST(HttpClient, NothingListeningThrows) {
  std::string port;
  {
    net::io_context io;
    tcp::acceptor closed(io, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
    port = std::to_string(closed.local_endpoint().port());
  }  // closed: the port refuses connections
  EXPECT_ANY_THROW(http_call({"127.0.0.1", port}, "GET", "/", "", "", 2));
}

TEST(HttpUrl, HostAndPortOfAnHttpUrl) {
  const HttpUrl a = parse_http_url("http://127.0.0.1:8080");
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, "8080");
  const HttpUrl b = parse_http_url("http://localhost/");  // a trailing slash; port 80
  EXPECT_EQ(b.host, "localhost");
  EXPECT_EQ(b.port, "80");
}

TEST(HttpUrl, AnythingElseIsAUsageErrorNamingTheFlag) {
  for (const std::string url : {"https://h:1", "h:1", "http://h:1/api", "http://:80", "http://h:",
                                "http://h:8o", "http://", ""}) {
    try {
      parse_http_url(url, "--into");
      ADD_FAILURE() << url << " accepted";
    } catch (const UsageError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--into: '" + url + "' must", 0), 0u) << e.what();
    }
  }
}

// A token file's first line without its trailing spaces or CR; else the
// environment's ENDOSWARM_TOKEN.
class TokenFrom : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* t = std::getenv("ENDOSWARM_TOKEN")) saved_ = t;
    unsetenv("ENDOSWARM_TOKEN");
  }
  void TearDown() override {
    if (saved_)
      setenv("ENDOSWARM_TOKEN", saved_->c_str(), 1);
    else
      unsetenv("ENDOSWARM_TOKEN");  // the servers other tests start inherit it
  }
  std::string write(const std::string& text) {
    std::ofstream(path_, std::ios::binary) << text;
    return path_;
  }

  // Each test a directory of its own: ctest runs these tests as parallel
  // processes, and a shared file name let one test's write meet another's.
  endoswarm::test::TempDir dir_;
  std::string path_ = dir_.file("token.txt");
  std::optional<std::string> saved_;
};

TEST_F(TokenFrom, TheFilesFirstLineTrimmed) {
  EXPECT_EQ(token_from(write("abc123 \r\nsecond line\n")), "abc123");
  EXPECT_EQ(token_from(write("only")), "only");
}

TEST_F(TokenFrom, AnEmptyOrMissingFileIsAUsageError) {
  EXPECT_THROW(token_from(write(" \r\n")), UsageError);
  EXPECT_THROW(token_from(write("")), UsageError);
  EXPECT_THROW(token_from(dir_.file("no_such_token_file")), UsageError);
}

TEST_F(TokenFrom, WithoutAFileTheEnvironment) {
  EXPECT_EQ(token_from(""), "");
  setenv("ENDOSWARM_TOKEN", "from-env", 1);
  EXPECT_EQ(token_from(""), "from-env");
  EXPECT_EQ(token_from(write("from-file")), "from-file");  // the file wins
}

}  // namespace
}  // namespace endoswarm::cli
