// parse_experiment_request, called directly: a request normalised (sorted,
// without repeats, defaults filled in), every problem reported at once with its
// pointer, the limits it is held to, the simulator's own checks per robot count,
// the stored JSON read back, and the runs an experiment expands into.
#include "service/experiment_config.hpp"

#include <gmock/gmock.h>

#include <set>

#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::service {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

json minimal_experiment_request() {
  return {{"scenario", "world1"},
          {"robot_counts", {1, 2}},
          {"runs_per_count", 1},
          {"duration_s", 10},
          {"checkpoints_s", {10}}};
}

// The problems parse_experiment_request reports for `body`, or none.
std::vector<Problem> problems_of(const json& body, const ExperimentLimits& limits = {}) {
  try {
    parse_experiment_request(body, limits);
  } catch (const ValidationError& error) {
    return error.problems();
  }
  return {};
}

TEST(ExperimentConfig, IsNormalisedWithDefaultsFilledIn) {
  auto body = minimal_experiment_request();
  body["robot_counts"] = {3, 1, 2};
  body["runs_per_count"] = 2;
  body["checkpoints_s"] = {10, 2.5, 10, 5};
  body["name"] = "";
  body["seed"] = nullptr;
  const auto config = parse_experiment_request(body);
  EXPECT_EQ(config.name, "experiment");
  EXPECT_EQ(config.scenario, "world1");
  EXPECT_EQ(config.robot_counts, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(config.checkpoints_s, (std::vector<double>{2.5, 5, 10}));
  EXPECT_EQ(config.duration_s, 10.0);
  EXPECT_EQ(config.seed, 1u);
  EXPECT_EQ(config.trace_interval_s, 0.0);
  EXPECT_EQ(config.speed, 0.0);
  EXPECT_TRUE(config.params.is_null());
  EXPECT_EQ(config.run_count(), 6u);
}

TEST(ExperimentConfig, ReportsEveryProblemAtOnceWithItsPointer) {
  auto body = minimal_experiment_request();
  body["robot_counts"] = {2, 2};
  body["runs_per_count"] = 1.5;
  body["checkpoints_s"] = {0, 11};
  body["trace_interval_s"] = 0.05;
  body["colour"] = "blue";
  EXPECT_EQ(problems_of(body),
            (std::vector<Problem>{
                {"/colour", "is not a field of an experiment"},
                {"/robot_counts", "must not repeat a robot count"},
                {"/runs_per_count", "must be a whole number"},
                {"/checkpoints_s/0", "must be after the start (> 0 s)"},
                {"/checkpoints_s/1", "must be within the duration (10.0 s)"},
                {"/trace_interval_s", "must be 0 (no trace) or at least 0.1 (one control tick)"},
            }));
  EXPECT_EQ(problems_of(json::array({1})),
            (std::vector<Problem>{{"", "the request body must be a JSON object"}}));
}

TEST(ExperimentConfig, HoldsEachExperimentToItsLimits) {
  ExperimentLimits limits;
  limits.max_robots = 4;
  auto body = minimal_experiment_request();
  body["robot_counts"] = {1, 5};
  EXPECT_EQ(problems_of(body, limits),
            (std::vector<Problem>{{"/robot_counts/1", "must be from 1 to 4"}}));

  limits = {};
  limits.max_runs = 3;
  body = minimal_experiment_request();
  body["runs_per_count"] = 2;
  EXPECT_EQ(problems_of(body, limits),
            (std::vector<Problem>{
                {"/runs_per_count", "the experiment would have 4 runs; at most 3 are allowed"}}));

  // Robots 1 + 2 for 10 s: 30 robot-seconds, and 60 trace rows at 0.5 s.
  limits = {};
  limits.max_robot_seconds = 20;
  limits.max_trace_rows = 50;
  body = minimal_experiment_request();
  body["trace_interval_s"] = 0.5;
  EXPECT_EQ(problems_of(body, limits),
            (std::vector<Problem>{
                {"/duration_s",
                 "the experiment would simulate 30.0 robot-seconds (robots x runs x "
                 "duration_s); the per-experiment budget is 20.0"},
                {"/trace_interval_s",
                 "the experiment would store 60.0 trace rows; at most 50.0 are allowed (use a "
                 "longer interval)"}}));
  limits.max_robot_seconds = 30;
  limits.max_trace_rows = 60;
  EXPECT_TRUE(problems_of(body, limits).empty());
}

TEST(ExperimentConfig, ARobotCountBeyondTheStartPlacesIsNamedByItsIndex) {
  // world1 starts robots in 3 m x 1.5 m at 0.7 m spacing: 4 x 2 places.
  const int start_places = 8;
  auto body = minimal_experiment_request();
  body["robot_counts"] = {start_places + 1, 1, start_places};
  const auto problems = problems_of(body);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "/robot_counts/2");  // sorted: 1, start_places, start_places + 1
  EXPECT_THAT(problems[0].message,
              HasSubstr("has start places for " + std::to_string(start_places)));
}

TEST(ExperimentConfig, KeepsValidParamsAndNamesBadOnesUnderParams) {
  auto body = minimal_experiment_request();
  body["params"] = {{"approach", {{"slow_m", 0.25}}}};
  EXPECT_EQ(parse_experiment_request(body).params, body["params"]);
  body["params"] = {{"approach", {{"slow_m", "slow"}}}};
  const auto problems = problems_of(body);
  ASSERT_FALSE(problems.empty());
  for (const auto& problem : problems) EXPECT_EQ(problem.path.rfind("/params/approach", 0), 0u);
}

TEST(ExperimentConfig, StoredJsonReadsBackAsTheSameConfiguration) {
  auto body = minimal_experiment_request();
  body["name"] = "sweep";
  body["seed"] = 9007199254740992LL;
  body["trace_interval_s"] = 0.5;
  body["speed"] = 4;
  body["params"] = {{"approach", {{"slow_m", 0.25}}}};
  const auto config = parse_experiment_request(body);
  const auto stored = to_json(config);
  EXPECT_EQ(stored["seed"], 9007199254740992ULL);
  const auto read_back = config_from_json(json::parse(stored.dump()));
  EXPECT_EQ(to_json(read_back), stored);
  EXPECT_EQ(read_back.name, "sweep");
  EXPECT_EQ(read_back.seed, 9007199254740992ULL);
  EXPECT_EQ(read_back.speed, 4.0);

  // What older versions stored without the optional fields reads as their defaults.
  const auto minimal = config_from_json(minimal_experiment_request());
  EXPECT_EQ(minimal.name, "experiment");
  EXPECT_EQ(minimal.seed, 1u);
  EXPECT_EQ(minimal.trace_interval_s, 0.0);
  EXPECT_TRUE(minimal.params.is_null());
}

TEST(ExperimentConfig, ExpandsIntoOneRunPerCountAndRepetitionWithItsOwnSeed) {
  auto body = minimal_experiment_request();
  body["robot_counts"] = {3, 1};
  body["runs_per_count"] = 2;
  body["seed"] = 7;
  const auto runs = expand_runs(parse_experiment_request(body));
  ASSERT_EQ(runs.size(), 4u);
  std::set<std::uint64_t> seeds;
  const int expected[4][2] = {{1, 0}, {1, 1}, {3, 0}, {3, 1}};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].robots, expected[i][0]);
    EXPECT_EQ(runs[i].repetition, expected[i][1]);
    EXPECT_EQ(runs[i].seed,
              sim::run_seed(7, std::uint32_t(expected[i][0]), std::uint32_t(expected[i][1])));
    seeds.insert(runs[i].seed);
  }
  EXPECT_EQ(seeds.size(), 4u);
}

}  // namespace
}  // namespace endoswarm::service
