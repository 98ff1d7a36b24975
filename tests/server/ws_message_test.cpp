// handle_live_message, the WebSocket session's handling of one client message,
// called directly with a real LiveHub: messages of the wrong shape get an
// "error" message and change nothing (found by the ws_message fuzz target:
// {"type":1} used to throw out of the session's read handler).
#include <gmock/gmock.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "service/ws_hub.hpp"
#include "service/ws_session.hpp"

namespace endoswarm::service {
namespace {

using nlohmann::json;

class Recorder final : public LiveSubscriber {
 public:
  void deliver_frame(std::int64_t, SharedMessage message) override { record(message); }
  void deliver_message(SharedMessage message) override { record(message); }
  void deliver_final(std::int64_t, SharedMessage message) override { record(message); }
  std::vector<json> messages;

 private:
  void record(const SharedMessage& message) { messages.push_back(json::parse(*message)); }
};

class LiveMessages : public ::testing::Test {
 protected:
  LiveMessages() {
    hub.set_lookups(
        [](std::int64_t id) -> std::optional<json> {
          if (id != 7) return std::nullopt;
          return json{{"id", 7}, {"experiment_id", 1}, {"status", "queued"}};
        },
        [](std::int64_t id) -> std::optional<json> {
          if (id != 1) return std::nullopt;
          return json{{"id", 1}, {"status", "running"}};
        });
  }
  // The types of the messages one client message produced.
  std::vector<std::string> answer(const std::string& text) {
    recorder->messages.clear();
    handle_live_message(text, hub, recorder);
    std::vector<std::string> types;
    for (const auto& m : recorder->messages) types.push_back(m["type"].get<std::string>());
    return types;
  }
  LiveHub hub;
  std::shared_ptr<Recorder> recorder = std::make_shared<Recorder>();
};

TEST_F(LiveMessages, WrongShapesGetAnErrorNotACrash) {
  for (const std::string text :
       {R"({"type":1})", R"({"type":null,"run":7})", R"({"type":["subscribe"]})", R"({})",
        R"({"type":"subscribe","lifecycle":"yes"})", R"({"type":"subscribe","lifecycle":1})",
        R"({"type":"subscribe","run":"7"})", R"({"type":"subscribe","run":7.5})",
        R"({"type":"subscribe","experiment":{}})", R"({"type":"subscribe"})", "[1]", "\"x\"", "{",
        "\xff", "", R"({"type":"publish"})"}) {
    SCOPED_TRACE(text);
    EXPECT_THAT(answer(text), ::testing::ElementsAre("error"));
  }
  EXPECT_EQ(hub.subscriber_count(), 0u);
}

TEST_F(LiveMessages, WellFormedMessagesStillSubscribeAndUnsubscribe) {
  EXPECT_THAT(answer(R"({"type":"subscribe","lifecycle":true})"),
              ::testing::ElementsAre("subscribed"));
  EXPECT_THAT(answer(R"({"type":"subscribe","experiment":1})"), ::testing::Contains("subscribed"));
  EXPECT_THAT(answer(R"({"type":"subscribe","run":7})"), ::testing::Contains("subscribed"));
  EXPECT_EQ(hub.subscriber_count(), 3u);  // lifecycle, experiment 1, run 7
  EXPECT_THAT(answer(R"({"type":"subscribe","run":8})"),
              ::testing::ElementsAre("subscribed", "error"));
  EXPECT_THAT(answer(R"({"type":"unsubscribe"})"), ::testing::ElementsAre("unsubscribed"));
  EXPECT_EQ(hub.subscriber_count(), 0u);
}

}  // namespace
}  // namespace endoswarm::service
