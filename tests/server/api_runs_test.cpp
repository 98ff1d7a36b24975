// Runs, events, traces (JSON and CSV), results.csv, scenarios, params, health,
// the OpenAPI document and static files, through Api::handle.
#include <gmock/gmock.h>
#include <sqlite3.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>

#include "api_test_support.hpp"
#include "service/problem.hpp"
#include "store/migrator.hpp"

namespace endoswarm::service::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

class Runs : public ApiFixture {
 protected:
  std::int64_t first_run_of(std::int64_t experiment) {
    return store_.runs_of(experiment).back().id;  // robots = 2
  }
};

TEST_F(Runs, RunDetailHasCheckpointsMetricsAndTimings) {
  const auto id = submit_and_finish();
  const auto run = json_of(get("/api/runs/" + std::to_string(first_run_of(id))));
  EXPECT_EQ(run["status"], "succeeded");
  EXPECT_EQ(run["robots"], 2);
  EXPECT_EQ(run["progress"], 1.0);
  ASSERT_EQ(run["checkpoints"].size(), 2u);
  EXPECT_EQ(run["checkpoints"][1]["t_s"], 60.0);
  EXPECT_EQ(run["checkpoints"][1]["per_robot"], json({2}));
  EXPECT_TRUE(run["metrics"].contains("collected"));
  EXPECT_EQ(run["timings"]["wall_s"], 0.01);
  EXPECT_EQ(run["gland_names"], json({"energy"}));
  EXPECT_TRUE(run["error"].is_null());
}

TEST_F(Runs, EventsAreListedInOrder) {
  const auto id = submit_and_finish();
  const auto events = json_of(get("/api/runs/" + std::to_string(first_run_of(id)) + "/events"));
  ASSERT_EQ(events["events"].size(), 1u);
  EXPECT_EQ(events["events"][0]["kind"], "pickup");
  EXPECT_EQ(events["events"][0]["success"], true);
}

TEST_F(Runs, TraceCsvHasTheColumnsOfEndoswarmRun) {
  const auto id = submit_and_finish();
  const auto target = "/api/runs/" + std::to_string(first_run_of(id)) + "/trace?format=csv";
  const auto response = get(target);
  EXPECT_EQ(response.result_int(), 200);
  EXPECT_EQ(response[http::field::content_type], "text/csv; charset=utf-8");
  EXPECT_EQ(response.body(),
            "t_s,robot,x_m,y_m,theta_rad,speed_mps,battery,carrying,beacon,crashed,behaviour,"
            "a_energy,c_energy\n"
            "1,0,0.5,-1.25,0.1,0.3,0.9,0,1,0,networks,0.25,0.3333333333333333\n"
            "1,1,1.5,-1.25,0.1,0.3,0.9,1,0,1,networks,0.25,0.3333333333333333\n");
}

TEST_F(Runs, TraceFiltersByRobotTimeAndFields) {
  const auto id = submit_and_finish();
  const auto base = "/api/runs/" + std::to_string(first_run_of(id)) + "/trace";
  EXPECT_EQ(get(base + "?format=csv&robot=1&fields=x_m,c_energy").body(),
            "t_s,robot,x_m,c_energy\n1,1,1.5,0.3333333333333333\n");
  // The fake run's rows are both at t = 1 s: bounds on either side keep none,
  // bounds around it keep both, and the bounds are inclusive.
  const std::string header =
      "t_s,robot,x_m,y_m,theta_rad,speed_mps,battery,carrying,beacon,crashed,behaviour,"
      "a_energy,c_energy\n";
  const std::string both = get(base + "?format=csv").body();
  ASSERT_EQ(both.substr(0, header.size()), header);
  ASSERT_EQ(std::count(both.begin(), both.end(), '\n'), 3);
  EXPECT_EQ(get(base + "?format=csv&from_s=2").body(), header);
  EXPECT_EQ(get(base + "?format=csv&to_s=0.5").body(), header);
  EXPECT_EQ(get(base + "?format=csv&from_s=0.5").body(), both);
  EXPECT_EQ(get(base + "?format=csv&to_s=2").body(), both);
  EXPECT_EQ(get(base + "?format=csv&from_s=1&to_s=1").body(), both);
  EXPECT_EQ(get(base + "?format=csv&from_s=0.5&to_s=0.9").body(), header);
  const auto trace = json_of(get(base + "?fields=carrying,beacon,crashed,behaviour"));
  EXPECT_EQ(trace["columns"], json({"t_s", "robot", "carrying", "beacon", "crashed", "behaviour"}));
  ASSERT_EQ(trace["rows"].size(), 2u);
  EXPECT_EQ(trace["rows"][0], json({1.0, 0, false, true, false, "networks"}));
  EXPECT_EQ(trace["rows"][1], json({1.0, 1, true, false, true, "networks"}));
  const auto bad = get(base + "?robot=7&fields=colour&from_s=soon&format=xml");
  EXPECT_EQ(bad.result_int(), 400);
  EXPECT_EQ(json_of(bad)["errors"].size(), 4u);
}

TEST_F(Runs, ResultsCsvHasARowPerRunAndCheckpoint) {
  const auto id = submit_and_finish();
  const auto response = get("/api/experiments/" + std::to_string(id) + "/results.csv");
  EXPECT_EQ(response.result_int(), 200);
  EXPECT_EQ(response[http::field::content_type], "text/csv; charset=utf-8");
  const auto& csv = response.body();
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "experiment_id,run_id,robots,repetition,seed,t_s,collected,collected_per_robot,"
            "per_robot");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4 * 2);
}

TEST_F(Runs, ScenariosParamsAndHealth) {
  const auto scenarios = json_of(get("/api/scenarios"))["scenarios"];
  ASSERT_FALSE(scenarios.empty());
  bool world1 = false;
  for (const auto& s : scenarios) world1 = world1 || s["name"] == "world1";
  EXPECT_TRUE(world1);
  const auto scenario = get("/api/scenarios/world1");
  EXPECT_EQ(scenario.result_int(), 200);
  EXPECT_TRUE(json_of(scenario).is_object());
  EXPECT_TRUE(json_of(get("/api/params/default")).is_object());
  post("/api/experiments", valid_request());
  const auto health = json_of(get("/api/health"));
  EXPECT_EQ(health["status"], "ok");
  EXPECT_EQ(health["database"], "ok");
  EXPECT_EQ(health["queue_depth"], 4);
  EXPECT_EQ(health["busy_workers"], 0);
  EXPECT_EQ(health["workers"], 1);
}

TEST_F(Runs, HealthReadsTheSchemaVersionFromTheFile) {
  const int latest = store::latest_schema_version();
  EXPECT_EQ(json_of(get("/api/health"))["schema_version"], latest);
  // A newer endoswarm migrated the file behind this one's back.
  ASSERT_EQ(AnotherConnection(dir_.file("endoswarm.sqlite"))
                .exec("PRAGMA user_version = " + std::to_string(latest + 1)),
            SQLITE_OK);
  const auto health = get("/api/health");
  EXPECT_EQ(health.result_int(), 503);
  const auto body = json_of(health);
  EXPECT_EQ(body["status"], "unhealthy");
  EXPECT_EQ(body["schema_version"], latest + 1);
  EXPECT_EQ(body["database"], "error: the file's schema version is " + std::to_string(latest + 1) +
                                  ", this endoswarm writes version " + std::to_string(latest));
}

TEST_F(Runs, HeadAnswersLikeGetWithoutABody) {
  const auto get_response = get("/api/health");
  const auto head = call(http::verb::head, "/api/health");
  EXPECT_EQ(head.result_int(), 200);
  EXPECT_TRUE(head.body().empty());
  EXPECT_EQ(head[http::field::content_length], std::to_string(get_response.body().size()));
}

TEST_F(Runs, OpenApiDocumentsEveryEndpoint) {
  const auto document = json_of(get("/api/openapi.json"));
  EXPECT_EQ(document["openapi"].get<std::string>().substr(0, 3), "3.1");
  const auto& paths = document["paths"];
  const std::vector<std::pair<std::string, std::string>> endpoints = {
      {"/api/experiments", "get"},
      {"/api/experiments", "post"},
      {"/api/experiments/{id}", "get"},
      {"/api/experiments/{id}", "delete"},
      {"/api/experiments/{id}/cancel", "post"},
      {"/api/experiments/{id}/runs", "get"},
      {"/api/experiments/{id}/results.csv", "get"},
      {"/api/runs/{id}", "get"},
      {"/api/runs/{id}/events", "get"},
      {"/api/runs/{id}/trace", "get"},
      {"/api/runs/{id}/world", "get"},
      {"/api/scenarios", "get"},
      {"/api/scenarios/{name}", "get"},
      {"/api/params/default", "get"},
      {"/api/params/schema", "get"},
      {"/api/health", "get"},
      {"/api/openapi.json", "get"}};
  for (const auto& [path, method] : endpoints) {
    ASSERT_TRUE(paths.contains(path)) << path;
    EXPECT_TRUE(paths[path].contains(method)) << method << " " << path;
    EXPECT_TRUE(paths[path][method].contains("responses")) << method << " " << path;
  }
}

TEST_F(Runs, OpenApiPathsAreExactlyTheRoutersRoutes) {
  // Both directions: every route the router answers is documented, and the
  // document names no path or method the router does not answer.
  const auto document = json_of(get("/api/openapi.json"));
  std::set<std::pair<std::string, std::string>> documented, routed;
  for (const auto& [path, item] : document["paths"].items())
    for (const auto& [method, operation] : item.items())
      if (method == "get" || method == "post" || method == "put" || method == "patch" ||
          method == "delete")
        documented.insert({method, path});
  for (auto [method, path] : Api::routes()) {
    std::transform(method.begin(), method.end(), method.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    routed.insert({method, path});
  }
  EXPECT_GE(routed.size(), 17u);
  EXPECT_EQ(documented, routed);
}

class StaticFilesTest : public ::testing::Test {
 protected:
  StaticFilesTest() {
    std::filesystem::create_directories(root / "assets");
    std::ofstream(root / "index.html") << "<h1>endoswarm</h1>";
    std::ofstream(root / "assets" / "app.js") << "console.log(1)";
    std::ofstream(dir.file("secret.txt")) << "do not serve";
    std::filesystem::create_symlink(dir.file("secret.txt"), root / "escape.txt");
  }
  Response get(const std::string& target) {
    Request request(http::verb::get, target, 11);
    const auto question = target.find('?');
    return *files.serve(request, target.substr(0, question));
  }
  int status_of(const std::string& target) {
    Request request(http::verb::get, target, 11);
    try {
      const auto response = files.serve(request, target);
      return response ? response->result_int() : 404;
    } catch (const HttpError& e) {
      return static_cast<int>(e.status());
    }
  }
  endoswarm::test::TempDir dir;
  std::filesystem::path root = dir.file("web");
  StaticFiles files{(std::filesystem::create_directories(root), root)};
};

TEST_F(StaticFilesTest, ServesFilesWithTheirContentTypes) {
  const auto index = get("/");
  EXPECT_EQ(index.body(), "<h1>endoswarm</h1>");
  EXPECT_EQ(index[http::field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ(get("/assets/app.js")[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(get("/assets/%61pp.js").body(), "console.log(1)");
  EXPECT_EQ(content_type_for("a.css"), "text/css; charset=utf-8");
  EXPECT_EQ(content_type_for("a.svg"), "image/svg+xml");
}

TEST_F(StaticFilesTest, NeverLeavesTheRoot) {
  EXPECT_EQ(status_of("/../secret.txt"), 403);
  EXPECT_EQ(status_of("/assets/../../secret.txt"), 403);
  EXPECT_EQ(status_of("/%2e%2e/secret.txt"), 403);
  EXPECT_EQ(status_of("/escape.txt"), 403);  // a symlink out of the root
  EXPECT_EQ(status_of("/a%00b"), 400);
  EXPECT_EQ(status_of("/%zz"), 400);
  EXPECT_EQ(status_of("/missing.html"), 404);
}

}  // namespace
}  // namespace endoswarm::service::testing
