// Fuzzes the live WebSocket's message handler (handle_live_message, what a
// session calls for every text message a client sends) against a real LiveHub
// whose look-ups know some runs and experiments. Invariants: it never throws,
// every message gets at least one answer, and unsubscribing leaves the hub empty.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string_view>

#include "service/ws_hub.hpp"
#include "service/ws_session.hpp"

namespace {
using endoswarm::service::SharedMessage;

class CountingSubscriber final : public endoswarm::service::LiveSubscriber {
 public:
  void deliver_frame(std::int64_t, SharedMessage message) override { check(message); }
  void deliver_message(SharedMessage message) override { check(message); }
  void deliver_final(std::int64_t, SharedMessage message) override { check(message); }
  std::size_t received = 0;

 private:
  void check(const SharedMessage& message) {
    // Every server message is a JSON object with a string "type".
    const auto parsed = nlohmann::json::parse(*message, nullptr, false);
    if (!parsed.is_object() || !parsed.contains("type") || !parsed["type"].is_string())
      std::abort();
    ++received;
  }
};

endoswarm::service::LiveHub& hub() {
  static auto* instance = [] {
    auto* h = new endoswarm::service::LiveHub();
    h->set_lookups(
        [](std::int64_t id) -> std::optional<nlohmann::json> {
          if (id <= 0 || id > 100) return std::nullopt;
          return nlohmann::json{
              {"id", id}, {"experiment_id", 1}, {"status", id % 2 ? "queued" : "succeeded"}};
        },
        [](std::int64_t id) -> std::optional<nlohmann::json> {
          if (id != 1) return std::nullopt;
          return nlohmann::json{{"id", 1}, {"status", "running"}};
        });
    return h;
  }();
  return *instance;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto subscriber = std::make_shared<CountingSubscriber>();
  // Newline-separated messages, so that one input can subscribe then unsubscribe.
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  for (int i = 0; i < 16; ++i) {
    const auto newline = rest.find('\n');
    const auto text = rest.substr(0, newline);
    const auto before = subscriber->received;
    endoswarm::service::handle_live_message(text, hub(), subscriber);
    if (subscriber->received == before) std::abort();  // every message is answered
    if (newline == std::string_view::npos) break;
    rest.remove_prefix(newline + 1);
  }
  hub().unsubscribe_all(subscriber.get());
  if (hub().subscriber_count() != 0) std::abort();
  return 0;
}
