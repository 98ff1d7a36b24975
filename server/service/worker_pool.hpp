// The worker pool: N threads, each claiming the oldest queued run from the
// store, executing it (the simulation) and committing its results. Workers
// never touch a socket; the HTTP side only reads the store and this pool's
// in-memory progress, and asks it to cancel runs.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "service/metrics.hpp"
#include "store/store.hpp"

namespace endoswarm::service {

/// Shared between a worker and the rest of the service while a run executes.
struct RunControl {
  std::int64_t experiment_id = 0;
  /// Set to stop the run between ticks (a user's cancel, or shutdown).
  std::atomic<bool> cancel{false};
  /// With cancel: put the run back in the queue instead of marking it cancelled.
  std::atomic<bool> requeue{false};
  /// Fraction of the duration simulated, [0, 1].
  std::atomic<double> progress{0.0};
  /// The store a traced run streams its trace into while it runs (set by the
  /// worker; an executor without it returns the trace in ExecutedRun::traces).
  store::Store* trace_store = nullptr;
};

/// What executing a run produced.
struct ExecutedRun {
  using Status = store::RunOutcome;
  Status status = Status::succeeded;
  store::RunOutput output;
  /// Trace rows not yet in the store (an executor that streamed them through
  /// RunControl::trace_store leaves this empty).
  std::vector<store::TraceRowData> traces;
  std::string error;
  /// Called by the worker once the outcome is committed to the store (so that
  /// whoever it tells can read the results at once), e.g. the live hub's
  /// "finished" announcement.
  std::function<void()> after_recorded;
};

/// Executes one claimed run (normally: the simulation, see run_executor.hpp).
using RunExecutor = std::function<ExecutedRun(const store::ClaimedRun&, RunControl&)>;

/// Runs whose outcome the store refused twice (the outcome, then "failed"):
/// their row still says `running`, which is true of no worker. A recovery
/// thread retries recording them with back-off until the store takes it.
struct UnrecordedRuns {
  int count = 0;
  /// The last store error, e.g. "database or disk is full"; empty when count is 0.
  std::string cause;
};

/// How the recovery thread retries: the first retry after `first_retry`, each
/// next one after twice the wait, at most `max_retry` apart (bounded back-off,
/// retried for as long as the server runs).
struct RecoveryBackoff {
  std::chrono::milliseconds first_retry{100};
  std::chrono::milliseconds max_retry{5000};
};

class WorkerPool {
 public:
  WorkerPool(store::Store& store, int workers, RunExecutor executor,
             RecoveryBackoff backoff = {});
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Counts finished runs in `metrics` (GET /metrics); call before start().
  void set_metrics(std::shared_ptr<Metrics> metrics) { metrics_ = std::move(metrics); }
  void start();
  /// Wakes idle workers: new runs were queued.
  void notify();
  /// Stops the given runs (they end as cancelled).
  void cancel_runs(std::span<const std::int64_t> run_ids);
  /// Stops claiming; waits up to `grace` for running runs to finish, then
  /// stops the rest and puts them back in the queue. Returns the number requeued.
  int stop(std::chrono::milliseconds grace);

  int size() const { return worker_count_; }
  int busy() const { return busy_.load(); }
  /// Progress of a run this pool is executing right now.
  std::optional<double> progress(std::int64_t run_id) const;
  /// Sum of the progress of this experiment's runs executing right now.
  double running_progress(std::int64_t experiment_id) const;
  /// Runs finished (any status) since start, for tests and health.
  std::uint64_t finished_count() const { return finished_.load(); }
  /// Runs left unrecorded right now (health is degraded while there are any).
  UnrecordedRuns unrecorded() const;
  /// Store writes of this pool that failed since start (claims, outcomes,
  /// retries), each also logged: a counter for metrics.
  std::uint64_t store_failures() const { return store_failures_.load(); }

 private:
  // What is still to be written for a run whose outcome the store refused.
  struct Unrecorded {
    enum class Action { fail, cancel, requeue };
    std::int64_t run_id = 0;
    std::int64_t experiment_id = 0;
    Action action = Action::fail;
    std::string error;  // the run's error, for Action::fail
    std::string cause;  // the store's last error
    int tries = 0;
    std::chrono::steady_clock::time_point next_try;
    std::chrono::milliseconds wait{0};
  };

  void work(int index);
  void record(const store::ClaimedRun& claimed, RunControl& control, ExecutedRun executed);
  /// Counts a failed store write (store_failures() and the metric).
  void count_store_failure();
  /// Writes a fallback outcome (failed, cancelled, requeued); throws when the store refuses.
  void write_fallback(const Unrecorded& unrecorded);
  void recover();

  store::Store& store_;
  const int worker_count_;
  RunExecutor executor_;
  std::shared_ptr<Metrics> metrics_;
  std::vector<std::thread> threads_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  bool stopping_ = false;
  /// Counts notify() calls: runs were queued since a worker last looked.
  std::uint64_t work_generation_ = 0;
  std::map<std::int64_t, std::shared_ptr<RunControl>> running_;
  std::set<std::int64_t> cancel_before_start_;
  std::atomic<int> busy_{0};
  std::atomic<std::uint64_t> finished_{0};
  std::atomic<std::uint64_t> store_failures_{0};

  const RecoveryBackoff backoff_;
  std::vector<Unrecorded> unrecorded_;  // guarded by mutex_
  bool recovery_stopping_ = false;       // guarded by mutex_
  std::condition_variable recovery_wake_;
  std::thread recovery_thread_;
};

}  // namespace endoswarm::service
