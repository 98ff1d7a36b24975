// The endoswarm database: experiments, the durable run queue and every run's
// results. One writer connection behind a mutex (every write is BEGIN
// IMMEDIATE on it) and a pool of reader connections, all in WAL mode, with
// prepared statements cached per connection. Thread-safe.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <utility>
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
  /// The experiment's status when already finished; after a cancel, running
  /// until its running runs stop, else cancelled.
  ExperimentStatus status = ExperimentStatus::queued;
};

enum class DeleteOutcome { not_found, still_running, deleted };

/// The most work a server may hold, and what a new experiment adds to it, in
/// robot-seconds (robots x duration, summed over runs).
struct WorkBudget {
  double max_robot_seconds = 0;
  double new_robot_seconds = 0;
};

/// create_experiment refused: the queued and running runs with the new
/// experiment's would exceed the budget.
class WorkBudgetExceeded : public StoreError {
 public:
  WorkBudgetExceeded(double held_robot_seconds, const WorkBudget& budget)
      : StoreError("the server's queued and running work would exceed its budget"),
        held_robot_seconds(held_robot_seconds),
        budget(budget) {}
  /// Robot-seconds of the runs queued or running when it was refused.
  double held_robot_seconds;
  WorkBudget budget;
};

/// A run that finished elsewhere (a cluster task), imported with its results.
struct ImportedRun {
  NewRun run;
  RunOutput output;
};

/// An import under way: POST /api/imports opened it, batches of runs
/// (POST /api/imports/{id}) fill it, and a commit turns it into an experiment.
/// Held in TEMP tables of the writer connection: a restart of the server drops
/// it (the client opens it again), and it never reaches the database file.
struct ImportSession {
  std::int64_t id = 0;
  std::string plan_id;
  std::string name;
  std::string config_json;
  int runs_total = 0;
  int runs_received = 0;
  double updated_at = 0;
};

/// What opening an import found.
struct ImportOpening {
  /// Set when the plan was imported before: the experiment that holds it.
  std::optional<std::int64_t> experiment_id;
  /// Otherwise the session, new or (same plan id) the one already open.
  std::optional<ImportSession> session;
  bool resumed = false;
  /// Set when neither: the number of sessions open (the limit was reached).
  int open_sessions = 0;
};

class Store {
 public:
  /// Opens `path`, creating and migrating it as needed (see migrate()).
  explicit Store(const std::string& path, IntegrityCheck check = IntegrityCheck::quick);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // --- writes ---

  /// Inserts an experiment and all its runs (queued) in one transaction. With a
  /// budget, first sums the work held (the queued and running runs' robots x
  /// their experiment's duration_s) in the same transaction, and throws
  /// WorkBudgetExceeded, inserting nothing, when the new work would exceed it.
  /// Higher `priority` experiments are claimed first (claim_next_run).
  std::int64_t create_experiment(const std::string& name, const std::string& config_json,
                                 std::span<const NewRun> runs, double now, int priority = 0,
                                 std::optional<WorkBudget> budget = std::nullopt);
  /// Inserts a finished experiment whose runs all succeeded elsewhere, with their
  /// results, in one transaction (POST /api/imports).
  std::int64_t import_experiment(const std::string& name, const std::string& config_json,
                                 std::span<const ImportedRun> runs, double now);
  /// The experiment an import of plan `plan_id` created (its config_json holds
  /// the plan id), if any.
  std::optional<std::int64_t> experiment_of_plan(const std::string& plan_id);
  /// Opens an import session for `plan_id`, or finds its experiment (imported
  /// before) or its open session (one with another config_json is dropped and
  /// opened afresh). Sessions idle for `idle_s` are dropped first;
  /// at most `max_sessions` are open at once.
  ImportOpening open_import(const std::string& plan_id, const std::string& name,
                            const std::string& config_json, int runs_total, double now,
                            int max_sessions, double idle_s);
  std::optional<ImportSession> import_session(std::int64_t session_id);
  /// Stages runs of an open session: (plan index, payload) pairs, the payload an
  /// opaque text decoded at commit. A run staged again replaces the earlier one.
  void stage_import_runs(std::int64_t session_id,
                         std::span<const std::pair<int, std::string>> runs, double now);
  /// The payload staged for run `index` of a session, if any.
  std::optional<std::string> staged_import_run(std::int64_t session_id, int index);
  /// Stages trace rows of run `index` of an open session, packed one sample per
  /// t_s (a sample staged again is replaced). Stages nothing and returns false
  /// when the run would then hold more than `max_samples` samples.
  bool stage_import_trace(std::int64_t session_id, int index,
                          std::span<const TraceRowData> rows, std::int64_t max_samples,
                          double now);
  /// Turns a session holding every run into a finished experiment in one
  /// transaction: `expected[i]` is run i, `decode` turns its payload into the
  /// rows a worker would have written. The session is gone afterwards.
  std::int64_t commit_import(std::int64_t session_id, std::span<const NewRun> expected,
                             const std::function<RunOutput(std::string_view)>& decode,
                             double now);
  /// Indices in [0, runs_total) that a session does not hold yet (at most `limit`).
  std::vector<int> missing_import_runs(std::int64_t session_id, int limit);
  /// Atomically moves the next queued run to running: from the experiment of the
  /// highest priority with queued runs, among equals the one whose last run was
  /// claimed longest ago (round-robin; never claimed first, then the oldest),
  /// and its oldest queued run.
  std::optional<ClaimedRun> claim_next_run(double now);
  /// Writes trace rows of a running run, packed one stored row per sample time
  /// (all robots at t_s), in transactions of about `batch_rows` rows (whole
  /// samples). Of rows with the same (t_s, robot) the last is kept; a sample
  /// time written again by a later call is replaced with that call's rows.
  void write_traces(std::int64_t run_id, std::span<const TraceRowData> rows,
                    std::size_t batch_rows = 4096);
  /// Before a running run streams its trace (write_traces while it runs):
  /// drops any trace rows of the run and records its gland names, so that the
  /// part written so far reads with every column.
  void begin_trace(std::int64_t run_id, const std::string& gland_names_json);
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
                                              std::optional<ExperimentStatus> status);
  /// The ids and statuses of the same page, without the run counts: an index
  /// range, no join (GET /api/experiments renders finished ones from memory).
  std::vector<ExperimentHead> list_experiment_heads(int limit,
                                                    std::optional<std::int64_t> before_id,
                                                    std::optional<ExperimentStatus> status);
  std::optional<ExperimentRow> experiment(std::int64_t id);
  std::vector<RunRow> runs_of(std::int64_t experiment_id);
  std::optional<RunRow> run(std::int64_t id);
  std::vector<CheckpointRow> checkpoints(std::int64_t run_id);
  /// The checkpoints of the experiment's succeeded runs, in (robots,
  /// repetition, t_s) order: all of them, or the page of at most `max_rows`
  /// after `after` (a download reads one page at a time and holds no more).
  std::vector<ExperimentCheckpointRow> experiment_checkpoints(
      std::int64_t experiment_id, std::optional<ExperimentCheckpointCursor> after = std::nullopt,
      std::size_t max_rows = std::numeric_limits<std::size_t>::max());
  std::vector<EventRow> events(std::int64_t run_id);
  /// Calls `row` for each matching trace row, in (t_s, robot) order.
  void for_each_trace(std::int64_t run_id, const TraceQuery& query,
                      const std::function<void(const TraceRowData&)>& row);
  /// One page of the same read: the rows of at most `max_samples` samples whose
  /// time is after `after_s` (unset: from the query's from_s on). Returns the
  /// time of the page's last sample; nullopt when no sample was left.
  std::optional<double> for_each_trace_page(std::int64_t run_id, const TraceQuery& query,
                                            std::optional<double> after_s, std::size_t max_samples,
                                            const std::function<void(const TraceRowData&)>& row);
  /// The time of the last trace sample inside the query's time bounds (a
  /// download's end, fixed when it starts); nullopt when there is none.
  std::optional<double> last_trace_time(std::int64_t run_id, const TraceQuery& query);
  std::optional<std::string> run_world(std::int64_t run_id);
  QueueStats queue_stats();
  /// Robot-seconds of the queued and running runs (the work a budget counts).
  double held_robot_seconds();
  /// Runs per status (only the statuses that have runs), for GET /metrics.
  std::vector<std::pair<RunStatus, std::int64_t>> run_counts();
  /// The file's schema version as the file says it (PRAGMA user_version), read
  /// on a reader connection; nullopt if the database cannot be read.
  std::optional<int> schema_version() noexcept;
  /// Why the last write that was to store data (an experiment, a run's results
  /// or trace) failed for want of storage, e.g. "database or disk is full"
  /// (SQLite's text for the code); empty once such a write succeeds again.
  std::optional<std::string> write_failure() const;
  /// The result of PRAGMA integrity_check ("ok" when sound).
  std::string integrity_check();

  /// The database file's path, as opened.
  const std::string& path() const { return path_; }
  /// Called after every write transaction with the seconds it held the writer
  /// (GET /metrics' write latency). Set before the store is shared between threads.
  void set_write_observer(std::function<void(double seconds)> observer) {
    write_observer_ = std::move(observer);
  }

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
  std::function<void(double)> write_observer_;
};

/// Seconds since the Unix epoch, as stored.
double unix_now();

}  // namespace endoswarm::store
