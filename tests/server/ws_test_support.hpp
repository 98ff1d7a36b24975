// A loopback server that hands every /ws upgrade to the live session (exactly what
// the HTTP session does), and a Beast WebSocket client with read timeouts.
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

#include "service/ws_hub.hpp"
#include "service/ws_session.hpp"

namespace endoswarm::service::testing {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

/// Accepts on 127.0.0.1:0, reads one HTTP request per connection and hands
/// upgrades on /ws to start_live_session; anything else gets 404.
class LiveTestServer {
 public:
  LiveTestServer(std::shared_ptr<LiveHub> hub, LiveSessionOptions options, int threads = 1)
      : hub_(std::move(hub)),
        options_(std::make_shared<const LiveSessionOptions>(std::move(options))),
        acceptor_(io_, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0)) {
    do_accept();
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { io_.run(); });
  }
  ~LiveTestServer() {
    io_.stop();
    for (auto& thread : threads_) thread.join();
  }
  unsigned short port() const { return acceptor_.local_endpoint().port(); }

 private:
  struct Pending {
    beast::tcp_stream stream;
    beast::flat_buffer buffer;
    http::request<http::string_body> request;
    explicit Pending(tcp::socket&& socket) : stream(std::move(socket)) {}
  };

  void do_accept() {
    acceptor_.async_accept(
        net::make_strand(io_), [this](beast::error_code error, tcp::socket socket) {
          if (error) return;
          auto pending = std::make_shared<Pending>(std::move(socket));
          pending->stream.expires_after(std::chrono::seconds(10));
          http::async_read(pending->stream, pending->buffer, pending->request,
                           [this, pending](beast::error_code read_error, std::size_t) {
                             if (read_error) return;
                             if (is_live_upgrade(pending->request)) {
                               start_live_session(std::move(pending->stream),
                                                  std::move(pending->request), hub_, options_);
                             }
                           });
          do_accept();
        });
  }

  std::shared_ptr<LiveHub> hub_;
  std::shared_ptr<const LiveSessionOptions> options_;
  net::io_context io_;
  tcp::acceptor acceptor_;
  std::vector<std::thread> threads_;
};

/// A blocking client; every read gives up after a timeout.
class LiveTestClient {
 public:
  /// Connects and performs the handshake; `origin` and `authorization` are sent
  /// when non-empty. Returns the handshake's HTTP status (101 on success).
  int connect(unsigned short port, const std::string& target = "/ws",
              const std::string& origin = "", const std::string& authorization = "") {
    tcp::resolver resolver(io_);
    auto endpoints = resolver.resolve("127.0.0.1", std::to_string(port));
    beast::get_lowest_layer(ws_).connect(endpoints);
    ws_.set_option(websocket::stream_base::decorator([=](websocket::request_type& request) {
      if (!origin.empty()) request.set(http::field::origin, origin);
      if (!authorization.empty()) request.set(http::field::authorization, authorization);
    }));
    websocket::response_type response;
    beast::error_code error;
    ws_.handshake(response, "127.0.0.1:" + std::to_string(port), target, error);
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
