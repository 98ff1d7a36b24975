// sim::ExperimentSpec: a request read by from_json and normalised (sorted,
// without repeats, defaults filled in), every problem reported at once with its
// pointer (from_json and validate), the limits it is held to, the simulator's
// own checks per robot count, the canonical JSON read back, the runs an
// experiment expands into and each run's configuration.
#include "endoswarm/sim/experiment.hpp"

#include <gmock/gmock.h>

#include <set>

#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::sim {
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

// The problems from_json reports for `body`, or none.
std::vector<Problem> problems_of(const json& body, const Limits& limits = request_limits) {
  try {
    from_json(body, limits);
  } catch (const ValidationError& error) {
    return error.problems();
  }
  return {};
}

TEST(ExperimentSpec, IsNormalisedWithDefaultsFilledIn) {
  auto body = minimal_experiment_request();
  body["robot_counts"] = {3, 1, 2};
  body["runs_per_count"] = 2;
  body["checkpoints_s"] = {10, 2.5, 10, 5};
  body["name"] = "";
  body["seed"] = nullptr;
  const auto config = from_json(body);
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

TEST(ExperimentSpec, ReportsEveryProblemAtOnceWithItsPointer) {
  auto body = minimal_experiment_request();
  body["robot_counts"] = {2, 2};
  body["runs_per_count"] = 1.5;
  body["checkpoints_s"] = {0, 11};
  body["trace_interval_s"] = 0.05;
  body["colour"] = "blue";
  EXPECT_EQ(problems_of(body),
            (std::vector<Problem>{
                {"/colour", "is not a known field"},
                {"/robot_counts", "must not repeat a robot count"},
                {"/runs_per_count", "must be a whole number (got 1.5)"},
                {"/checkpoints_s/0", "must be after the start (> 0 s)"},
                {"/checkpoints_s/1", "must be within the duration (10.0 s)"},
                {"/trace_interval_s", "must be 0 (no trace) or at least 0.1 (one control tick)"},
            }));
  EXPECT_EQ(problems_of(json::array({1})),
            (std::vector<Problem>{{"", "the request body must be a JSON object"}}));
}

TEST(ExperimentSpec, HoldsEachExperimentToItsLimits) {
  Limits limits = request_limits;
  limits.max_robots = 4;
  auto body = minimal_experiment_request();
  body["robot_counts"] = {1, 5};
  EXPECT_EQ(problems_of(body, limits),
            (std::vector<Problem>{{"/robot_counts/1", "must be from 1 to 4 (got 5)"}}));

  limits = request_limits;
  limits.max_runs = 3;
  body = minimal_experiment_request();
  body["runs_per_count"] = 2;
  EXPECT_EQ(problems_of(body, limits),
            (std::vector<Problem>{
                {"/runs_per_count", "the experiment would have 4 runs; at most 3 are allowed"}}));

  // Robots 1 + 2 for 10 s: 30 robot-seconds, and 60 trace rows at 0.5 s.
  limits = request_limits;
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

TEST(ExperimentSpec, ARobotCountBeyondTheStartPlacesIsNamedByItsIndex) {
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

TEST(ExperimentSpec, KeepsValidParamsAndNamesBadOnesUnderParams) {
  auto body = minimal_experiment_request();
  body["params"] = {{"approach", {{"slow_m", 0.25}}}};
  EXPECT_EQ(from_json(body).params, body["params"]);
  body["params"] = {{"approach", {{"slow_m", "slow"}}}};
  const auto problems = problems_of(body);
  ASSERT_FALSE(problems.empty());
  for (const auto& problem : problems) EXPECT_EQ(problem.path.rfind("/params/approach", 0), 0u);
}

TEST(ExperimentSpec, StoredJsonReadsBackAsTheSameConfiguration) {
  auto body = minimal_experiment_request();
  body["name"] = "sweep";
  body["seed"] = 9007199254740992LL;
  body["trace_interval_s"] = 0.5;
  body["speed"] = 4;
  body["params"] = {{"approach", {{"slow_m", 0.25}}}};
  const auto config = from_json(body);
  const auto stored = to_json(config);
  EXPECT_EQ(stored["seed"], 9007199254740992ULL);
  const auto read_back = from_stored_json(json::parse(stored.dump()));
  EXPECT_EQ(to_json(read_back), stored);
  EXPECT_EQ(read_back.name, "sweep");
  EXPECT_EQ(read_back.seed, 9007199254740992ULL);
  EXPECT_EQ(read_back.speed, 4.0);

  // What older versions stored without the optional fields reads as their defaults.
  const auto minimal = from_stored_json(minimal_experiment_request());
  EXPECT_EQ(minimal.name, "experiment");
  EXPECT_EQ(minimal.seed, 1u);
  EXPECT_EQ(minimal.trace_interval_s, 0.0);
  EXPECT_TRUE(minimal.params.is_null());
}

TEST(ExperimentSpec, ExpandsIntoOneRunPerCountAndRepetitionWithItsOwnSeed) {
  auto body = minimal_experiment_request();
  body["robot_counts"] = {3, 1};
  body["runs_per_count"] = 2;
  body["seed"] = 7;
  const auto runs = expand(from_json(body));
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

TEST(ExperimentSpec, ValidateReportsEveryProblemOfABuiltSpecWithItsPointer) {
  ExperimentSpec spec;
  spec.scenario = "world1";
  spec.robot_counts = {0, 2, 2000};
  spec.runs_per_count = 0;
  spec.duration_s = 10;
  spec.checkpoints_s = {5, 20};
  spec.trace_interval_s = 0.05;
  spec.speed = -1;
  spec.priority = 5000;
  EXPECT_EQ(validate(spec),
            (std::vector<Problem>{
                {"/robot_counts/0", "must be from 1 to 1000 (got 0)"},
                {"/robot_counts/2", "must be from 1 to 1000 (got 2000)"},
                {"/runs_per_count", "must be from 1 to 100000 (got 0)"},
                {"/checkpoints_s/1", "must be within the duration (10.0 s)"},
                {"/trace_interval_s", "must be 0 (no trace) or at least 0.1 (one control tick)"},
                {"/speed", "must be from 0 to 1000 (got -1)"},
                {"/priority", "must be from -1000 to 1000 (got 5000)"},
            }));

  // A valid one is valid under the defaults, but not under a request's tighter bound.
  spec = from_json(minimal_experiment_request());
  spec.runs_per_count = 5000;
  EXPECT_TRUE(validate(spec).empty());
  EXPECT_EQ(validate(spec, request_limits),
            (std::vector<Problem>{{"/runs_per_count", "must be from 1 to 1000 (got 5000)"}}));
}

TEST(ExperimentSpec, LimitsAreThoseOfAPlanAndARequestIsTighter) {
  const Limits plan;
  EXPECT_EQ(plan.max_robots, 1000);
  EXPECT_EQ(plan.max_runs_per_count, 100000);
  EXPECT_EQ(plan.max_runs, 1'000'000);
  EXPECT_EQ(plan.max_robot_seconds, 1e9);
  EXPECT_EQ(request_limits.max_runs_per_count, 1000);
  EXPECT_EQ(request_limits.max_runs, 10000);
  EXPECT_EQ(request_limits.max_robot_seconds, 1e8);
  EXPECT_EQ(request_limits.max_robots, plan.max_robots);
  EXPECT_EQ(request_limits.max_duration_s, plan.max_duration_s);
}

TEST(ExperimentSpec, ExpandsCountsOuterRepetitionsInnerWithTodaysSeeds) {
  ExperimentSpec spec;
  spec.robot_counts = {2, 5};
  spec.runs_per_count = 3;
  spec.seed = 42;
  const auto keys = expand(spec);
  ASSERT_EQ(keys.size(), 6u);
  std::size_t i = 0;
  for (const int robots : {2, 5})
    for (int repetition = 0; repetition < 3; ++repetition, ++i)
      EXPECT_EQ(keys[i], (RunKey{robots, repetition,
                                 run_seed(42, std::uint32_t(robots), std::uint32_t(repetition))}));
  // Pinned: a change of the seeds would change every stored and planned run.
  EXPECT_EQ(keys[0].seed, run_seed(42, 2, 0));
  EXPECT_LT(keys[5].seed, std::uint64_t{1} << 53);
}

TEST(ExperimentSpec, TheCanonicalJsonRoundTripsByteForByte) {
  auto body = minimal_experiment_request();
  body["robot_counts"] = {3, 1};
  body["checkpoints_s"] = {10, 2.5};
  body["trace_interval_s"] = 0.5;
  body["priority"] = -3;
  body["params"] = {{"approach", {{"slow_m", 0.25}}}};
  const auto stored = to_json(from_json(body));
  // The bytes stored experiments have (and the API echoes).
  EXPECT_EQ(stored.dump(),
            R"({"checkpoints_s":[2.5,10.0],"duration_s":10.0,"name":"experiment",)"
            R"("params":{"approach":{"slow_m":0.25}},"priority":-3,"robot_counts":[1,3],)"
            R"("runs_per_count":1,"scenario":"world1","seed":1,"speed":0.0,)"
            R"("trace_interval_s":0.5})");
  EXPECT_EQ(to_json(from_json(stored)).dump(), stored.dump());
  EXPECT_EQ(to_json(from_stored_json(stored)).dump(), stored.dump());
  EXPECT_EQ(from_json(stored).robot_counts, (std::vector<int>{1, 3}));
}

TEST(ExperimentSpec, RunConfigHasTheSpecsFieldsAndTheKeys) {
  auto body = minimal_experiment_request();
  body["duration_s"] = 30;
  body["checkpoints_s"] = {10, 30};
  body["trace_interval_s"] = 0.5;
  body["speed"] = 4;
  body["params"] = {{"approach", {{"slow_m", 0.25}}}};
  const auto spec = from_json(body);
  const auto config = run_config(spec, {2, 1, 77});
  EXPECT_EQ(config.scenario, find_builtin_scenario("world1"));
  EXPECT_EQ(config.robots, 2);
  EXPECT_EQ(config.seed, 77u);
  EXPECT_EQ(config.duration_s, 30.0);
  EXPECT_EQ(config.checkpoints_s, (std::vector<double>{10, 30}));
  EXPECT_EQ(config.trace_interval_s, 0.5);
  EXPECT_EQ(config.speed, 4.0);
  ASSERT_TRUE(config.params);
  EXPECT_EQ(controller::params_document(*config.params),
            controller::params_document(*controller::params_with_overrides(body["params"])));
  EXPECT_TRUE(sim::validate(config).empty());
  // The stored experiment gives the same run.
  const auto again = run_config(from_stored_json(to_json(spec)), {2, 1, 77});
  EXPECT_EQ(again.scenario, config.scenario);
  EXPECT_EQ(controller::params_document(*again.params),
            controller::params_document(*config.params));
  // No overrides: the defaults (null).
  EXPECT_FALSE(run_config(from_json(minimal_experiment_request()), {1, 0, 1}).params);
}

}  // namespace
}  // namespace endoswarm::sim
