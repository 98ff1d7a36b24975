// `endoswarm reproduce` through the real executable (and a real gnuplot): a
// tiny study writes a report with every finding, the statistics and figures
// that exist beside it; and `--controller fsm` on run gives glandless results.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "cli/run_process.hpp"
#include "endoswarm/sim/findings.hpp"

namespace {

namespace fs = std::filesystem;
using endoswarm::test::run_process;

fs::path temp_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() /
                   ("endoswarm_cli_reproduce_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CliReproduce, WritesTheReportWithFindingsTablesAndFigures) {
  const auto dir = temp_dir("out");
  const auto report = dir / "doc" / "reproduction.md";
  const auto r =
      run_process({ENDOSWARM_EXE, "reproduce", "--runs", "2", "--robots", "1,2", "--duration", "20",
                   "--threads", "2", "--ablation-robots", "2", "--out",
                   (dir / "doc" / "reproduction").string(), "--report", report.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string md = read(report);
  // Every finding the library knows, by its statement, with a verdict, in the
  // main study's table (the study's one checkpoint, 20 s, is early and late).
  endoswarm::sim::StudySummary no_study;
  no_study.checkpoints_s = {20};
  endoswarm::sim::FindingOptions thresholds;
  thresholds.early_s = thresholds.late_s = 20;
  const auto findings = endoswarm::sim::evaluate_findings(no_study, thresholds);
  EXPECT_EQ(findings.size(), 15u);
  const auto main_study = md.substr(0, md.find("## Ablation"));
  const auto verdict_of = [&](const std::string& statement) -> std::string {
    const auto cell = "| " + statement + " | **";
    const auto at = main_study.find(cell);
    if (at == std::string::npos) return "missing";
    const auto from = at + cell.size();
    return main_study.substr(from, main_study.find("**", from) - from);
  };
  for (const auto& finding : findings)
    EXPECT_THAT(verdict_of(finding.statement),
                ::testing::AnyOf("HOLDS", "DOES NOT HOLD", "NOT EVALUATED"))
        << finding.id << ": " << finding.statement;
  // No five robots in this study: the findings about five robots are not evaluated.
  for (const char* id :
       {"level_out_300", "drop_1200", "five_best_1200", "five_smallest_iqr_1200",
        "five_smallest_iqr_per_robot_1200", "interference_after_five", "blocking_after_five"}) {
    const auto it = std::find_if(findings.begin(), findings.end(),
                                 [&](const auto& f) { return f.id == id; });
    ASSERT_NE(it, findings.end()) << id;
    EXPECT_EQ(verdict_of(it->statement), "NOT EVALUATED") << id;
  }
  // The paper's claims carry its words; the seeds are stated, none a tuning seed.
  EXPECT_NE(md.find("“Both the graphs show a strong positive correlation"), std::string::npos);
  EXPECT_NE(md.find("Tuning seeds (the parameters were tuned or judged on these while they were "
                    "chosen; nothing here is judged on them): 1–32. Test seeds (every verdict "
                    "below): 1001."),
            std::string::npos);
  // The sections: main study, ablation (11 behaviours + constant hormones), FSM, world2.
  for (const char* needle :
       {"## world1, neural-endocrine", "### The paper's claims", "### The project's own checks",
        "## Add-on ablation", "| `bin_seen_through_walls` |",
        "| **all** | every add-on at the paper's reading |", "## Ablation", "| seek_bin |",
        "| hormones constant |", "## world1, FSM baseline", "## world2, neural-endocrine",
        "## Side by side", "## Parameters"})
    EXPECT_NE(md.find(needle), std::string::npos) << needle;
  // The statistics table has one row per robot count (one checkpoint: 20 s).
  EXPECT_NE(md.find("| 1 | 20 | 2 | "), std::string::npos);
  EXPECT_NE(md.find("| 2 | 20 | 2 | "), std::string::npos);
  // Figures: relative links from the report's folder, each an SVG gnuplot drew.
  const std::regex link(R"(!\[[^\]]*\]\(([^)]+\.svg)\))");
  int figures = 0;
  for (std::sregex_iterator it(md.begin(), md.end(), link), end; it != end; ++it) {
    const std::string target = (*it)[1];
    EXPECT_EQ(target.rfind("reproduction/", 0), 0u) << target;
    const auto svg = read(report.parent_path() / target);
    EXPECT_NE(svg.find("<svg"), std::string::npos) << target;
    ++figures;
  }
  EXPECT_EQ(figures, 2 + 1 + 2 + 2);  // fig4, fig5 per study; the ablation
  fs::remove_all(dir);
}

TEST(CliReproduce, JudgesTheFindingsOnOtherSeedsAndTheAblationAtTheFirstCheckpoint) {
  const auto dir = temp_dir("seeds");
  const auto r = run_process(
      {ENDOSWARM_EXE, "reproduce", "--runs",        "1",           "--robots",          "1,2",
       "--duration",  "320",       "--threads",     "2",           "--ablation-robots", "2",
       "--world2",    "none",      "--no-baseline", "--no-addons", "--check-seeds",     "1002-1003",
       "--out",       dir.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("seed 1002: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("seed 1003: "), std::string::npos) << r.out;
  const std::string md = read(dir / "report.md");
  EXPECT_NE(md.find("### The findings on other seeds"), std::string::npos);
  EXPECT_NE(md.find("| finding | seed 1001 | 1002 | 1003 | holds on | pooled | in a 1-run study |"),
            std::string::npos);
  // Fifteen claims and checks, one row each, judged on three seeds and on their runs pooled.
  const std::regex row(
      R"(\| `[a-z_0-9]+`( \(paper\))? \| [^\n]* \| [0-3] of 3 \| (✓|✗|–) \| [0-9]+% \|)");
  EXPECT_EQ(std::distance(std::sregex_iterator(md.begin(), md.end(), row), std::sregex_iterator()),
            15);
  EXPECT_NE(md.find(" of 30 verdicts on the paper's claims hold, and "), std::string::npos);
  EXPECT_NE(md.find(" of 15 on the project's checks."), std::string::npos);
  // Without five robots five_best_1200 is not evaluated on any seed.
  EXPECT_NE(md.find("| `five_best_1200` (paper) | – | – | – | 0 of 3 | – | 0% |"),
            std::string::npos);
  EXPECT_NE(r.out.find("all seeds pooled: "), std::string::npos) << r.out;
  // The ablation has its medians at 300 s as well as at 320 s.
  EXPECT_NE(md.find("| median at 300 s | Δ |"), std::string::npos);
  const std::regex full(R"(\| full model \| nothing \|( [0-9.]+ \|){5} – \| – \| [0-9.]+ \| – \|)");
  EXPECT_TRUE(std::regex_search(md, full)) << md.substr(md.find("## Ablation"), 800);
  fs::remove_all(dir);
}

// The pooled verdicts are judged on the union of the seeds' runs: their medians
// are those of the same runs taken from `endoswarm sweep` on each seed.
TEST(CliReproduce, PoolsTheRunsOfEverySeedIntoOneStudy) {
  const auto dir = temp_dir("pooled");
  const auto r = run_process({ENDOSWARM_EXE,
                              "reproduce",
                              "--runs",
                              "2",
                              "--robots",
                              "1-5",
                              "--duration",
                              "300",
                              "--threads",
                              "2",
                              "--world2",
                              "none",
                              "--no-ablation",
                              "--no-baseline",
                              "--no-addons",
                              "--check-seeds",
                              "1002-1003",
                              "--resample-runs",
                              "4",
                              "--out",
                              dir.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string md = read(dir / "report.md");
  const auto section = md.find("### The findings on all these runs pooled");
  ASSERT_NE(section, std::string::npos);
  const std::string pooled = md.substr(section, md.find("\n### ", section + 1) - section);
  EXPECT_NE(pooled.find("6 runs per robot count"), std::string::npos) << pooled;
  EXPECT_NE(pooled.find("1000 studies of 4 runs per count"), std::string::npos) << pooled;
  EXPECT_NE(md.find("| holds on | pooled | in a 4-run study |"), std::string::npos);
  EXPECT_NE(r.out.find("in a study of 4 runs per count, resampled: rise_300 holds "),
            std::string::npos)
      << r.out;

  std::map<int, std::vector<double>> collected;  // robots -> collected at 300 s, all seeds
  for (const char* seed : {"1001", "1002", "1003"}) {
    const auto s =
        run_process({ENDOSWARM_EXE, "sweep", "--scenario", "world1", "--robots", "1-5", "--runs",
                     "2", "--duration", "300", "--seed", seed, "--threads", "2", "--json"});
    ASSERT_EQ(s.status, 0) << s.err;
    const auto sweep = nlohmann::json::parse(s.out);
    for (const auto& count : sweep.at("results"))
      for (const auto& run : count.at("runs"))
        collected[count.at("robots").get<int>()].push_back(run.at("collected").at(0));
  }
  std::smatch m;
  const std::regex medians(
      R"(rises strongly[^\n]*; medians 1: ([0-9.]+), 2: ([0-9.]+), 3: ([0-9.]+), 4: ([0-9.]+), 5: ([0-9.]+))");
  ASSERT_TRUE(std::regex_search(pooled, m, medians)) << pooled;
  for (int n = 1; n <= 5; ++n) {
    auto v = collected[n];
    ASSERT_EQ(v.size(), 6u);
    std::sort(v.begin(), v.end());
    EXPECT_NEAR(std::stod(m[n].str()), (v[2] + v[3]) / 2, 0.005) << n << " robots";
  }
  fs::remove_all(dir);
}

TEST(CliReproduce, BadInputExitsTwo) {
  const auto dir = temp_dir("bad");
  for (const auto& args : std::vector<std::vector<std::string>>{{"--runs", "0"},
                                                                {"--controller", "pid"},
                                                                {"--world2", "nosuch"},
                                                                {"--robots", "0-3"},
                                                                {"--check-seeds", "two"},
                                                                {"--check-seeds", "3-1"},
                                                                {"--resample-runs", "0"},
                                                                {"--resample-runs", "1001"},
                                                                {"--tuning-seeds", "x"},
                                                                {"--seed", "7"},
                                                                {"--check-seeds", "1002,32"},
                                                                {"--tuning-seeds", "1001"}}) {
    std::vector<std::string> argv{ENDOSWARM_EXE, "reproduce", "--out", dir.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_process(argv);
    EXPECT_EQ(r.status, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find(args[0]), std::string::npos) << r.err;
  }
  fs::remove_all(dir);
}

TEST(CliReproduce, RefusesToJudgeOnTheSeedsTheParametersWereTunedOn) {
  const auto dir = temp_dir("tuning");
  const std::vector<std::string> tiny = {"--runs",        "1",
                                         "--robots",      "1",
                                         "--duration",    "5",
                                         "--world2",      "none",
                                         "--no-ablation", "--no-baseline",
                                         "--no-addons",   "--out",
                                         dir.string()};
  auto argv = std::vector<std::string>{ENDOSWARM_EXE, "reproduce", "--check-seeds", "1002,7"};
  argv.insert(argv.end(), tiny.begin(), tiny.end());
  const auto refused = run_process(argv);
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_NE(refused.err.find("--check-seeds: study seed 7 is a tuning seed (listed in "
                             "provenance.tuned_on_study_seeds of controller/params/default.json)"),
            std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(dir / "report.md"));
  // A parameter file whose provenance lists no seeds may be judged on seed 7.
  auto params = nlohmann::json::parse(
      read(fs::path(ENDOSWARM_SOURCE_DIR) / "controller/params/default.json"));
  params.erase("provenance");
  fs::create_directories(dir);
  const auto file = dir / "untuned.json";
  std::ofstream(file) << params.dump();
  argv = {ENDOSWARM_EXE, "reproduce", "--seed", "7", "--params", file.string()};
  argv.insert(argv.end(), tiny.begin(), tiny.end());
  const auto judged = run_process(argv);
  EXPECT_EQ(judged.status, 0) << judged.err;
  EXPECT_NE(read(dir / "report.md").find("nothing here is judged on them): none declared."),
            std::string::npos);
  fs::remove_all(dir);
}

TEST(CliRun, FsmControllerRunsWithoutGlands) {
  const auto r = run_process({ENDOSWARM_EXE, "run", "--scenario", "world1", "--robots", "3",
                              "--duration", "30", "--controller", "fsm"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["glands"].empty());
  EXPECT_TRUE(j["metrics"]["mean_concentration"].empty());
  EXPECT_GT(j["metrics"]["distance_m"].get<double>(), 0.0);
  const auto ne = run_process(
      {ENDOSWARM_EXE, "run", "--scenario", "world1", "--robots", "3", "--duration", "30"});
  ASSERT_EQ(ne.status, 0) << ne.err;
  EXPECT_EQ(nlohmann::json::parse(ne.out)["glands"].size(), 6u);
}

}  // namespace
