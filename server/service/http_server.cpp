#include "service/http_server.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <algorithm>
#include <array>
#include <deque>
#include <optional>

#include "service/problem.hpp"

namespace endoswarm::service {
namespace beast = boost::beast;
namespace {

// One connection: read a request, answer it, repeat while keep-alive holds.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, const HttpServerOptions& options, const RequestHandler& handler,
              const UpgradeHandler& upgrade)
      : stream_(std::move(socket)), options_(options), handler_(handler), upgrade_(upgrade) {}

  void run() {
    // Start on the connection's strand.
    net::dispatch(stream_.get_executor(),
                  beast::bind_front_handler(&HttpSession::do_read, shared_from_this()));
  }

 private:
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
        upgrade_(std::move(stream_), std::move(request), std::move(buffer_));
        return;
      }
    }
    // Network threads only read the store; simulation happens on workers.
    Response response = handler_(request);
    const bool keep_alive = response.keep_alive();
    queue_write(std::move(response));
    if (keep_alive && queue_.size() < options_.max_pipelined) do_read();
  }

  void queue_write(Response response) {
    queue_.push_back(std::move(response));
    if (queue_.size() == 1) do_write();
  }

  void do_write() {
    auto& response = queue_.front();
    const bool keep_alive = response.keep_alive();
    http::async_write(
        stream_, response,
        beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), keep_alive));
  }

  void on_write(bool keep_alive, beast::error_code ec, std::size_t) {
    if (ec) return;
    if (!keep_alive) return do_close();
    const bool was_full = queue_.size() == options_.max_pipelined;
    queue_.pop_front();
    // A full queue had paused reading; resume it.
    if (was_full) do_read();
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
  std::optional<http::request_parser<http::string_body>> parser_;
  std::deque<Response> queue_;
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

HttpServer::HttpServer(HttpServerOptions options, RequestHandler handler, UpgradeHandler upgrade)
    : options_(std::move(options)),
      handler_(std::move(handler)),
      upgrade_(std::move(upgrade)),
      acceptor_(net::make_strand(io_context_)) {}

HttpServer::~HttpServer() {
  stop();
}

namespace {
void accept_loop(net::io_context& io, tcp::acceptor& acceptor, const HttpServerOptions& options,
                 const RequestHandler& handler, const UpgradeHandler& upgrade) {
  acceptor.async_accept(net::make_strand(io), [&io, &acceptor, &options, &handler, &upgrade](
                                                  beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
    if (!ec) {
      socket.set_option(tcp::no_delay(true), ec);
      std::make_shared<HttpSession>(std::move(socket), options, handler, upgrade)->run();
    }
    accept_loop(io, acceptor, options, handler, upgrade);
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
  accept_loop(io_context_, acceptor_, options_, handler_, upgrade_);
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
