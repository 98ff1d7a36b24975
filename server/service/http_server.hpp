// The HTTP server on Boost.Beast: an acceptor, and a session per connection on
// its own strand. Every read gets a fresh parser with a body limit and a
// timeout; keep-alive; up to `max_pipelined` responses and `max_queued_bytes`
// of their bodies queued per connection (past either, the next request is not
// read until the client has taken some); a streamed body (Reply::body_source)
// is pulled one piece at a time as the socket drains; at most
// `max_connections` connections at once (HTTP and WebSocket), a 503 beyond.
// Requests are answered by a plain function (Api::handle); WebSocket upgrades
// on /ws are handed to an upgrade handler when one is installed.
#pragma once

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "service/http_types.hpp"

namespace endoswarm::service {

namespace net = boost::asio;
using tcp = net::ip::tcp;

/// Answers one request (runs on a network thread; must not simulate).
using RequestHandler = std::function<Reply(const Request&)>;

/// Held by a connection for as long as it is open (a WebSocket session keeps
/// its HTTP connection's): the count of open connections is the count of these.
using ConnectionSlot = std::shared_ptr<const void>;

/// Takes over a connection whose request is a WebSocket upgrade to /ws (issue 6:
/// the hub accepts it with websocket::stream::async_accept(request)).
/// `already_read` holds the bytes the HTTP reader took from the socket past the
/// request (a client's first WebSocket frames, sent with the upgrade).
/// `slot` is the connection's place under --max-connections: keep it while
/// the connection lives.
using UpgradeHandler =
    std::function<void(boost::beast::tcp_stream stream, Request request,
                       boost::beast::flat_buffer already_read, ConnectionSlot slot)>;

/// The answer to a request Beast's parser refused with `ec` (RFC 9112): 413
/// and 431 for the limits, 505 for a well-formed HTTP version other than 1.0
/// and 1.1, 400 for any other malformed message (request line, line endings,
/// header fields, Content-Length, chunk sizes, NUL bytes, a TLS handshake sent
/// to the plain port). `received` is what the client had sent when the parser
/// stopped (its first line names the version). Always Connection: close.
/// nullopt when `ec` is no fault of the request (the connection ended between
/// requests, was reset, or timed out): then nothing is answered. `target` is
/// the request's, when its line was read (the problem's "instance").
std::optional<Response> refused_request_response(boost::beast::error_code ec,
                                                 std::string_view received,
                                                 std::string_view target = {});
/// The answer to a request that parsed but asks for what the server does not
/// do: 501 for a transfer coding other than chunked. nullopt when supported.
std::optional<Response> unsupported_request_response(const Request& request);

/// What the server tells of its connections (the service's metrics implement it).
class ConnectionObserver {
 public:
  virtual ~ConnectionObserver() = default;
  virtual void connection_opened() = 0;
  virtual void connection_closed() = 0;
  /// A connection answered 503 and closed: max_connections were open.
  virtual void connection_refused() = 0;
};

struct HttpServerOptions {
  std::string bind_address = "127.0.0.1";
  /// 0 picks an ephemeral port (see port()).
  unsigned short port = 8080;
  int threads = 2;
  /// Time a client has to send one whole request (headers and body), and to
  /// take each reply (each piece of a streamed one); then the connection is
  /// closed (slowloris, and clients that stop reading).
  std::chrono::milliseconds read_timeout{30000};
  std::size_t max_pipelined = 8;
  /// Bytes of response bodies a connection may have waiting to be sent; past
  /// them it reads no further request until the client has taken some (a
  /// client that pipelines downloads and never reads holds this much, plus the
  /// piece being written). A streamed body counts its current piece.
  std::size_t max_queued_bytes = 4 * 1024 * 1024;
  /// Open connections (HTTP and WebSocket) at most; a connection past them is
  /// answered 503 with Retry-After and closed (serve --max-connections).
  std::size_t max_connections = 1000;
  /// Told of every connection opened, closed and refused (GET /metrics); may be null.
  std::shared_ptr<ConnectionObserver> observer;
};

class HttpServer {
 public:
  HttpServer(HttpServerOptions options, RequestHandler handler, UpgradeHandler upgrade = {});
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds and listens (throws on failure), then runs the network threads.
  void start();
  /// The port actually bound.
  unsigned short port() const { return port_; }
  /// Stops accepting new connections; open ones are still served.
  void stop_accepting();
  /// Stops everything and joins the network threads.
  void stop();
  net::io_context& io_context() { return io_context_; }
  /// Connections open now (HTTP and WebSocket).
  std::size_t open_connections() const;

  /// The count of open connections, shared with their slots (http_server.cpp).
  struct Connections;

 private:
  HttpServerOptions options_;
  RequestHandler handler_;
  UpgradeHandler upgrade_;
  net::io_context io_context_;
  tcp::acceptor acceptor_;
  std::vector<std::thread> threads_;
  unsigned short port_ = 0;
  std::atomic<bool> stopped_{false};
  std::shared_ptr<Connections> connections_;
};

}  // namespace endoswarm::service
