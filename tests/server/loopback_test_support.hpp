// Options for a real HttpServer on 127.0.0.1, and a raw loopback client that
// writes exact bytes and reads HTTP responses and WebSocket frames, every read
// bounded by a timeout.
#pragma once

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "service/http_server.hpp"

namespace endoswarm::service::testing {

/// HttpServer options for 127.0.0.1 on an ephemeral port.
inline HttpServerOptions loopback_server_options(int threads = 1) {
  HttpServerOptions options;
  options.bind_address = "127.0.0.1";
  options.port = 0;
  options.threads = threads;
  return options;
}

/// A client WebSocket text frame (masked, as a client's must be) of under 126 bytes.
inline std::string masked_text_frame(std::string_view payload) {
  const char mask[4] = {0x12, 0x34, 0x56, 0x78};
  std::string frame = {char(0x81), char(0x80 | payload.size())};
  frame.append(mask, sizeof mask);
  for (std::size_t i = 0; i < payload.size(); ++i) frame.push_back(char(payload[i] ^ mask[i % 4]));
  return frame;
}

/// The upgrade request a WebSocket client sends for `target` (RFC 6455's sample key).
inline std::string websocket_upgrade_request(unsigned short port, std::string_view target = "/ws") {
  return "GET " + std::string(target) + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
         "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
}

/// One TCP connection to 127.0.0.1 written and read byte for byte.
class LoopbackConnection {
 public:
  using Timeout = std::chrono::milliseconds;

  /// `receive_buffer_bytes` > 0 sets SO_RCVBUF before connecting (a small
  /// window, so that what the server has sent is not hidden in kernel buffers).
  explicit LoopbackConnection(unsigned short port, int receive_buffer_bytes = 0) {
    const boost::asio::ip::tcp::endpoint server(boost::asio::ip::make_address("127.0.0.1"), port);
    if (receive_buffer_bytes > 0) {
      stream_.socket().open(server.protocol());
      stream_.socket().set_option(
          boost::asio::socket_base::receive_buffer_size(receive_buffer_bytes));
    }
    stream_.connect(server);
  }

  /// Appends what arrives next to `out`: the byte count, 0 once the connection
  /// is closed or on timeout.
  std::size_t read_raw(std::string& out, Timeout timeout = Timeout(10000)) {
    stream_.expires_after(timeout);
    if (buffer_.size() == 0 && !read_some()) return 0;
    const std::size_t n = buffer_.size();
    out += boost::beast::buffers_to_string(buffer_.data());
    buffer_.consume(n);
    return n;
  }

  /// Sends `bytes` in one write.
  void write(std::string_view bytes) { boost::asio::write(stream_, boost::asio::buffer(bytes)); }

  /// Tells the server that nothing more will be sent (a half close).
  void finish_sending() { stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send); }

  /// The next HTTP response, or nullopt on timeout or a closed connection.
  std::optional<http::response<http::string_body>> read_response(Timeout timeout = Timeout(10000)) {
    http::response<http::string_body> response;
    boost::beast::error_code error;
    stream_.expires_after(timeout);
    http::async_read(stream_, buffer_, response,
                     [&](boost::beast::error_code e, std::size_t) { error = e; });
    run();
    if (error) return std::nullopt;
    return response;
  }

  /// The payload of the next server WebSocket text frame (unmasked, under 64 KiB),
  /// or nullopt on timeout or a closed connection.
  std::optional<std::string> read_text_frame(Timeout timeout = Timeout(10000)) {
    stream_.expires_after(timeout);
    while (true) {
      const std::string_view bytes(static_cast<const char*>(buffer_.data().data()), buffer_.size());
      if (bytes.size() >= 2) {
        const std::size_t short_length = static_cast<unsigned char>(bytes[1]) & 0x7f;
        const std::size_t header = short_length == 126 ? 4 : 2;
        if (bytes.size() >= header) {
          const std::size_t length = short_length == 126
                                         ? std::size_t(static_cast<unsigned char>(bytes[2])) << 8 |
                                               static_cast<unsigned char>(bytes[3])
                                         : short_length;
          if (bytes.size() >= header + length) {
            std::string payload(bytes.substr(header, length));
            buffer_.consume(header + length);
            return payload;
          }
        }
      }
      if (!read_some()) return std::nullopt;
    }
  }

  /// Whether the server closes the connection within `timeout` (what it sends
  /// before is discarded).
  bool closed_by_server(Timeout timeout = Timeout(10000)) {
    stream_.expires_after(timeout);
    while (read_some()) buffer_.consume(buffer_.size());
    return last_error_ != boost::beast::error::timeout;
  }

 private:
  // Reads what has arrived into buffer_; false once the read failed.
  bool read_some() {
    stream_.async_read_some(buffer_.prepare(16 * 1024),
                            [&](boost::beast::error_code e, std::size_t n) {
                              last_error_ = e;
                              buffer_.commit(n);
                            });
    run();
    return !last_error_;
  }

  void run() {
    io_.restart();
    io_.run();
  }

  boost::asio::io_context io_;
  boost::beast::tcp_stream stream_{io_};
  boost::beast::flat_buffer buffer_;
  boost::beast::error_code last_error_;
};

}  // namespace endoswarm::service::testing
