// `endoswarm serve` as a real child process on a loopback port with a real
// SQLite file: results equal `endoswarm run`, crash recovery after kill -9,
// graceful SIGTERM, many concurrent clients, and the health and migrate commands.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include "cli/rerun.hpp"
#include "cli/run_process.hpp"
#include "cli/server_process.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

TEST(Serve, RunsEqualEndoswarmRunWithTheirSeeds) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "2"}, dir.file("log"));
  const json request = {{"name", "compare"},   {"scenario", "world1"}, {"robot_counts", {1, 2}},
                        {"runs_per_count", 2}, {"duration_s", 60},     {"checkpoints_s", {30, 60}},
                        {"seed", 11},          {"trace_interval_s", 1}};
  const auto created = server.post("/api/experiments", request);
  ASSERT_EQ(created.status, 201) << created.body;
  const auto id = created.json()["id"].get<std::int64_t>();
  EXPECT_EQ(created.location, "/api/experiments/" + std::to_string(id));

  const auto experiment = wait_for_experiment(server, id);
  ASSERT_EQ(experiment["status"], "succeeded") << experiment.dump();
  EXPECT_EQ(experiment["statistics"].size(), 4u);
  const auto runs = server.get("/api/experiments/" + std::to_string(id) + "/runs").json()["runs"];
  ASSERT_EQ(runs.size(), 4u);
  for (const auto& summary : runs) {
    const auto run = server.get("/api/runs/" + summary["id"].dump()).json();
    const auto expected = rerun(experiment["config"], run);
    EXPECT_EQ(run["checkpoints"], expected["checkpoints"]) << "run " << run["id"];
    EXPECT_EQ(run["metrics"], expected["metrics"]) << "run " << run["id"];
  }
  // The stored trace is byte for byte the trace `endoswarm run --trace-csv` writes.
  const auto last = server.get("/api/runs/" + runs.back()["id"].dump()).json();
  rerun(experiment["config"], last, dir.file("trace.csv"));
  const auto trace = server.get("/api/runs/" + last["id"].dump() + "/trace?format=csv");
  EXPECT_EQ(trace.status, 200);
  EXPECT_EQ(trace.body, read_bytes(dir.file("trace.csv")));
  const auto csv = server.get("/api/experiments/" + std::to_string(id) + "/results.csv");
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 1 + 4 * 2);
}

TEST(Serve, RecoversFromKillNineAndFinishesEveryRunOnce) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  // Paced runs (60 simulated s per wall s) are surely in flight when we kill.
  const json request = {{"scenario", "world1"}, {"robot_counts", {1, 2}},    {"runs_per_count", 2},
                        {"duration_s", 90},     {"checkpoints_s", {45, 90}}, {"seed", 5},
                        {"speed", 60},          {"trace_interval_s", 5}};
  std::int64_t id = 0;
  std::vector<std::int64_t> in_flight;
  {
    ServerProcess server({"--db", db, "--workers", "2"}, dir.file("log1"));
    const auto created = server.post("/api/experiments", request);
    ASSERT_EQ(created.status, 201) << created.body;
    id = created.json()["id"].get<std::int64_t>();
    ASSERT_TRUE(eventually(
        [&] {
          in_flight.clear();
          const auto runs = server.get("/api/experiments/" + std::to_string(id) + "/runs").json();
          for (const auto& run : runs["runs"])
            if (run["status"] == "running" && run["progress"].get<double>() > 0.1)
              in_flight.push_back(run["id"].get<std::int64_t>());
          return !in_flight.empty();
        },
        60s));
    server.signal(SIGKILL);
    EXPECT_EQ(server.wait(10s), 128 + SIGKILL);
  }
  ServerProcess server({"--db", db, "--workers", "2"}, dir.file("log2"));
  EXPECT_NE(server.log().find("event=runs_requeued"), std::string::npos) << server.log();
  const auto experiment = wait_for_experiment(server, id);
  ASSERT_EQ(experiment["status"], "succeeded") << experiment.dump();
  EXPECT_EQ(experiment["progress"]["runs_succeeded"], 4);
  const auto runs = server.get("/api/experiments/" + std::to_string(id) + "/runs").json();
  for (const auto& summary : runs["runs"]) {
    const auto run = server.get("/api/runs/" + summary["id"].dump()).json();
    EXPECT_EQ(run["status"], "succeeded");
    ASSERT_EQ(run["checkpoints"].size(), 2u);
    const bool was_in_flight = std::find(in_flight.begin(), in_flight.end(),
                                         run["id"].get<std::int64_t>()) != in_flight.end();
    if (was_in_flight) {
      EXPECT_EQ(run["attempts"], 2) << run.dump();
    }
    const auto expected = rerun(experiment["config"], run);
    EXPECT_EQ(run["checkpoints"], expected["checkpoints"]) << "run " << run["id"];
    // Exactly one trace: robots x samples (t = 0, 5, ..., 90), no duplicates.
    const auto trace = server.get("/api/runs/" + run["id"].dump() + "/trace?fields=x_m").json();
    std::set<std::pair<double, int>> keys;
    for (const auto& row : trace["rows"]) keys.insert({row[0].get<double>(), row[1].get<int>()});
    EXPECT_EQ(keys.size(), trace["rows"].size());
    std::set<std::pair<double, int>> expected_keys;
    for (int sample = 0; sample <= 18; ++sample)
      for (int robot = 0; robot < run["robots"].get<int>(); ++robot)
        expected_keys.insert({5.0 * sample, robot});
    EXPECT_EQ(keys, expected_keys) << "run " << run["id"];
  }
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), 0);
  EXPECT_EQ(sqlite_integrity(db), "ok\n");
}

TEST(Serve, SigtermRequeuesRunsThatOutlastTheGracePeriodAndExitsZero) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  ServerProcess server({"--db", db, "--workers", "1", "--grace-s", "0.2"}, dir.file("log"));
  const json request = {{"scenario", "world1"}, {"robot_counts", {1}},    {"runs_per_count", 1},
                        {"duration_s", 600},    {"checkpoints_s", {600}}, {"speed", 10}};
  const auto created = server.post("/api/experiments", request);
  ASSERT_EQ(created.status, 201);
  ASSERT_TRUE(
      eventually([&] { return server.get("/api/health").json()["busy_workers"] == 1; }, 30s));
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), 0) << server.log();
  const auto log = server.log();
  EXPECT_NE(log.find("event=run_requeued"), std::string::npos) << log;
  EXPECT_NE(log.find("event=shutdown_done requeued_runs=1"), std::string::npos) << log;
  EXPECT_EQ(sqlite_integrity(db), "ok\n");
  // Back in the queue, not lost and not failed.
  ServerProcess again({"--db", db, "--workers", "1"}, dir.file("log2"));
  const auto run = again.get("/api/runs/1").json();
  EXPECT_TRUE(run["status"] == "queued" || run["status"] == "running") << run.dump();
}

TEST(Serve, ManyConcurrentClientsSubmitAndRead) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "2"}, dir.file("log"));
  const json request = {{"scenario", "world1"},
                        {"robot_counts", {1}},
                        {"runs_per_count", 1},
                        {"duration_s", 5},
                        {"checkpoints_s", {5}}};
  constexpr int clients = 8, requests_each = 20;
  std::atomic<int> created{0}, read_ok{0}, unexpected{0};
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&, c] {
      for (int i = 0; i < requests_each; ++i) {
        try {
          if ((i + c) % 4 == 0) {
            const auto reply = server.post("/api/experiments", request);
            (reply.status == 201 ? created : unexpected)++;
          } else {
            const auto reply = server.get(i % 2 ? "/api/experiments?limit=5" : "/api/health");
            (reply.status == 200 ? read_ok : unexpected)++;
          }
        } catch (const std::exception&) {
          unexpected++;
        }
      }
    });
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(unexpected, 0);
  EXPECT_EQ(created + read_ok, clients * requests_each);
  int listed = 0;
  for (std::string cursor;;) {
    std::string target = "/api/experiments?limit=500";
    if (!cursor.empty()) target += "&cursor=" + cursor;
    const auto page = server.get(target).json();
    listed += int(page["experiments"].size());
    if (page["next_cursor"].is_null()) break;
    cursor = page["next_cursor"].get<std::string>();
  }
  EXPECT_EQ(listed, created.load());
  server.signal(SIGINT);
  EXPECT_EQ(server.wait(60s), 0);
}

TEST(Serve, TokenProtectsMutationsOverTheWire) {
  TempDir dir;
  std::ofstream(dir.file("token")) << "t0ken\n";
  ServerProcess server(
      {"--db", dir.file("db.sqlite"), "--workers", "1", "--token-file", dir.file("token")},
      dir.file("log"));
  const json request = {{"scenario", "world1"},
                        {"robot_counts", {1}},
                        {"runs_per_count", 1},
                        {"duration_s", 5},
                        {"checkpoints_s", {5}}};
  EXPECT_EQ(server.post("/api/experiments", request).status, 401);
  EXPECT_EQ(http_request(server.port(), "POST", "/api/experiments", request.dump(),
                         "application/json", "Bearer nope")
                .status,
            403);
  EXPECT_EQ(http_request(server.port(), "POST", "/api/experiments", request.dump(),
                         "application/json", "Bearer t0ken")
                .status,
            201);
  EXPECT_EQ(server.get("/api/experiments").status, 200);
}

// The server answers 413 as soon as the headers announce a body over the limit,
// and closes: the client sends only the headers, so that the answer cannot be
// lost to a reset caused by a body the server never reads.
TEST(Serve, OversizedBodiesGet413OverTheWire) {
  namespace beast = boost::beast;
  namespace http = beast::http;
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1"}, dir.file("log"));
  boost::asio::io_context io;
  beast::tcp_stream stream(io);
  stream.expires_after(std::chrono::seconds(30));
  stream.connect({boost::asio::ip::make_address("127.0.0.1"), server.server_port()});
  const std::string head =
      "POST /api/experiments HTTP/1.1\r\nHost: 127.0.0.1\r\n"
      "Content-Type: application/json\r\nContent-Length: " +
      std::to_string(2 << 20) + "\r\n\r\n";
  boost::asio::write(stream, boost::asio::buffer(head));
  beast::flat_buffer buffer;
  http::response<http::string_body> response;
  http::read(stream, buffer, response);
  EXPECT_EQ(response.result_int(), 413u);
  EXPECT_EQ(response[http::field::content_type], "application/problem+json");
}

TEST(Health, ExitsZeroOnlyForAHealthyService) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1"}, dir.file("log"));
  const auto url = "http://127.0.0.1:" + std::to_string(server.port());
  const auto healthy = run_process({ENDOSWARM_EXE, "health", "--url", url});
  EXPECT_EQ(healthy.status, 0) << healthy.err;
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait(30s), 0);
  EXPECT_EQ(run_process({ENDOSWARM_EXE, "health", "--url", url}).status, 1);
  EXPECT_EQ(run_process({ENDOSWARM_EXE, "health", "--url", "https://127.0.0.1:1"}).status, 2);
  EXPECT_EQ(run_process({ENDOSWARM_EXE, "health", "--url", "http://127.0.0.1:1/x"}).status, 2);
}

TEST(Health, ExitsOneWithTheCauseWhileTheServiceIsDegraded) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  ServerProcess server({"--db", db, "--workers", "1", "--web-root", ""}, dir.file("log"));
  const auto url = "http://127.0.0.1:" + std::to_string(server.port());
  // Another process holds the write lock past the server's 5 s busy timeout:
  // the submission cannot be stored, and health answers 503 with the cause.
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &other), SQLITE_OK);
  // Taking the lock waits for a write of the server's own (start-up, a
  // worker's claim) instead of failing with SQLITE_BUSY.
  sqlite3_busy_timeout(other, 10000);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  const json request = {{"scenario", "world1"}, {"robot_counts", {1}},   {"runs_per_count", 1},
                        {"duration_s", 5},      {"checkpoints_s", {5}}};
  EXPECT_EQ(server.post("/api/experiments", request).status, 503);
  const auto degraded = run_process({ENDOSWARM_EXE, "health", "--url", url});
  EXPECT_EQ(degraded.status, 1) << degraded.out << degraded.err;
  EXPECT_EQ(degraded.out.rfind("unhealthy: 503 ", 0), 0u) << degraded.out;
  EXPECT_NE(degraded.out.find("database is locked"), std::string::npos) << degraded.out;
  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);
  // The lock released, the next stored write makes it healthy again.
  EXPECT_EQ(server.post("/api/experiments", request).status, 201);
  const auto healthy = run_process({ENDOSWARM_EXE, "health", "--url", url});
  EXPECT_EQ(healthy.status, 0) << healthy.out << healthy.err;
  EXPECT_EQ(healthy.out.rfind("healthy: 200 ", 0), 0u) << healthy.out;
}

TEST(Migrate, CreatesASchemaAndRefusesForeignFilesUntouched) {
  TempDir dir;
  const auto created = run_process({ENDOSWARM_EXE, "migrate", "--db", dir.file("new.sqlite")});
  EXPECT_EQ(created.status, 0) << created.err;
  EXPECT_NE(created.out.find("from schema version 0 to"), std::string::npos) << created.out;
  std::ofstream(dir.file("notes.txt")) << "not a database";
  const auto refused = run_process({ENDOSWARM_EXE, "migrate", "--db", dir.file("notes.txt")});
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("not an SQLite database"), std::string::npos) << refused.err;
  EXPECT_EQ(read_bytes(dir.file("notes.txt")), "not a database");
  const auto serve = run_process(
      {ENDOSWARM_EXE, "serve", "--port", "0", "--db", dir.file("notes.txt"), "--web-root", ""});
  EXPECT_EQ(serve.status, 2);
  EXPECT_EQ(read_bytes(dir.file("notes.txt")), "not a database");
}

}  // namespace
}  // namespace endoswarm::test
