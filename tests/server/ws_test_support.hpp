// The real HTTP server on loopback with the live session behind /ws, and a Beast
// WebSocket client with read timeouts.
#pragma once

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "loopback_test_support.hpp"
#include "service/http_server.hpp"
#include "service/problem.hpp"
#include "service/ws_hub.hpp"
#include "service/ws_session.hpp"

namespace endoswarm::service::testing {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

/// The real HttpServer on 127.0.0.1 (an ephemeral port), handing /ws upgrades to
/// the live session exactly as `endoswarm serve` does; other requests get 404.
class LiveTestServer {
 public:
  LiveTestServer(std::shared_ptr<LiveHub> hub, LiveSessionOptions options, int threads = 1)
      : server_(
            loopback_server_options(threads),
            [](const Request& request) {
              return problem_response(request, HttpError(http::status::not_found, "not /ws"));
            },
            live_upgrade_handler(std::move(hub),
                                 std::make_shared<const LiveSessionOptions>(std::move(options)))) {
    server_.start();
  }
  unsigned short port() const { return server_.port(); }

 private:
  HttpServer server_;
};

/// A blocking client; every read gives up after a timeout.
class LiveTestClient {
 public:
  /// Connects and performs the handshake; `origin` and `authorization` are sent
  /// when non-empty, `host` as the Host header (default 127.0.0.1:port).
  /// Returns the handshake's HTTP status (101 on success).
  int connect(unsigned short port, const std::string& target = "/ws",
              const std::string& origin = "", const std::string& authorization = "",
              const std::string& host = "") {
    tcp::resolver resolver(io_);
    auto endpoints = resolver.resolve("127.0.0.1", std::to_string(port));
    beast::get_lowest_layer(ws_).connect(endpoints);
    ws_.set_option(websocket::stream_base::decorator([=](websocket::request_type& request) {
      if (!origin.empty()) request.set(http::field::origin, origin);
      if (!authorization.empty()) request.set(http::field::authorization, authorization);
    }));
    websocket::response_type response;
    beast::error_code error;
    ws_.handshake(response, host.empty() ? "127.0.0.1:" + std::to_string(port) : host, target,
                  error);
    return static_cast<int>(response.result_int());
  }

  void send(const nlohmann::json& message) { ws_.write(net::buffer(message.dump())); }

  /// Why the last read ended without a message (websocket::error::closed when the
  /// server closed the connection), and the close frame's code then.
  beast::error_code last_error() const { return last_error_; }
  websocket::close_code close_code() const {
    return static_cast<websocket::close_code>(ws_.reason().code);
  }

  /// The next message, or nullopt after `timeout` or on a closed connection.
  std::optional<nlohmann::json> read(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    bool done = false;
    beast::error_code result;
    ws_.async_read(buffer_, [&](beast::error_code error, std::size_t) {
      result = error;
      done = true;
    });
    io_.restart();
    io_.run_for(timeout);
    if (!done) {
      beast::get_lowest_layer(ws_).cancel();
      io_.restart();
      io_.run();
      return std::nullopt;
    }
    last_error_ = result;
    if (result) return std::nullopt;
    auto message = nlohmann::json::parse(beast::buffers_to_string(buffer_.data()));
    buffer_.consume(buffer_.size());
    return message;
  }

  /// Reads until a message of `type` arrives (nullopt on timeout).
  std::optional<nlohmann::json> read_until(
      const std::string& type, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    while (auto message = read(timeout)) {
      if (message->value("type", "") == type) return message;
    }
    return std::nullopt;
  }

 private:
  net::io_context io_;
  websocket::stream<beast::tcp_stream> ws_{io_};
  beast::flat_buffer buffer_;
  beast::error_code last_error_;
};

}  // namespace endoswarm::service::testing
