// The endoswarm database: experiments, the durable run queue and every run's
// results. One writer connection behind a mutex (every write is BEGIN
// IMMEDIATE on it) and a pool of reader connections, all in WAL mode, with
// prepared statements cached per connection. Thread-safe.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "store/migrator.hpp"
#include "store/rows.hpp"
#include "store/sqlite.hpp"

namespace endoswarm::store {

enum class CancelOutcome { not_found, already_finished, cancelled };
struct CancelResult {
  CancelOutcome outcome = CancelOutcome::not_found;
  /// Runs that were running when the cancel arrived (their workers must stop).
  std::vector<std::int64_t> running_run_ids;
  std::string status;  // the experiment's status when already finished
};

enum class DeleteOutcome { not_found, still_running, deleted };

/// A run that finished elsewhere (a cluster task), imported with its results.
struct ImportedRun {
  NewRun run;
  RunOutput output;
};

class Store {
 public:
  /// Opens `path`, creating and migrating it as needed (see migrate()).
  explicit Store(const std::string& path, IntegrityCheck check = IntegrityCheck::quick);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // --- writes ---

  /// Inserts an experiment and all its runs (queued) in one transaction.
  std::int64_t create_experiment(const std::string& name, const std::string& config_json,
                                 std::span<const NewRun> runs, double now);
  /// Inserts a finished experiment whose runs all succeeded elsewhere, with their
  /// results, in one transaction (POST /api/experiments/import).
  std::int64_t import_experiment(const std::string& name, const std::string& config_json,
                                 std::span<const ImportedRun> runs, double now);
  /// Atomically moves the oldest queued run (oldest experiment first) to running.
  std::optional<ClaimedRun> claim_next_run(double now);
  /// Writes trace rows of a running run, packed one stored row per sample time
  /// (all robots at t_s), in transactions of about `batch_rows` rows (whole
  /// samples). Of rows with the same (t_s, robot) the last is kept; a sample
  /// time written again by a later call is replaced with that call's rows.
  void write_traces(std::int64_t run_id, std::span<const TraceRowData> rows,
                    std::size_t batch_rows = 4096);
  /// Commits a run's results and its succeeded status in one transaction.
  void finish_run_succeeded(std::int64_t run_id, const RunOutput& output, double now);
  void finish_run_failed(std::int64_t run_id, const std::string& error, double now);
  void finish_run_cancelled(std::int64_t run_id, double now);
  /// Puts a running run back in the queue, discarding what it wrote (shutdown).
  void requeue_run(std::int64_t run_id);
  /// What a start-up does with the runs a dead process left `running`.
  struct AbandonedRuns {
    /// Put back in the queue.
    int requeued = 0;
    /// Failed: they had been left running `max_crashes` times.
    int failed = 0;
  };
  /// Each run left `running` counts one crash; it is put back in the queue, or
  /// failed ("crashed the server N times") once its crashes reach
  /// `max_crashes`, and its experiment goes on.
  AbandonedRuns recover_abandoned_runs(int max_crashes, double now);
  CancelResult cancel_experiment(std::int64_t experiment_id, double now);
  DeleteOutcome delete_experiment(std::int64_t experiment_id);

  // --- reads ---

  /// Newest first; `before_id` is the paging cursor (ids below it).
  std::vector<ExperimentRow> list_experiments(int limit, std::optional<std::int64_t> before_id,
                                              const std::optional<std::string>& status);
  std::optional<ExperimentRow> experiment(std::int64_t id);
  std::vector<RunRow> runs_of(std::int64_t experiment_id);
  std::optional<RunRow> run(std::int64_t id);
  std::vector<CheckpointRow> checkpoints(std::int64_t run_id);
  std::vector<ExperimentCheckpointRow> experiment_checkpoints(std::int64_t experiment_id);
  std::vector<EventRow> events(std::int64_t run_id);
  /// Calls `row` for each matching trace row, in (t_s, robot) order.
  void for_each_trace(std::int64_t run_id, const TraceQuery& query,
                      const std::function<void(const TraceRowData&)>& row);
  std::optional<std::string> run_world(std::int64_t run_id);
  QueueStats queue_stats();
  /// The file's schema version as the file says it (PRAGMA user_version), read
  /// on a reader connection; nullopt if the database cannot be read.
  std::optional<int> schema_version() noexcept;
  /// Why the last write that was to store data (an experiment, a run's results
  /// or trace) failed for want of storage, e.g. "database or disk is full"
  /// (SQLite's text for the code); empty once such a write succeeds again.
  std::optional<std::string> write_failure() const;
  /// The result of PRAGMA integrity_check ("ok" when sound).
  std::string integrity_check();

 private:
  class ReaderLease;
  ReaderLease reader();
  void update_experiment_status(std::int64_t experiment_id, double now);
  void delete_run_outputs(std::int64_t run_id);
  /// A run's results and succeeded status (writer lock and transaction held).
  void write_run_succeeded(std::int64_t run_id, const RunOutput& output, double now);
  /// Runs `body` holding the writer lock, remembering a storage failure for
  /// write_failure(); when `stores_data`, success forgets it.
  template <class Body>
  auto write(bool stores_data, Body&& body);

  std::string path_;
  std::mutex writer_mutex_;
  std::unique_ptr<Connection> writer_;
  std::mutex readers_mutex_;
  std::vector<std::unique_ptr<Connection>> idle_readers_;
  mutable std::mutex write_failure_mutex_;
  std::optional<std::string> write_failure_;
};

/// Seconds since the Unix epoch, as stored.
double unix_now();

}  // namespace endoswarm::store
