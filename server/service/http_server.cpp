#include "service/http_server.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <deque>
#include <optional>
#include <sstream>

#include "service/problem.hpp"

namespace endoswarm::service {
namespace beast = boost::beast;
namespace {

// One connection: read a request, answer it, repeat while keep-alive holds.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, const HttpServerOptions& options, const RequestHandler& handler,
              const UpgradeHandler& upgrade, ConnectionSlot slot)
      : stream_(std::move(socket)),
        options_(options),
        handler_(handler),
        upgrade_(upgrade),
        slot_(std::move(slot)) {}

  void run() {
    // Start on the connection's strand.
    net::dispatch(stream_.get_executor(),
                  beast::bind_front_handler(&HttpSession::do_read, shared_from_this()));
  }

 private:
  // A reply waiting to be sent, and the bytes of it held here.
  struct Outgoing {
    Reply reply;
    std::size_t bytes = 0;
  };

  void do_read() {
    parser_.emplace();
    parser_->body_limit(max_body_bytes);
    parser_->header_limit(max_header_bytes);
    stream_.expires_after(options_.read_timeout);
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec) {
      // A malformed request is answered (RFC 9112), then the connection closed;
      // a connection that ended, was reset or timed out is just dropped.
      const auto& data = buffer_.data();
      const std::string_view received(static_cast<const char*>(data.data()),
                                      std::min<std::size_t>(data.size(), 512));
      // The target once the request line was parsed (empty before).
      const auto parsed_target = parser_->get().target();
      const std::string_view target(parsed_target.data(), parsed_target.size());
      if (auto response = refused_request_response(ec, received, target)) {
        spdlog::info("event=request_refused status={} error=\"{}\"", response->result_int(),
                     ec.message());
        return queue_write(std::move(*response));
      }
      if (ec == http::error::end_of_stream) return do_close();
      return;
    }
    Request request = parser_->release();
    if (auto response = unsupported_request_response(request))
      return queue_write(std::move(*response));

    if (beast::websocket::is_upgrade(request)) {
      const auto target = request.target();
      const auto path = target.substr(0, target.find('?'));
      if (path == "/ws" && upgrade_) {
        // Hand the connection (and any bytes already read) to the WebSocket side.
        stream_.expires_never();
        upgrade_(std::move(stream_), std::move(request), std::move(buffer_), std::move(slot_));
        return;
      }
    }
    // Network threads only read the store; simulation happens on workers.
    Reply reply = handler_(request);
    // A streamed body to an HTTP/1.0 client ends with the close.
    const bool keep_alive =
        reply.response.keep_alive() && !(reply.body_source && reply.response.version() < 11);
    queue_write(std::move(reply));
    if (!keep_alive) return;
    if (may_read_more())
      do_read();
    else
      read_paused_ = true;
  }

  // Another request may be read: the replies waiting are within both bounds.
  bool may_read_more() const {
    return queue_.size() < options_.max_pipelined && queued_bytes_ < options_.max_queued_bytes;
  }

  void queue_write(Reply reply) {
    const std::size_t bytes = reply.response.body().size();
    queued_bytes_ += bytes;
    queue_.push_back({std::move(reply), bytes});
    if (queue_.size() == 1) do_write();
  }

  void do_write() {
    auto& outgoing = queue_.front();
    if (outgoing.reply.body_source) return write_streamed_head();
    const bool keep_alive = outgoing.reply.response.keep_alive();
    // The client has the read timeout to take each reply (and each piece of a
    // streamed one); this also extends a pipelined read's deadline.
    stream_.expires_after(options_.read_timeout);
    http::async_write(
        stream_, outgoing.reply.response,
        beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), keep_alive));
  }

  // A streamed body: the head, then a chunk per piece (HTTP/1.0: the pieces as
  // they are, and the close ends the body).
  void write_streamed_head() {
    auto& response = queue_.front().reply.response;
    chunked_ = response.version() >= 11;
    if (!chunked_) response.keep_alive(false);
    head_.emplace(std::move(response.base()));
    if (chunked_)
      head_->chunked(true);
    else
      head_->erase(http::field::content_length);
    head_serializer_.emplace(*head_);
    stream_.expires_after(options_.read_timeout);
    http::async_write_header(
        stream_, *head_serializer_,
        beast::bind_front_handler(&HttpSession::on_piece_written, shared_from_this()));
  }

  void on_piece_written(beast::error_code ec, std::size_t) {
    if (ec) return;
    auto& outgoing = queue_.front();
    queued_bytes_ -= outgoing.bytes;
    piece_.clear();
    bool more = false;
    try {
      more = outgoing.reply.body_source(piece_);
    } catch (const std::exception& error) {
      // Closed without the last chunk: the client cannot take the body for whole.
      spdlog::warn("event=download_aborted error=\"{}\"", error.what());
      beast::error_code ignored;
      stream_.socket().close(ignored);
      return;
    }
    outgoing.bytes = piece_.size();
    queued_bytes_ += outgoing.bytes;
    const bool keep_alive = head_->keep_alive();
    stream_.expires_after(options_.read_timeout);
    if (!more) {
      // The last piece, then the end of the body (and of the reply).
      auto self = shared_from_this();
      auto finish = [self, keep_alive](beast::error_code error, std::size_t) {
        if (error) return;
        if (!self->chunked_) return self->on_write(false, error, 0);
        net::async_write(self->stream_, http::make_chunk_last(),
                         beast::bind_front_handler(&HttpSession::on_write, self, keep_alive));
      };
      if (piece_.empty()) return finish({}, 0);
      if (chunked_)
        return net::async_write(stream_, http::make_chunk(net::buffer(piece_)), std::move(finish));
      return net::async_write(stream_, net::buffer(piece_), std::move(finish));
    }
    // An empty piece that is not the last is not a chunk (a zero-size chunk ends the body).
    if (piece_.empty())
      return net::post(stream_.get_executor(),
                       beast::bind_front_handler(&HttpSession::on_piece_written, shared_from_this(),
                                                 beast::error_code{}, 0));
    auto next = beast::bind_front_handler(&HttpSession::on_piece_written, shared_from_this());
    if (chunked_)
      return net::async_write(stream_, http::make_chunk(net::buffer(piece_)), std::move(next));
    net::async_write(stream_, net::buffer(piece_), std::move(next));
  }

  void on_write(bool keep_alive, beast::error_code ec, std::size_t) {
    if (ec) return;
    if (!keep_alive) return do_close();
    queued_bytes_ -= queue_.front().bytes;
    queue_.pop_front();
    head_serializer_.reset();
    head_.reset();
    piece_ = {};
    // Reading had paused at a bound that no longer holds: resume it.
    if (read_paused_ && may_read_more()) {
      read_paused_ = false;
      do_read();
    }
    if (!queue_.empty()) do_write();
  }

  void do_close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    // Lingering close: read and discard what the client still sends (the rest of
    // an oversized request) for a short while. Closing a socket with unread bytes
    // resets the connection, and the reset can destroy the 413/431 answer before
    // the client has read it.
    stream_.expires_after(std::chrono::seconds(2));
    drain();
  }

  void drain() {
    stream_.async_read_some(
        net::buffer(drain_buffer_), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
          self->drained_ += n;
          if (ec || self->drained_ > 4 * max_body_bytes) return;
          self->drain();
        });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  const HttpServerOptions& options_;
  const RequestHandler& handler_;
  const UpgradeHandler& upgrade_;
  ConnectionSlot slot_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::deque<Outgoing> queue_;
  std::size_t queued_bytes_ = 0;
  bool read_paused_ = false;
  // The streamed reply at the front of the queue: its head and current piece.
  std::optional<http::response<http::empty_body>> head_;
  std::optional<http::response_serializer<http::empty_body>> head_serializer_;
  bool chunked_ = false;
  std::string piece_;
  std::array<char, 16 * 1024> drain_buffer_;
  std::size_t drained_ = 0;
};

}  // namespace

namespace {

Response refusal(http::status status, std::string detail, std::string_view target) {
  Request request;
  request.version(11);
  request.target(target);
  request.keep_alive(false);
  auto response = problem_response(request, HttpError(status, std::move(detail)));
  if (target.empty()) {
    // The request line was not read: no instance to name.
    auto body = nlohmann::json::parse(response.body());
    body.erase("instance");
    response.body() = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    response.prepare_payload();
  }
  response.keep_alive(false);
  return response;
}

// "HTTP/D.D" at the end of the first line of `received`, as major * 10 + minor.
std::optional<int> version_of_request_line(std::string_view received) {
  auto line = received.substr(0, received.find('\n'));
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  constexpr std::string_view prefix = " HTTP/";
  if (line.size() < prefix.size() + 3) return std::nullopt;
  const auto version = line.substr(line.size() - prefix.size() - 3);
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (version.substr(0, prefix.size()) != prefix || !digit(version[prefix.size()]) ||
      version[prefix.size() + 1] != '.' || !digit(version[prefix.size() + 2]))
    return std::nullopt;
  return (version[prefix.size()] - '0') * 10 + (version[prefix.size() + 2] - '0');
}

}  // namespace

std::optional<Response> refused_request_response(beast::error_code ec, std::string_view received,
                                                 std::string_view target) {
  if (ec == http::error::body_limit)
    return refusal(http::status::payload_too_large, "the request body is larger than " +
                                                        std::to_string(max_body_bytes) + " bytes",
                   target);
  if (ec == http::error::header_limit)
    return refusal(http::status::request_header_fields_too_large,
                   "the request line and headers are larger than " +
                       std::to_string(max_header_bytes) + " bytes",
                   target);
  // The connection ended between requests: nothing to answer.
  if (ec == http::error::end_of_stream) return std::nullopt;
  if (ec.category() != http::make_error_code(http::error::bad_method).category())
    return std::nullopt;  // timeout, reset, aborted: the socket's, not the request's
  if (ec == http::error::bad_version) {
    if (const auto version = version_of_request_line(received); version && *version != 10 &&
                                                                 *version != 11)
      return refusal(http::status::http_version_not_supported,
                     "HTTP/" + std::to_string(*version / 10) + "." + std::to_string(*version % 10) +
                         " is not supported; this server speaks HTTP/1.1 (and 1.0)",
                     target);
  }
  std::string what;
  if (ec == http::error::bad_method)
    what = "the request line does not start with a method (is this TLS sent to a plain HTTP "
           "port, or not HTTP at all?)";
  else if (ec == http::error::bad_target)
    what = "the request target holds a byte that is not allowed there (a space, a control "
           "character or NUL)";
  else if (ec == http::error::bad_version)
    what = "the request line does not end with HTTP/1.1 (or HTTP/1.0) and CRLF";
  else if (ec == http::error::bad_line_ending)
    what = "a line does not end with CRLF";
  else if (ec == http::error::bad_field)
    what = "a header field is not \"name: value\"";
  else if (ec == http::error::bad_value)
    what = "a header field's value holds a byte that is not allowed (a control character or NUL)";
  else if (ec == http::error::bad_content_length || ec == http::error::multiple_content_length)
    what = "Content-Length is not one decimal number of bytes (negative, too large, repeated "
           "with different values, or sent with Transfer-Encoding)";
  else if (ec == http::error::bad_transfer_encoding)
    what = "Transfer-Encoding is repeated or sent with Content-Length";
  else if (ec == http::error::bad_chunk || ec == http::error::bad_chunk_extension)
    what = "a chunk size of the chunked body is not a hexadecimal number followed by CRLF";
  else if (ec == http::error::partial_message)
    what = "the connection ended in the middle of the request";
  else
    what = "the request is malformed (" + ec.message() + ")";
  return refusal(http::status::bad_request, what, target);
}

std::optional<Response> unsupported_request_response(const Request& request) {
  // Beast decodes chunked only; any other coding (gzip, a typo) would be taken
  // as a body it is not.
  const auto [first, last] = request.equal_range(http::field::transfer_encoding);
  for (auto field = first; field != last; ++field) {
    for (const auto& coding : http::token_list(field->value())) {
      if (beast::iequals(coding, "chunked")) continue;
      auto response = refusal(http::status::not_implemented,
                              "the transfer coding \"" + std::string(coding) +
                                  "\" is not implemented; send the body as is (with "
                                  "Content-Length) or chunked",
                              request.target());
      return response;
    }
  }
  return std::nullopt;
}

// The connections open now; a slot gives its place back when its last holder goes.
struct HttpServer::Connections {
  std::atomic<std::size_t> open{0};
  // Refusals still lingering (bounded: past it a refusal is a plain close).
  std::atomic<std::size_t> refusing{0};
  std::shared_ptr<ConnectionObserver> observer;
  // The 503 a connection past the limit gets, as bytes.
  std::string refusal_bytes;
};

namespace {

constexpr std::size_t max_lingering_refusals = 64;

// A slot, or null when `max` connections are open.
ConnectionSlot take_slot(const std::shared_ptr<HttpServer::Connections>& connections,
                         std::size_t max) {
  auto open = connections->open.load();
  do {
    if (open >= max) return nullptr;
  } while (!connections->open.compare_exchange_weak(open, open + 1));
  if (connections->observer) connections->observer->connection_opened();
  return ConnectionSlot(connections.get(), [connections](const void*) {
    connections->open.fetch_sub(1);
    if (connections->observer) connections->observer->connection_closed();
  });
}

std::string too_many_connections_bytes(std::size_t max) {
  auto response = refusal(http::status::service_unavailable,
                          "the server has " + std::to_string(max) +
                              " connections open, its limit (serve --max-connections); try "
                              "again shortly",
                          {});
  response.set(http::field::retry_after, "1");
  std::ostringstream out;
  out << response;
  return out.str();
}

// Answers 503 and closes: write, shut the sending side, and read what the
// client sends for up to a second, so that its request does not turn the close
// into a reset that destroys the answer before it is read.
class Refusal : public std::enable_shared_from_this<Refusal> {
 public:
  Refusal(tcp::socket&& socket, std::shared_ptr<HttpServer::Connections> connections,
          const std::string& bytes)
      : stream_(std::move(socket)), connections_(std::move(connections)), bytes_(bytes) {}
  ~Refusal() { connections_->refusing.fetch_sub(1); }

  void run() {
    stream_.expires_after(std::chrono::seconds(1));
    net::async_write(stream_, net::buffer(bytes_),
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (ec) return;
                       self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
                       self->drain();
                     });
  }

 private:
  void drain() {
    stream_.async_read_some(net::buffer(buffer_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t) {
                              if (!ec) self->drain();
                            });
  }

  beast::tcp_stream stream_;
  std::shared_ptr<HttpServer::Connections> connections_;
  const std::string& bytes_;
  std::array<char, 4096> buffer_;
};

void refuse(tcp::socket socket, const std::shared_ptr<HttpServer::Connections>& connections) {
  if (connections->observer) connections->observer->connection_refused();
  if (connections->refusing.fetch_add(1) >= max_lingering_refusals) {
    connections->refusing.fetch_sub(1);
    beast::error_code ignored;
    socket.close(ignored);
    return;
  }
  std::make_shared<Refusal>(std::move(socket), connections, connections->refusal_bytes)->run();
}

}  // namespace

HttpServer::HttpServer(HttpServerOptions options, RequestHandler handler, UpgradeHandler upgrade)
    : options_(std::move(options)),
      handler_(std::move(handler)),
      upgrade_(std::move(upgrade)),
      acceptor_(net::make_strand(io_context_)),
      connections_(std::make_shared<Connections>()) {
  connections_->observer = options_.observer;
  connections_->refusal_bytes = too_many_connections_bytes(options_.max_connections);
}

HttpServer::~HttpServer() {
  stop();
}

std::size_t HttpServer::open_connections() const {
  return connections_->open.load();
}

namespace {
void accept_loop(net::io_context& io, tcp::acceptor& acceptor, const HttpServerOptions& options,
                 const RequestHandler& handler, const UpgradeHandler& upgrade,
                 const std::shared_ptr<HttpServer::Connections>& connections) {
  acceptor.async_accept(net::make_strand(io), [&io, &acceptor, &options, &handler, &upgrade,
                                               connections](beast::error_code ec,
                                                            tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
    if (ec) {
      // Out of file descriptors, say: accepting again at once would spin.
      spdlog::warn("event=accept_failed error=\"{}\"", ec.message());
      auto timer = std::make_shared<net::steady_timer>(acceptor.get_executor(),
                                                       std::chrono::milliseconds(100));
      timer->async_wait(
          [&io, &acceptor, &options, &handler, &upgrade, connections, timer](beast::error_code) {
            if (acceptor.is_open())
              accept_loop(io, acceptor, options, handler, upgrade, connections);
          });
      return;
    }
    {
      socket.set_option(tcp::no_delay(true), ec);
      if (auto slot = take_slot(connections, options.max_connections))
        std::make_shared<HttpSession>(std::move(socket), options, handler, upgrade, std::move(slot))
            ->run();
      else
        refuse(std::move(socket), connections);
    }
    accept_loop(io, acceptor, options, handler, upgrade, connections);
  });
}
}  // namespace

void HttpServer::start() {
  const tcp::endpoint endpoint(net::ip::make_address(options_.bind_address), options_.port);
  acceptor_.open(endpoint.protocol());
  acceptor_.set_option(net::socket_base::reuse_address(true));
  acceptor_.bind(endpoint);
  acceptor_.listen(net::socket_base::max_listen_connections);
  port_ = acceptor_.local_endpoint().port();
  accept_loop(io_context_, acceptor_, options_, handler_, upgrade_, connections_);
  for (int i = 0; i < std::max(1, options_.threads); ++i)
    threads_.emplace_back([this] { io_context_.run(); });
}

void HttpServer::stop_accepting() {
  net::post(acceptor_.get_executor(), [this] {
    beast::error_code ec;
    acceptor_.close(ec);
  });
}

void HttpServer::stop() {
  if (stopped_.exchange(true)) return;
  stop_accepting();
  io_context_.stop();
  for (auto& thread : threads_)
    if (thread.joinable()) thread.join();
  threads_.clear();
}

}  // namespace endoswarm::service
