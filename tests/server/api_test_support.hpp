// A store, a worker pool with a fake executor and the Api, in a temp dir: the
// handler tests call Api::handle directly, without sockets.
#pragma once

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "service/api.hpp"
#include "service/csv.hpp"
#include "service/worker_pool.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::service::testing {

/// A connection of its own to a store's file, as another process would open
/// it. It waits up to 10 s for a lock the service holds (a worker's last write
/// can still be committing when a test sees its run finished) instead of
/// answering SQLITE_BUSY at once.
class AnotherConnection {
 public:
  explicit AnotherConnection(const std::filesystem::path& file) {
    if (sqlite3_open(file.c_str(), &db_) == SQLITE_OK) sqlite3_busy_timeout(db_, 10000);
  }
  ~AnotherConnection() { sqlite3_close(db_); }
  AnotherConnection(const AnotherConnection&) = delete;
  AnotherConnection& operator=(const AnotherConnection&) = delete;
  sqlite3* get() const { return db_; }
  int exec(const std::string& sql) {
    return sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  }

 private:
  sqlite3* db_ = nullptr;
};

/// The value of the sample written exactly as `series` (name{labels}) in a
/// Prometheus text exposition, or nullopt.
inline std::optional<double> sample(const std::string& text, const std::string& series) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (line.size() > series.size() && line.compare(0, series.size(), series) == 0 &&
        line[series.size()] == ' ')
      return std::strtod(line.c_str() + series.size() + 1, nullptr);
  return std::nullopt;
}

/// The JSON pointers a problem+json body's `errors` list names, in order.
inline std::vector<std::string> error_paths(const nlohmann::json& problem) {
  std::vector<std::string> paths;
  for (const auto& e : problem["errors"]) paths.push_back(e["path"].get<std::string>());
  return paths;
}

/// The CSV of GET /api/runs/{id}/trace?format=csv for `rows` of a run with
/// `glands`, written without any store (every column).
inline std::string expected_trace_csv(const std::vector<store::TraceRowData>& rows,
                                      const std::vector<std::string>& glands) {
  const auto columns = trace_columns(glands);
  std::vector<std::size_t> all(columns.size());
  std::string csv;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    all[i] = i;
    csv += (i ? "," : "") + columns[i];
  }
  csv.push_back('\n');
  for (const auto& row : rows) append_trace_csv_row(csv, row, all, glands.size());
  return csv;
}

/// Stores a succeeded run of 3 robots (seed 7) with trace `rows` as run 1 of a
/// new experiment, as a worker would have written it.
inline void store_succeeded_traced_run(store::Store& store,
                                       const std::vector<store::TraceRowData>& rows,
                                       const std::string& gland_names_json) {
  store.create_experiment("traced", "{}", std::vector<store::NewRun>{{3, 0, 7}}, 1.0);
  const auto claimed = store.claim_next_run(1.0);
  ASSERT_TRUE(claimed);
  ASSERT_EQ(claimed->run.id, 1);
  store.write_traces(1, rows);
  store::RunOutput output;
  output.gland_names_json = gland_names_json;
  store.finish_run_succeeded(1, output, 2.0);
}

/// A quick, deterministic stand-in for the simulation: two checkpoints whose
/// counts depend on the robots and the seed, and one trace row per robot.
inline ExecutedRun fake_run(const store::ClaimedRun& claimed, RunControl& control) {
  ExecutedRun executed;
  const int collected = claimed.run.robots * 2 + int(claimed.run.seed % 97);
  executed.output.checkpoints = {{30.0, collected / 2, "[1]"}, {60.0, collected, "[2]"}};
  executed.output.events = {{1.0, 0, "pickup", true}};
  executed.output.metrics_json = R"({"collected":)" + std::to_string(collected) + "}";
  executed.output.gland_names_json = R"(["energy"])";
  executed.output.wall_s = 0.01;
  executed.output.simulated_s = 60;
  for (int robot = 0; robot < claimed.run.robots; ++robot) {
    store::TraceRowData row;
    row.t_s = 1.0;
    row.robot = robot;
    row.x_m = 0.5 + robot;
    row.y_m = -1.25;
    row.theta_rad = 0.1;
    row.speed_mps = 0.3;
    row.battery = 0.9;
    row.carrying = robot % 2 == 1;
    row.beacon = robot == 0;
    row.crashed = robot == 1;
    row.behaviour = "networks";
    row.activation = {0.25};
    row.concentration = {1.0 / 3.0};
    executed.traces.push_back(row);
  }
  control.progress = 1.0;
  return executed;
}

/// Waits (polling with short waits) until `done` or the deadline; true when done.
template <class Predicate>
bool wait_until(Predicate done, std::chrono::milliseconds deadline = std::chrono::seconds(20)) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

class ApiFixture : public ::testing::Test {
 protected:
  explicit ApiFixture(ApiOptions options = {}, RunExecutor executor = fake_run, int workers = 1)
      : store_(dir_.file("endoswarm.sqlite")),
        workers_(store_, workers, std::move(executor)),
        api_(store_, workers_, std::move(options)) {
    spdlog::set_level(spdlog::level::warn);
  }
  ~ApiFixture() override { workers_.stop(std::chrono::milliseconds(0)); }

  Response call(http::verb method, const std::string& target, const std::string& body = "",
                const std::string& content_type = "application/json",
                const std::string& authorization = "") {
    Request request(method, target, 11);
    if (!body.empty() || method == http::verb::post) {
      request.body() = body;
      if (!content_type.empty()) request.set(http::field::content_type, content_type);
      request.prepare_payload();
    }
    if (!authorization.empty()) request.set(http::field::authorization, authorization);
    return api_.handle(request);
  }
  Response get(const std::string& target) { return call(http::verb::get, target); }
  Response post(const std::string& target, const nlohmann::json& body,
                const std::string& authorization = "") {
    return call(http::verb::post, target, body.dump(), "application/json", authorization);
  }
  static nlohmann::json json_of(const Response& response) {
    return nlohmann::json::parse(response.body());
  }
  static nlohmann::json valid_request() {
    return {{"scenario", "world1"}, {"robot_counts", {1, 2}},    {"runs_per_count", 2},
            {"duration_s", 60},     {"checkpoints_s", {30, 60}}, {"seed", 7},
            {"trace_interval_s", 1}};
  }
  /// Submits valid_request() and waits until every run finished.
  std::int64_t submit_and_finish(nlohmann::json body = valid_request()) {
    const auto response = post("/api/experiments", body);
    EXPECT_EQ(response.result_int(), 201) << response.body();
    const auto id = json_of(response)["id"].get<std::int64_t>();
    workers_.start();
    EXPECT_TRUE(wait_until([&] {
      const auto row = store_.experiment(id);
      return row && row->status != store::RunStatus::queued &&
             row->status != store::RunStatus::running;
    }));
    return id;
  }
  int experiments_stored() { return int(store_.list_experiments(500, {}, {}).size()); }

  endoswarm::test::TempDir dir_;
  store::Store store_;
  WorkerPool workers_;
  Api api_;
};

}  // namespace endoswarm::service::testing
