// The WebSocket endpoint /ws: the hand-off from an HTTP session that read an
// upgrade request, the handshake checks (Origin, bearer token) and the session
// that relays a LiveHub's messages to one browser. Protocol: docs/live.md.
#pragma once

#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "service/http_server.hpp"
#include "service/metrics.hpp"
#include "service/ws_hub.hpp"

namespace endoswarm::service {

/// Settings of every WebSocket session.
struct LiveSessionOptions {
  /// Origins accepted besides the server's own (own_origins: "http://host:port"
  /// as sent by browsers; "*" accepts any), e.g. the name a proxy or Docker's
  /// port mapping serves the dashboard under. A request with no Origin header is
  /// not a browser's cross-site request and is accepted.
  std::vector<std::string> allowed_origins;
  /// When non-empty, the handshake needs "Authorization: Bearer <token>" or
  /// "?token=<token>" (401 without, 403 when wrong).
  std::string token;
  /// Largest client message, bytes.
  std::size_t read_message_max = 16 * 1024;
  /// World, event and status messages kept for a slow client before the oldest
  /// are dropped (frames are never queued: only the newest is kept).
  std::size_t max_queued_messages = 256;
  /// Counts viewers and frames sent and dropped (null: not counted).
  std::shared_ptr<Metrics> metrics;
};

/// Whether a request asks for the live WebSocket (an upgrade on /ws).
bool is_live_upgrade(const boost::beast::http::request<boost::beast::http::string_body>& request);

/// The origins a browser shows for pages this server served over the
/// connection that reached `local` (the address and port it was accepted on):
/// that address, localhost, 127.0.0.1 and [::1], each with the port (and
/// without it on 80/443), over http and https.
std::vector<std::string> own_origins(const boost::asio::ip::tcp::endpoint& local);

/// The status a handshake is refused with (401, 403), or 0 when it may proceed.
/// An Origin must be one of own_origins(local) or allowed_origins; the request's
/// Host header is never trusted for it. `reason` receives a one-line explanation.
int check_live_handshake(
    const boost::beast::http::request<boost::beast::http::string_body>& request,
    const LiveSessionOptions& options, const boost::asio::ip::tcp::endpoint& local,
    std::string& reason);

/// Answers one client message (docs/live.md): subscribes or unsubscribes
/// `subscriber` on `hub`, or delivers an "error" message to it. Never throws;
/// the session's read handler calls it, and so does the ws_message fuzz target.
void handle_live_message(std::string_view text, LiveHub& hub,
                         const std::shared_ptr<LiveSubscriber>& subscriber);

/// Takes over a connection whose upgrade request was read by the HTTP session:
/// answers 401/403 and closes, or completes the handshake and serves the client,
/// reading `already_read` (bytes the HTTP session read past the request) as the
/// start of the client's frames. The stream's executor should be the connection's
/// strand. The session holds `slot` (its connection's place) until it ends.
void start_live_session(boost::beast::tcp_stream stream,
                        boost::beast::http::request<boost::beast::http::string_body> request,
                        boost::beast::flat_buffer already_read, std::shared_ptr<LiveHub> hub,
                        std::shared_ptr<const LiveSessionOptions> options,
                        ConnectionSlot slot = nullptr);

/// The HttpServer's upgrade handler for /ws: start_live_session on `hub`.
UpgradeHandler live_upgrade_handler(std::shared_ptr<LiveHub> hub,
                                    std::shared_ptr<const LiveSessionOptions> options);

}  // namespace endoswarm::service
