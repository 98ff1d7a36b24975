// The worker pool on a real store: every queued run executed and its outcome
// committed (succeeded, failed, thrown), cancels before and during a run, the
// grace of stop() and the requeue after it, progress of running runs, notify()
// waking an idle worker, and after_recorded called once the outcome is stored.
#include "service/worker_pool.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>

#include "api_test_support.hpp"
#include "service/api.hpp"
#include "service/metrics.hpp"
#include "store/sqlite.hpp"

namespace endoswarm::service::testing {
namespace {

using namespace std::chrono_literals;

class WorkerPoolTest : public ::testing::Test {
 protected:
  WorkerPoolTest() { spdlog::set_level(spdlog::level::warn); }

  /// Queues an experiment of `runs` runs (robots 1, 2, ..., repetition 0) and
  /// returns their ids in order.
  std::vector<std::int64_t> queue_runs(int runs) {
    std::vector<store::NewRun> new_runs;
    for (int i = 0; i < runs; ++i) new_runs.push_back({i + 1, 0, std::uint64_t(10 + i)});
    experiment_id = store.create_experiment("pool", "{}", new_runs, store::unix_now());
    std::vector<std::int64_t> ids;
    for (const auto& run : store.runs_of(experiment_id)) ids.push_back(run.id);
    return ids;
  }
  std::string status_of(std::int64_t run_id) { return to_string(store.run(run_id)->status); }

  /// An executor that marks the run started, sets its progress to 0.25 per robot
  /// and runs until cancelled (at most 5 s), then ends cancelled.
  RunExecutor until_cancelled() {
    return [this](const store::ClaimedRun& claimed, RunControl& control) {
      control.progress = 0.25 * claimed.run.robots;
      ++started;
      wait_until([&] { return control.cancel.load(); }, 5s);
      requeue_seen = control.requeue.load();
      ExecutedRun executed = fake_run(claimed, control);
      if (control.cancel) executed.status = ExecutedRun::Status::cancelled;
      return executed;
    };
  }

  /// An executor that marks the run started and ends it (as fake_run) only once
  /// lock_the_store() has taken the database's write lock on another connection,
  /// so that storing its outcome meets that lock.
  RunExecutor ends_once_the_store_is_locked() {
    return [this](const store::ClaimedRun& claimed, RunControl& control) {
      ++started;
      wait_until([&] { return store_locked.load(); }, 10s);
      return fake_run(claimed, control);
    };
  }
  /// Waits for the run to start, then holds the write lock until the returned
  /// connection is reset: SQLite answers "database is locked" after the store's
  /// 5 s busy timeout.
  std::unique_ptr<store::Connection> lock_the_store() {
    EXPECT_TRUE(wait_until([&] { return started.load() == 1; }));
    auto blocker = std::make_unique<store::Connection>(dir.file("endoswarm.sqlite"),
                                                       store::OpenMode::read_write);
    blocker->exec("BEGIN IMMEDIATE");
    store_locked = true;
    return blocker;
  }

  endoswarm::test::TempDir dir;
  store::Store store{dir.file("endoswarm.sqlite")};
  std::int64_t experiment_id = 0;
  std::atomic<int> started{0};
  std::atomic<bool> requeue_seen{false};
  std::atomic<bool> store_locked{false};
};

TEST_F(WorkerPoolTest, ExecutesEveryQueuedRunAndCommitsItsResults) {
  const auto ids = queue_runs(3);
  WorkerPool pool(store, 2, fake_run);
  EXPECT_EQ(pool.size(), 2);
  pool.start();
  ASSERT_TRUE(wait_until([&] { return pool.finished_count() == 3; }));
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const int robots = int(i) + 1;
    EXPECT_EQ(status_of(ids[i]), "succeeded");
    const auto checkpoints = store.checkpoints(ids[i]);
    ASSERT_EQ(checkpoints.size(), 2u);
    EXPECT_EQ(checkpoints[1].collected, robots * 2 + (10 + robots - 1) % 97);
    int trace_rows = 0;
    store.for_each_trace(ids[i], {}, [&](const store::TraceRowData&) { ++trace_rows; });
    EXPECT_EQ(trace_rows, robots);
  }
  EXPECT_EQ(store.experiment(experiment_id)->status, store::RunStatus::succeeded);
  EXPECT_TRUE(wait_until([&] { return pool.busy() == 0; }));
}

TEST_F(WorkerPoolTest, AFailedOrThrowingRunEndsFailedWithItsError) {
  const auto ids = queue_runs(2);
  WorkerPool pool(store, 1, [](const store::ClaimedRun& claimed, RunControl&) -> ExecutedRun {
    if (claimed.run.robots == 1) throw std::runtime_error("the executor threw");
    ExecutedRun failed;
    failed.status = ExecutedRun::Status::failed;
    failed.error = "the simulator refused";
    return failed;
  });
  pool.start();
  ASSERT_TRUE(wait_until([&] { return pool.finished_count() == 2; }));
  EXPECT_EQ(status_of(ids[0]), "failed");
  EXPECT_EQ(store.run(ids[0])->error, "the executor threw");
  EXPECT_EQ(status_of(ids[1]), "failed");
  EXPECT_EQ(store.run(ids[1])->error, "the simulator refused");
}

TEST_F(WorkerPoolTest, CancellingARunningRunStopsItAsCancelled) {
  const auto ids = queue_runs(1);
  WorkerPool pool(store, 1, until_cancelled());
  pool.start();
  ASSERT_TRUE(wait_until([&] { return started == 1; }));
  const auto begun = std::chrono::steady_clock::now();
  pool.cancel_runs(ids);
  ASSERT_TRUE(wait_until([&] { return pool.finished_count() == 1; }));
  EXPECT_LT(std::chrono::steady_clock::now() - begun, 4s);
  EXPECT_EQ(status_of(ids[0]), "cancelled");
  EXPECT_FALSE(requeue_seen);
}

TEST_F(WorkerPoolTest, ARunCancelledBeforeItStartsIsCancelledAtOnce) {
  const auto ids = queue_runs(2);
  WorkerPool pool(store, 1, until_cancelled());
  const std::vector<std::int64_t> second = {ids[1]};
  pool.cancel_runs(second);
  pool.start();
  ASSERT_TRUE(wait_until([&] { return started == 1; }));
  pool.cancel_runs(std::vector<std::int64_t>{ids[0]});
  ASSERT_TRUE(wait_until([&] { return pool.finished_count() == 2; }));
  EXPECT_EQ(status_of(ids[0]), "cancelled");
  EXPECT_EQ(status_of(ids[1]), "cancelled");
  EXPECT_EQ(started, 2);
}

TEST_F(WorkerPoolTest, ReportsTheProgressOfRunsWhileTheyRun) {
  const auto ids = queue_runs(2);
  WorkerPool pool(store, 2, until_cancelled());
  pool.start();
  ASSERT_TRUE(wait_until([&] { return started == 2; }));
  EXPECT_EQ(pool.busy(), 2);
  EXPECT_EQ(pool.progress(ids[0]), 0.25);
  EXPECT_EQ(pool.progress(ids[1]), 0.5);
  EXPECT_EQ(pool.running_progress(experiment_id), 0.75);
  EXPECT_EQ(pool.running_progress(experiment_id + 1), 0.0);
  pool.cancel_runs(ids);
  ASSERT_TRUE(wait_until([&] { return pool.finished_count() == 2; }));
  EXPECT_EQ(pool.progress(ids[0]), std::nullopt);
  EXPECT_EQ(pool.running_progress(experiment_id), 0.0);
}

TEST_F(WorkerPoolTest, StopRequeuesTheRunsStillRunningAfterTheGrace) {
  const auto ids = queue_runs(2);
  WorkerPool pool(store, 1, until_cancelled());
  pool.start();
  ASSERT_TRUE(wait_until([&] { return started == 1; }));
  EXPECT_EQ(pool.stop(20ms), 1);
  EXPECT_TRUE(requeue_seen);
  // Both queued again: the first put back, the second never claimed.
  EXPECT_EQ(status_of(ids[0]), "queued");
  EXPECT_EQ(status_of(ids[1]), "queued");
  EXPECT_EQ(store.queue_stats().queued, 2);
  EXPECT_EQ(started, 1);
}

TEST_F(WorkerPoolTest, NotifyWakesAnIdleWorkerAtOnce) {
  WorkerPool pool(store, 1, fake_run);
  pool.start();
  // The worker found nothing and waits (its own poll is every 2 s).
  queue_runs(1);
  pool.notify();
  ASSERT_TRUE(wait_until([&] { return pool.finished_count() == 1; }));
  const auto queued = std::chrono::steady_clock::now();
  const auto ids = queue_runs(1);
  pool.notify();
  ASSERT_TRUE(wait_until([&] { return pool.finished_count() == 2; }));
  EXPECT_LT(std::chrono::steady_clock::now() - queued, 1s);
  EXPECT_EQ(status_of(ids[0]), "succeeded");
}

TEST_F(WorkerPoolTest, AfterRecordedIsCalledOnceTheOutcomeIsStored) {
  const auto ids = queue_runs(1);
  std::string status_when_told;
  WorkerPool pool(store, 1, [&](const store::ClaimedRun& claimed, RunControl& control) {
    auto executed = fake_run(claimed, control);
    executed.after_recorded = [&, id = claimed.run.id] { status_when_told = status_of(id); };
    return executed;
  });
  pool.start();
  ASSERT_TRUE(wait_until([&] { return pool.finished_count() == 1; }));
  EXPECT_EQ(status_when_told, "succeeded");
}

// Issue 22 point 1: an outcome the store refuses, and then refuses as a
// failure too, leaves the run's row `running` with no worker on it. The pool
// keeps retrying with back-off, health says degraded meanwhile, and once the
// store takes writes again the run ends failed with the reason. The fault is
// real: another connection holds the database's write lock (SQLite answers
// "database is locked" after the store's 5 s busy timeout, twice).
TEST_F(WorkerPoolTest, AnOutcomeTheStoreRefusesIsRetriedUntilTheRunEndsFailedWithTheReason) {
  const auto ids = queue_runs(1);
  WorkerPool pool(store, 1, ends_once_the_store_is_locked(), RecoveryBackoff{10ms, 40ms});
  const auto metrics = std::make_shared<Metrics>();
  pool.set_metrics(metrics);
  Api api(store, pool, {});
  const auto health = [&] {
    Request request(http::verb::get, "/api/health", 11);
    const auto response = api.handle(request);
    return std::pair{response.result_int(), nlohmann::json::parse(response.body())};
  };
  pool.start();
  auto blocker = lock_the_store();
  // The worker is free again (it leaves the outcome to the recovery thread):
  // it counts itself idle just after handing the outcome over, so wait for both.
  ASSERT_TRUE(wait_until([&] { return pool.unrecorded().count == 1 && pool.busy() == 0; }, 30s));
  EXPECT_EQ(status_of(ids[0]), "running");
  EXPECT_EQ(pool.unrecorded().cause, "database is locked");
  EXPECT_GE(pool.store_failures(), 2u);
  // Each refused write is counted in the scrape too, as many as the pool saw.
  EXPECT_GE(sample(metrics->scrape(store), "endoswarm_store_write_failures_total").value_or(-1),
            2.0);
  const auto [stuck_status, stuck] = health();
  EXPECT_EQ(stuck_status, 503);
  // Unhealthy: the lock is also a write failure (degraded when that is all).
  EXPECT_EQ(stuck["status"], "unhealthy");
  EXPECT_EQ(stuck["unrecorded_runs"], 1);
  EXPECT_THAT(stuck["cause"].get<std::string>(), ::testing::HasSubstr("database is locked"));

  blocker.reset();  // the lock is released: the next retry records the failure
  ASSERT_TRUE(wait_until([&] { return pool.unrecorded().count == 0; }, 30s));
  const auto run = store.run(ids[0]);
  EXPECT_EQ(run->status, store::RunStatus::failed);
  EXPECT_EQ(run->error, "storing results failed: database is locked");
  EXPECT_EQ(store.experiment(experiment_id)->status, store::RunStatus::failed);
  // Storing data again (a new experiment) clears the write failure: healthy.
  queue_runs(1);
  pool.notify();
  ASSERT_TRUE(wait_until([&] { return pool.finished_count() == 2; }));
  const auto [well_status, well] = health();
  EXPECT_EQ(well_status, 200) << well.dump();
  EXPECT_EQ(well["unrecorded_runs"], 0);
}

TEST_F(WorkerPoolTest, AnOutcomeStillUnrecordedAtStopIsTriedOnceMoreBeforeTheProcessEnds) {
  const auto ids = queue_runs(1);
  // A retry far beyond the test: only stop() can record the outcome.
  WorkerPool pool(store, 1, ends_once_the_store_is_locked(), RecoveryBackoff{1h, 1h});
  pool.start();
  auto blocker = lock_the_store();
  ASSERT_TRUE(wait_until([&] { return pool.unrecorded().count == 1; }, 30s));
  blocker.reset();
  // The store takes writes again (a new experiment is stored) while the run's
  // outcome waits for its retry: no write is failing, but the run's state is
  // still undefined, so the service says degraded, with the cause.
  Api api(store, pool, {});
  queue_runs(1);
  Request request(http::verb::get, "/api/health", 11);
  const auto response = api.handle(request);
  const auto health = nlohmann::json::parse(response.body());
  EXPECT_EQ(response.result_int(), 503);
  EXPECT_EQ(health["status"], "degraded") << health.dump();
  EXPECT_EQ(health["database"], "ok");
  EXPECT_EQ(health["unrecorded_runs"], 1);
  EXPECT_THAT(health["cause"].get<std::string>(), ::testing::HasSubstr("database is locked"));
  pool.stop(0ms);
  // Recorded at stop, so the next start finds nothing running to count as a crash.
  const auto run = store.run(ids[0]);
  EXPECT_EQ(run->status, store::RunStatus::failed);
  EXPECT_EQ(run->error, "storing results failed: database is locked");
  EXPECT_EQ(pool.unrecorded().count, 0);
  store.cancel_experiment(experiment_id, store::unix_now());  // the second, never started
  const auto recovered = store.recover_abandoned_runs(3, store::unix_now());
  EXPECT_EQ(recovered.requeued, 0);
  EXPECT_EQ(recovered.failed, 0);
}

}  // namespace
}  // namespace endoswarm::service::testing
