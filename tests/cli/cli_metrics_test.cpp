// GET /metrics scraped from a real `endoswarm serve` on 127.0.0.1 and read with
// Prometheus's own text-format parser (prometheus_client.parser, Debian's
// python3-prometheus-client), not with code written here: finished runs,
// requests per route template and status, the gauges read at scrape time, as
// numbers; and --metrics-auth puts the bearer token in front of it.
//
// (npm's parse-prometheus-text-format 1.1.1 was tried first: it throws on valid
// input whose label-less histogram lists _count and _sum before its buckets, the
// order prometheus-cpp writes.)
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cli/run_process.hpp"
#include "cli/server_process.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

// The parser reads the exposition text on stdin and prints every family (name,
// type) with its samples (name, labels, value) as JSON.
constexpr const char* parser_script = R"(
import json, sys
from prometheus_client.parser import text_string_to_metric_families
families = [{"name": f.name, "type": f.type,
             "samples": [{"name": s.name, "labels": s.labels, "value": s.value} for s in f.samples]}
            for f in text_string_to_metric_families(sys.stdin.read())]
print(json.dumps(families))
)";

class Scrape {
 public:
  explicit Scrape(const std::string& text) {
    // Debian's interpreter, where python3-prometheus-client installs the parser.
    const auto parsed = run_process({"/usr/bin/python3", "-c", parser_script}, text);
    EXPECT_EQ(parsed.status, 0) << parsed.err;
    families_ = json::parse(parsed.out);
  }
  /// The family's type ("counter", "gauge", "histogram"), or "" when absent.
  std::string type(const std::string& family) const {
    for (const auto& f : families_)
      if (f["name"] == family) return f["type"];
    return "";
  }
  /// The value of the one sample named `name` whose labels include `labels`;
  /// nullopt when there is none (a failure when more than one match).
  std::optional<double> value(const std::string& name, const json& labels = json::object()) const {
    std::optional<double> found;
    for (const auto& f : families_)
      for (const auto& s : f["samples"]) {
        if (s["name"] != name) continue;
        bool match = true;
        for (const auto& [key, wanted] : labels.items())
          match = match && s["labels"].contains(key) && s["labels"][key] == wanted;
        if (!match) continue;
        EXPECT_FALSE(found) << name << labels.dump() << " matches more than one sample";
        found = s["value"].get<double>();
      }
    return found;
  }
  double at(const std::string& name, const json& labels = json::object()) const {
    const auto v = value(name, labels);
    EXPECT_TRUE(v) << "no sample " << name << labels.dump();
    return v.value_or(std::nan(""));
  }
  /// Every value the label `label` takes in the samples named `name`.
  std::set<std::string> label_values(const std::string& name, const std::string& label) const {
    std::set<std::string> values;
    for (const auto& f : families_)
      for (const auto& s : f["samples"])
        if (s["name"] == name && s["labels"].contains(label)) values.insert(s["labels"][label]);
    return values;
  }

 private:
  json families_;
};

Scrape scrape(const ServerProcess& server, const std::string& authorization = "") {
  const auto reply = http_request(server.port(), "GET", "/metrics", "", "", authorization);
  EXPECT_EQ(reply.status, 200) << reply.body;
  EXPECT_EQ(reply.content_type, "text/plain; version=0.0.4; charset=utf-8");
  return Scrape(reply.body);
}

TEST(ServeMetrics, TwoFinishedRunsAreCountedWithTheirTimesAndRobotSeconds) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "2"}, dir.file("log"));
  const auto first = scrape(server);
  for (const auto* status : {"queued", "running", "succeeded", "failed", "cancelled"})
    EXPECT_EQ(first.at("endoswarm_runs", {{"status", status}}), 0) << status;
  EXPECT_EQ(first.type("endoswarm_runs"), "gauge");

  const auto created = server.post("/api/experiments", {{"scenario", "world1"},
                                                        {"robot_counts", {3}},
                                                        {"runs_per_count", 2},
                                                        {"duration_s", 20},
                                                        {"checkpoints_s", {20}}});
  ASSERT_EQ(created.status, 201) << created.body;
  const auto experiment = wait_for_experiment(server, created.json()["id"].get<std::int64_t>());
  ASSERT_EQ(experiment["status"], "succeeded");

  const auto after = scrape(server);
  EXPECT_EQ(after.at("endoswarm_runs", {{"status", "succeeded"}}), 2);
  EXPECT_EQ(after.at("endoswarm_runs", {{"status", "queued"}}), 0);
  EXPECT_EQ(after.at("endoswarm_runs_finished_total", {{"status", "succeeded"}}), 2);
  EXPECT_EQ(after.at("endoswarm_runs_finished_total", {{"status", "failed"}}), 0);
  EXPECT_EQ(after.type("endoswarm_runs_finished"), "counter");
  EXPECT_EQ(after.type("endoswarm_run_wall_seconds"), "histogram");
  EXPECT_EQ(after.at("endoswarm_run_wall_seconds_count"), 2);
  const double wall_sum = after.at("endoswarm_run_wall_seconds_sum");
  EXPECT_GT(wall_sum, 0);
  EXPECT_EQ(after.at("endoswarm_run_wall_seconds_bucket", {{"le", "+Inf"}}), 2);
  EXPECT_EQ(after.at("endoswarm_run_realtime_factor_count"), 2);
  // 20 simulated seconds each: 20/w1 + 20/w2 >= 4 * 20 / (w1 + w2).
  EXPECT_GE(after.at("endoswarm_run_realtime_factor_sum"), 80 / wall_sum * (1 - 1e-9));
  // 2 runs x 3 robots x 20 simulated seconds.
  EXPECT_NEAR(after.at("endoswarm_simulated_robot_seconds_total"), 120, 1e-6);
  // Stored: the experiment, then per run a claim, its trace and its result.
  EXPECT_GE(after.at("endoswarm_sqlite_write_duration_seconds_count"), 7);
  EXPECT_GT(after.at("endoswarm_sqlite_database_bytes"), 4096);
  EXPECT_EQ(after.at("endoswarm_sqlite_up"), 1);
}

TEST(ServeMetrics, RequestsAreCountedByRouteTemplateExactlyAsMade) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1"}, dir.file("log"));
  const auto created = server.post("/api/experiments", {{"scenario", "world1"},
                                                        {"robot_counts", {1}},
                                                        {"runs_per_count", 1},
                                                        {"duration_s", 5},
                                                        {"checkpoints_s", {5}}});
  ASSERT_EQ(created.status, 201) << created.body;
  const auto id = std::to_string(created.json()["id"].get<std::int64_t>());
  const std::string route = "/api/experiments/{id}";
  const json ok = {{"method", "GET"}, {"route", route}, {"status", "200"}};
  const json missing = {{"method", "GET"}, {"route", route}, {"status", "404"}};
  const json scrapes = {{"method", "GET"}, {"route", "/metrics"}, {"status", "200"}};
  const json latency = {{"method", "GET"}, {"route", route}};

  const auto before = scrape(server);
  for (int i = 0; i < 7; ++i) ASSERT_EQ(server.get("/api/experiments/" + id).status, 200);
  for (const auto* unknown : {"999999", "888888", "777777"})
    ASSERT_EQ(server.get(std::string("/api/experiments/") + unknown).status, 404);
  const auto after = scrape(server);

  EXPECT_EQ(after.at("endoswarm_http_requests_total", ok) -
                before.value("endoswarm_http_requests_total", ok).value_or(0),
            7);
  EXPECT_EQ(after.at("endoswarm_http_requests_total", missing) -
                before.value("endoswarm_http_requests_total", missing).value_or(0),
            3);
  // The first scrape is counted once it has been answered.
  EXPECT_EQ(after.at("endoswarm_http_requests_total", scrapes) -
                before.value("endoswarm_http_requests_total", scrapes).value_or(0),
            1);
  EXPECT_EQ(after.at("endoswarm_http_request_duration_seconds_count", latency) -
                before.value("endoswarm_http_request_duration_seconds_count", latency).value_or(0),
            10);
  EXPECT_EQ(after.at("endoswarm_http_request_duration_seconds_bucket",
                     {{"method", "GET"}, {"route", route}, {"le", "+Inf"}}),
            after.at("endoswarm_http_request_duration_seconds_count", latency));

  // Labels are route templates, never raw paths: each is a path of the OpenAPI
  // document, or static / unmatched.
  std::set<std::string> templates = {"static", "unmatched"};
  const auto document = server.get("/api/openapi.json").json();
  for (const auto& [path, item] : document["paths"].items()) templates.insert(path);
  ASSERT_GE(templates.size(), 18u);
  for (const auto* name :
       {"endoswarm_http_requests_total", "endoswarm_http_request_duration_seconds_count"})
    for (const auto& label : after.label_values(name, "route"))
      EXPECT_TRUE(templates.count(label)) << name << " route=" << label;
}

TEST(ServeMetrics, ProcessCpuMemoryAndFilesUseTheStandardNames) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1"}, dir.file("log"));
  const auto metrics = scrape(server);
  EXPECT_GT(metrics.at("process_resident_memory_bytes"), 1e6);
  EXPECT_GE(metrics.at("process_virtual_memory_bytes"),
            metrics.at("process_resident_memory_bytes"));
  // CPU time counts in clock ticks (10 ms): a server just started on a quiet
  // machine may not have used one yet. It must advance as the server works
  // (a bounded loop of requests).
  const double cpu_at_start = metrics.at("process_cpu_seconds_total");
  EXPECT_GE(cpu_at_start, 0);
  EXPECT_EQ(metrics.type("process_cpu_seconds"), "counter");
  double cpu = cpu_at_start;
  for (int i = 0; i < 200 && cpu <= cpu_at_start; ++i) {
    for (int k = 0; k < 50; ++k) server.get("/api/openapi.json");
    cpu = scrape(server).at("process_cpu_seconds_total");
  }
  EXPECT_GT(cpu, cpu_at_start);
  const double started = metrics.at("process_start_time_seconds");
  EXPECT_LT(std::abs(started - double(std::time(nullptr))), 600) << started;
  EXPECT_GE(metrics.at("process_open_fds"), 3);
  EXPECT_EQ(metrics.at("endoswarm_ws_viewers"), 0);
}

TEST(ServeMetrics, MetricsAuthNeedsTheBearerToken) {
  TempDir dir;
  { std::ofstream(dir.file("token")) << "metrics-scrape-token\n"; }
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1", "--token-file",
                        dir.file("token"), "--metrics-auth"},
                       dir.file("log"));
  const auto without = server.get("/metrics");
  EXPECT_EQ(without.status, 401);
  EXPECT_EQ(without.content_type, "application/problem+json");
  EXPECT_EQ(http_request(server.port(), "GET", "/metrics", "", "", "Bearer nope").status, 403);
  const auto metrics = scrape(server, "Bearer metrics-scrape-token");
  EXPECT_EQ(metrics.at("endoswarm_runs", {{"status", "queued"}}), 0);
  EXPECT_EQ(server.get("/api/health").status, 200) << "other reads stay open";
}

}  // namespace
}  // namespace endoswarm::test
