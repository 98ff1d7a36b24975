// A WebSocket client of the live endpoint that counts the frames it reads, for
// the tests that watch one run with many clients or with clients that do not read.
#pragma once

#include <netinet/in.h>
#include <netinet/tcp.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace endoswarm::service::testing {

namespace beast = boost::beast;
namespace net = boost::asio;

// A client that counts the frames it reads until its connection closes. A slow
// one asks for the least receive buffer and a small segment size before it
// connects, so that its connection holds 25-45 kB instead of about 4 MB (measured
// on loopback; Linux sizes the sender's buffer from the segment size): frames it
// does not read then back up into its session within a run of a few seconds.
class Viewer : public std::enable_shared_from_this<Viewer> {
  using tcp = net::ip::tcp;

 public:
  explicit Viewer(net::io_context& io) : ws_(net::make_strand(io)) {}

  void connect_and_subscribe(unsigned short port, std::int64_t run_id, bool slow = false) {
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.open(tcp::v4());
    if (slow) {
      socket.set_option(net::socket_base::receive_buffer_size(1));  // Linux's least: 2304
      socket.set_option(net::detail::socket_option::integer<IPPROTO_TCP, TCP_MAXSEG>(256));
    }
    socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    ws_.handshake("127.0.0.1:" + std::to_string(port), "/ws");
    ws_.write(net::buffer(nlohmann::json{{"type", "subscribe"}, {"run", run_id}}.dump()));
  }

  /// Starts reading (on the viewer's strand: callable from any thread).
  void start_reading() {
    net::post(ws_.get_executor(), [self = shared_from_this()] { self->do_read(); });
  }
  int frames() const { return frames_.load(); }
  long frame_bytes() const { return frame_bytes_.load(); }
  bool finished() const { return finished_.load(); }
  /// The simulated time of the last frame read.
  double last_t_s() const { return last_t_s_.load(); }

 private:
  void do_read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code error, std::size_t) {
      if (error) return;
      const auto text = beast::buffers_to_string(self->buffer_.data());
      self->buffer_.consume(self->buffer_.size());
      if (text.compare(0, 15, R"({"type":"frame")") == 0) {
        self->frames_.fetch_add(1);
        self->frame_bytes_.fetch_add(static_cast<long>(text.size()));
        // The frame's simulated time (no member of a robot has that name).
        const auto t_s = text.rfind(R"("t_s":)");
        if (t_s != std::string::npos) {
          self->last_t_s_.store(std::strtod(text.c_str() + t_s + 6, nullptr));
        }
      } else if (text.find(R"("finished":true)") != std::string::npos) {
        self->finished_.store(true);
        return;
      }
      self->do_read();
    });
  }

  beast::websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::atomic<int> frames_{0};
  std::atomic<long> frame_bytes_{0};
  std::atomic<double> last_t_s_{0.0};
  std::atomic<bool> finished_{false};
};

}  // namespace endoswarm::service::testing
