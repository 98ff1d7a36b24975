// Traces stored by schema version 3 (a row per robot and sample) and migrated
// to the packed samples of version 4 answer GET /api/runs/{id}/trace exactly as
// traces written now do and as the rows themselves say, in JSON and CSV, with
// every filter.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api_test_support.hpp"
#include "service/csv.hpp"
#include "store/migrator.hpp"
#include "store/v3_traces.hpp"

namespace endoswarm::service::testing {
namespace {

using nlohmann::json;

const std::vector<std::string> glands = {"energy", "hunger"};
constexpr const char* gland_names_json = R"(["energy","hunger"])";

// A store with one succeeded 3-robot run (id 1) and the API over it.
struct TracedService {
  explicit TracedService(const std::string& path)
      : store(path), workers(store, 1, fake_run), api(store, workers, {}) {}
  Response get(const std::string& target) {
    return api.handle(Request(http::verb::get, target, 11));
  }
  store::Store store;
  WorkerPool workers;
  Api api;
};

TEST(TraceStorage, AMigratedVersion3DatabaseAnswersTheSameJsonAndCsv) {
  spdlog::set_level(spdlog::level::warn);
  const auto rows = endoswarm::test::varied_trace_rows(3, 30);
  endoswarm::test::TempDir dir;

  // Version 3, as the previous endoswarm left it.
  const auto old_path = dir.file("v3.sqlite");
  store::migrate(old_path, store::builtin_migrations().first(3));
  {
    store::Connection connection(old_path, store::OpenMode::read_write);
    connection.exec(
        "INSERT INTO experiments (id, name, config_json, runs_total, created_at, status) "
        "VALUES (1, 'old', '{}', 1, 1.0, 'succeeded')");
    connection.exec(
        std::string("INSERT INTO runs (id, experiment_id, robots, repetition, seed, queued_at, "
                    "status, progress, gland_names_json) VALUES (1, 1, 3, 0, 7, 1.0, "
                    "'succeeded', 1, '") +
        gland_names_json + "')");
    endoswarm::test::insert_v3_trace_rows(connection, 1, rows);
  }
  TracedService migrated(old_path);

  // The same rows written by this endoswarm.
  TracedService fresh(dir.file("v4.sqlite"));
  store_succeeded_traced_run(fresh.store, rows, gland_names_json);

  const auto csv = migrated.get("/api/runs/1/trace?format=csv");
  ASSERT_EQ(csv.result_int(), 200) << csv.body();
  EXPECT_EQ(csv.body(), expected_trace_csv(rows, glands));
  EXPECT_EQ(csv[http::field::content_type], "text/csv; charset=utf-8");

  const auto whole = json::parse(migrated.get("/api/runs/1/trace").body());
  EXPECT_EQ(whole["gland_names"], json(glands));
  ASSERT_EQ(whole["rows"].size(), rows.size());
  const auto& row = rows[7];  // t = 1 s, robot 1
  EXPECT_EQ(whole["rows"][7],
            json({row.t_s, row.robot, row.x_m, row.y_m, row.theta_rad, row.speed_mps, row.battery,
                  row.carrying, row.beacon, row.crashed, row.behaviour, row.activation[0],
                  row.concentration[0], row.activation[1], row.concentration[1]}));

  for (const std::string query :
       {"", "?format=csv", "?robot=1", "?robot=2&format=csv", "?from_s=2&to_s=5.5",
        "?to_s=0.5&format=csv", "?fields=x_m,battery,c_hunger,behaviour,crashed",
        "?robot=0&from_s=3&to_s=4&fields=beacon,a_energy&format=csv", "?from_s=100"}) {
    SCOPED_TRACE(query);
    const auto old_answer = migrated.get("/api/runs/1/trace" + query);
    const auto new_answer = fresh.get("/api/runs/1/trace" + query);
    EXPECT_EQ(old_answer.result_int(), 200);
    EXPECT_EQ(old_answer.result_int(), new_answer.result_int());
    EXPECT_EQ(old_answer.body(), new_answer.body());
    EXPECT_EQ(old_answer[http::field::content_type], new_answer[http::field::content_type]);
  }
  const auto filtered =
      json::parse(migrated.get("/api/runs/1/trace?robot=2&from_s=2&to_s=5.5").body());
  EXPECT_EQ(filtered["rows"].size(), 8u);  // t = 2.0, 2.5, ..., 5.5
}

}  // namespace
}  // namespace endoswarm::service::testing
