// The views (server/service/views.hpp): the live hub's look-ups, connected by
// connect_hub_to_views, give exactly the bodies of GET /api/runs/{id} and GET
// /api/experiments/{id}, for queued and finished runs; a list entry is the
// experiment's body without its statistics; and the final state the live
// executor announces on /ws is the run's GET body once its results are stored.
#include <gtest/gtest.h>

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "api_test_support.hpp"
#include "service/live_run.hpp"
#include "service/ws_hub.hpp"

namespace endoswarm::service::testing {
namespace {

using nlohmann::json;

class Views : public ApiFixture {
 protected:
  Views() { connect_hub_to_views(hub_, store_, workers_); }

  json get_body(const std::string& target) {
    const auto response = get(target);
    EXPECT_EQ(response.result_int(), 200) << target << ": " << response.body();
    return json_of(response);
  }
  // Every run of the experiment and the experiment itself: the hub's look-up
  // equals the GET body.
  void expect_lookups_are_get_bodies(std::int64_t experiment_id) {
    const auto runs = store_.runs_of(experiment_id);
    ASSERT_FALSE(runs.empty());
    for (const auto& run : runs) {
      const auto looked_up = hub_.find_run(run.id);
      ASSERT_TRUE(looked_up) << "run " << run.id;
      EXPECT_EQ(*looked_up, get_body("/api/runs/" + std::to_string(run.id)));
    }
    const auto looked_up = hub_.find_experiment(experiment_id);
    ASSERT_TRUE(looked_up);
    EXPECT_EQ(*looked_up, get_body("/api/experiments/" + std::to_string(experiment_id)));
  }

  LiveHub hub_;
};

TEST_F(Views, TheHubsLookupsOfAQueuedRunAndExperimentAreTheirGetBodies) {
  const auto response = post("/api/experiments", valid_request());
  ASSERT_EQ(response.result_int(), 201) << response.body();
  const auto id = json_of(response)["id"].get<std::int64_t>();
  for (const auto& run : store_.runs_of(id)) ASSERT_EQ(run.status, store::RunStatus::queued);
  expect_lookups_are_get_bodies(id);
  EXPECT_EQ((*hub_.find_experiment(id))["status"], "queued");

  // What does not exist is nullopt where the GET is a 404.
  EXPECT_EQ(get("/api/runs/999").result_int(), 404);
  EXPECT_FALSE(hub_.find_run(999));
  EXPECT_EQ(get("/api/experiments/999").result_int(), 404);
  EXPECT_FALSE(hub_.find_experiment(999));
}

TEST_F(Views, TheHubsLookupsOfAFinishedRunAndExperimentAreTheirGetBodies) {
  const auto id = submit_and_finish();
  for (const auto& run : store_.runs_of(id)) ASSERT_EQ(run.status, store::RunStatus::succeeded);
  // Twice: the first GET renders and keeps the finished experiment, the second
  // answers from memory.
  expect_lookups_are_get_bodies(id);
  expect_lookups_are_get_bodies(id);
  const auto experiment = *hub_.find_experiment(id);
  EXPECT_EQ(experiment["status"], "succeeded");
  EXPECT_FALSE(experiment["statistics"].empty());
  EXPECT_FALSE((*hub_.find_run(store_.runs_of(id).front().id))["checkpoints"].empty());

  // The list entry is the same document without statistics (rendered, then kept).
  for (int page = 0; page < 2; ++page) {
    const auto entries = get_body("/api/experiments")["experiments"];
    ASSERT_EQ(entries.size(), 1u);
    auto without_statistics = experiment;
    without_statistics.erase("statistics");
    EXPECT_EQ(entries[0], without_statistics);
  }
  // And an experiment's runs are the runs' summaries.
  const auto runs = get_body("/api/experiments/" + std::to_string(id) + "/runs")["runs"];
  ASSERT_EQ(runs.size(), store_.runs_of(id).size());
  for (const auto& summary : runs) {
    auto body = get_body("/api/runs/" + std::to_string(summary["id"].get<std::int64_t>()));
    for (const char* detail : {"checkpoints", "metrics", "gland_names"}) body.erase(detail);
    EXPECT_EQ(summary, body);
  }
}

// Records what the hub delivers to one viewer (from the worker's thread too).
class FinalStateViewer final : public LiveSubscriber {
 public:
  void deliver_frame(std::int64_t, SharedMessage) override {}
  void deliver_message(SharedMessage message) override { record(message); }
  void deliver_final(std::int64_t, SharedMessage message) override {
    std::lock_guard lock(mutex_);
    final_ = json::parse(*message);
  }
  std::optional<json> final_message() {
    std::lock_guard lock(mutex_);
    return final_;
  }

 private:
  void record(const SharedMessage& message) {
    auto parsed = json::parse(*message);
    std::lock_guard lock(mutex_);
    if (parsed.value("finished", false)) final_ = std::move(parsed);
  }
  std::mutex mutex_;
  std::optional<json> final_;
};

// The hub exists before the fixture's worker pool, whose executor needs it.
struct LiveHubFirst {
  std::shared_ptr<LiveHub> live_hub = std::make_shared<LiveHub>();
};

class ViewsLive : protected LiveHubFirst, public ApiFixture {
 protected:
  ViewsLive() : ApiFixture({}, live_simulation_executor(live_hub)) {
    connect_hub_to_views(*live_hub, store_, workers_);
  }
};

TEST_F(ViewsLive, TheFinalStateOnTheWebSocketIsTheStoredRunsGetBody) {
  auto request = valid_request();
  request["robot_counts"] = {1};
  request["runs_per_count"] = 1;
  const auto response = post("/api/experiments", request);
  ASSERT_EQ(response.result_int(), 201) << response.body();
  const auto experiment_id = json_of(response)["id"].get<std::int64_t>();
  const auto run_id = store_.runs_of(experiment_id).front().id;

  auto viewer = std::make_shared<FinalStateViewer>();
  ASSERT_FALSE(live_hub->subscribe_run(run_id, viewer));  // queued: waits for the run
  workers_.start();
  ASSERT_TRUE(
      wait_until([&] { return viewer->final_message().has_value(); }, std::chrono::seconds(60)));
  const auto final_message = *viewer->final_message();
  EXPECT_EQ(final_message["type"], "status");
  EXPECT_EQ(final_message["run"], run_id);
  EXPECT_EQ(final_message["experiment"], experiment_id);
  EXPECT_EQ(final_message["status"], "succeeded");
  EXPECT_EQ(final_message["finished"], true);
  const auto run = get("/api/runs/" + std::to_string(run_id));
  ASSERT_EQ(run.result_int(), 200);
  EXPECT_EQ(final_message["result"], json_of(run));
  EXPECT_FALSE(final_message["result"]["checkpoints"].empty());

  // A viewer subscribing afterwards gets the same message.
  auto late = std::make_shared<FinalStateViewer>();
  ASSERT_FALSE(live_hub->subscribe_run(run_id, late));
  ASSERT_TRUE(late->final_message());
  EXPECT_EQ(*late->final_message(), final_message);
}

}  // namespace
}  // namespace endoswarm::service::testing
