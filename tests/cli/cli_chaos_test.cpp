// Chaos against a real `endoswarm serve` child on one SQLite file (issue 8):
// twenty kill -9 at varied moments of a sweep, each followed by a restart; SIGTERM
// in the middle of a sweep; and a full disk (a small tmpfs) while runs write.
// Afterwards every run has succeeded exactly once with the results of
// `endoswarm run` for its seed, and `PRAGMA integrity_check` is ok.
#include <gtest/gtest.h>
#include <signal.h>
#include <fcntl.h>
#include <sys/mount.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "cli/rerun.hpp"
#include "cli/run_process.hpp"
#include "cli/server_process.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

// Every run of the experiment succeeded once: its checkpoints equal `endoswarm
// run` for its seed, and its trace has each (time, robot) exactly once.
void expect_each_run_succeeded_once(const ServerProcess& server, std::int64_t id,
                                    std::size_t expected_runs) {
  const auto experiment = server.get("/api/experiments/" + std::to_string(id)).json();
  const auto runs = server.get("/api/experiments/" + std::to_string(id) + "/runs").json()["runs"];
  ASSERT_EQ(runs.size(), expected_runs);
  for (const auto& summary : runs) {
    const auto run = server.get("/api/runs/" + summary["id"].dump()).json();
    SCOPED_TRACE("run " + run["id"].dump());
    EXPECT_EQ(run["status"], "succeeded");
    const auto expected = rerun(experiment["config"], run);
    EXPECT_EQ(run["checkpoints"], expected["checkpoints"]);
    const auto trace = server.get("/api/runs/" + run["id"].dump() + "/trace?fields=x_m").json();
    std::set<std::pair<double, int>> keys;
    for (const auto& row : trace["rows"]) keys.insert({row[0].get<double>(), row[1].get<int>()});
    EXPECT_EQ(keys.size(), trace["rows"].size());
    const double samples = experiment["config"]["duration_s"].get<double>() /
                               experiment["config"]["trace_interval_s"].get<double>() +
                           1;
    EXPECT_EQ(trace["rows"].size(), std::size_t(samples) * run["robots"].get<std::size_t>());
  }
}

TEST(Chaos, TwentyKillNinesDuringASweepLoseNothing) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  // 16 short paced runs (0.2 s of wall time each at 100x): kills land before,
  // during and between runs, while results and traces are being written.
  const json request = {{"scenario", "world1"}, {"robot_counts", {1, 3}},    {"runs_per_count", 8},
                        {"duration_s", 20},     {"checkpoints_s", {10, 20}}, {"seed", 11},
                        {"speed", 100},         {"trace_interval_s", 2}};
  std::int64_t id = 0;
  std::mt19937 random(2026);  // varied but reproducible kill moments
  std::uniform_int_distribution<int> pause_ms(0, 400);
  int kills = 0;
  int requeued_logs = 0;
  // A run may be in hand at many of the kills: --max-crashes well above 20
  // keeps every run in play (ARunThatKeepsCrashingTheServer... tests the cap).
  for (int round = 0; round < 20; ++round) {
    ServerProcess server({"--db", db, "--workers", "2", "--web-root", "", "--max-crashes", "100"},
                         dir.file("log" + std::to_string(round)));
    if (round == 0) {
      const auto created = server.post("/api/experiments", request);
      ASSERT_EQ(created.status, 201) << created.body;
      id = created.json()["id"].get<std::int64_t>();
    }
    if (server.log().find("event=runs_requeued") != std::string::npos) ++requeued_logs;
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(random)));
    server.signal(SIGKILL);
    ASSERT_EQ(server.wait(10s), 128 + SIGKILL);
    ++kills;
  }
  ServerProcess server({"--db", db, "--workers", "2", "--web-root", ""}, dir.file("log-final"));
  const auto experiment = wait_for_experiment(server, id);
  ASSERT_EQ(experiment["status"], "succeeded") << experiment.dump();
  EXPECT_EQ(experiment["progress"]["runs_succeeded"], 16);
  expect_each_run_succeeded_once(server, id, 16);
  int attempts = 0;
  const auto listed = server.get("/api/experiments/" + std::to_string(id) + "/runs").json();
  for (const auto& run : listed["runs"])
    attempts += server.get("/api/runs/" + run["id"].dump()).json()["attempts"].get<int>();
  std::printf(
      "[ measure  ] %d kills, %d restarts found runs left running, %d attempts for 16 runs\n",
      kills, requeued_logs, attempts);
  EXPECT_GT(requeued_logs, 0);  // some kills did land mid-run
  EXPECT_GT(attempts, 16);      // and those runs were tried again
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), 0);
  EXPECT_EQ(sqlite_integrity(db), "ok\n");
}

TEST(Chaos, SigtermMidSweepExitsWithinTheGracePeriodAndLosesNothing) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  const json request = {{"scenario", "world1"}, {"robot_counts", {2}},       {"runs_per_count", 6},
                        {"duration_s", 60},     {"checkpoints_s", {30, 60}}, {"seed", 3},
                        {"speed", 30},          {"trace_interval_s", 6}};
  std::int64_t id = 0;
  {
    // A grace period shorter than a run (2 s of wall time): running runs are requeued.
    ServerProcess server({"--db", db, "--workers", "2", "--web-root", "", "--grace-s", "0.3"},
                         dir.file("log1"));
    id = server.post("/api/experiments", request).json()["id"].get<std::int64_t>();
    ASSERT_TRUE(
        eventually([&] { return server.get("/api/health").json()["busy_workers"] == 2; }, 30s));
    const auto start = std::chrono::steady_clock::now();
    server.signal(SIGTERM);
    ASSERT_EQ(server.wait(30s), 0) << server.log();
    const double exit_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("[ measure  ] SIGTERM with --grace-s 0.3 and 2 busy workers: exited after %.2f s\n",
                exit_s);
    // It waits out the grace period, then stops the runs rather than letting
    // them finish (each has about 2 s of wall time left at speed 30): a second
    // beyond the grace covers requeueing and closing the database.
    EXPECT_GE(exit_s, 0.3);
    EXPECT_LT(exit_s, 0.3 + 1.0);
    EXPECT_NE(server.log().find("event=shutdown_done requeued_runs=2"), std::string::npos)
        << server.log();
  }
  EXPECT_EQ(sqlite_integrity(db), "ok\n");
  {
    // A grace period longer than a run: the running runs finish before the exit.
    ServerProcess server({"--db", db, "--workers", "2", "--web-root", "", "--grace-s", "30"},
                         dir.file("log2"));
    ASSERT_TRUE(
        eventually([&] { return server.get("/api/health").json()["busy_workers"] == 2; }, 30s));
    server.signal(SIGTERM);
    ASSERT_EQ(server.wait(60s), 0) << server.log();
    EXPECT_NE(server.log().find("event=shutdown_done requeued_runs=0"), std::string::npos)
        << server.log();
  }
  ServerProcess server({"--db", db, "--workers", "2", "--web-root", ""}, dir.file("log3"));
  const auto experiment = wait_for_experiment(server, id);
  ASSERT_EQ(experiment["status"], "succeeded") << experiment.dump();
  expect_each_run_succeeded_once(server, id, 6);
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), 0);
  EXPECT_EQ(sqlite_integrity(db), "ok\n");
}

TEST(Chaos, ASecondServerOnTheSameDatabaseExits2NamingTheFirst) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  auto first = std::make_unique<ServerProcess>(
      std::vector<std::string>{"--db", db, "--workers", "1", "--web-root", ""}, dir.file("log1"));
  const json request = {{"scenario", "world1"}, {"robot_counts", {1}},    {"runs_per_count", 1},
                        {"duration_s", 600},    {"checkpoints_s", {600}}, {"speed", 10}};
  ASSERT_EQ(first->post("/api/experiments", request).status, 201);
  ASSERT_TRUE(
      eventually([&] { return first->get("/api/health").json()["busy_workers"] == 1; }, 30s));
  // Bounded by timeout(1): a second server that did start would be stopped
  // after 20 s and show status 124.
  const std::vector<std::string> second = {
      "/usr/bin/timeout", "20", ENDOSWARM_EXE, "serve", "--port", "0", "--db", db, "--web-root", ""};
  // Another spelling of the same file meets the same lock.
  const std::vector<std::string> respelled = {
      "/usr/bin/timeout", "20",   ENDOSWARM_EXE, "serve", "--port", "0",
      "--db",             dir.file("./db.sqlite"), "--web-root", ""};
  for (const auto& argv : {second, respelled}) {
    const auto refused = run_process(argv);
    EXPECT_EQ(refused.status, 2) << refused.err;
    EXPECT_NE(refused.err.find("in use by another endoswarm process (PID " +
                               std::to_string(first->pid()) + ")"),
              std::string::npos)
        << refused.err;
  }
  const auto migrate = run_process({ENDOSWARM_EXE, "migrate", "--db", db});
  EXPECT_EQ(migrate.status, 2) << migrate.err;
  // The first server's run is still its own: running, once.
  const auto run = first->get("/api/runs/1").json();
  EXPECT_EQ(run["status"], "running") << run.dump();
  EXPECT_EQ(run["attempts"], 1) << run.dump();
  // kill -9 releases the lock: the next server takes the file and requeues the run.
  first->signal(SIGKILL);
  EXPECT_EQ(first->wait(10s), 128 + SIGKILL);
  first.reset();
  ServerProcess next({"--db", db, "--workers", "1", "--web-root", "", "--grace-s", "0.1"},
                     dir.file("log2"));
  EXPECT_NE(next.log().find("event=runs_requeued count=1"), std::string::npos) << next.log();
  next.signal(SIGTERM);
  EXPECT_EQ(next.wait(30s), 0);
}

TEST(Chaos, ARunThatKeepsCrashingTheServerIsFailedAfterMaxCrashes) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  // One long paced run and a short one; the long one is in hand at each kill -9.
  const json request = {{"scenario", "world1"}, {"robot_counts", {1}},     {"runs_per_count", 2},
                        {"duration_s", 600},    {"checkpoints_s", {600}}, {"speed", 10}};
  const std::vector<std::string> flags = {"--db",          db, "--workers", "1", "--web-root", "",
                                          "--max-crashes", "2"};
  std::int64_t id = 0;
  for (int crash = 1; crash <= 2; ++crash) {
    ServerProcess server(flags, dir.file("log" + std::to_string(crash)));
    if (crash == 1) id = server.post("/api/experiments", request).json()["id"].get<std::int64_t>();
    ASSERT_TRUE(eventually(
        [&] { return server.get("/api/runs/1").json()["status"] == "running"; }, 30s));
    server.signal(SIGKILL);
    EXPECT_EQ(server.wait(10s), 128 + SIGKILL);
  }
  ServerProcess server(flags, dir.file("log3"));
  EXPECT_NE(server.log().find("event=runs_failed count=1 reason=crashed_the_server"),
            std::string::npos)
      << server.log();
  const auto poison = server.get("/api/runs/1").json();
  EXPECT_EQ(poison["status"], "failed");
  EXPECT_EQ(poison["attempts"], 2);
  EXPECT_EQ(poison["error"],
            "crashed the server 2 times (it was running when the process died); not tried again");
  // The experiment goes on with its other run.
  ASSERT_TRUE(
      eventually([&] { return server.get("/api/runs/2").json()["status"] == "running"; }, 30s));
  EXPECT_EQ(server.get("/api/experiments/" + std::to_string(id)).json()["status"], "running");
}

// A tmpfs of its own, unmounted at the end; empty when mounting is not permitted.
class SmallFileSystem {
 public:
  explicit SmallFileSystem(const std::string& path, const std::string& size = "1m")
      : path_(path) {
    std::filesystem::create_directories(path_);
    mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
  }
  ~SmallFileSystem() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  bool resize(const std::string& size) {
    return ::mount("tmpfs", path_.c_str(), "tmpfs", MS_REMOUNT, ("size=" + size).c_str()) == 0;
  }

 private:
  std::string path_;
  bool mounted_ = false;
};

// Writes zeros to `path` until the file system is full; the bytes written.
std::size_t fill_until_full(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) return 0;
  const std::vector<char> block(64 * 1024, 0);
  std::size_t written = 0;
  // Whole blocks, then single bytes: nothing left for SQLite to grow into.
  for (std::size_t size : {block.size(), std::size_t{512}, std::size_t{1}}) {
    while (true) {
      const auto n = ::write(fd, block.data(), size);
      if (n <= 0) break;
      written += std::size_t(n);
    }
  }
  ::close(fd);
  return written;
}

// Issue 22 point 1: a disk that fills up in the middle of a sweep of traced
// runs. While it is full, health answers 503 (with the cause); no run is left
// in an undefined state once space returns: every run ends succeeded, or
// failed with a reason that says the disk was full, without a restart — a run
// whose failure could not be recorded either is retried by the server's
// recovery loop — and a new experiment runs and health is 200 again.
TEST(Chaos, ADiskThatFillsMidSweepLeavesEveryRunDefinedAndTheServiceRecovers) {
  TempDir dir;
  SmallFileSystem disk(dir.file("disk"), "4m");
  if (!disk.mounted())
    GTEST_SKIP() << "mounting a tmpfs is not permitted here (it needs root and CAP_SYS_ADMIN)";
  const auto db = dir.file("disk/db.sqlite");
  ServerProcess server({"--db", db, "--workers", "2", "--web-root", ""}, dir.file("log"));
  // Traces of 5 robots every 0.1 s: about 3000 rows a run.
  const json heavy = {{"scenario", "world1"},   {"robot_counts", {5}},   {"runs_per_count", 8},
                      {"duration_s", 60},       {"checkpoints_s", {60}}, {"seed", 1},
                      {"trace_interval_s", 0.1}};
  const auto created = server.post("/api/experiments", heavy);
  ASSERT_EQ(created.status, 201) << created.body;
  const auto id = created.json()["id"].get<std::int64_t>();
  const auto path = "/api/experiments/" + std::to_string(id);
  // Full once the first run has stored its results.
  ASSERT_TRUE(eventually(
      [&] { return server.get(path).json()["progress"]["runs_done"].get<int>() >= 1; }, 120s));
  const auto filled = fill_until_full(dir.file("disk/filler"));
  EXPECT_GT(filled, 0u);
  // The workers run into the full disk; health says so while they do.
  int most_unrecorded = 0;
  json sick;
  ASSERT_TRUE(eventually(
      [&] {
        const auto health = server.get("/api/health");
        sick = health.json();
        most_unrecorded = std::max(most_unrecorded, sick.value("unrecorded_runs", 0));
        const auto progress = server.get(path).json()["progress"];
        // Every run has been tried against the full disk (none queued or running
        // but those no worker holds), or none can be claimed any more.
        const int undefined = progress["runs_running"].get<int>() - sick["busy_workers"].get<int>();
        return health.status == 503 && sick["busy_workers"] == 0 &&
               (progress["runs_queued"] == 0 || sick["database"] != "ok") &&
               undefined == sick["unrecorded_runs"].get<int>();
      },
      120s))
      << sick.dump();
  EXPECT_EQ(server.get(path).status, 200);  // reads still answer
  EXPECT_NE(sick["status"], "ok");
  EXPECT_NE(sick["database"].get<std::string>() + sick.value("cause", ""), "ok");
  const auto before = server.get(path).json()["progress"];
  std::printf(
      "[ measure  ] disk full after %zu filler bytes: %d runs failed, %d queued, %d running "
      "(%d unrecorded at most), health %s\n",
      filled, before["runs_failed"].get<int>(), before["runs_queued"].get<int>(),
      before["runs_running"].get<int>(), most_unrecorded, sick.dump().c_str());

  // Space returns: the same process brings every run to an end.
  std::filesystem::remove(dir.file("disk/filler"));
  ASSERT_TRUE(disk.resize("64m"));
  const auto experiment = wait_for_experiment(server, id, 180s);
  const auto runs = server.get(path + "/runs").json()["runs"];
  ASSERT_EQ(runs.size(), 8u);
  int failed = 0, succeeded = 0;
  for (const auto& summary : runs) {
    const auto run = server.get("/api/runs/" + summary["id"].dump()).json();
    SCOPED_TRACE(run.dump());
    if (run["status"] == "succeeded") {
      ++succeeded;
      continue;
    }
    ASSERT_EQ(run["status"], "failed");
    ++failed;
    EXPECT_NE(run["error"].get<std::string>().find("full"), std::string::npos);
  }
  std::printf("[ measure  ] after space returned: %d succeeded, %d failed (disk full), status %s\n",
              succeeded, failed, experiment["status"].get<std::string>().c_str());
  EXPECT_EQ(succeeded + failed, 8);
  EXPECT_GT(failed, 0);
  EXPECT_EQ(server.get("/api/health").json()["unrecorded_runs"], 0);
  // The refusals are in the log. Traces are stored in batches while a run runs,
  // so the full disk meets a run either while it runs (the run fails:
  // event=run_failed with the store's error) or when its outcome is stored
  // (event=run_store_failed); which one depends on timing.
  {
    std::istringstream log(server.log());
    int refusals_logged = 0;
    for (std::string line; std::getline(log, line);)
      refusals_logged += line.find("event=run_store_failed") != std::string::npos ||
                         (line.find("event=run_failed") != std::string::npos &&
                          line.find("full") != std::string::npos);
    EXPECT_GE(refusals_logged, failed) << server.log();
  }

  const json light = {{"scenario", "world1"}, {"robot_counts", {2}},       {"runs_per_count", 2},
                      {"duration_s", 20},     {"checkpoints_s", {10, 20}}, {"seed", 4},
                      {"trace_interval_s", 2}};
  const auto again = server.post("/api/experiments", light);
  ASSERT_EQ(again.status, 201) << again.body;
  const auto again_id = again.json()["id"].get<std::int64_t>();
  ASSERT_EQ(wait_for_experiment(server, again_id)["status"], "succeeded");
  expect_each_run_succeeded_once(server, again_id, 2);
  const auto well = server.get("/api/health");
  EXPECT_EQ(well.status, 200) << well.body;
  EXPECT_EQ(well.json()["database"], "ok");
  EXPECT_EQ(well.json()["unrecorded_runs"], 0);
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), 0) << server.log();
  EXPECT_EQ(sqlite_integrity(db), "ok\n");
}

}  // namespace
}  // namespace endoswarm::test
