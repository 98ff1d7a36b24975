#include "service/http_server.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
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
    if (ec == http::error::end_of_stream) return do_close();
    if (ec == http::error::body_limit) {
      // Answer 413, then close: the rest of the body is not read.
      Request request;
      request.version(11);
      request.target(parser_->get().target());
      request.keep_alive(false);
      auto response =
          problem_response(request, HttpError(http::status::payload_too_large,
                                              "the request body is larger than " +
                                                  std::to_string(max_body_bytes) + " bytes"));
      response.keep_alive(false);
      return queue_write(std::move(response));
    }
    if (ec == http::error::header_limit) {
      // Answer 431, then close: the rest of the request is not read.
      Request request;
      request.version(11);
      auto response = problem_response(
          request, HttpError(http::status::request_header_fields_too_large,
                             "the request line and headers are larger than " +
                                 std::to_string(max_header_bytes) + " bytes"));
      response.keep_alive(false);
      return queue_write(std::move(response));
    }
    if (ec) return;  // timeout, reset, malformed request: drop the connection
    Request request = parser_->release();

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
