#include "store/store.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <thread>

#include "store/temp_dir.hpp"

namespace endoswarm::store {
namespace {

using endoswarm::test::TempDir;

std::vector<NewRun> runs_for(std::initializer_list<int> robot_counts, int repetitions) {
  std::vector<NewRun> runs;
  for (int robots : robot_counts)
    for (int r = 0; r < repetitions; ++r)
      runs.push_back({robots, r, std::uint64_t(robots * 100 + r)});
  return runs;
}

RunOutput output_with(int collected) {
  RunOutput output;
  output.checkpoints = {{60.0, collected / 2, "[1,0]"}, {120.0, collected, "[2,1]"}};
  output.events = {{1.5, 0, "pickup", true}, {3.25, 1, "drop", false}};
  output.metrics_json = R"({"collected":)" + std::to_string(collected) + "}";
  output.gland_names_json = R"(["energy","load"])";
  output.world_json = R"({"arena":{}})";
  output.wall_s = 0.5;
  output.simulated_s = 120;
  return output;
}

class StoreTest : public ::testing::Test {
 protected:
  TempDir dir;
  std::string path = dir.file("endoswarm.sqlite");
  Store store{path};
};

TEST_F(StoreTest, CreatesAnExperimentWithAllItsRunsQueued) {
  const auto id =
      store.create_experiment("sweep", R"({"scenario":"world1"})", runs_for({1, 3}, 2), 1000.0);
  const auto experiment = store.experiment(id);
  ASSERT_TRUE(experiment);
  EXPECT_EQ(experiment->name, "sweep");
  EXPECT_EQ(experiment->status, RunStatus::queued);
  EXPECT_EQ(experiment->runs_total, 4);
  EXPECT_EQ(experiment->runs_queued, 4);
  const auto runs = store.runs_of(id);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].robots, 1);
  EXPECT_EQ(runs[3].robots, 3);
  EXPECT_EQ(runs[3].seed, 301u);
  EXPECT_EQ(store.queue_stats().queued, 4);
  EXPECT_FALSE(store.experiment(id + 1));
}

// Experiments take turns (the fair queue; see the claim-order tests below).
TEST_F(StoreTest, ClaimsEachRunOnceTakingTurnsAcrossExperiments) {
  const auto first = store.create_experiment("a", "{}", runs_for({2}, 2), 1.0);
  const auto second = store.create_experiment("b", "{}", runs_for({1}, 1), 2.0);
  const auto r1 = store.claim_next_run(3.0);
  const auto r2 = store.claim_next_run(3.0);
  const auto r3 = store.claim_next_run(3.0);
  ASSERT_TRUE(r1 && r2 && r3);
  EXPECT_EQ(r1->run.experiment_id, first);
  EXPECT_EQ(r2->run.experiment_id, second);
  EXPECT_EQ(r3->run.experiment_id, first);
  EXPECT_NE(r1->run.id, r3->run.id);
  EXPECT_EQ(r1->experiment_config_json, "{}");
  EXPECT_EQ(r1->run.status, RunStatus::running);
  EXPECT_EQ(r1->run.attempts, 1);
  EXPECT_FALSE(store.claim_next_run(3.0));
  EXPECT_EQ(store.experiment(first)->status, RunStatus::running);
  EXPECT_EQ(store.queue_stats().running, 3);
}

TEST_F(StoreTest, SucceededRunsCarryAllTheirResultsAndFinishTheExperiment) {
  const auto id = store.create_experiment("a", "{}", runs_for({2}, 2), 1.0);
  const auto a = store.claim_next_run(2.0);
  const auto b = store.claim_next_run(2.0);
  store.finish_run_succeeded(a->run.id, output_with(6), 3.0);
  EXPECT_EQ(store.experiment(id)->status, RunStatus::running);
  store.finish_run_succeeded(b->run.id, output_with(8), 4.0);
  const auto experiment = store.experiment(id);
  EXPECT_EQ(experiment->status, RunStatus::succeeded);
  EXPECT_EQ(experiment->runs_succeeded, 2);
  ASSERT_TRUE(experiment->finished_at);
  EXPECT_DOUBLE_EQ(*experiment->finished_at, 4.0);
  EXPECT_DOUBLE_EQ(*experiment->mean_run_wall_s, 0.5);

  const auto run = store.run(b->run.id);
  EXPECT_EQ(run->status, RunStatus::succeeded);
  EXPECT_DOUBLE_EQ(run->progress, 1.0);
  EXPECT_EQ(*run->metrics_json, R"({"collected":8})");
  const auto checkpoints = store.checkpoints(b->run.id);
  ASSERT_EQ(checkpoints.size(), 2u);
  EXPECT_EQ(checkpoints[1].collected, 8);
  EXPECT_EQ(checkpoints[1].per_robot_json, "[2,1]");
  const auto events = store.events(b->run.id);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].kind, "drop");
  EXPECT_FALSE(events[1].success);
  EXPECT_EQ(*store.run_world(b->run.id), R"({"arena":{}})");
  const auto all = store.experiment_checkpoints(id);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[3].checkpoint.collected, 8);
}

TEST_F(StoreTest, AFailedRunFailsTheExperiment) {
  const auto id = store.create_experiment("a", "{}", runs_for({1}, 1), 1.0);
  const auto a = store.claim_next_run(2.0);
  store.finish_run_failed(a->run.id, "boom", 3.0);
  EXPECT_EQ(store.experiment(id)->status, RunStatus::failed);
  EXPECT_EQ(*store.run(a->run.id)->error, "boom");
}

TEST_F(StoreTest, TracesAreWrittenInBatchesAndFiltered) {
  store.create_experiment("a", "{}", runs_for({2}, 1), 1.0);
  const auto run = store.claim_next_run(2.0);
  std::vector<TraceRowData> rows;
  for (int step = 0; step < 50; ++step)
    for (int robot = 0; robot < 2; ++robot) {
      TraceRowData row;
      row.t_s = step * 0.5;
      row.robot = robot;
      row.x_m = step + robot * 0.25;
      row.beacon = step % 3 == 0;
      row.crashed = robot == 1 && step >= 40;
      row.behaviour = "networks";
      row.activation = {0.1, 0.2};
      row.concentration = {1.0 / 3.0, 2.5};
      rows.push_back(row);
    }
  store.write_traces(run->run.id, rows, 7);
  std::vector<TraceRowData> read;
  store.for_each_trace(run->run.id, {}, [&](const TraceRowData& row) { read.push_back(row); });
  ASSERT_EQ(read.size(), 100u);
  EXPECT_EQ(read[3].robot, 1);
  EXPECT_DOUBLE_EQ(read[3].t_s, 0.5);
  EXPECT_EQ(read[3].concentration, (std::vector<double>{1.0 / 3.0, 2.5}));
  // The flags come back as written: beacon every third sample, robot 1 crashed from t = 20 s.
  int beacons = 0, crashed = 0;
  for (const auto& row : read) beacons += row.beacon, crashed += row.crashed;
  EXPECT_EQ(beacons, 2 * 17);
  EXPECT_EQ(crashed, 10);
  EXPECT_TRUE(read[81].crashed);  // t = 20 s, robot 1
  EXPECT_FALSE(read[80].crashed);
  EXPECT_FALSE(read[79].crashed);
  read.clear();
  store.for_each_trace(run->run.id, {1, 2.0, 3.0},
                       [&](const TraceRowData& row) { read.push_back(row); });
  ASSERT_EQ(read.size(), 3u);  // t = 2.0, 2.5, 3.0 for robot 1
  EXPECT_DOUBLE_EQ(read.front().x_m, 4.25);
}

TEST_F(StoreTest, TraceRowsComeBackInTimeAndRobotOrderTheLastOfEqualKeysKept) {
  store.create_experiment("a", "{}", runs_for({3}, 1), 1.0);
  const auto run = store.claim_next_run(2.0);
  const auto row = [](double t_s, int robot, double x_m) {
    TraceRowData data;
    data.t_s = t_s;
    data.robot = robot;
    data.x_m = x_m;
    data.behaviour = "networks";
    return data;
  };
  // Out of order, with (1.0, robot 2) twice: the later one wins, as it did when
  // every row was an INSERT OR REPLACE of its own.
  const std::vector<TraceRowData> rows = {row(1.0, 2, 1), row(0.0, 1, 2), row(1.0, 0, 3),
                                          row(0.0, 0, 4), row(1.0, 2, 5), row(0.5, 2, 6)};
  store.write_traces(run->run.id, rows, 2);
  std::vector<std::pair<double, int>> keys;
  std::vector<double> xs;
  store.for_each_trace(run->run.id, {}, [&](const TraceRowData& read) {
    keys.emplace_back(read.t_s, read.robot);
    xs.push_back(read.x_m);
  });
  EXPECT_EQ(keys, (std::vector<std::pair<double, int>>{
                      {0.0, 0}, {0.0, 1}, {0.5, 2}, {1.0, 0}, {1.0, 2}}));
  EXPECT_EQ(xs, (std::vector<double>{4, 2, 6, 3, 5}));
  // A sample written again replaces the earlier one.
  store.write_traces(run->run.id, std::vector<TraceRowData>{row(0.5, 1, 7)});
  int at_half = 0;
  store.for_each_trace(run->run.id, {std::nullopt, 0.5, 0.5}, [&](const TraceRowData& read) {
    ++at_half;
    EXPECT_EQ(read.robot, 1);
    EXPECT_EQ(read.x_m, 7);
  });
  EXPECT_EQ(at_half, 1);
}

TEST_F(StoreTest, CancelStopsQueuedRunsAndReportsRunningOnes) {
  const auto id = store.create_experiment("a", "{}", runs_for({1}, 3), 1.0);
  const auto running = store.claim_next_run(2.0);
  const auto result = store.cancel_experiment(id, 3.0);
  EXPECT_EQ(result.outcome, CancelOutcome::cancelled);
  ASSERT_EQ(result.running_run_ids.size(), 1u);
  EXPECT_EQ(result.running_run_ids[0], running->run.id);
  EXPECT_EQ(store.experiment(id)->runs_cancelled, 2);
  EXPECT_EQ(store.experiment(id)->status, RunStatus::running);
  EXPECT_FALSE(store.claim_next_run(4.0));
  store.finish_run_cancelled(running->run.id, 5.0);
  EXPECT_EQ(store.experiment(id)->status, RunStatus::cancelled);
  EXPECT_EQ(store.cancel_experiment(id, 6.0).outcome, CancelOutcome::already_finished);
  EXPECT_EQ(store.cancel_experiment(id + 10, 6.0).outcome, CancelOutcome::not_found);
}

TEST_F(StoreTest, DeleteRefusesRunningExperimentsAndRemovesEverythingElse) {
  const auto id = store.create_experiment("a", "{}", runs_for({1}, 1), 1.0);
  const auto run = store.claim_next_run(2.0);
  EXPECT_EQ(store.delete_experiment(id), DeleteOutcome::still_running);
  store.write_traces(run->run.id, std::vector<TraceRowData>(1));
  store.finish_run_succeeded(run->run.id, output_with(2), 3.0);
  EXPECT_EQ(store.delete_experiment(id), DeleteOutcome::deleted);
  EXPECT_EQ(store.delete_experiment(id), DeleteOutcome::not_found);
  EXPECT_FALSE(store.run(run->run.id));
  int traces = 0;
  store.for_each_trace(run->run.id, {}, [&](const TraceRowData&) { ++traces; });
  EXPECT_EQ(traces, 0);
  EXPECT_TRUE(store.checkpoints(run->run.id).empty());
  // Ids are never reused after a delete.
  EXPECT_GT(store.create_experiment("b", "{}", runs_for({1}, 1), 4.0), id);
}

TEST_F(StoreTest, RequeuesRunsLeftRunningAndDropsTheirPartialTraces) {
  store.create_experiment("a", "{}", runs_for({1}, 2), 1.0);
  const auto run = store.claim_next_run(2.0);
  store.write_traces(run->run.id, std::vector<TraceRowData>(3));
  const auto recovered = store.recover_abandoned_runs(3, 2.5);
  EXPECT_EQ(recovered.requeued, 1);
  EXPECT_EQ(recovered.failed, 0);
  const auto again = store.run(run->run.id);
  EXPECT_EQ(again->status, RunStatus::queued);
  int traces = 0;
  store.for_each_trace(run->run.id, {}, [&](const TraceRowData&) { ++traces; });
  EXPECT_EQ(traces, 0);
  const auto reclaimed = store.claim_next_run(3.0);
  EXPECT_EQ(reclaimed->run.id, run->run.id);
  EXPECT_EQ(reclaimed->run.attempts, 2);
}

TEST_F(StoreTest, ARunThatKeepsCrashingTheServerIsFailedAndItsExperimentGoesOn) {
  const auto id = store.create_experiment("a", "{}", runs_for({1}, 2), 1.0);
  const auto poison = store.claim_next_run(2.0)->run.id;
  // Two crashes with the run in hand: requeued each time.
  for (int crash = 1; crash <= 2; ++crash) {
    const auto recovered = store.recover_abandoned_runs(3, 2.0 + crash);
    EXPECT_EQ(recovered.requeued, 1);
    EXPECT_EQ(recovered.failed, 0);
    ASSERT_EQ(store.claim_next_run(3.0 + crash)->run.id, poison);
  }
  // The third: failed with the count, and the other run is claimed next.
  const auto third = store.recover_abandoned_runs(3, 6.0);
  EXPECT_EQ(third.requeued, 0);
  EXPECT_EQ(third.failed, 1);
  const auto failed = store.run(poison);
  EXPECT_EQ(failed->status, RunStatus::failed);
  EXPECT_EQ(failed->error,
            "crashed the server 3 times (it was running when the process died); not tried again");
  EXPECT_EQ(failed->attempts, 3);
  const auto next = store.claim_next_run(7.0);
  ASSERT_TRUE(next);
  EXPECT_NE(next->run.id, poison);
  store.finish_run_succeeded(next->run.id, output_with(2), 8.0);
  EXPECT_EQ(store.experiment(id)->status, RunStatus::failed);  // one run failed, none left
  // Nothing is left running: a later start changes nothing.
  const auto later = store.recover_abandoned_runs(3, 9.0);
  EXPECT_EQ(later.requeued + later.failed, 0);
}

TEST_F(StoreTest, ListsNewestFirstWithCursorAndStatusFilter) {
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 5; ++i)
    ids.push_back(store.create_experiment("e", "{}", runs_for({1}, 1), i));
  const auto page = store.list_experiments(2, std::nullopt, std::nullopt);
  ASSERT_EQ(page.size(), 2u);
  EXPECT_EQ(page[0].id, ids[4]);
  EXPECT_EQ(page[1].id, ids[3]);
  const auto next = store.list_experiments(10, page[1].id, std::nullopt);
  ASSERT_EQ(next.size(), 3u);
  EXPECT_EQ(next[0].id, ids[2]);
  store.claim_next_run(9.0);
  const auto running = store.list_experiments(10, std::nullopt, RunStatus::running);
  ASSERT_EQ(running.size(), 1u);
  EXPECT_EQ(running[0].id, ids[0]);
}

TEST_F(StoreTest, ConcurrentClaimsHandOutEveryRunExactlyOnce) {
  store.create_experiment("a", "{}", runs_for({1, 2, 3, 4}, 25), 1.0);
  std::mutex mutex;
  std::vector<std::int64_t> claimed;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      while (const auto run = store.claim_next_run(2.0)) {
        store.finish_run_succeeded(run->run.id, output_with(1), 3.0);
        std::lock_guard lock(mutex);
        claimed.push_back(run->run.id);
      }
    });
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(claimed.size(), 100u);
  EXPECT_EQ(std::set<std::int64_t>(claimed.begin(), claimed.end()).size(), 100u);
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST(StoreFile, ReopensWithEverythingKept) {
  TempDir dir;
  const auto path = dir.file("db.sqlite");
  std::int64_t id = 0;
  {
    Store store(path);
    id = store.create_experiment("kept", "{}", runs_for({1}, 1), 1.0);
  }
  Store store(path);
  EXPECT_EQ(store.experiment(id)->name, "kept");
}

// The fair queue (issue 22 point 5, migration 0006): claim order, not time.
TEST_F(StoreTest, AOneRunExperimentSubmittedAfterA200RunOneIsClaimedNext) {
  const auto large =
      store.create_experiment("large", R"({"duration_s":10})", runs_for({1}, 200), 1000.0);
  const auto first = store.claim_next_run(1001.0);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->run.experiment_id, large);
  store.finish_run_succeeded(first->run.id, output_with(1), 1002.0);
  const auto small =
      store.create_experiment("small", R"({"duration_s":10})", runs_for({1}, 1), 1003.0);
  const auto next = store.claim_next_run(1004.0);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->run.experiment_id, small);
  EXPECT_EQ(store.experiment(large)->runs_queued, 199);
  EXPECT_EQ(store.claim_next_run(1005.0)->run.experiment_id, large);
}

TEST_F(StoreTest, ExperimentsTakeTurnsOneRunEachInTheirOwnOrder) {
  const auto a = store.create_experiment("a", "{}", runs_for({1, 2, 3}, 1), 1000.0);
  const auto b = store.create_experiment("b", "{}", runs_for({4, 5, 6}, 1), 1000.0);
  const auto c = store.create_experiment("c", "{}", runs_for({7, 8}, 1), 1000.0);
  std::vector<std::pair<std::int64_t, int>> claimed;
  while (const auto run = store.claim_next_run(1001.0))
    claimed.emplace_back(run->run.experiment_id, run->run.robots);
  const std::vector<std::pair<std::int64_t, int>> expected = {
      {a, 1}, {b, 4}, {c, 7}, {a, 2}, {b, 5}, {c, 8}, {a, 3}, {b, 6}};
  EXPECT_EQ(claimed, expected);
}

TEST_F(StoreTest, HigherPriorityExperimentsAreClaimedFirst) {
  const auto normal = store.create_experiment("normal", "{}", runs_for({1, 2}, 1), 1000.0);
  const auto urgent = store.create_experiment("urgent", "{}", runs_for({3, 4}, 1), 1001.0, 5);
  const auto later = store.create_experiment("later", "{}", runs_for({5}, 1), 1002.0, -1);
  std::vector<std::int64_t> order;
  while (const auto run = store.claim_next_run(1003.0)) order.push_back(run->run.experiment_id);
  EXPECT_EQ(order, (std::vector<std::int64_t>{urgent, urgent, normal, normal, later}));
}

TEST_F(StoreTest, AServerBudgetCountsQueuedAndRunningWorkAndRefusesBeyondIt) {
  // 2 runs of 3 robots for 100 s: 600 robot-seconds held.
  const auto held =
      store.create_experiment("held", R"({"duration_s":100})", runs_for({3}, 2), 1000.0);
  EXPECT_DOUBLE_EQ(store.held_robot_seconds(), 600.0);
  try {
    store.create_experiment("refused", R"({"duration_s":100})", runs_for({5}, 1), 1001.0, 0,
                            WorkBudget{1000.0, 500.0});
    ADD_FAILURE() << "no WorkBudgetExceeded";
  } catch (const WorkBudgetExceeded& e) {
    EXPECT_DOUBLE_EQ(e.held_robot_seconds, 600.0);
    EXPECT_DOUBLE_EQ(e.budget.max_robot_seconds, 1000.0);
  }
  EXPECT_EQ(store.list_experiments(10, {}, {}).size(), 1u);
  store.create_experiment("fits", R"({"duration_s":100})", runs_for({4}, 1), 1002.0, 0,
                          WorkBudget{1000.0, 400.0});
  EXPECT_DOUBLE_EQ(store.held_robot_seconds(), 1000.0);
  // Running work still counts; finished work does not.
  const auto run = store.claim_next_run(1003.0);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->run.experiment_id, held);
  EXPECT_DOUBLE_EQ(store.held_robot_seconds(), 1000.0);
  store.finish_run_succeeded(run->run.id, output_with(1), 1004.0);
  EXPECT_DOUBLE_EQ(store.held_robot_seconds(), 700.0);
}

}  // namespace
}  // namespace endoswarm::store
