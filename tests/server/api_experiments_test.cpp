// POST/GET/cancel/delete of experiments through Api::handle, every error case
// with its status code and problem+json fields.
#include <gmock/gmock.h>

#include <sqlite3.h>

#include <algorithm>
#include <filesystem>

#include "api_test_support.hpp"
#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::service::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

/// Renames an experiment through a connection of its own, as another process would.
void rename_behind_the_service(const std::filesystem::path& database, std::int64_t id,
                        const std::string& name) {
  sqlite3* connection = nullptr;
  ASSERT_EQ(sqlite3_open(database.c_str(), &connection), SQLITE_OK);
  sqlite3_stmt* update = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(connection, "UPDATE experiments SET name = ?1 WHERE id = ?2", -1,
                               &update, nullptr),
            SQLITE_OK);
  sqlite3_bind_text(update, 1, name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(update, 2, id);
  EXPECT_EQ(sqlite3_step(update), SQLITE_DONE);
  sqlite3_finalize(update);
  sqlite3_close(connection);
}

class Experiments : public ApiFixture {
 protected:
  void rename_in_database(std::int64_t id, const std::string& name) {
    rename_behind_the_service(dir_.file("endoswarm.sqlite"), id, name);
  }
};

TEST_F(Experiments, CreatesAnExperimentWithItsRunsAndSeeds) {
  const auto response = post("/api/experiments", valid_request());
  ASSERT_EQ(response.result_int(), 201) << response.body();
  const auto body = json_of(response);
  const auto id = body["id"].get<std::int64_t>();
  EXPECT_EQ(response[http::field::location], "/api/experiments/" + std::to_string(id));
  EXPECT_EQ(response[http::field::content_type], "application/json");
  EXPECT_EQ(body["status"], "queued");
  EXPECT_EQ(body["progress"]["runs_total"], 4);
  EXPECT_EQ(body["config"]["robot_counts"], json({1, 2}));
  const auto runs = json_of(get("/api/experiments/" + std::to_string(id) + "/runs"))["runs"];
  ASSERT_EQ(runs.size(), 4u);
  for (const auto& run : runs)
    EXPECT_EQ(run["seed"].get<std::uint64_t>(),
              sim::run_seed(7, run["robots"].get<std::uint32_t>(),
                            run["repetition"].get<std::uint32_t>()));
}

TEST_F(Experiments, RejectsABodyOverOneMebibyteWith413) {
  json body = valid_request();
  body["name"] = std::string(1024 * 1024 + 10, 'x');
  const auto response = call(http::verb::post, "/api/experiments", body.dump());
  EXPECT_EQ(response.result_int(), 413);
  EXPECT_EQ(response[http::field::content_type], "application/problem+json");
  EXPECT_EQ(json_of(response)["status"], 413);
  EXPECT_EQ(experiments_stored(), 0);
}

TEST_F(Experiments, RejectsAWrongContentTypeWith415) {
  const auto response =
      call(http::verb::post, "/api/experiments", valid_request().dump(), "text/plain");
  EXPECT_EQ(response.result_int(), 415);
  EXPECT_EQ(json_of(response)["title"], "Unsupported Media Type");
  EXPECT_EQ(call(http::verb::post, "/api/experiments", valid_request().dump(),
                 "application/json; charset=utf-8")
                .result_int(),
            201);
}

TEST_F(Experiments, RejectsMalformedJsonWith400AndThePosition) {
  const auto response = call(http::verb::post, "/api/experiments", R"({"scenario": "world1",})");
  EXPECT_EQ(response.result_int(), 400);
  const auto problem = json_of(response);
  EXPECT_EQ(problem["status"], 400);
  EXPECT_EQ(problem["position"], 23);  // the 23rd byte, "}"
  EXPECT_THAT(problem["detail"].get<std::string>(), HasSubstr("byte 23"));
  EXPECT_EQ(problem["instance"], "/api/experiments");
  EXPECT_EQ(experiments_stored(), 0);
}

TEST_F(Experiments, RejectsABodyThatGoesOnAfterANulByte) {
  const std::string body = valid_request().dump() + std::string("\0xyz", 4);
  const auto response = call(http::verb::post, "/api/experiments", body);
  EXPECT_EQ(response.result_int(), 400);
  EXPECT_EQ(json_of(response)["position"], body.size() - 3);
  EXPECT_EQ(experiments_stored(), 0);
}

TEST_F(Experiments, ANumberBeyondADoubleIsA422NamingItsField) {
  for (const char* target : {"/api/experiments", "/api/experiments/import"}) {
    auto body = valid_request().dump();
    body.replace(body.find("\"duration_s\":60"), 16, "\"duration_s\":1e309");
    const auto response = call(http::verb::post, target, body);
    EXPECT_EQ(response.result_int(), 422) << target << ": " << response.body();
    EXPECT_EQ(error_paths(json_of(response)), std::vector<std::string>{"/duration_s"}) << target;
  }
  EXPECT_EQ(experiments_stored(), 0);
}

TEST_F(Experiments, ListsEveryInvalidFieldAtOnceWith422) {
  const json body = {{"scenario", "world9"},      {"robot_counts", {0, 3, 1001}},
                     {"runs_per_count", 0},       {"duration_s", 0.5},
                     {"checkpoints_s", {10, -1}}, {"seed", -3},
                     {"trace_interval_s", 0.01},  {"speed", -1},
                     {"colour", "blue"}};
  const auto response = post("/api/experiments", body);
  ASSERT_EQ(response.result_int(), 422) << response.body();
  const auto problem = json_of(response);
  EXPECT_EQ(response[http::field::content_type], "application/problem+json");
  EXPECT_EQ(problem["title"], "Unprocessable Entity");
  EXPECT_EQ(problem["detail"], "the experiment has 10 invalid fields");
  EXPECT_THAT(error_paths(problem),
              ::testing::UnorderedElementsAre("/scenario", "/robot_counts/0", "/robot_counts/2",
                                              "/runs_per_count", "/duration_s", "/checkpoints_s/1",
                                              "/seed", "/trace_interval_s", "/speed", "/colour"));
  for (const auto& e : problem["errors"]) {
    if (e["path"] == "/scenario") {
      EXPECT_THAT(e["message"].get<std::string>(), HasSubstr("unknown scenario 'world9'"));
    }
  }
  EXPECT_EQ(experiments_stored(), 0);
}

TEST_F(Experiments, RequiresTheMandatoryFields) {
  const auto response = post("/api/experiments", json::object());
  ASSERT_EQ(response.result_int(), 422);
  EXPECT_THAT(error_paths(json_of(response)),
              ::testing::UnorderedElementsAre("/scenario", "/robot_counts", "/runs_per_count",
                                              "/duration_s", "/checkpoints_s"));
  EXPECT_EQ(post("/api/experiments", json::array()).result_int(), 422);
}

TEST_F(Experiments, CheckpointsMustLieWithinTheDuration) {
  auto body = valid_request();
  body["checkpoints_s"] = {30, 61};
  const auto problem = json_of(post("/api/experiments", body));
  EXPECT_EQ(problem["status"], 422);
  EXPECT_THAT(error_paths(problem), ::testing::ElementsAre("/checkpoints_s/1"));
}

TEST_F(Experiments, RefusesMoreThanTenThousandRuns) {
  auto body = valid_request();
  body["robot_counts"] = json::array();
  for (int n = 1; n <= 11; ++n) body["robot_counts"].push_back(n);
  body["runs_per_count"] = 1000;
  body["duration_s"] = 1;
  body["checkpoints_s"] = {1};
  body.erase("trace_interval_s");
  const auto problem = json_of(post("/api/experiments", body));
  EXPECT_EQ(problem["status"], 422);
  EXPECT_THAT(error_paths(problem), ::testing::ElementsAre("/runs_per_count"));
  EXPECT_THAT(problem["errors"][0]["message"].get<std::string>(), HasSubstr("11000 runs"));
  EXPECT_EQ(experiments_stored(), 0);
}

TEST_F(Experiments, RefusesMoreThanABillionRobotSeconds) {
  auto body = valid_request();
  body["robot_counts"] = {1000};
  body["runs_per_count"] = 20;
  body["duration_s"] = 86400;
  body["checkpoints_s"] = {86400};
  body.erase("trace_interval_s");
  const auto problem = json_of(post("/api/experiments", body));
  EXPECT_EQ(problem["status"], 422);
  EXPECT_THAT(error_paths(problem), ::testing::ElementsAre("/duration_s"));
}

TEST_F(Experiments, MapsControllerParameterProblemsUnderParams) {
  auto body = valid_request();
  body["params"] = {{"glands", "not a list"}};
  const auto response = post("/api/experiments", body);
  ASSERT_EQ(response.result_int(), 422) << response.body();
  for (const auto& path : error_paths(json_of(response))) EXPECT_EQ(path.rfind("/params", 0), 0u);
  body["params"] = 3;
  EXPECT_THAT(error_paths(json_of(post("/api/experiments", body))),
              ::testing::ElementsAre("/params"));
}

TEST_F(Experiments, UnknownIdsAnswer404) {
  for (const char* target :
       {"/api/experiments/99", "/api/experiments/abc", "/api/experiments/99/runs",
        "/api/experiments/99/results.csv", "/api/runs/5", "/api/runs/5/events", "/api/runs/5/trace",
        "/api/scenarios/nowhere", "/api/nothing-here"}) {
    const auto response = get(target);
    EXPECT_EQ(response.result_int(), 404) << target;
    EXPECT_EQ(json_of(response)["status"], 404) << target;
  }
  EXPECT_EQ(call(http::verb::post, "/api/experiments/99/cancel").result_int(), 404);
  EXPECT_EQ(call(http::verb::delete_, "/api/experiments/99").result_int(), 404);
}

TEST_F(Experiments, WrongMethodsAnswer405WithAllow) {
  const auto put = call(http::verb::put, "/api/experiments", "{}");
  EXPECT_EQ(put.result_int(), 405);
  EXPECT_EQ(put[http::field::allow], "GET, HEAD, POST");
  const auto cancel = get("/api/experiments/1/cancel");
  EXPECT_EQ(cancel.result_int(), 405);
  EXPECT_EQ(cancel[http::field::allow], "POST");
  EXPECT_EQ(call(http::verb::delete_, "/api/health").result_int(), 405);
  EXPECT_EQ(call(http::verb::post, "/index.html").result_int(), 405);
}

TEST_F(Experiments, FinishedExperimentsShowBoxplotStatistics) {
  auto request = valid_request();
  request["runs_per_count"] = 5;
  const auto id = submit_and_finish(request);
  const auto body = json_of(get("/api/experiments/" + std::to_string(id)));
  EXPECT_EQ(body["status"], "succeeded");
  EXPECT_EQ(body["progress"]["runs_done"], 10);
  EXPECT_EQ(body["progress"]["fraction"], 1.0);
  EXPECT_EQ(body["progress"]["eta_s"], 0.0);
  ASSERT_EQ(body["statistics"].size(), 4u);  // 2 robot counts x 2 checkpoints
  // fake_run collects robots * 2 + seed % 97 by the last checkpoint and half of
  // that (rounded down) by the first, so every statistic is known exactly.
  // With five runs, type-7 quartiles are the 2nd, 3rd and 4th sorted values;
  // outliers lie beyond 1.5 IQR of them.
  const auto expect_box = [&](const json& box, std::vector<double> values, double scale) {
    std::sort(values.begin(), values.end());
    ASSERT_EQ(values.size(), 5u);
    EXPECT_EQ(box["n"], 5);
    EXPECT_DOUBLE_EQ(box["min"].get<double>(), values[0] / scale);
    EXPECT_DOUBLE_EQ(box["q1"].get<double>(), values[1] / scale);
    EXPECT_DOUBLE_EQ(box["median"].get<double>(), values[2] / scale);
    EXPECT_DOUBLE_EQ(box["q3"].get<double>(), values[3] / scale);
    EXPECT_DOUBLE_EQ(box["max"].get<double>(), values[4] / scale);
    const double fence = 1.5 * (values[3] - values[1]);
    json outliers = json::array();
    for (const double v : values)
      if (v < values[1] - fence || v > values[3] + fence) outliers.push_back(v / scale);
    EXPECT_EQ(box["outliers"], outliers) << box.dump();
  };
  const auto collected = [&](int robots, bool last) {
    std::vector<double> values;
    for (const auto& run : store_.runs_of(id)) {
      if (run.robots != robots) continue;
      const int total = robots * 2 + int(run.seed % 97);
      values.push_back(last ? total : total / 2);
    }
    return values;
  };
  for (const int robots : {1, 2}) {
    auto values = collected(robots, false);
    std::sort(values.begin(), values.end());
    ASSERT_EQ(std::adjacent_find(values.begin(), values.end()), values.end())
        << "the seeds must give runs that differ, or the quartiles prove nothing";
  }
  const std::vector<std::pair<int, double>> groups = {{1, 30.0}, {1, 60.0}, {2, 30.0}, {2, 60.0}};
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& [robots, t_s] = groups[g];
    const auto& statistic = body["statistics"][g];
    SCOPED_TRACE(statistic.dump());
    EXPECT_EQ(statistic["robots"], robots);
    EXPECT_EQ(statistic["t_s"], t_s);
    expect_box(statistic["collected"], collected(robots, t_s == 60.0), 1.0);
    expect_box(statistic["collected_per_robot"], collected(robots, t_s == 60.0), robots);
  }
}

TEST_F(Experiments, AFinishedExperimentIsReadFromTheCacheUntilDeleted) {
  const auto id = submit_and_finish();
  const auto target = "/api/experiments/" + std::to_string(id);
  const auto first_read = get(target).body();
  // Renamed behind the service's back: only a cached body still shows the old name.
  rename_in_database(id, "renamed behind the cache");
  EXPECT_EQ(get(target).body(), first_read);
  EXPECT_EQ(call(http::verb::delete_, target).result_int(), 204);
  EXPECT_EQ(get(target).result_int(), 404);
}

TEST_F(Experiments, AnUnfinishedExperimentIsNeverCached) {
  const auto id = json_of(post("/api/experiments", valid_request()))["id"].get<std::int64_t>();
  const auto target = "/api/experiments/" + std::to_string(id);
  EXPECT_EQ(json_of(get(target))["status"], "queued");
  rename_in_database(id, "renamed while queued");
  EXPECT_EQ(json_of(get(target))["name"], "renamed while queued");
}

TEST_F(Experiments, CancellingAFinishedExperimentAnswers409) {
  const auto id = submit_and_finish();
  const auto response =
      call(http::verb::post, "/api/experiments/" + std::to_string(id) + "/cancel");
  EXPECT_EQ(response.result_int(), 409);
  EXPECT_EQ(json_of(response)["experiment_status"], "succeeded");
}

TEST_F(Experiments, CancelMarksQueuedRunsCancelled) {
  const auto id = json_of(post("/api/experiments", valid_request()))["id"].get<std::int64_t>();
  const auto response =
      call(http::verb::post, "/api/experiments/" + std::to_string(id) + "/cancel");
  EXPECT_EQ(response.result_int(), 202);
  EXPECT_EQ(json_of(response)["status"], "cancelled");
  EXPECT_EQ(json_of(response)["progress"]["runs_cancelled"], 4);
}

TEST_F(Experiments, DeleteRemovesTheExperimentAndItsRuns) {
  const auto id = submit_and_finish();
  const auto target = "/api/experiments/" + std::to_string(id);
  const auto run_id = store_.runs_of(id).front().id;
  EXPECT_EQ(get(target).result_int(), 200);
  EXPECT_EQ(call(http::verb::delete_, target).result_int(), 204);
  EXPECT_EQ(get(target).result_int(), 404);
  EXPECT_EQ(get("/api/runs/" + std::to_string(run_id)).result_int(), 404);
}

TEST_F(Experiments, ListsNewestFirstWithCursorAndStatus) {
  for (int i = 0; i < 3; ++i) post("/api/experiments", valid_request());
  const auto page = json_of(get("/api/experiments?limit=2"));
  ASSERT_EQ(page["experiments"].size(), 2u);
  EXPECT_EQ(page["experiments"][0]["id"], 3);
  EXPECT_EQ(page["next_cursor"], "2");
  const auto rest = json_of(get("/api/experiments?limit=2&cursor=2"));
  ASSERT_EQ(rest["experiments"].size(), 1u);
  EXPECT_EQ(rest["experiments"][0]["id"], 1);
  EXPECT_TRUE(rest["next_cursor"].is_null());
  EXPECT_EQ(json_of(get("/api/experiments?status=succeeded"))["experiments"].size(), 0u);
  const auto bad = get("/api/experiments?limit=0&status=done");
  EXPECT_EQ(bad.result_int(), 400);
  EXPECT_EQ(json_of(bad)["errors"].size(), 2u);
}

class Authenticated : public ApiFixture {
 protected:
  Authenticated() : ApiFixture(ApiOptions{"s3cret-token", "", {}}) {}
};

TEST_F(Authenticated, MutatingRequestsNeedTheBearerToken) {
  const auto missing = post("/api/experiments", valid_request());
  EXPECT_EQ(missing.result_int(), 401);
  EXPECT_THAT(std::string(missing[http::field::www_authenticate]), HasSubstr("Bearer"));
  EXPECT_EQ(post("/api/experiments", valid_request(), "Basic abc").result_int(), 401);
  EXPECT_EQ(post("/api/experiments", valid_request(), "Bearer s3cret-tokeN").result_int(), 403);
  EXPECT_EQ(post("/api/experiments", valid_request(), "Bearer s3cret").result_int(), 403);
  EXPECT_EQ(experiments_stored(), 0);
  EXPECT_EQ(post("/api/experiments", valid_request(), "Bearer s3cret-token").result_int(), 201);
  EXPECT_EQ(call(http::verb::delete_, "/api/experiments/1").result_int(), 401);
  // Reads stay open.
  EXPECT_EQ(get("/api/experiments/1").result_int(), 200);
  EXPECT_EQ(get("/api/health").result_int(), 200);
}

TEST_F(Experiments, NoCorsHeadersUnlessAsked) {
  EXPECT_EQ(get("/api/health").count(http::field::access_control_allow_origin), 0u);
  EXPECT_EQ(call(http::verb::options, "/api/experiments").result_int(), 405);
}

class Cors : public ApiFixture {
 protected:
  Cors() : ApiFixture(ApiOptions{"", "http://lab.example", {}}) {}
};

TEST_F(Cors, AddsTheConfiguredOrigin) {
  EXPECT_EQ(get("/api/health")[http::field::access_control_allow_origin], "http://lab.example");
  EXPECT_EQ(call(http::verb::options, "/api/experiments").result_int(), 204);
}

}  // namespace
}  // namespace endoswarm::service::testing
