// `endoswarm run` and `endoswarm sweep` through the real executable: outputs,
// CSV files, determinism across thread counts, and status 2 with one clear
// message for each kind of bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/run_process.hpp"

namespace {

using endoswarm::test::run_process;

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("endoswarm_cli_run_" + std::to_string(getpid()) + "_" + name))
      .string();
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void expect_usage_error(const std::vector<std::string>& args, const std::string& needle) {
  std::vector<std::string> argv{ENDOSWARM_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto r = run_process(argv);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliRun, PrintsOneJsonObjectAndWritesCsv) {
  const auto trace = temp_path("trace.csv"), events = temp_path("events.csv");
  const auto r =
      run_process({ENDOSWARM_EXE, "run", "--scenario", "world1", "--robots", "2", "--duration",
                   "20", "--seed", "7", "--checkpoints", "10,20", "--trace-csv", trace,
                   "--trace-interval", "0.1", "--events-csv", events});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["scenario"], "world1");
  EXPECT_EQ(j["robots"], 2);
  EXPECT_EQ(j["seed"], 7);
  EXPECT_EQ(j["duration_s"], 20.0);
  ASSERT_EQ(j["checkpoints"].size(), 2u);
  EXPECT_EQ(j["checkpoints"][1]["t_s"], 20.0);
  EXPECT_EQ(j["checkpoints"][1]["per_robot"].size(), 2u);
  EXPECT_TRUE(j["metrics"].contains("collected"));
  EXPECT_GT(j["real_time_factor"].get<double>(), 0);
  const auto rows = lines_of(trace);
  ASSERT_EQ(rows.size(), 1u + 2u * 201u);  // header, then t = 0, 0.1, ..., 20 for each robot
  EXPECT_EQ(
      rows[0].rfind(
          "t_s,robot,x_m,y_m,theta_rad,speed_mps,battery,carrying,beacon,crashed,behaviour,a_", 0),
      0u)
      << rows[0];
  EXPECT_NE(rows[0].find(",c_"), std::string::npos);
  EXPECT_EQ(rows.back().rfind("20,1,", 0), 0u) << rows.back();
  EXPECT_EQ(lines_of(events).at(0), "t_s,robot,event,success");
  // The same flags give the same output (apart from wall-clock fields).
  const auto again = run_process({ENDOSWARM_EXE, "run", "--scenario", "world1", "--robots", "2",
                                  "--duration", "20", "--seed", "7", "--checkpoints", "10,20"});
  auto a = j, b = nlohmann::json::parse(again.out);
  for (auto* x : {&a, &b}) x->erase("wall_s"), x->erase("real_time_factor");
  EXPECT_EQ(a, b);
  std::filesystem::remove(trace);
  std::filesystem::remove(events);
}

TEST(CliRun, ScenarioFromAFile) {
  const auto path = temp_path("scenario.json");
  const auto world1 =
      run_process({ENDOSWARM_EXE, "run", "--scenario", "world1", "--duration", "1"});
  ASSERT_EQ(world1.status, 0) << world1.err;
  std::ofstream(path) << R"({"name": "broken", "arena": {"width_m": -3}})";
  const auto r = run_process({ENDOSWARM_EXE, "run", "--scenario", path, "--duration", "1"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/arena/width_m"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/bins"), std::string::npos) << r.err;
  std::filesystem::remove(path);
  expect_usage_error({"run", "--scenario", temp_path("missing.json")}, "does not exist");
  expect_usage_error({"run", "--scenario", "/tmp"}, "is not a regular file");
}

TEST(CliRun, BadInputExitsTwoWithOneMessage) {
  expect_usage_error({"run"}, "--scenario");
  expect_usage_error({"run", "--scenario", "world9"}, "unknown scenario 'world9'");
  expect_usage_error({"run", "--scenario", "world1", "--robots", "0"}, "--robots");
  expect_usage_error({"run", "--scenario", "world1", "--robots", "1001"}, "--robots");
  expect_usage_error({"run", "--scenario", "world1", "--robots", "five"}, "--robots");
  expect_usage_error({"run", "--scenario", "world1", "--duration", "0"}, "--duration");
  expect_usage_error({"run", "--scenario", "world1", "--duration", "86401"}, "--duration");
  expect_usage_error(
      {"run", "--scenario", "world1", "--duration", "1200", "--checkpoints", "300,1500"},
      "--checkpoints");
  expect_usage_error({"run", "--scenario", "world1", "--checkpoints", "3x"}, "--checkpoints");
  expect_usage_error({"run", "--scenario", "world1", "--robots", "9"}, "start places");
  expect_usage_error({"run", "--scenario", "world1", "--frobnicate"}, "--frobnicate");
  expect_usage_error({"run", "--scenario", "world1", "--params", temp_path("none.json")},
                     "--params");
}

TEST(CliRun, InvalidParamsFileExitsTwo) {
  const auto path = temp_path("params.json");
  std::ofstream(path) << R"({"glands": 3})";
  expect_usage_error({"run", "--scenario", "world1", "--params", path}, "parameter file");
  std::ofstream(path) << "{not json";
  expect_usage_error({"run", "--scenario", "world1", "--params", path}, "not valid JSON");
  std::filesystem::remove(path);
}

nlohmann::json sweep(const std::string& threads) {
  const auto r = run_process({ENDOSWARM_EXE, "sweep", "--scenario", "world1", "--robots", "1-2",
                              "--runs", "3", "--duration", "30", "--checkpoints", "10,30", "--seed",
                              "5", "--threads", threads, "--json"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "no progress line when stderr is not a terminal: " << r.err;
  auto j = nlohmann::json::parse(r.out);
  j.erase("wall_s");
  j.erase("real_time_factor");
  return j;
}

TEST(CliSweep, SameStatisticsOnOneAndTwoThreadsAndRunsRerunAlone) {
  const auto one = sweep("1");
  EXPECT_EQ(one, sweep("2"));
  ASSERT_EQ(one["results"].size(), 2u);
  const auto& group = one["results"][1];
  EXPECT_EQ(group["robots"], 2);
  ASSERT_EQ(group["checkpoints"].size(), 2u);
  const auto& total = group["checkpoints"][1]["collected"];
  for (const char* key : {"n", "min", "q1", "median", "q3", "max", "outliers"})
    EXPECT_TRUE(total.contains(key)) << key;
  EXPECT_EQ(total["n"], 3);
  EXPECT_TRUE(group["checkpoints"][1].contains("per_robot"));
  ASSERT_EQ(group["runs"].size(), 3u);
  // Any run of the sweep, rerun alone with its seed, collects the same.
  const auto& run = group["runs"][2];
  const auto alone =
      run_process({ENDOSWARM_EXE, "run", "--scenario", "world1", "--robots", "2", "--duration",
                   "30", "--checkpoints", "10,30", "--seed", run["seed"].dump()});
  ASSERT_EQ(alone.status, 0) << alone.err;
  const auto a = nlohmann::json::parse(alone.out);
  EXPECT_EQ(a["checkpoints"][0]["collected"], run["collected"][0]);
  EXPECT_EQ(a["checkpoints"][1]["collected"], run["collected"][1]);
  EXPECT_EQ(a["metrics"]["crashes"], run["crashes"]);
}

TEST(CliSweep, TableAndCsv) {
  auto r = run_process({ENDOSWARM_EXE, "sweep", "--scenario", "world1", "--robots", "1,2", "--runs",
                        "2", "--duration", "5", "--threads", "2"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("median"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("run seeds"), std::string::npos) << r.out;
  r = run_process({ENDOSWARM_EXE, "sweep", "--scenario", "world1", "--robots", "1,2", "--runs", "2",
                   "--duration", "5", "--csv"});
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header, "robots,t_s,measure,n,min,q1,median,q3,max,outliers,seeds");
  int rows = 0;
  for (std::string line; std::getline(lines, line);) ++rows;
  EXPECT_EQ(rows, 4);  // 2 robot counts x 1 checkpoint x (collected, per_robot)
}

TEST(CliSweep, BadInputExitsTwo) {
  expect_usage_error({"sweep", "--scenario", "world1", "--robots", "0-3"}, "--robots");
  expect_usage_error({"sweep", "--scenario", "world1", "--robots", "1-1001"}, "--robots");
  expect_usage_error({"sweep", "--scenario", "world1", "--runs", "0"}, "--runs");
  expect_usage_error({"sweep", "--scenario", "world1", "--duration", "-5"}, "--duration");
  expect_usage_error({"sweep", "--scenario", "world1", "--duration", "100", "--checkpoints", "300"},
                     "--checkpoints");
  expect_usage_error({"sweep", "--scenario", "world1", "--threads", "-1"}, "--threads");
  expect_usage_error({"sweep", "--scenario", "world1", "--json", "--csv"}, "--csv");
  expect_usage_error({"sweep", "--scenario", "nowhere"}, "unknown scenario");
}

}  // namespace
