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

TEST_F(LiveMessages, ARepeatedSubscriptionIsAcknowledgedAndHeldOnce) {
  for (int repeat = 0; repeat < 1000; ++repeat) {
    ASSERT_THAT(answer(R"({"type":"subscribe","lifecycle":true})"),
                ::testing::ElementsAre("subscribed"));
    ASSERT_THAT(answer(R"({"type":"subscribe","experiment":1})"), ::testing::Contains("subscribed"));
    ASSERT_THAT(answer(R"({"type":"subscribe","run":7})"), ::testing::Contains("subscribed"));
  }
  EXPECT_EQ(hub.subscriber_count(), 3u);
  // One change of the experiment reaches the client once per subscription:
  // on its experiment channel and on the lifecycle channel.
  recorder->messages.clear();
  hub.experiment_changed(1, json{{"status", "running"}});
  EXPECT_EQ(recorder->messages.size(), 2u);
}

TEST(LiveHubLimits, AConnectionHoldsABoundedNumberOfSubscriptions) {
  LiveHubOptions options;
  options.max_subscriptions_per_connection = 3;
  LiveHub hub(options);
  const auto any = [](std::int64_t id) -> std::optional<json> {
    return json{{"id", id}, {"experiment_id", 1}, {"status", "queued"}};
  };
  hub.set_lookups(any, any);
  const auto subscriber = std::make_shared<Recorder>();
  for (std::int64_t run = 1; run <= 3; ++run) EXPECT_FALSE(hub.subscribe_run(run, subscriber));
  EXPECT_FALSE(hub.subscribe_run(2, subscriber)) << "a repeat is not a new subscription";
  const auto refused = hub.subscribe_experiment(1, subscriber);
  ASSERT_TRUE(refused);
  EXPECT_EQ(*refused, "at most 3 subscriptions per connection (unsubscribe first)");
  EXPECT_TRUE(hub.subscribe_lifecycle(subscriber));
  EXPECT_TRUE(hub.subscribe_run(4, subscriber));
  EXPECT_EQ(hub.subscriber_count(), 3u);
  // Another connection has a budget of its own.
  const auto other = std::make_shared<Recorder>();
  EXPECT_FALSE(hub.subscribe_lifecycle(other));
  hub.unsubscribe_all(subscriber.get());
  EXPECT_EQ(hub.subscriber_count(), 1u);
  EXPECT_FALSE(hub.subscribe_experiment(1, subscriber));
}

}  // namespace
}  // namespace endoswarm::service
