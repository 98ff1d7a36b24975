// Sweeps beyond one machine through the real executable: `endoswarm plan`, one
// `endoswarm run --plan` process per array index (two at a time, some killed
// with SIGKILL and retried), `endoswarm collect` giving exactly the statistics
// of `endoswarm sweep` with the same seed, collect's reports of missing,
// duplicated, foreign and corrupted results, and `collect --into` loading the
// results into a real `endoswarm serve` child.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "cli/run_process.hpp"
#include "cli/server_process.hpp"
#include "sanitized_build.hpp"
#include "store/temp_dir.hpp"

extern char** environ;

namespace endoswarm::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

// A child with stdout discarded and stderr in `stderr_path`, for a test to kill.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& stderr_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// CPU ticks (user + system) the process used so far, from /proc/PID/stat.
long cpu_ticks(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto paren = stat.rfind(')');
  if (paren == std::string::npos) return 0;
  std::istringstream fields(stat.substr(paren + 2));
  std::string field;
  long utime = 0, stime = 0;
  for (int i = 3; fields >> field; ++i) {
    if (i == 14) utime = std::stol(field);
    if (i == 15) {
      stime = std::stol(field);
      break;
    }
  }
  return utime + stime;
}

int wait_status(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Whole-run statistics without the wall-clock fields, which differ by nature.
json without_timing(json report) {
  report.erase("wall_s");
  report.erase("real_time_factor");
  return report;
}

TEST(Cluster, ArrayWithKilledAndRetriedTasksCollectsToTheSweep) {
  TempDir dir;
  const auto plan = dir.file("plan.json"), out = dir.file("results");
  const std::vector<std::string> sweep_flags = {"--scenario", "world1", "--robots",      "1,2",
                                                "--runs",     "3",      "--duration",    "300",
                                                "--seed",     "11",     "--checkpoints", "150,300"};
  auto args = sweep_flags;
  args.insert(args.begin(), "plan");
  args.insert(args.end(), {"--out", plan});
  const auto planned = endoswarm(args);
  ASSERT_EQ(planned.status, 0) << planned.err;
  EXPECT_EQ(planned.out.rfind("6 runs", 0), 0u) << planned.out;
  const auto plan_id = json::parse(read_bytes(plan))["id"].get<std::string>();
  ASSERT_EQ(plan_id.size(), 16u);

  const auto task = [&](const std::string& index) {
    return std::vector<std::string>{ENDOSWARM_EXE, "run", "--plan", plan,
                                    "--index",     index, "--out",  out};
  };
  // Indices 1 and 4 are killed mid-run first (paced at 10x real time, a
  // 300 s run needs 30 s of wall time; the kill comes once the task has said
  // it started the run and has computed for a while since).
  for (const std::string index : {"1", "4"}) {
    auto argv = task(index);
    argv.insert(argv.end(), {"--speed", "10", "--trace"});
    const auto task_log = dir.file("task-" + index + ".log");
    const pid_t pid = spawn_logged(argv, task_log);
    ASSERT_GT(pid, 0);
    const auto started = "run " + index + " of plan " + plan_id + ": started";
    ASSERT_TRUE(eventually(
        [&] { return read_bytes(task_log).find(started) != std::string::npos; }, 30s))
        << read_bytes(task_log);
    const long ticks_at_start = cpu_ticks(pid);
    EXPECT_TRUE(eventually([&] { return cpu_ticks(pid) > ticks_at_start; }, 30s));
    kill(pid, SIGKILL);
    EXPECT_EQ(wait_status(pid), 128 + SIGKILL);
    // Killed mid-run: neither its result nor its trace, whole or partial.
    for (const auto& entry : fs::directory_iterator(out))
      EXPECT_EQ(entry.path().filename().string().find("run-" + index), std::string::npos)
          << entry.path();
  }
  // What a killed attempt leaves where files cannot be unnamed (a network file
  // system): hidden temporaries, which the next attempt at that index removes.
  for (const char* name : {"/.run-0.trace.csv.4242.tmp", "/.run-0.json.4243.tmp"})
    std::ofstream(out + name) << "partial";
  // Then every index in its own process, two at a time; index 0 runs twice
  // (a retried task replaces its own file).
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"0", "1"}, {"2", "3"}, {"4", "5"}, {"0", "5"}};
  for (const auto& [a, b] : pairs) {
    ProcessResult ra, rb;
    std::thread other([&, b = b] { rb = run_process(task(b)); });
    ra = run_process(task(a));
    other.join();
    ASSERT_EQ(ra.status, 0) << ra.err;
    ASSERT_EQ(rb.status, 0) << rb.err;
  }
  int files = 0;
  for (const auto& entry : fs::directory_iterator(out)) {
    ++files;
    EXPECT_NE(entry.path().filename().string().front(), '.') << "a temporary file was left";
  }
  EXPECT_EQ(files, 6);
  const auto run3 = json::parse(read_bytes(out + "/run-3.json"));
  EXPECT_EQ(run3["plan_id"], plan_id);
  EXPECT_EQ(run3["plan_index"], 3);
  EXPECT_EQ(run3["robots"], 2);
  EXPECT_TRUE(run3["metrics"].contains("collected"));

  const auto collected = endoswarm({"collect", "--plan", plan, out, "--json"});
  ASSERT_EQ(collected.status, 0) << collected.err;
  args = sweep_flags;
  args.insert(args.begin(), "sweep");
  args.insert(args.end(), {"--threads", "2", "--json"});
  const auto swept = endoswarm(args);
  ASSERT_EQ(swept.status, 0) << swept.err;
  const auto c = json::parse(collected.out), s = json::parse(swept.out);
  EXPECT_EQ(without_timing(c), without_timing(s));
  ASSERT_EQ(c["results"].size(), 2u);
  EXPECT_EQ(c["results"][1]["runs"][0]["seed"], run3["seed"]);

  // The CSV has no timing at all: byte for byte the same.
  const auto collected_csv = endoswarm({"collect", "--plan", plan, out, "--csv"});
  args.back() = "--csv";
  const auto swept_csv = endoswarm(args);
  ASSERT_EQ(collected_csv.status, 0) << collected_csv.err;
  EXPECT_EQ(collected_csv.out, swept_csv.out);
  EXPECT_EQ(std::count(collected_csv.out.begin(), collected_csv.out.end(), '\n'), 1 + 2 * 2 * 2);
}

// A small finished plan in `dir`: 3 runs of world1 with one robot.
std::string small_plan(const TempDir& dir, const std::string& out) {
  const auto plan = dir.file("plan.json");
  const auto planned = endoswarm({"plan", "--scenario", "world1", "--robots", "1", "--runs", "3",
                                  "--duration", "10", "--seed", "3", "--out", plan});
  EXPECT_EQ(planned.status, 0) << planned.err;
  const auto ran = endoswarm({"run", "--plan", plan, "--shard", "0/1", "--out", out});
  EXPECT_EQ(ran.status, 0) << ran.err;
  return plan;
}

TEST(Cluster, CollectListsMissingDuplicatedForeignAndCorruptedResults) {
  TempDir dir;
  const auto out = dir.file("results");
  const auto plan = small_plan(dir, out);
  ASSERT_EQ(endoswarm({"collect", "--plan", plan, out}).status, 0);

  fs::copy_file(out + "/run-1.json", out + "/run-1-copy.json");
  fs::remove(out + "/run-2.json");
  std::ofstream(out + "/run-7.json") << "{\"plan_id\": \"abc\", trunc";
  auto foreign = json::parse(read_bytes(out + "/run-0.json"));
  foreign["plan_id"] = "0123456789abcdef";
  std::ofstream(out + "/other.json") << foreign.dump();
  std::ofstream(out + "/.run-2.json.999.tmp") << "{";  // a killed task's leftover: ignored

  const auto r = endoswarm({"collect", "--plan", plan, out});
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  for (const std::string needle :
       {"missing 1: 2", "duplicated: run 1 in run-1-copy.json, run-1.json", "corrupted: run-7.json",
        "foreign: other.json (plan 0123456789abcdef)"})
    EXPECT_NE(r.err.find(needle), std::string::npos) << needle << " not in:\n" << r.err;
  EXPECT_EQ(r.err.find(".run-2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("resubmit the missing runs: sbatch --array=0-0 sweep.sbatch"),
            std::string::npos)
      << r.err;

  // With --json the report is on stdout too, for scripts (collect.sbatch).
  const auto j = endoswarm({"collect", "--plan", plan, out, "--json"});
  EXPECT_EQ(j.status, 2);
  const auto report = json::parse(j.out);
  EXPECT_EQ(report["complete"], false);
  EXPECT_EQ(report["runs"], 3);
  EXPECT_EQ(report["missing"], json({2}));
  EXPECT_EQ(report["missing_ranges"], "2");
  EXPECT_EQ(report["resubmit"], "sbatch --array=0-0 sweep.sbatch " + plan + " " + out + " 2");
  EXPECT_EQ(report["duplicated"].size(), 1u);
  EXPECT_EQ(report["corrupted"].size(), 1u);
  EXPECT_EQ(report["foreign"].size(), 1u);

  // A result edited to claim another run's seed no longer matches its plan.
  fs::remove(out + "/run-1-copy.json");
  fs::remove(out + "/run-7.json");
  fs::remove(out + "/other.json");
  auto edited = json::parse(read_bytes(out + "/run-1.json"));
  edited["plan_index"] = 2;
  std::ofstream(out + "/run-2.json") << edited.dump();
  const auto m = endoswarm({"collect", "--plan", plan, out});
  EXPECT_EQ(m.status, 2);
  EXPECT_NE(m.err.find("mismatched: run-2.json (run 2: seed is not"), std::string::npos) << m.err;
}

// Runs resubmitted for traced results are rerun traced too: the resubmit line
// hands sweep.sbatch the same flags, so an import does not refuse the reruns.
TEST(Cluster, TheResubmitLineOfTracedResultsAsksForTheSameFiles) {
  TempDir dir;
  const auto out = dir.file("results");
  const auto plan = dir.file("plan.json");
  ASSERT_EQ(endoswarm({"plan", "--scenario", "world1", "--robots", "1", "--runs", "2", "--duration",
                       "5", "--seed", "3", "--out", plan})
                .status,
            0);
  const auto ran =
      endoswarm({"run", "--plan", plan, "--shard", "0/1", "--trace", "--events", "--out", out});
  ASSERT_EQ(ran.status, 0) << ran.err;
  for (const char* suffix : {".json", ".trace.csv", ".events.csv"})
    fs::remove(out + "/run-1" + suffix);
  const auto j = endoswarm({"collect", "--plan", plan, out, "--json"});
  EXPECT_EQ(j.status, 2);
  EXPECT_EQ(json::parse(j.out)["resubmit"],
            "ENDOSWARM_RUN_ARGS='--trace --events' sbatch --array=0-0 sweep.sbatch " + plan + " " +
                out + " 1");
  fs::remove(out + "/run-0.events.csv");
  EXPECT_EQ(
      json::parse(endoswarm({"collect", "--plan", plan, out, "--json"}).out)["resubmit"],
      "ENDOSWARM_RUN_ARGS=--trace sbatch --array=0-0 sweep.sbatch " + plan + " " + out + " 1");
}

TEST(Cluster, BadIndicesPlansAndFlagsExit2) {
  TempDir dir;
  const auto out = dir.file("results");
  const auto plan = small_plan(dir, out);
  const auto expect_usage = [](const ProcessResult& r, const std::string& needle) {
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
  };
  for (const std::string index : {"3", "-1", "1x", " 1", "99999999999999999999"})
    expect_usage(endoswarm({"run", "--plan", plan, "--index", index, "--out", out}),
                 "--index: '" + index + "' is not an index of the plan, which has 3 runs");
  expect_usage(endoswarm({"run", "--plan", plan, "--out", out}), "SLURM_ARRAY_TASK_ID");
  expect_usage(endoswarm({"run", "--plan", plan, "--shard", "2/2", "--out", out}), "--shard");
  expect_usage(endoswarm({"run", "--plan", plan, "--index", "0", "--out", plan}),
               "is not a directory");
  expect_usage(endoswarm({"run", "--plan", plan, "--index", "0", "--robots", "3", "--out", out}),
               "--plan excludes --robots");
  expect_usage(endoswarm({"run", "--index", "0"}), "--index requires --plan");

  // The engines' variables, read strictly.
  setenv("SLURM_ARRAY_TASK_ID", "3", 1);
  expect_usage(endoswarm({"run", "--plan", plan, "--out", out}),
               "SLURM_ARRAY_TASK_ID: '3' is not an index");
  setenv("SLURM_ARRAY_TASK_ID", "+1", 1);
  expect_usage(endoswarm({"run", "--plan", plan, "--out", out}), "SLURM_ARRAY_TASK_ID: '+1'");
  unsetenv("SLURM_ARRAY_TASK_ID");
  setenv("JOB_COMPLETION_INDEX", "2", 1);
  fs::remove(out + "/run-2.json");
  const auto indexed = endoswarm({"run", "--plan", plan, "--out", out, "--trace", "--events"});
  unsetenv("JOB_COMPLETION_INDEX");
  EXPECT_EQ(indexed.status, 0) << indexed.err;
  EXPECT_EQ(json::parse(read_bytes(out + "/run-2.json"))["plan_index"], 2);
  // The trace (one robot, t = 0, 0.1, ..., 10 s) and the events beside it, as `endoswarm run`
  // writes them.
  const auto trace = read_bytes(out + "/run-2.trace.csv");
  EXPECT_EQ(trace.rfind("t_s,robot,x_m,y_m,theta_rad,speed_mps,battery,carrying,", 0), 0u);
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 1 + 101);
  EXPECT_EQ(read_bytes(out + "/run-2.events.csv").rfind("t_s,robot,event,success\n", 0), 0u);

  // A plan edited after `endoswarm plan` (here: a seed) is refused by its id.
  auto edited = json::parse(read_bytes(plan));
  edited["seed"] = 4;
  for (std::size_t i = 0; i < 3; ++i)
    edited["runs"][i]["seed"] =
        json::parse(read_bytes(out + "/run-" + std::to_string(i) + ".json"))["seed"];
  std::ofstream(dir.file("edited.json")) << edited.dump();
  expect_usage(endoswarm({"collect", "--plan", dir.file("edited.json"), out}), "/runs/0");
  edited = json::parse(read_bytes(plan));
  edited["name"] = "renamed";
  std::ofstream(dir.file("edited.json")) << edited.dump();
  expect_usage(endoswarm({"run", "--plan", dir.file("edited.json"), "--index", "0", "--out", out}),
               "/id: is ");
  std::ofstream(dir.file("broken.json")) << "{\"format\": \"endoswarm-plan\"";
  expect_usage(endoswarm({"collect", "--plan", dir.file("broken.json"), out}), "--plan");

  // plan --experiment takes exactly what POST /api/experiments takes.
  std::ofstream(dir.file("experiment.json"))
      << R"({"scenario": "world1", "robot_counts": [0, 2], "runs_per_count": 2,
             "duration_s": 10, "checkpoints_s": [20], "colour": "red"})";
  const auto bad = endoswarm(
      {"plan", "--experiment", dir.file("experiment.json"), "--out", dir.file("p2.json")});
  expect_usage(bad, "/robot_counts/0");
  EXPECT_NE(bad.err.find("/checkpoints_s/0"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("/colour"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir.file("p2.json")));
  expect_usage(endoswarm({"plan", "--experiment", dir.file("experiment.json"), "--robots", "2",
                          "--out", dir.file("p2.json")}),
               "--experiment excludes --robots");
}

TEST(Cluster, ImportIntoServiceEqualsCollectedAndLocalExperiment) {
  TempDir dir;
  std::ofstream(dir.file("token")) << "s3cret\n";
  const json experiment = {{"name", "cluster import"},
                           {"scenario", "world1"},
                           {"robot_counts", {1, 2}},
                           {"runs_per_count", 2},
                           {"duration_s", 20},
                           {"checkpoints_s", {10, 20}},
                           {"seed", 5}};
  std::ofstream(dir.file("experiment.json")) << experiment.dump();
  const auto plan = dir.file("plan.json"), out = dir.file("results");
  ASSERT_EQ(endoswarm({"plan", "--experiment", dir.file("experiment.json"), "--out", plan}).status,
            0);
  for (const std::string shard : {"0/2", "1/2"})
    ASSERT_EQ(endoswarm({"run", "--plan", plan, "--shard", shard, "--out", out}).status, 0);

  ServerProcess server(
      {"--db", dir.file("db.sqlite"), "--workers", "2", "--token-file", dir.file("token")},
      dir.file("log"));
  const auto url = "http://127.0.0.1:" + std::to_string(server.port());
  const auto refused = endoswarm({"collect", "--plan", plan, out, "--into", url});
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_NE(refused.err.find("(401)"), std::string::npos) << refused.err;

  const auto r = endoswarm(
      {"collect", "--plan", plan, out, "--json", "--into", url, "--token-file", dir.file("token")});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto collected = json::parse(r.out);
  const auto at = r.err.find("imported as experiment ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const auto id = std::stoll(r.err.substr(at + 23));
  const auto imported = server.get("/api/experiments/" + std::to_string(id)).json();
  EXPECT_EQ(imported["status"], "succeeded");
  EXPECT_EQ(imported["name"], "cluster import");
  EXPECT_EQ(imported["progress"]["runs_succeeded"], 4);
  ASSERT_EQ(imported["statistics"].size(), 4u);  // 2 robot counts x 2 checkpoints
  std::size_t k = 0;
  for (const auto& group : collected["results"])
    for (const auto& checkpoint : group["checkpoints"]) {
      const auto& s = imported["statistics"][k++];
      EXPECT_EQ(s["robots"], group["robots"]);
      EXPECT_EQ(s["t_s"], checkpoint["t_s"]);
      EXPECT_EQ(s["collected"], checkpoint["collected"]);
      EXPECT_EQ(s["collected_per_robot"], checkpoint["per_robot"]);
    }
  // Every run as if it had run in the service: its checkpoints and metrics.
  const auto runs = server.get("/api/experiments/" + std::to_string(id) + "/runs").json()["runs"];
  ASSERT_EQ(runs.size(), 4u);
  const auto run = server.get("/api/runs/" + runs[3]["id"].dump()).json();
  const auto file = json::parse(read_bytes(out + "/run-3.json"));
  EXPECT_EQ(run["status"], "succeeded");
  EXPECT_EQ(run["seed"], file["seed"]);
  EXPECT_EQ(run["metrics"], file["metrics"]);
  EXPECT_EQ(run["checkpoints"], file["checkpoints"]);

  // The same experiment run by the service itself has the same statistics.
  const auto token = "Bearer s3cret";
  const auto created = http_request(server.port(), "POST", "/api/experiments", experiment.dump(),
                                    "application/json", token);
  ASSERT_EQ(created.status, 201) << created.body;
  const auto local_id = created.json()["id"].get<std::int64_t>();
  json local;
  EXPECT_TRUE(eventually(
      [&] {
        local = server.get("/api/experiments/" + std::to_string(local_id)).json();
        return local["status"] != "queued" && local["status"] != "running";
      },
      180s));
  EXPECT_EQ(local["status"], "succeeded");
  EXPECT_EQ(local["statistics"], imported["statistics"]);

  // A bad import is a problem+json with the field it is about.
  const auto bad = http_request(
      server.port(), "POST", "/api/imports",
      json{{"plan_id", "00000000000000aa"}, {"experiment", experiment}, {"runs", json::array()}}
          .dump(),
      "application/json", token);
  EXPECT_EQ(bad.status, 422);
  EXPECT_EQ(bad.content_type, "application/problem+json");
  EXPECT_NE(bad.body.find("/runs"), std::string::npos) << bad.body;
}

// The experiments the service lists (one page is enough here).
std::size_t experiment_count(const ServerProcess& server) {
  return server.get("/api/experiments?limit=100").json()["experiments"].size();
}

std::int64_t imported_id(const std::string& err, const std::string& how) {
  const auto at = err.find(how + " experiment ");
  if (at == std::string::npos) return -1;
  return std::stoll(err.substr(at + how.size() + 12));
}

// 10,000 runs (2,000 under the sanitizers, whose JSON parsing at -O0 would make
// the test take many minutes; they check the same code paths).
TEST(Cluster, ALargePlanImportsAsOneExperimentOnce) {
  const int per_count = sanitized_build ? 400 : 2000, runs = 5 * per_count;
  TempDir dir;
  const auto plan = dir.file("plan.json"), out = dir.file("results");
  const auto planned = endoswarm({"plan", "--scenario", "world1", "--robots", "1-5", "--runs",
                                  std::to_string(per_count), "--duration", "1", "--checkpoints",
                                  "1", "--seed", "9", "--out", plan});
  ASSERT_EQ(planned.status, 0) << planned.err;
  ASSERT_EQ(planned.out.rfind(std::to_string(runs) + " runs", 0), 0u) << planned.out;
  ProcessResult other_half;
  std::thread other([&] {
    other_half = endoswarm({"run", "--plan", plan, "--shard", "1/2", "--out", out});
  });
  const auto half = endoswarm({"run", "--plan", plan, "--shard", "0/2", "--out", out});
  other.join();
  ASSERT_EQ(half.status, 0) << half.err;
  ASSERT_EQ(other_half.status, 0) << other_half.err;

  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1"}, dir.file("log"));
  const auto url = "http://127.0.0.1:" + std::to_string(server.port());
  const auto r = endoswarm({"collect", "--plan", plan, out, "--json", "--into", url});
  ASSERT_EQ(r.status, 0) << r.err;
  // collect keeps a few numbers per run and reads each file again to send it:
  // 23 MB here, where holding every result as JSON took 99 MB (about 1 GB at
  // 100,000 runs). Sanitizers inflate memory; the bound is for plain builds.
  if (!sanitized_build) {
    EXPECT_LT(r.peak_rss_kb, 64 * 1024) << "collect --into of 10,000 runs";
  }
  const auto id = imported_id(r.err, "imported as");
  ASSERT_GT(id, 0) << r.err;
  // About 1.4 KB per run: many requests of at most 768 KiB (18 for 10,000 runs).
  const std::string sent_line = "sent " + std::to_string(runs) + " runs in ";
  const auto sent = r.err.find(sent_line);
  ASSERT_NE(sent, std::string::npos) << r.err;
  EXPECT_GE(std::stoi(r.err.substr(sent + sent_line.size())), runs * 1000 / (768 * 1024)) << r.err;

  const auto imported = server.get("/api/experiments/" + std::to_string(id)).json();
  EXPECT_EQ(imported["status"], "succeeded");
  EXPECT_EQ(imported["progress"]["runs_total"], runs);
  EXPECT_EQ(imported["progress"]["runs_succeeded"], runs);
  EXPECT_EQ(imported["config"]["plan_id"], json::parse(read_bytes(plan))["id"]);
  const auto collected = json::parse(r.out);
  ASSERT_EQ(collected["results"].size(), 5u);
  ASSERT_EQ(imported["statistics"].size(), 5u);  // 5 robot counts x 1 checkpoint
  for (std::size_t k = 0; k < 5; ++k) {
    const auto& group = collected["results"][k];
    EXPECT_EQ(imported["statistics"][k]["robots"], group["robots"]);
    EXPECT_EQ(imported["statistics"][k]["collected"], group["checkpoints"][0]["collected"]);
  }

  // The same plan again: answered with the same experiment, nothing duplicated.
  const auto again = endoswarm({"collect", "--plan", plan, out, "--into", url});
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(imported_id(again.err, "already imported as"), id) << again.err;
  EXPECT_EQ(experiment_count(server), 1u);
  const auto reopened = server.post("/api/imports", json{{"plan_id", imported["config"]["plan_id"]},
                                                         {"experiment",
                                                          {{"scenario", "world1"},
                                                           {"robot_counts", {1, 2, 3, 4, 5}},
                                                           {"runs_per_count", per_count},
                                                           {"duration_s", 1},
                                                           {"checkpoints_s", {1}},
                                                           {"seed", 9}}}});
  EXPECT_EQ(reopened.status, 200) << reopened.body;
  EXPECT_EQ(reopened.location, "/api/experiments/" + std::to_string(id));
  EXPECT_EQ(experiment_count(server), 1u);
}

TEST(Cluster, ImportCarriesEventsTracesAndACustomScenario) {
  TempDir dir;
  // A scenario of our own: world1 under another name (the service does not know it).
  auto scenario = json::parse(read_bytes(std::string(ENDOSWARM_SOURCE_DIR) +
                                         "/sim/scenarios/world1.json"));
  scenario["name"] = "my-arena";
  std::ofstream(dir.file("my-arena.json")) << scenario.dump();
  const auto plan = dir.file("plan.json"), out = dir.file("results");
  ASSERT_EQ(endoswarm({"plan", "--scenario", dir.file("my-arena.json"), "--robots", "2", "--runs",
                       "2", "--duration", "30", "--checkpoints", "30", "--seed", "4",
                       "--trace-interval", "0.5", "--out", plan})
                .status,
            0);
  const auto ran =
      endoswarm({"run", "--plan", plan, "--shard", "0/1", "--trace", "--events", "--out", out});
  ASSERT_EQ(ran.status, 0) << ran.err;

  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1"}, dir.file("log"));
  const auto url = "http://127.0.0.1:" + std::to_string(server.port());
  // Small requests, so that each trace goes in several parts.
  const auto r =
      endoswarm({"collect", "--plan", plan, out, "--into", url, "--batch-bytes", "8192"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("with events and traces"), std::string::npos) << r.err;
  const auto id = imported_id(r.err, "imported as");
  ASSERT_GT(id, 0) << r.err;
  const auto experiment = server.get("/api/experiments/" + std::to_string(id)).json();
  EXPECT_EQ(experiment["config"]["scenario"], "my-arena");
  EXPECT_EQ(experiment["config"]["scenario_document"]["name"], "my-arena");
  const auto runs = server.get("/api/experiments/" + std::to_string(id) + "/runs").json()["runs"];
  ASSERT_EQ(runs.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto run_id = runs[i]["id"].dump();
    const auto trace = server.get("/api/runs/" + run_id + "/trace?format=csv");
    ASSERT_EQ(trace.status, 200) << trace.body;
    const auto file = read_bytes(out + "/run-" + std::to_string(i) + ".trace.csv");
    EXPECT_GT(std::count(file.begin(), file.end(), '\n'), 100);
    EXPECT_EQ(trace.body, file) << "run " << i;
    const auto events = server.get("/api/runs/" + run_id + "/events").json();
    const auto events_file = read_bytes(out + "/run-" + std::to_string(i) + ".events.csv");
    const auto lines = std::count(events_file.begin(), events_file.end(), '\n');
    ASSERT_TRUE(events.contains("events")) << events.dump();
    EXPECT_EQ(std::ptrdiff_t(events["events"].size()), lines - 1);
  }

  // What a client may not send: a trace out of order, a batch of an import that
  // is not open, a commit with runs missing.
  const auto opened = server.post(
      "/api/imports",
      json{{"plan_id", "0123456789abcdef"},
           {"experiment", {{"scenario", "world1"}, {"robot_counts", {1}}, {"runs_per_count", 2},
                           {"duration_s", 10}, {"checkpoints_s", {10}}, {"trace_interval_s", 1}}}});
  ASSERT_EQ(opened.status, 201) << opened.body;
  const auto session = opened.location;
  ASSERT_EQ(session.rfind("/api/imports/", 0), 0u) << session;
  const auto result = json::parse(read_bytes(out + "/run-0.json"));
  const auto early = server.post(session, json{{"commit", true}});
  EXPECT_EQ(early.status, 409) << early.body;
  EXPECT_EQ(early.json()["missing"], json({0, 1}));
  const auto foreign_run = server.post(
      session, json{{"runs", {{{"index", 0}, {"robots", 1}, {"repetition", 0}, {"seed", 1},
                               {"result", result}}}}});
  EXPECT_EQ(foreign_run.status, 422) << foreign_run.body;
  EXPECT_EQ(foreign_run.content_type, "application/problem+json");
  EXPECT_NE(foreign_run.body.find("/runs/0"), std::string::npos) << foreign_run.body;
  const auto orphan_trace =
      server.post(session, json{{"traces", {{{"index", 1}, {"csv", "t_s,robot\n"}}}}});
  EXPECT_EQ(orphan_trace.status, 422) << orphan_trace.body;
  EXPECT_NE(orphan_trace.body.find("before or with its trace"), std::string::npos)
      << orphan_trace.body;
  const auto gone = server.post("/api/imports/999", json{{"commit", true}});
  EXPECT_EQ(gone.status, 404) << gone.body;
  // Not the document's shape at all: straight to the server (a contract proxy
  // would answer it itself).
  const auto unknown =
      http_request(server.server_port(), "POST", session, json{{"rows", 1}}.dump());
  EXPECT_EQ(unknown.status, 422) << unknown.body;
  EXPECT_EQ(experiment_count(server), 1u);
}

}  // namespace
}  // namespace endoswarm::test
