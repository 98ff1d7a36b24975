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
};

/// What executing a run produced.
struct ExecutedRun {
  enum class Status { succeeded, failed, cancelled };
  Status status = Status::succeeded;
  store::RunOutput output;
  std::vector<store::TraceRowData> traces;
  std::string error;
  /// Called by the worker once the outcome is committed to the store (so that
  /// whoever it tells can read the results at once), e.g. the live hub's
  /// "finished" announcement.
  std::function<void()> after_recorded;
};

/// Executes one claimed run (normally: the simulation, see run_executor.hpp).
using RunExecutor = std::function<ExecutedRun(const store::ClaimedRun&, RunControl&)>;

class WorkerPool {
 public:
  WorkerPool(store::Store& store, int workers, RunExecutor executor);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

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

 private:
  void work(int index);
  void record(const store::ClaimedRun& claimed, RunControl& control, ExecutedRun executed);

  store::Store& store_;
  const int worker_count_;
  RunExecutor executor_;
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
};

}  // namespace endoswarm::service
