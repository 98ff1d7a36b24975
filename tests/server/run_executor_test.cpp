// The run executor: a claimed run's sim::RunConfig, a sim::RunResult turned into
// store rows, and the simulation executor on short real runs (succeeded with
// its world and progress, cancelled, refused by the simulator).
#include "service/run_executor.hpp"

#include <gmock/gmock.h>

#include <nlohmann/json.hpp>

#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/experiment.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::service {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

// Run 41 (3 robots, seed 12345) of a short world1 experiment with `changes`.
store::ClaimedRun claimed_world1_run(const json& changes = json::object()) {
  json body = {{"scenario", "world1"}, {"robot_counts", {3}},     {"runs_per_count", 1},
               {"duration_s", 4},      {"checkpoints_s", {2, 4}}, {"trace_interval_s", 1}};
  body.update(changes);
  store::ClaimedRun claimed;
  claimed.run.id = 41;
  claimed.run.experiment_id = 5;
  claimed.run.robots = 3;
  claimed.run.seed = 12345;
  claimed.experiment_config_json = sim::to_json(sim::from_json(body)).dump();
  return claimed;
}

// Counts what a run tells its live observer.
class CountingObserver final : public sim::RunObserver {
 public:
  bool frames_wanted() const override { return false; }
  void on_world(const sim::WorldView&) override { ++worlds; }
  void on_frame(const sim::Frame&) override {}
  void on_event(const sim::Event&) override { ++events; }
  void on_progress(double fraction) override { last_progress = fraction; }
  int worlds = 0, events = 0;
  double last_progress = -1;
};

TEST(RunExecutor, RunConfigIsTheStoredExperimentWithTheRunsRobotsAndSeed) {
  const auto claimed =
      claimed_world1_run({{"speed", 2}, {"params", {{"approach", {{"slow_m", 0.25}}}}}});
  const auto config = run_config(claimed);
  ASSERT_TRUE(config.scenario);
  EXPECT_EQ(sim::scenario_name(*config.scenario), "world1");
  EXPECT_EQ(config.robots, 3);
  EXPECT_EQ(config.seed, 12345u);
  EXPECT_EQ(config.duration_s, 4.0);
  EXPECT_EQ(config.checkpoints_s, (std::vector<double>{2, 4}));
  EXPECT_EQ(config.trace_interval_s, 1.0);
  EXPECT_EQ(config.speed, 2.0);
  ASSERT_TRUE(config.params);
  EXPECT_EQ(config.params->approach.slow_m, 0.25);
  EXPECT_FALSE(run_config(claimed_world1_run()).params);
}

// A worker reads each stored experiment once: the runs of one experiment share
// its resolved spec (the parameters loaded once), another experiment's text is
// another spec, and the least recently used of more than `capacity` leaves.
TEST(RunExecutor, StoredExperimentsResolveEachExperimentOnce) {
  StoredExperiments experiments;
  const auto tuned = claimed_world1_run({{"params", {{"approach", {{"slow_m", 0.25}}}}}});
  const auto first = experiments.resolve(tuned.experiment_config_json);
  EXPECT_EQ(experiments.resolve(tuned.experiment_config_json), first);
  ASSERT_TRUE(first->params_model);
  EXPECT_EQ(first->params_model->approach.slow_m, 0.25);
  EXPECT_EQ(run_config(tuned, &experiments).params, first->params_model);
  EXPECT_EQ(run_config(tuned, &experiments).params->approach.slow_m,
            run_config(tuned).params->approach.slow_m);
  EXPECT_NE(experiments.resolve(claimed_world1_run().experiment_config_json), first);

  // `capacity` other experiments later, the first is read again.
  for (std::size_t i = 0; i < StoredExperiments::capacity; ++i)
    experiments.resolve(claimed_world1_run({{"seed", 100 + i}}).experiment_config_json);
  EXPECT_NE(experiments.resolve(tuned.experiment_config_json), first);
  // A recently used one stays: touched, then one more added.
  const auto kept = experiments.resolve(tuned.experiment_config_json);
  experiments.resolve(claimed_world1_run({{"seed", 999}}).experiment_config_json);
  EXPECT_EQ(experiments.resolve(tuned.experiment_config_json), kept);
}

TEST(RunExecutor, RunConfigRefusesAnUnknownScenario) {
  auto claimed = claimed_world1_run();
  auto stored = json::parse(claimed.experiment_config_json);
  stored["scenario"] = "world9";
  claimed.experiment_config_json = stored.dump();
  EXPECT_THROW(run_config(claimed), std::runtime_error);
}

TEST(RunExecutor, ExecutedRunTurnsEveryResultIntoRows) {
  sim::RunResult result;
  result.gland_names = {"energy", "load"};
  result.checkpoints = {{2.5, 3, {1, 2}}};
  result.events = {{1.5, 1, sim::EventKind::drop, false}};
  result.metrics_document = std::make_shared<const json>(json{{"collected", 3}});
  result.wall_s = 0.5;
  result.simulated_s = 5;
  result.trace = {{.t_s = 1,
                   .robot = 1,
                   .x_m = 0.5,
                   .battery = 0.75,
                   .beacon = true,
                   .behaviour = controller::Fap::recharge,
                   .activation = {0.1, 0.2, 0.3},
                   .concentration = {1.5, 2.5, 3.5}}};

  const auto executed = executed_run(result, R"({"arena":{}})");
  EXPECT_EQ(executed.status, ExecutedRun::Status::succeeded);
  ASSERT_EQ(executed.output.checkpoints.size(), 1u);
  EXPECT_EQ(executed.output.checkpoints[0].t_s, 2.5);
  EXPECT_EQ(executed.output.checkpoints[0].collected, 3);
  EXPECT_EQ(executed.output.checkpoints[0].per_robot_json, "[1,2]");
  ASSERT_EQ(executed.output.events.size(), 1u);
  EXPECT_EQ(executed.output.events[0].t_s, 1.5);
  EXPECT_EQ(executed.output.events[0].robot, 1);
  EXPECT_EQ(executed.output.events[0].kind, "drop");
  EXPECT_FALSE(executed.output.events[0].success);
  EXPECT_EQ(executed.output.metrics_json, R"({"collected":3})");
  EXPECT_EQ(executed.output.gland_names_json, R"(["energy","load"])");
  EXPECT_EQ(executed.output.world_json, R"({"arena":{}})");
  EXPECT_EQ(executed.output.wall_s, 0.5);
  EXPECT_EQ(executed.output.simulated_s, 5.0);
  EXPECT_EQ(json::parse(executed.output.result_json)["checkpoints"][0]["collected"], 3);
  // Gland values beyond the run's glands are not stored.
  const store::TraceRowData expected = {.t_s = 1,
                                        .robot = 1,
                                        .x_m = 0.5,
                                        .battery = 0.75,
                                        .beacon = true,
                                        .behaviour = "recharge",
                                        .activation = {0.1, 0.2},
                                        .concentration = {1.5, 2.5}};
  EXPECT_EQ(executed.traces, std::vector<store::TraceRowData>{expected});

  result.cancelled = true;
  EXPECT_EQ(executed_run(result, std::nullopt).status, ExecutedRun::Status::cancelled);
}

TEST(RunExecutor, SimulatesTheRunAndRecordsItsWorldAndProgress) {
  auto observer = std::make_shared<CountingObserver>();
  std::int64_t observed_run = 0;
  const auto execute = simulation_executor([&](const store::RunRow& run) {
    observed_run = run.id;
    return observer;
  });
  const auto claimed = claimed_world1_run();
  RunControl control;
  const auto executed = execute(claimed, control);
  ASSERT_EQ(executed.status, ExecutedRun::Status::succeeded) << executed.error;
  EXPECT_EQ(observed_run, 41);
  EXPECT_EQ(observer->worlds, 1);
  EXPECT_EQ(observer->last_progress, 1.0);
  EXPECT_EQ(control.progress.load(), 1.0);
  EXPECT_EQ(executed.output.simulated_s, 4.0);
  ASSERT_EQ(executed.output.checkpoints.size(), 2u);
  EXPECT_EQ(executed.output.checkpoints[1].t_s, 4.0);
  ASSERT_TRUE(executed.output.world_json);
  EXPECT_EQ(json::parse(*executed.output.world_json)["robots"], 3);
  // A sample of the three robots every second, each with a value per gland.
  const auto glands = json::parse(executed.output.gland_names_json).size();
  ASSERT_FALSE(executed.traces.empty());
  EXPECT_EQ(executed.traces.size() % 3, 0u);
  for (std::size_t i = 0; i < executed.traces.size(); ++i) {
    EXPECT_EQ(executed.traces[i].robot, int(i % 3));
    EXPECT_EQ(executed.traces[i].activation.size(), glands);
  }
  // Seeded: the same run again gives the same results, without an observer too.
  RunControl again;
  const auto repeated = simulation_executor()(claimed, again);
  EXPECT_EQ(repeated.output.metrics_json, executed.output.metrics_json);
  EXPECT_EQ(repeated.traces, executed.traces);
  EXPECT_EQ(again.progress.load(), 1.0);
}

// With a store to stream into (as every worker gives it), the trace goes to the
// store while the run runs, row for row what the run returns without one, and
// the run's gland names are there before it ends; nothing is held back.
TEST(RunExecutor, ATracedRunStreamsItsTraceIntoTheStore) {
  endoswarm::test::TempDir dir;
  store::Store store(dir.file("streamed.sqlite"));
  auto claimed = claimed_world1_run();
  const store::NewRun new_run{.robots = 3, .repetition = 0, .seed = 12345};
  const auto experiment = store.create_experiment("streamed", claimed.experiment_config_json,
                                                  std::span(&new_run, 1), 1.0);
  const auto stored = store.claim_next_run(2.0);
  ASSERT_TRUE(stored);
  ASSERT_EQ(stored->run.experiment_id, experiment);
  claimed.run.id = stored->run.id;

  RunControl held;
  const auto expected = simulation_executor()(claimed, held);
  ASSERT_FALSE(expected.traces.empty());

  RunControl control;
  control.trace_store = &store;
  const auto executed = simulation_executor()(claimed, control);
  ASSERT_EQ(executed.status, ExecutedRun::Status::succeeded) << executed.error;
  EXPECT_TRUE(executed.traces.empty());
  std::vector<store::TraceRowData> written;
  store.for_each_trace(claimed.run.id, {}, [&](const store::TraceRowData& row) {
    written.push_back(row);
  });
  EXPECT_EQ(written, expected.traces);
  const auto run = store.run(claimed.run.id);
  ASSERT_TRUE(run && run->gland_names_json);
  EXPECT_EQ(*run->gland_names_json, expected.output.gland_names_json);
}

TEST(RunExecutor, ACancelledRunEndsCancelled) {
  RunControl control;
  control.cancel = true;
  const auto executed = simulation_executor()(claimed_world1_run(), control);
  EXPECT_EQ(executed.status, ExecutedRun::Status::cancelled);
  EXPECT_LT(executed.output.simulated_s, 4.0);
}

TEST(RunExecutor, ARunTheSimulatorRefusesEndsFailedWithItsProblems) {
  auto claimed = claimed_world1_run();
  claimed.run.robots = 0;
  RunControl control;
  const auto executed = simulation_executor()(claimed, control);
  EXPECT_EQ(executed.status, ExecutedRun::Status::failed);
  EXPECT_THAT(executed.error, HasSubstr("/robots"));
}

}  // namespace
}  // namespace endoswarm::service
