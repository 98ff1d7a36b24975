// POST/GET/cancel/delete of experiments through Api::handle, every error case
// with its status code and problem+json fields.
#include <gmock/gmock.h>
#include <sqlite3.h>

#include <algorithm>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>

#include "api_test_support.hpp"
#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::service::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

/// Renames an experiment through a connection of its own, as another process would.
void rename_behind_the_service(const std::filesystem::path& database, std::int64_t id,
                        const std::string& name) {
  AnotherConnection connection(database);
  sqlite3_stmt* update = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(connection.get(), "UPDATE experiments SET name = ?1 WHERE id = ?2",
                               -1, &update, nullptr),
            SQLITE_OK);
  sqlite3_bind_text(update, 1, name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(update, 2, id);
  EXPECT_EQ(sqlite3_step(update), SQLITE_DONE);
  sqlite3_finalize(update);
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
  for (const char* target : {"/api/experiments", "/api/imports"}) {
    auto body = valid_request().dump();
    body.replace(body.find("\"duration_s\":60"), 16, "\"duration_s\":1e309");
    const auto response = call(http::verb::post, target, body);
    EXPECT_EQ(response.result_int(), 422) << target << ": " << response.body();
    EXPECT_EQ(error_paths(json_of(response)), std::vector<std::string>{"/duration_s"}) << target;
  }
  EXPECT_EQ(experiments_stored(), 0);
}

TEST_F(Experiments, ASeedBeyond2To53IsRefusedNotRounded) {
  // 2^53 + 1 has no double; read as one it would be stored as 2^53.
  auto body = valid_request().dump();
  body.replace(body.find("\"seed\":7"), 8, "\"seed\":9007199254740993");
  const auto refused = call(http::verb::post, "/api/experiments", body);
  EXPECT_EQ(refused.result_int(), 422) << refused.body();
  EXPECT_EQ(error_paths(json_of(refused)), std::vector<std::string>{"/seed"});
  for (const char* beyond : {"18446744073709551615", "9007199254740993.0", "1e16"}) {
    auto other = valid_request().dump();
    other.replace(other.find("\"seed\":7"), 8, std::string("\"seed\":") + beyond);
    EXPECT_EQ(call(http::verb::post, "/api/experiments", other).result_int(), 422) << beyond;
  }
  EXPECT_EQ(experiments_stored(), 0);
  body.replace(body.find("9007199254740993"), 16, "9007199254740992");
  const auto created = call(http::verb::post, "/api/experiments", body);
  ASSERT_EQ(created.result_int(), 201) << created.body();
  EXPECT_EQ(json_of(created)["config"]["seed"].get<std::uint64_t>(), 9007199254740992ULL);
}

TEST_F(Experiments, ParamsAppearOnlyAsAnObject) {
  // Without overrides there is no "params" (never null) in any rendering.
  const auto created = post("/api/experiments", valid_request());
  ASSERT_EQ(created.result_int(), 201);
  auto with_params = valid_request();
  with_params["params"] = {{"wander", {{"forward_fraction", 0.6}}}};
  const auto overridden = post("/api/experiments", with_params);
  ASSERT_EQ(overridden.result_int(), 201) << overridden.body();
  EXPECT_EQ(json_of(overridden)["config"]["params"], with_params["params"]);
  const auto cancelled = call(http::verb::post, "/api/experiments/1/cancel");
  ASSERT_EQ(cancelled.result_int(), 202);
  const auto list = json_of(get("/api/experiments"));
  ASSERT_EQ(list["experiments"].size(), 2u);
  for (const auto& config :
       {json_of(created)["config"], json_of(cancelled)["config"],
        json_of(get("/api/experiments/1"))["config"], list["experiments"][1]["config"]}) {
    EXPECT_FALSE(config.contains("params")) << config.dump();
    EXPECT_EQ(config["seed"], 7);
  }
  EXPECT_TRUE(list["experiments"][0]["config"]["params"].is_object());
}

TEST_F(Experiments, AConfigStoredWithNullParamsReadsWithoutThem) {
  // Experiments stored before "params" was left out have "params": null in
  // their stored configuration.
  ASSERT_EQ(post("/api/experiments", valid_request()).result_int(), 201);
  ASSERT_EQ(AnotherConnection(dir_.file("endoswarm.sqlite"))
                .exec("UPDATE experiments SET config_json = json_set(config_json, "
                      "'$.params', json('null'))"),
            SQLITE_OK);
  ASSERT_NE(store_.experiment(1)->config_json.find("\"params\":null"), std::string::npos);
  const auto one = json_of(get("/api/experiments/1"))["config"];
  const auto listed = json_of(get("/api/experiments"))["experiments"][0]["config"];
  for (const auto& config : {one, listed}) {
    EXPECT_FALSE(config.contains("params")) << config.dump();
    EXPECT_EQ(config["robot_counts"], json({1, 2}));
  }
}

// Runs wait while the gate is closed, so that a test can look at an experiment
// that is certainly unfinished.
struct RunGate {
  std::mutex mutex;
  std::condition_variable changed;
  bool open = true;
  void set(bool to) {
    {
      std::lock_guard lock(mutex);
      open = to;
    }
    changed.notify_all();
  }
  void wait() {
    std::unique_lock lock(mutex);
    changed.wait(lock, [&] { return open; });
  }
};

class GatedExperiments : public ApiFixture {
 protected:
  GatedExperiments() : GatedExperiments(std::make_shared<RunGate>()) {}
  ~GatedExperiments() override { gate_->set(true); }  // before the workers stop
  std::shared_ptr<RunGate> gate_;

 private:
  explicit GatedExperiments(std::shared_ptr<RunGate> gate)
      : ApiFixture({},
                   [gate](const store::ClaimedRun& claimed, RunControl& control) {
                     gate->wait();
                     return fake_run(claimed, control);
                   }),
        gate_(std::move(gate)) {}
};

TEST_F(GatedExperiments, ListEntriesFollowRunningExperimentsAndForgetDeletedOnes) {
  const auto id = submit_and_finish();
  const auto finished = json_of(get("/api/experiments"))["experiments"][0];
  EXPECT_EQ(finished["status"], "succeeded");
  EXPECT_EQ(finished["progress"]["runs_done"], 4);
  // Served from memory now, and the same as rendered from the row.
  EXPECT_EQ(json_of(get("/api/experiments"))["experiments"][0], finished);
  ASSERT_EQ(call(http::verb::delete_, "/api/experiments/" + std::to_string(id)).result_int(), 204);
  EXPECT_EQ(json_of(get("/api/experiments"))["experiments"].size(), 0u);
  // An unfinished experiment is rendered from its row each time (a worker may
  // already have claimed its first run, which waits at the gate: queued or running).
  gate_->set(false);
  const auto queued = json_of(post("/api/experiments", valid_request()))["id"];
  const auto first = json_of(get("/api/experiments"))["experiments"][0];
  EXPECT_TRUE(first["status"] == "queued" || first["status"] == "running") << first.dump();
  EXPECT_EQ(first["progress"]["runs_done"], 0) << first.dump();
  // Not kept from when it was unfinished: the entry follows it to the end.
  gate_->set(true);
  json later;
  EXPECT_TRUE(wait_until([&] {
    later = json_of(get("/api/experiments"))["experiments"][0];
    return later["status"] == "succeeded";
  })) << later.dump();
  EXPECT_EQ(later["id"], queued);
  EXPECT_EQ(later["progress"]["runs_done"], 4) << later.dump();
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
  Authenticated() : ApiFixture([] {
    ApiOptions options;
    options.token = "s3cret-token";
    return options;
  }()) {}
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

// Budgets (issue 22 point 5): the two jobs that held a queue for days are
// refused by the default per-experiment budget, each 422 naming it and its value.
TEST_F(Experiments, TheDefaultPerExperimentBudgetRefusesAWeeksQueueInOneRequest) {
  const json world1 = {{"scenario", "world1"},  {"robot_counts", {8}},
                       {"runs_per_count", 1000}, {"duration_s", 86400},
                       {"checkpoints_s", {86400}}};
  const json large1000 = {{"scenario", "large1000"}, {"robot_counts", {1000}},
                          {"runs_per_count", 11},     {"duration_s", 86400},
                          {"checkpoints_s", {86400}}};
  const std::pair<json, std::string> jobs[] = {{world1, "691200000.0"},
                                               {large1000, "950400000.0"}};
  for (const auto& [body, robot_seconds] : jobs) {
    const auto response = post("/api/experiments", body);
    EXPECT_EQ(response.result_int(), 422) << response.body();
    const auto problem = json_of(response);
    EXPECT_THAT(error_paths(problem), ::testing::ElementsAre("/duration_s"));
    EXPECT_EQ(problem["errors"][0]["message"],
              "the experiment would simulate " + robot_seconds +
                  " robot-seconds (robots x runs x duration_s); the per-experiment budget is "
                  "100000000.0");
  }
  EXPECT_EQ(experiments_stored(), 0);
}

class SmallServerBudget : public ApiFixture {
 protected:
  // valid_request() is (1 + 2 robots) x 2 runs x 60 s = 360 robot-seconds.
  SmallServerBudget() : ApiFixture([] {
    ApiOptions options;
    options.max_server_robot_seconds = 500;
    return options;
  }()) {}
};

TEST_F(SmallServerBudget, RefusesAnExperimentThatWouldExceedTheQueuedAndRunningWork) {
  ASSERT_EQ(post("/api/experiments", valid_request()).result_int(), 201);
  const auto refused = post("/api/experiments", valid_request());
  EXPECT_EQ(refused.result_int(), 422) << refused.body();
  EXPECT_EQ(refused[http::field::content_type], "application/problem+json");
  const auto problem = json_of(refused);
  EXPECT_EQ(problem["budget"], "server");
  EXPECT_EQ(problem["budget_robot_seconds"], 500.0);
  EXPECT_EQ(problem["held_robot_seconds"], 360.0);
  EXPECT_EQ(problem["experiment_robot_seconds"], 360.0);
  EXPECT_THAT(problem["detail"].get<std::string>(),
              HasSubstr("the server's budget of 500.0 robot-seconds"));
  EXPECT_EQ(experiments_stored(), 1);
  // A smaller one fits (360 + 120 <= 500); finished work no longer counts.
  auto small = valid_request();
  small["robot_counts"] = {1};
  EXPECT_EQ(post("/api/experiments", small).result_int(), 201);
  EXPECT_EQ(store_.held_robot_seconds(), 480.0);
  workers_.start();
  ASSERT_TRUE(wait_until([&] {
    const auto stats = store_.queue_stats();
    return stats.queued + stats.running == 0;
  }));
  EXPECT_EQ(store_.held_robot_seconds(), 0.0);
  EXPECT_EQ(post("/api/experiments", valid_request()).result_int(), 201);
}

TEST_F(Experiments, PriorityIsAnOptionalWholeNumberEchoedInTheConfig) {
  auto body = valid_request();
  EXPECT_EQ(json_of(post("/api/experiments", body))["config"]["priority"], 0);
  body["priority"] = 7;
  EXPECT_EQ(json_of(post("/api/experiments", body))["config"]["priority"], 7);
  for (const json& bad : {json(1.5), json("high"), json(1001), json(-1001)}) {
    body["priority"] = bad;
    const auto problem = json_of(post("/api/experiments", body));
    EXPECT_EQ(problem["status"], 422) << bad;
    EXPECT_THAT(error_paths(problem), ::testing::ElementsAre("/priority")) << bad;
  }
}

class Cors : public ApiFixture {
 protected:
  Cors() : ApiFixture([] {
    ApiOptions options;
    options.cors_origin = "http://lab.example";
    return options;
  }()) {}
};

TEST_F(Cors, OnlyTheConfiguredOriginIsAllowedToRead) {
  const auto from = [&](const std::string& origin) {
    Request request(http::verb::get, "/api/health", 11);
    if (!origin.empty()) request.set(http::field::origin, origin);
    return api_.handle(request);
  };
  const auto allowed = from("http://lab.example");
  EXPECT_EQ(allowed[http::field::access_control_allow_origin], "http://lab.example");
  EXPECT_THAT(std::string(allowed[http::field::access_control_expose_headers]),
              HasSubstr("Location"));
  EXPECT_EQ(allowed[http::field::vary], "Origin");
  for (const std::string other : {"http://evil.example", "http://lab.example.evil", ""}) {
    const auto refused = from(other);
    EXPECT_EQ(refused.result_int(), 200) << other;
    EXPECT_EQ(refused.count(http::field::access_control_allow_origin), 0u) << other;
    EXPECT_EQ(refused.count(http::field::access_control_expose_headers), 0u) << other;
    EXPECT_EQ(refused[http::field::vary], "Origin") << other;
  }
}

TEST_F(Cors, APageMayReadTheLocationOfWhatItCreated) {
  Request request(http::verb::post, "/api/experiments", 11);
  request.set(http::field::origin, "http://lab.example");
  request.set(http::field::content_type, "application/json");
  request.body() = valid_request().dump();
  request.prepare_payload();
  const auto created = api_.handle(request);
  ASSERT_EQ(created.result_int(), 201) << created.body();
  EXPECT_EQ(created[http::field::location], "/api/experiments/1");
  EXPECT_THAT(std::string(created[http::field::access_control_expose_headers]),
              HasSubstr("Location"));
}

TEST_F(Cors, PreflightsAreAnsweredOnTheApisEndpointsOnly) {
  const auto preflight = [&](const std::string& target) {
    Request request(http::verb::options, target, 11);
    request.set(http::field::origin, "http://lab.example");
    request.set(http::field::access_control_request_method, "POST");
    return api_.handle(request);
  };
  const auto experiments = preflight("/api/experiments");
  EXPECT_EQ(experiments.result_int(), 204);
  EXPECT_EQ(experiments[http::field::access_control_allow_methods], "GET, HEAD, POST");
  EXPECT_EQ(experiments[http::field::access_control_allow_origin], "http://lab.example");
  EXPECT_EQ(preflight("/api/experiments/7/cancel")[http::field::access_control_allow_methods],
            "POST");
  for (const char* unknown : {"/api/nothing", "/api/experiments/7/nothing", "/index.html", "/"}) {
    const auto answer = preflight(unknown);
    EXPECT_EQ(answer.result_int(), 404) << unknown;
    EXPECT_EQ(answer[http::field::content_type], "application/problem+json") << unknown;
  }
}

// A GET that read a finished experiment before its DELETE must not put it back
// in the cache after the DELETE. The DELETE runs exactly in that window (the
// test hook between the GET's read and its cache fill); before the fix the
// deleted experiment then answered 200 from memory until a restart.
TEST_F(Experiments, AGetRacingTheDeleteOfTheSameExperimentDoesNotBringItBack) {
  auto body = valid_request();
  body["robot_counts"] = {1};
  body["runs_per_count"] = 1;
  const auto id = submit_and_finish(body);
  const std::string target = "/api/experiments/" + std::to_string(id);
  int deletes = 0;
  api_.before_cache_fill_for_testing = [&](std::int64_t filling) {
    if (filling != id || deletes++) return;
    EXPECT_EQ(call(http::verb::delete_, target).result_int(), 204);
  };
  EXPECT_EQ(get(target).result_int(), 200) << "read before the delete";
  EXPECT_EQ(deletes, 1);
  EXPECT_EQ(get(target).result_int(), 404) << "the deleted experiment came back from the cache";
  EXPECT_EQ(json_of(get("/api/experiments"))["experiments"].size(), 0u);
}

}  // namespace
}  // namespace endoswarm::service::testing
