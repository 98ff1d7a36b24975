// sim::run_study: every (count, repetition) once, in order, with the seeds of
// seeds.hpp, and the same results at any thread count.
#include "endoswarm/sim/sweep.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::sim {
namespace {

RunConfig base() {
  RunConfig c;
  c.scenario = find_builtin_scenario("world1");
  c.duration_s = 20;
  c.checkpoints_s = {10, 20};
  return c;
}

std::vector<StudyRun> small_study(int threads, ControllerKind controller) {
  auto config = base();
  config.controller = controller;
  StudyOptions o;
  o.threads = threads;
  return run_study(study_spec(config, {1, 3}, 3, 42), o, config.controller);
}

TEST(Study, RunsEveryCountAndRepetitionInOrderWithDerivedSeeds) {
  std::size_t progress_calls = 0;
  auto config = base();
  StudyOptions o;
  o.threads = 2;
  o.on_progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 6u);
    EXPECT_LE(done, total);
    ++progress_calls;
  };
  const auto runs = run_study(study_spec(config, {1, 3}, 3, 42), o);
  ASSERT_EQ(runs.size(), 6u);
  EXPECT_EQ(progress_calls, 6u);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const int robots = i < 3 ? 1 : 3;
    const int rep = static_cast<int>(i % 3);
    EXPECT_EQ(runs[i].robots, robots);
    EXPECT_EQ(runs[i].repetition, rep);
    EXPECT_EQ(runs[i].seed, run_seed(42, robots, rep));
    ASSERT_EQ(runs[i].checkpoints.size(), 2u);
    ASSERT_TRUE(runs[i].metrics);
    EXPECT_EQ((*runs[i].metrics)["crashes"].get<int>(), runs[i].crashes);
  }
}

TEST(Study, ResultsDoNotDependOnThreadCount) {
  for (const auto controller : {ControllerKind::neural_endocrine, ControllerKind::fsm}) {
    const auto one = small_study(1, controller), two = small_study(2, controller);
    ASSERT_EQ(one.size(), two.size());
    for (std::size_t i = 0; i < one.size(); ++i) {
      EXPECT_EQ(one[i].seed, two[i].seed);
      for (std::size_t k = 0; k < one[i].checkpoints.size(); ++k)
        EXPECT_EQ(one[i].checkpoints[k].per_robot, two[i].checkpoints[k].per_robot);
      EXPECT_EQ(one[i].metrics->dump(), two[i].metrics->dump()) << "run " << i;
    }
  }
}

TEST(Study, ARunOfTheStudyRepeatsAloneWithItsSeed) {
  const auto runs = small_study(2, ControllerKind::neural_endocrine);
  auto config = base();
  config.robots = runs[4].robots;
  config.seed = runs[4].seed;
  EXPECT_EQ(run(config).metrics().dump(), runs[4].metrics->dump());
}

TEST(Study, InvalidOptionsAreAllReportedBeforeAnythingRuns) {
  StudyOptions o;
  o.threads = 0;
  try {
    run_study(study_spec(base(), {1, 9}, 0, 1), o);  // world1 has start places for 8
    FAIL() << "expected ValidationError";
  } catch (const ValidationError& e) {
    std::vector<std::string> paths;
    for (const auto& p : e.problems()) paths.push_back(p.path);
    EXPECT_EQ(paths, (std::vector<std::string>{"/runs_per_count", "/threads", "/robot_counts/1"}));
  }
}

}  // namespace
}  // namespace endoswarm::sim
