// GET /metrics as the Api answers it (no sockets), and the live WebSocket's
// viewer and frame counters over loopback. The exposition text is read line by
// line here; web/tests/metrics.test.mjs reads a real server's with a Prometheus
// text-format parser.
#include "service/metrics.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <sstream>
#include <thread>

#include "api_test_support.hpp"
#include "ws_test_support.hpp"

namespace endoswarm::service {
namespace {

using testing::LiveTestClient;
using testing::LiveTestServer;
using testing::sample;

std::shared_ptr<Metrics> shared_metrics() {
  return std::make_shared<Metrics>();
}

// A store, a worker pool with the fake executor and the Api answering /metrics
// from `metrics`, in a temp dir; requests through Api::handle.
class MetricsFixture : public ::testing::Test {
 protected:
  explicit MetricsFixture(std::string token = "", bool need_token = false)
      : store_(dir_.file("endoswarm.sqlite")),
        workers_(store_, 1, testing::fake_run),
        api_(store_, workers_, options(std::move(token)), MetricsEndpoint{metrics_, need_token}) {
    spdlog::set_level(spdlog::level::warn);
    workers_.set_metrics(metrics_);
  }
  ~MetricsFixture() override { workers_.stop(std::chrono::milliseconds(0)); }
  static ApiOptions options(std::string token) {
    ApiOptions options;
    options.token = std::move(token);
    return options;
  }
  Response call(http::verb method, const std::string& target,
                const std::string& authorization = "") {
    Request request(method, target, 11);
    if (!authorization.empty()) request.set(http::field::authorization, authorization);
    return api_.handle(request);
  }
  Response get(const std::string& target) { return call(http::verb::get, target); }
  std::string scrape() {
    const auto response = get("/metrics");
    EXPECT_EQ(response.result_int(), 200) << response.body();
    EXPECT_EQ(response[http::field::content_type], metrics_content_type);
    return response.body();
  }
  // Submits robot counts 1 and 2, two runs each, and waits until all finished.
  void submit_and_finish() {
    Request request(http::verb::post, "/api/experiments", 11);
    request.set(http::field::content_type, "application/json");
    request.body() = R"({"scenario":"world1","robot_counts":[1,2],"runs_per_count":2,)"
                     R"("duration_s":60,"checkpoints_s":[30,60],"seed":7})";
    request.prepare_payload();
    const auto response = api_.handle(request);
    ASSERT_EQ(response.result_int(), 201) << response.body();
    const auto id = nlohmann::json::parse(response.body())["id"].get<std::int64_t>();
    workers_.start();
    ASSERT_TRUE(testing::wait_until([&] {
      const auto row = store_.experiment(id);
      return row && row->status != store::RunStatus::queued &&
             row->status != store::RunStatus::running;
    }));
  }

  std::shared_ptr<Metrics> metrics_ = shared_metrics();
  endoswarm::test::TempDir dir_;
  store::Store store_;
  WorkerPool workers_;
  Api api_;
};

using MetricsApi = MetricsFixture;

TEST_F(MetricsApi, RequestsAreCountedByRouteTemplateMethodAndStatus) {
  for (int i = 0; i < 3; ++i) EXPECT_EQ(get("/api/health").result_int(), 200);
  EXPECT_EQ(get("/api/experiments/5").result_int(), 404);
  EXPECT_EQ(get("/api/experiments/6").result_int(), 404);
  EXPECT_EQ(call(http::verb::delete_, "/api/health").result_int(), 405);
  EXPECT_EQ(get("/api/nothing/here").result_int(), 404);
  EXPECT_EQ(get("/favicon.ico").result_int(), 404);
  EXPECT_EQ(call(http::verb::head, "/api/health").result_int(), 200);
  const auto text = scrape();
  EXPECT_EQ(
      sample(text,
             R"(endoswarm_http_requests_total{method="GET",route="/api/health",status="200"})"),
      3);
  EXPECT_EQ(
      sample(text,
             R"(endoswarm_http_requests_total{method="HEAD",route="/api/health",status="200"})"),
      1);
  EXPECT_EQ(
      sample(text,
             R"(endoswarm_http_requests_total{method="DELETE",route="/api/health",status="405"})"),
      1);
  // Both ids count under the template, never under their own paths.
  EXPECT_EQ(
      sample(
          text,
          R"(endoswarm_http_requests_total{method="GET",route="/api/experiments/{id}",status="404"})"),
      2);
  EXPECT_EQ(
      sample(text, R"(endoswarm_http_requests_total{method="GET",route="unmatched",status="404"})"),
      1);
  EXPECT_EQ(
      sample(text, R"(endoswarm_http_requests_total{method="GET",route="static",status="404"})"),
      1);
  EXPECT_EQ(text.find("/api/experiments/5"), std::string::npos);
  EXPECT_EQ(
      sample(text,
             R"(endoswarm_http_request_duration_seconds_count{method="GET",route="/api/health"})"),
      3);
  EXPECT_EQ(
      sample(
          text,
          R"(endoswarm_http_request_duration_seconds_bucket{method="GET",route="/api/health",le="+Inf"})"),
      3);
  // This scrape is counted once answered: the next one sees it.
  EXPECT_EQ(sample(scrape(),
                   R"(endoswarm_http_requests_total{method="GET",route="/metrics",status="200"})"),
            1);
}

TEST_F(MetricsApi, AMethodNoOneDefinedIsCountedAsOther) {
  Request request(http::verb::unknown, "/api/health", 11);
  request.method_string("BREW");
  EXPECT_EQ(api_.handle(request).result_int(), 405);
  const auto text = scrape();
  EXPECT_EQ(
      sample(text,
             R"(endoswarm_http_requests_total{method="other",route="/api/health",status="405"})"),
      1);
  EXPECT_EQ(text.find("BREW"), std::string::npos);
}

TEST_F(MetricsApi, RunsPerStateFromTheStoreAndFinishedRunsFromTheWorkers) {
  auto text = scrape();
  EXPECT_EQ(sample(text, R"(endoswarm_runs{status="succeeded"})"), 0);
  EXPECT_EQ(sample(text, R"(endoswarm_runs{status="queued"})"), 0);
  // Robot counts 1 and 2, two runs each, 60 simulated seconds in 0.01 s each (fake_run).
  submit_and_finish();
  text = scrape();
  EXPECT_EQ(sample(text, R"(endoswarm_runs{status="succeeded"})"), 4);
  EXPECT_EQ(sample(text, R"(endoswarm_runs{status="queued"})"), 0);
  EXPECT_EQ(sample(text, R"(endoswarm_runs{status="running"})"), 0);
  EXPECT_EQ(sample(text, R"(endoswarm_runs_finished_total{status="succeeded"})"), 4);
  EXPECT_EQ(sample(text, R"(endoswarm_runs_finished_total{status="failed"})"), 0);
  EXPECT_EQ(sample(text, "endoswarm_run_wall_seconds_count"), 4);
  EXPECT_NEAR(*sample(text, "endoswarm_run_wall_seconds_sum"), 4 * 0.01, 1e-12);
  // 60 simulated s in 0.01 wall s: a factor of 6000, in the (5000, 10000] bucket.
  EXPECT_EQ(sample(text, R"(endoswarm_run_realtime_factor_bucket{le="5000"})"), 0);
  EXPECT_EQ(sample(text, R"(endoswarm_run_realtime_factor_bucket{le="10000"})"), 4);
  // (1 + 1 + 2 + 2) robots x 60 s.
  EXPECT_NEAR(*sample(text, "endoswarm_simulated_robot_seconds_total"), 360, 1e-9);
  EXPECT_GT(*sample(text, "endoswarm_sqlite_database_bytes"), 4096);
  EXPECT_EQ(sample(text, "endoswarm_sqlite_up"), 1);
}

TEST_F(MetricsApi, StoreWritesAreTimed) {
  auto metrics = metrics_;
  store_.set_write_observer([metrics](double seconds) { metrics->observe_write(seconds); });
  submit_and_finish();
  const auto text = scrape();
  // One experiment, then per run a claim, its trace and its result: 1 + 4 x 3.
  EXPECT_GE(sample(text, "endoswarm_sqlite_write_duration_seconds_count"), 13);
  EXPECT_GT(*sample(text, "endoswarm_sqlite_write_duration_seconds_sum"), 0);
}

TEST_F(MetricsApi, ProcessMetricsUseTheStandardNames) {
  const auto text = scrape();
  EXPECT_GT(*sample(text, "process_resident_memory_bytes"), 1e6);
  // CPU time counts in 10 ms clock ticks, which a test process just started
  // may not have used yet: it must advance as the process works (bounded).
  const double cpu_at_start = *sample(text, "process_cpu_seconds_total");
  EXPECT_GE(cpu_at_start, 0);
  double cpu = cpu_at_start;
  for (int i = 0; i < 200 && cpu <= cpu_at_start; ++i) {
    for (int k = 0; k < 50; ++k) get("/api/openapi.json");
    cpu = *sample(scrape(), "process_cpu_seconds_total");
  }
  EXPECT_GT(cpu, cpu_at_start);
  EXPECT_GE(*sample(text, "process_open_fds"), 3);
  EXPECT_NE(text.find("# TYPE process_cpu_seconds_total counter"), std::string::npos);
  EXPECT_NE(text.find("# TYPE endoswarm_runs gauge"), std::string::npos);
}

class MetricsAuth : public MetricsFixture {
 protected:
  MetricsAuth() : MetricsFixture("t0ken", true) {}
};

TEST_F(MetricsAuth, MetricsNeedTheTokenWhenAsked) {
  EXPECT_EQ(get("/metrics").result_int(), 401);
  EXPECT_EQ(call(http::verb::get, "/metrics", "Bearer wrong").result_int(), 403);
  const auto ok = call(http::verb::get, "/metrics", "Bearer t0ken");
  EXPECT_EQ(ok.result_int(), 200);
  EXPECT_EQ(sample(ok.body(),
                   R"(endoswarm_http_requests_total{method="GET",route="/metrics",status="401"})"),
            1);
  EXPECT_EQ(get("/api/health").result_int(), 200);  // other reads stay open
}

class MetricsOpenWithToken : public MetricsFixture {
 protected:
  MetricsOpenWithToken() : MetricsFixture("t0ken", false) {}
};

TEST_F(MetricsOpenWithToken, MetricsAreOpenByDefault) {
  EXPECT_EQ(get("/metrics").result_int(), 200);
}

// A reading client's frames: each one published is either written to it or
// replaced by a newer one first (dropped); the viewer gauge follows the connection.
TEST(LiveMetrics, ViewersAndFramesSentAndDropped) {
  auto metrics = shared_metrics();
  LiveHubOptions hub_options;
  hub_options.frame_interval_s = 0.0;
  hub_options.progress_interval_s = 0.0;
  auto hub = std::make_shared<LiveHub>(hub_options);
  LiveSessionOptions options;
  options.metrics = metrics;
  LiveTestServer server(hub, options);
  endoswarm::test::TempDir dir;
  store::Store store(dir.file("endoswarm.sqlite"));
  const auto viewers = [&] { return *sample(metrics->scrape(store), "endoswarm_ws_viewers"); };
  int frames_read = 0;
  constexpr int frames_published = 200;
  {
    LiveTestClient client;
    ASSERT_EQ(client.connect(server.port()), 101);
    client.send({{"type", "subscribe"}, {"run", 9}});
    ASSERT_TRUE(client.read_until("subscribed"));  // the session is reading: counted
    EXPECT_EQ(viewers(), 1);
    std::thread worker([&] {
      auto observer = hub->run_started(9, 1);
      observer->on_world(sim::WorldView{});
      sim::Frame frame;
      for (int i = 1; i <= frames_published; ++i) {
        frame.t_s = 0.1 * i;
        observer->on_frame(frame);
      }
      hub->run_finished(9, 1, {{"status", "succeeded"}});
    });
    while (auto message = client.read()) {
      if ((*message)["type"] == "frame") ++frames_read;
      if ((*message)["type"] == "status" && (*message)["finished"] == true) break;
    }
    worker.join();
    const auto text = metrics->scrape(store);
    EXPECT_EQ(sample(text, "endoswarm_ws_frames_sent_total"), frames_read);
    EXPECT_EQ(*sample(text, "endoswarm_ws_frames_sent_total") +
                  *sample(text, "endoswarm_ws_frames_dropped_total"),
              frames_published);
    EXPECT_GE(frames_read, 1);
  }
  // The server notices the close, then the session ends.
  EXPECT_TRUE(testing::wait_until([&] { return viewers() == 0; }));
}

}  // namespace
}  // namespace endoswarm::service
