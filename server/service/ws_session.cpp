// One WebSocket client of the live hub: handshake checks, the subscribe protocol
// and a write path that keeps one write in flight, a capped message queue and only
// the newest frame of each run.
#include "service/ws_session.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cstdlib>
#include <deque>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <utility>

#include "service/bearer.hpp"

namespace endoswarm::service {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;

namespace {

std::string_view path_of(std::string_view target) {
  return target.substr(0, target.find('?'));
}

// The value of `name` in a target's query string (no percent-decoding: tokens are
// plain ASCII), or empty.
std::string query_value(std::string_view target, std::string_view name) {
  const auto question = target.find('?');
  if (question == std::string_view::npos) return {};
  std::string_view query = target.substr(question + 1);
  while (!query.empty()) {
    const auto amp = query.find('&');
    const auto pair = query.substr(0, amp);
    const auto equals = pair.find('=');
    if (equals != std::string_view::npos && pair.substr(0, equals) == name) {
      return std::string(pair.substr(equals + 1));
    }
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return {};
}

}  // namespace

bool is_live_upgrade(const http::request<http::string_body>& request) {
  return websocket::is_upgrade(request) && path_of(request.target()) == "/ws";
}

std::vector<std::string> own_origins(const net::ip::tcp::endpoint& local) {
  auto address = local.address();
  if (address.is_v6() && address.to_v6().is_v4_mapped())
    address = net::ip::make_address_v4(net::ip::v4_mapped, address.to_v6());
  std::vector<std::string> hosts = {"localhost", "127.0.0.1", "[::1]"};
  const std::string literal =
      address.is_v6() ? "[" + address.to_string() + "]" : address.to_string();
  if (std::find(hosts.begin(), hosts.end(), literal) == hosts.end()) hosts.push_back(literal);
  std::vector<std::string> origins;
  for (const auto& host : hosts) {
    const std::pair<std::string, unsigned short> schemes[] = {{"http", 80}, {"https", 443}};
    for (const auto& [scheme, default_port] : schemes) {
      origins.push_back(scheme + "://" + host + ":" + std::to_string(local.port()));
      if (local.port() == default_port) origins.push_back(scheme + "://" + host);
    }
  }
  return origins;
}

int check_live_handshake(const http::request<http::string_body>& request,
                         const LiveSessionOptions& options, const net::ip::tcp::endpoint& local,
                         std::string& reason) {
  // Origin: absent (not a browser), the server's own — the address and port the
  // connection reached, or a loopback name with that port — or allow-listed.
  // Never the request's own Host header: a page of http://evil.example:8080
  // whose name an attacker points at 127.0.0.1 (DNS rebinding) sends
  // "Host: evil.example:8080" too.
  if (auto origin_field = request.find(http::field::origin); origin_field != request.end()) {
    const std::string origin(origin_field->value());
    const auto own = own_origins(local);
    const bool same_origin = std::find(own.begin(), own.end(), origin) != own.end();
    const bool allowed =
        std::any_of(options.allowed_origins.begin(), options.allowed_origins.end(),
                    [&](const std::string& entry) { return entry == "*" || entry == origin; });
    if (!same_origin && !allowed) {
      reason = "origin " + origin +
               " is not allowed (this server accepts its own address and port, localhost with "
               "its port, and the origins given with serve --allow-origin)";
      return 403;
    }
  }
  // The token from the Authorization header, or from ?token= (a browser's
  // WebSocket cannot set headers).
  std::string from_query;
  auto presented = bearer_token(request[http::field::authorization]);
  if (!presented && !options.token.empty()) {
    from_query = query_value(request.target(), "token");
    if (!from_query.empty()) presented = from_query;
  }
  switch (check_bearer(presented, options.token)) {
    case BearerCheck::ok:
      break;
    case BearerCheck::missing:
      reason = "a bearer token is required (Authorization header or ?token=)";
      return 401;
    case BearerCheck::wrong:
      reason = "the bearer token is wrong";
      return 403;
  }
  return 0;
}

namespace {

class LiveSession final : public LiveSubscriber, public std::enable_shared_from_this<LiveSession> {
 public:
  LiveSession(beast::tcp_stream&& stream, std::shared_ptr<LiveHub> hub,
              std::shared_ptr<const LiveSessionOptions> options, ConnectionSlot slot)
      : ws_(std::move(stream)),
        hub_(std::move(hub)),
        options_(std::move(options)),
        slot_(std::move(slot)) {}

  // The hub keys a connection's subscriptions by its address: never leave them
  // behind for another session that might reuse it.
  ~LiveSession() override {
    hub_->unsubscribe_all(this);
    if (accepted_ && options_->metrics) options_->metrics->viewer_disconnected();
  }

  void start(http::request<http::string_body> request, beast::flat_buffer already_read) {
    std::string reason;
    beast::error_code local_error;
    const auto local = beast::get_lowest_layer(ws_).socket().local_endpoint(local_error);
    if (const int status = check_live_handshake(request, *options_, local, reason); status != 0) {
      reject(status, reason, request);
      return;
    }
    // The WebSocket's own timeouts replace the TCP stream's.
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
      response.set(http::field::server, "endoswarm");
    }));
    ws_.read_message_max(options_->read_message_max);
    ws_.text(true);
    request_ = std::move(request);
    auto on_accept = beast::bind_front_handler(&LiveSession::on_accept, shared_from_this());
    if (already_read.size() == 0) {
      ws_.async_accept(request_, std::move(on_accept));
      return;
    }
    // async_accept(request) discards what the stream buffered; async_accept(bytes)
    // parses the upgrade from `bytes` and keeps what follows as the first frames.
    // So the request goes back to its header bytes, with the bytes read past it.
    // (Beast buffers 1536 bytes there: a longer request with frames behind it
    // fails the handshake instead of losing the frames.)
    // async_accept copies the bytes before it returns.
    std::ostringstream handshake;
    handshake << request_.base() << beast::buffers_to_string(already_read.data());
    const std::string handshake_bytes = handshake.str();
    ws_.async_accept(net::buffer(handshake_bytes), std::move(on_accept));
  }

  void deliver_frame(std::int64_t run_id, SharedMessage message) override {
    bool replaced = false;
    {
      std::lock_guard lock(mutex_);
      auto& pending = pending_frames_[run_id];
      replaced = pending != nullptr;
      pending = std::move(message);
    }
    if (replaced && options_->metrics) options_->metrics->frame_dropped();
    schedule_flush();
  }

  void deliver_final(std::int64_t run_id, SharedMessage message) override {
    {
      std::lock_guard lock(mutex_);
      if (auto frame = pending_frames_.find(run_id); frame != pending_frames_.end()) {
        queue_.push_back(std::move(frame->second));
        pending_frames_.erase(frame);
      }
    }
    deliver_message(std::move(message));
  }

  void deliver_message(SharedMessage message) override {
    std::size_t dropped = 0;
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(message));
      while (queue_.size() > options_->max_queued_messages) {
        queue_.pop_front();
        ++dropped_messages_;
        ++dropped;
      }
    }
    if (options_->metrics)
      for (; dropped > 0; --dropped) options_->metrics->message_dropped();
    schedule_flush();
  }

 private:
  void reject(int status, const std::string& reason,
              const http::request<http::string_body>& request) {
    spdlog::info("ws refused {} {}: {}", status, std::string(path_of(request.target())), reason);
    auto response = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(status), request.version());
    response->set(http::field::content_type, "application/problem+json");
    response->set(http::field::server, "endoswarm");
    if (status == 401) response->set(http::field::www_authenticate, "Bearer");
    response->body() = nlohmann::json{
        {"type", "about:blank"},
        {"title", status == 401 ? "Unauthorized" : "Forbidden"},
        {"status", status},
        {"detail", reason}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    response->keep_alive(false);
    response->prepare_payload();
    auto& stream = beast::get_lowest_layer(ws_);
    stream.expires_after(std::chrono::seconds(10));
    http::async_write(stream, *response,
                      [self = shared_from_this(), response](beast::error_code, std::size_t) {
                        beast::error_code ignored;
                        beast::get_lowest_layer(self->ws_).socket().shutdown(
                            net::ip::tcp::socket::shutdown_send, ignored);
                      });
  }

  void on_accept(beast::error_code error) {
    if (error) {
      spdlog::debug("ws handshake failed: {}", error.message());
      return;
    }
    accepted_ = true;
    if (options_->metrics) options_->metrics->viewer_connected();
    do_read();
  }

  void do_read() {
    ws_.async_read(read_buffer_,
                   beast::bind_front_handler(&LiveSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code error, std::size_t) {
    if (error) {
      closed_ = true;
      hub_->unsubscribe_all(this);
      return;
    }
    const std::string text = beast::buffers_to_string(read_buffer_.data());
    read_buffer_.consume(read_buffer_.size());
    handle_live_message(text, *hub_, shared_from_this());
    do_read();
  }

  void schedule_flush() {
    if (flush_scheduled_.exchange(true)) return;
    net::post(ws_.get_executor(),
              beast::bind_front_handler(&LiveSession::flush, shared_from_this()));
  }

  // On the strand: start the next write unless one is in flight. Queued messages
  // and frames alternate so that neither starves the other; a run's frames wait
  // until its world has been sent.
  void flush() {
    flush_scheduled_.store(false);
    if (writing_ || closed_ || !accepted_) return;
    {
      std::lock_guard lock(mutex_);
      auto frame = std::find_if(pending_frames_.begin(), pending_frames_.end(),
                                [&](const auto& entry) { return worlds_sent_.count(entry.first); });
      const bool frame_ready = frame != pending_frames_.end();
      if (frame_ready && (queue_.empty() || !last_write_was_frame_)) {
        current_ = std::move(frame->second);
        pending_frames_.erase(frame);
        last_write_was_frame_ = true;
      } else if (!queue_.empty()) {
        current_ = std::move(queue_.front());
        queue_.pop_front();
        last_write_was_frame_ = false;
        note_world(*current_);
      } else {
        return;
      }
    }
    writing_ = true;
    ws_.async_write(net::buffer(*current_),
                    beast::bind_front_handler(&LiveSession::on_write, shared_from_this()));
  }

  // Remembers the runs whose world message this client has been sent.
  void note_world(const std::string& message) {
    constexpr std::string_view prefix = R"({"type":"world","run":)";
    if (message.compare(0, prefix.size(), prefix) != 0) return;
    worlds_sent_.insert(std::strtoll(message.c_str() + prefix.size(), nullptr, 10));
  }

  void on_write(beast::error_code error, std::size_t) {
    writing_ = false;
    // Every frame written counts, also a run's last one sent in the queue before its final state.
    const bool was_frame = current_->compare(0, 15, R"({"type":"frame")") == 0;
    current_.reset();
    if (error) {
      closed_ = true;
      hub_->unsubscribe_all(this);
      return;
    }
    if (was_frame && options_->metrics) options_->metrics->frame_sent();
    flush();
  }

  websocket::stream<beast::tcp_stream, false> ws_;
  std::shared_ptr<LiveHub> hub_;
  std::shared_ptr<const LiveSessionOptions> options_;
  // The connection's place under --max-connections, given back with the session.
  ConnectionSlot slot_;
  http::request<http::string_body> request_;
  beast::flat_buffer read_buffer_;
  // Strand-only state.
  bool accepted_ = false;
  bool writing_ = false;
  bool closed_ = false;
  bool last_write_was_frame_ = false;
  SharedMessage current_;
  // Shared with delivering threads, under mutex_.
  std::mutex mutex_;
  std::deque<SharedMessage> queue_;
  std::map<std::int64_t, SharedMessage> pending_frames_;
  std::size_t dropped_messages_ = 0;
  std::set<std::int64_t> worlds_sent_;
  std::atomic<bool> flush_scheduled_{false};
};

}  // namespace

void handle_live_message(std::string_view text, LiveHub& hub,
                         const std::shared_ptr<LiveSubscriber>& subscriber) {
  const auto send_error = [&](const std::string& message) {
    subscriber->deliver_message(make_message("error", {{"message", message}}));
  };
  const auto request = nlohmann::json::parse(text, nullptr, false);
  if (request.is_discarded() || !request.is_object()) {
    send_error("a message must be a JSON object");
    return;
  }
  // Fields are read by type check, never with json::value(), which throws on a
  // field of the wrong type (found by the ws_message fuzz target: an exception
  // escaping a read handler would end the process).
  const auto type_field = request.find("type");
  if (type_field == request.end() || !type_field->is_string()) {
    send_error("/type must be a string: subscribe, unsubscribe, set_speed, pause, resume or step");
    return;
  }
  const auto& type = type_field->get_ref<const std::string&>();
  if (type == "unsubscribe") {
    hub.unsubscribe_all(subscriber.get());
    subscriber->deliver_message(make_message("unsubscribed", nlohmann::json::object()));
    return;
  }
  if (type == "set_speed") {
    const auto run = request.find("run");
    const auto speed = request.find("speed");
    if (run == request.end() || !run->is_number_integer()) {
      send_error("/run must be an integer run id");
    } else if (speed == request.end() || !speed->is_number()) {
      send_error("/speed must be a number (simulated s per wall s)");
    } else if (auto problem = hub.set_speed(run->get<std::int64_t>(), speed->get<double>(),
                                            subscriber.get())) {
      send_error(*problem);
    }
    return;
  }
  if (type == "pause" || type == "resume" || type == "step") {
    const auto run = request.find("run");
    if (run == request.end() || !run->is_number_integer()) {
      send_error("/run must be an integer run id");
      return;
    }
    const auto run_id = run->get<std::int64_t>();
    const auto problem = type == "pause"    ? hub.pause(run_id, subscriber.get())
                         : type == "resume" ? hub.resume(run_id, subscriber.get())
                                            : hub.step(run_id, subscriber.get());
    if (problem) send_error(*problem);
    return;
  }
  if (type != "subscribe") {
    send_error("unknown message type '" + type +
               "' (expected subscribe, unsubscribe, set_speed, pause, resume or step)");
    return;
  }
  if (request.contains("run")) {
    if (!request["run"].is_number_integer()) {
      send_error("/run must be an integer run id");
      return;
    }
    const auto run_id = request["run"].get<std::int64_t>();
    subscriber->deliver_message(make_message("subscribed", {{"run", run_id}}));
    if (auto problem = hub.subscribe_run(run_id, subscriber)) send_error(*problem);
  } else if (request.contains("experiment")) {
    if (!request["experiment"].is_number_integer()) {
      send_error("/experiment must be an integer experiment id");
      return;
    }
    const auto experiment_id = request["experiment"].get<std::int64_t>();
    subscriber->deliver_message(make_message("subscribed", {{"experiment", experiment_id}}));
    if (auto problem = hub.subscribe_experiment(experiment_id, subscriber)) send_error(*problem);
  } else if (const auto lifecycle = request.find("lifecycle");
             lifecycle != request.end() && lifecycle->is_boolean() && lifecycle->get<bool>()) {
    if (auto problem = hub.subscribe_lifecycle(subscriber)) {
      send_error(*problem);
      return;
    }
    subscriber->deliver_message(make_message("subscribed", {{"lifecycle", true}}));
  } else {
    send_error("subscribe needs one of run, experiment or lifecycle: true");
  }
}

void start_live_session(beast::tcp_stream stream, http::request<http::string_body> request,
                        beast::flat_buffer already_read, std::shared_ptr<LiveHub> hub,
                        std::shared_ptr<const LiveSessionOptions> options, ConnectionSlot slot) {
  std::make_shared<LiveSession>(std::move(stream), std::move(hub), std::move(options),
                                std::move(slot))
      ->start(std::move(request), std::move(already_read));
}

UpgradeHandler live_upgrade_handler(std::shared_ptr<LiveHub> hub,
                                    std::shared_ptr<const LiveSessionOptions> options) {
  return [hub = std::move(hub), options = std::move(options)](
             beast::tcp_stream stream, Request request, beast::flat_buffer already_read,
             ConnectionSlot slot) {
    start_live_session(std::move(stream), std::move(request), std::move(already_read), hub, options,
                       std::move(slot));
  };
}

}  // namespace endoswarm::service
