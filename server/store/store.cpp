#include "store/store.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <numeric>
#include <type_traits>

#include "store/migrator.hpp"
#include "store/trace_samples.hpp"

namespace endoswarm::store {
namespace {

constexpr const char* experiment_columns = R"(
  SELECT e.id, e.name, e.config_json, e.status, e.cancel_requested, e.runs_total, e.created_at,
         e.started_at, e.finished_at,
         coalesce(sum(r.status = 'queued'), 0), coalesce(sum(r.status = 'running'), 0),
         coalesce(sum(r.status = 'succeeded'), 0), coalesce(sum(r.status = 'failed'), 0),
         coalesce(sum(r.status = 'cancelled'), 0),
         avg(CASE WHEN r.status = 'succeeded' THEN r.wall_s END)
  FROM experiments e LEFT JOIN runs r ON r.experiment_id = e.id )";

constexpr const char* run_columns = R"(
  SELECT id, experiment_id, robots, repetition, seed, status, progress, attempts, queued_at,
         started_at, finished_at, wall_s, simulated_s, error, metrics_json, result_json,
         gland_names_json FROM runs )";

ExperimentRow read_experiment(Statement& s) {
  ExperimentRow row;
  row.id = s.int64(0);
  row.name = s.text(1);
  row.config_json = s.text(2);
  row.status = s.text(3);
  row.cancel_requested = s.int64(4) != 0;
  row.runs_total = static_cast<int>(s.int64(5));
  row.created_at = s.real(6);
  row.started_at = s.optional_real(7);
  row.finished_at = s.optional_real(8);
  row.runs_queued = static_cast<int>(s.int64(9));
  row.runs_running = static_cast<int>(s.int64(10));
  row.runs_succeeded = static_cast<int>(s.int64(11));
  row.runs_failed = static_cast<int>(s.int64(12));
  row.runs_cancelled = static_cast<int>(s.int64(13));
  row.mean_run_wall_s = s.optional_real(14);
  return row;
}

RunRow read_run(Statement& s) {
  RunRow row;
  row.id = s.int64(0);
  row.experiment_id = s.int64(1);
  row.robots = static_cast<int>(s.int64(2));
  row.repetition = static_cast<int>(s.int64(3));
  row.seed = static_cast<std::uint64_t>(s.int64(4));
  row.status = s.text(5);
  row.progress = s.real(6);
  row.attempts = static_cast<int>(s.int64(7));
  row.queued_at = s.real(8);
  row.started_at = s.optional_real(9);
  row.finished_at = s.optional_real(10);
  row.wall_s = s.optional_real(11);
  row.simulated_s = s.optional_real(12);
  row.error = s.optional_text(13);
  row.metrics_json = s.optional_text(14);
  row.result_json = s.optional_text(15);
  row.gland_names_json = s.optional_text(16);
  return row;
}

void configure(Connection& connection) {
  connection.exec("PRAGMA foreign_keys = ON");
  connection.exec("PRAGMA synchronous = NORMAL");
}

}  // namespace

double unix_now() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

// A reader connection borrowed from the pool, returned when the lease ends.
class Store::ReaderLease {
 public:
  ReaderLease(Store& store, std::unique_ptr<Connection> connection)
      : store_(store), connection_(std::move(connection)) {}
  ReaderLease(ReaderLease&& other) noexcept
      : store_(other.store_), connection_(std::move(other.connection_)) {}
  ~ReaderLease() {
    if (!connection_) return;
    std::lock_guard lock(store_.readers_mutex_);
    store_.idle_readers_.push_back(std::move(connection_));
  }
  Connection* operator->() { return connection_.get(); }
  Connection& operator*() { return *connection_; }

 private:
  Store& store_;
  std::unique_ptr<Connection> connection_;
};

Store::Store(const std::string& path, IntegrityCheck check) : path_(path) {
  migrate(path, builtin_migrations(), check);
  writer_ = std::make_unique<Connection>(path, OpenMode::read_write);
  configure(*writer_);
}

Store::~Store() {
  std::lock_guard readers(readers_mutex_);
  idle_readers_.clear();
  std::lock_guard writer(writer_mutex_);
  // Leave a clean, checkpointed file behind.
  try {
    writer_->exec("PRAGMA wal_checkpoint(TRUNCATE)");
  } catch (const StoreError&) {
  }
  writer_.reset();
}

Store::ReaderLease Store::reader() {
  {
    std::lock_guard lock(readers_mutex_);
    if (!idle_readers_.empty()) {
      auto connection = std::move(idle_readers_.back());
      idle_readers_.pop_back();
      return ReaderLease(*this, std::move(connection));
    }
  }
  auto connection = std::make_unique<Connection>(path_, OpenMode::read_write);
  configure(*connection);
  connection->exec("PRAGMA query_only = ON");
  return ReaderLease(*this, std::move(connection));
}

namespace {
// Failures of the storage itself, as opposed to a bad statement or argument.
bool is_storage_failure(int sqlite_code) {
  switch (sqlite_code & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
    case SQLITE_READONLY:
    case SQLITE_CANTOPEN:
    case SQLITE_NOMEM:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_PROTOCOL:
      return true;
    default:
      return false;
  }
}
}  // namespace

template <class Body>
auto Store::write(bool stores_data, Body&& body) {
  std::lock_guard lock(writer_mutex_);
  const auto succeeded = [&] {
    if (!stores_data) return;
    std::lock_guard failure(write_failure_mutex_);
    write_failure_.reset();
  };
  try {
    if constexpr (std::is_void_v<std::invoke_result_t<Body&>>) {
      body();
      succeeded();
    } else {
      auto result = body();
      succeeded();
      return result;
    }
  } catch (const StoreError& e) {
    if (is_storage_failure(e.sqlite_code())) {
      std::lock_guard failure(write_failure_mutex_);
      write_failure_ = sqlite3_errstr(e.sqlite_code());
    }
    throw;
  }
}

std::optional<std::string> Store::write_failure() const {
  std::lock_guard lock(write_failure_mutex_);
  return write_failure_;
}

std::int64_t Store::create_experiment(const std::string& name, const std::string& config_json,
                                      std::span<const NewRun> runs, double now) {
  return write(true, [&]() -> std::int64_t {
    WriteTransaction transaction(*writer_);
    {
      auto insert = writer_->prepare(
          "INSERT INTO experiments (name, config_json, runs_total, created_at) "
          "VALUES (?, ?, ?, ?)");
      insert->bind(1, name).bind(2, config_json).bind(3, static_cast<int>(runs.size()));
      insert->bind(4, now);
      insert->run();
    }
    const std::int64_t id = writer_->last_insert_rowid();
    auto insert_run = writer_->prepare(
        "INSERT INTO runs (experiment_id, robots, repetition, seed, queued_at) VALUES (?,?,?,?,?)");
    for (const auto& run : runs) {
      insert_run->bind(1, id).bind(2, run.robots).bind(3, run.repetition);
      insert_run->bind(4, static_cast<std::int64_t>(run.seed)).bind(5, now);
      insert_run->run();
    }
    transaction.commit();
    return id;
  });
}

std::optional<ClaimedRun> Store::claim_next_run(double now) {
  return write(false, [&]() -> std::optional<ClaimedRun> {
    WriteTransaction transaction(*writer_);
    std::optional<ClaimedRun> claimed;
    {
      auto claim = writer_->prepare(R"(
        UPDATE runs SET status = 'running', started_at = ?1, attempts = attempts + 1, progress = 0
        WHERE id = (SELECT r.id FROM runs r WHERE r.status = 'queued'
                    ORDER BY r.experiment_id, r.id LIMIT 1)
        RETURNING id, experiment_id, robots, repetition, seed, status, progress, attempts,
                  queued_at, started_at, finished_at, wall_s, simulated_s, error, metrics_json,
                  result_json, gland_names_json)");
      claim->bind(1, now);
      if (!claim->step()) return std::nullopt;
      claimed.emplace();
      claimed->run = read_run(*claim);
      while (claim->step()) {
      }
    }
    {
      auto config = writer_->prepare("SELECT config_json FROM experiments WHERE id = ?");
      config->bind(1, claimed->run.experiment_id);
      if (config->step()) claimed->experiment_config_json = config->text(0);
    }
    {
      auto start = writer_->prepare(
          "UPDATE experiments SET status = 'running', started_at = coalesce(started_at, ?2) "
          "WHERE id = ?1 AND status = 'queued'");
      start->bind(1, claimed->run.experiment_id).bind(2, now);
      start->run();
    }
    transaction.commit();
    return claimed;
  });
}

void Store::write_traces(std::int64_t run_id, std::span<const TraceRowData> rows,
                         std::size_t batch_rows) {
  // Rows in (t_s, robot) order (they come so from a run), equal keys in the
  // order given so that the last one wins, as one INSERT OR REPLACE each did.
  const auto before = [&](std::size_t a, std::size_t b) {
    return rows[a].t_s < rows[b].t_s ||
           (rows[a].t_s == rows[b].t_s && rows[a].robot < rows[b].robot);
  };
  std::vector<std::size_t> order(rows.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (!std::is_sorted(order.begin(), order.end(), before))
    std::stable_sort(order.begin(), order.end(), before);
  const std::size_t batch = std::max<std::size_t>(batch_rows, 1);
  std::string sample;
  std::size_t next = 0;
  while (next < order.size()) {
    write(true, [&] {
      WriteTransaction transaction(*writer_);
      auto insert = writer_->prepare(
          "INSERT OR REPLACE INTO trace_samples (run_id, t_s, robots) VALUES (?, ?, ?)");
      std::size_t written = 0;
      while (next < order.size() && written < batch) {
        const double t_s = rows[order[next]].t_s;
        begin_trace_sample(sample);
        while (next < order.size() && rows[order[next]].t_s == t_s) {
          std::size_t last = next;
          while (last + 1 < order.size() && !before(order[last], order[last + 1])) ++last;
          append_trace_robot(sample, rows[order[last]]);
          written += last - next + 1;
          next = last + 1;
        }
        insert->bind(1, run_id).bind(2, t_s).bind_blob(3, sample.data(), sample.size());
        insert->run();
      }
      transaction.commit();
    });
  }
}

void Store::update_experiment_status(std::int64_t experiment_id, double now) {
  auto update = writer_->prepare(R"(
    UPDATE experiments SET
      status = CASE
        WHEN EXISTS (SELECT 1 FROM runs WHERE experiment_id = ?1 AND status = 'running')
          THEN 'running'
        WHEN EXISTS (SELECT 1 FROM runs WHERE experiment_id = ?1 AND status = 'queued')
          THEN status
        WHEN cancel_requested THEN 'cancelled'
        WHEN EXISTS (SELECT 1 FROM runs WHERE experiment_id = ?1 AND status = 'failed')
          THEN 'failed'
        WHEN EXISTS (SELECT 1 FROM runs WHERE experiment_id = ?1 AND status = 'cancelled')
          THEN 'cancelled'
        ELSE 'succeeded' END,
      finished_at = CASE
        WHEN EXISTS (SELECT 1 FROM runs WHERE experiment_id = ?1
                     AND status IN ('queued', 'running')) THEN NULL
        ELSE coalesce(finished_at, ?2) END
    WHERE id = ?1)");
  update->bind(1, experiment_id).bind(2, now);
  update->run();
}

void Store::delete_run_outputs(std::int64_t run_id) {
  for (const char* sql :
       {"DELETE FROM checkpoints WHERE run_id = ?", "DELETE FROM events WHERE run_id = ?",
        "DELETE FROM trace_samples WHERE run_id = ?", "DELETE FROM run_worlds WHERE run_id = ?"}) {
    auto statement = writer_->prepare(sql);
    statement->bind(1, run_id);
    statement->run();
  }
}

namespace {
std::int64_t experiment_of(Connection& connection, std::int64_t run_id) {
  auto select = connection.prepare("SELECT experiment_id FROM runs WHERE id = ?");
  select->bind(1, run_id);
  if (!select->step()) throw StoreError("no run " + std::to_string(run_id));
  return select->int64(0);
}
}  // namespace

void Store::finish_run_succeeded(std::int64_t run_id, const RunOutput& output, double now) {
  return write(true, [&]() -> void {
    WriteTransaction transaction(*writer_);
    const std::int64_t experiment_id = experiment_of(*writer_, run_id);
    write_run_succeeded(run_id, output, now);
    update_experiment_status(experiment_id, now);
    transaction.commit();
  });
}

std::int64_t Store::import_experiment(const std::string& name, const std::string& config_json,
                                      std::span<const ImportedRun> runs, double now) {
  return write(true, [&]() -> std::int64_t {
    WriteTransaction transaction(*writer_);
    {
      auto insert = writer_->prepare(
          "INSERT INTO experiments (name, config_json, runs_total, created_at, started_at) "
          "VALUES (?, ?, ?, ?, ?)");
      insert->bind(1, name).bind(2, config_json).bind(3, static_cast<int>(runs.size()));
      insert->bind(4, now).bind(5, now);
      insert->run();
    }
    const std::int64_t id = writer_->last_insert_rowid();
    auto insert_run = writer_->prepare(
        "INSERT INTO runs (experiment_id, robots, repetition, seed, queued_at, started_at, "
        "attempts) VALUES (?,?,?,?,?,?,1)");
    for (const auto& run : runs) {
      insert_run->bind(1, id).bind(2, run.run.robots).bind(3, run.run.repetition);
      insert_run->bind(4, static_cast<std::int64_t>(run.run.seed)).bind(5, now).bind(6, now);
      insert_run->run();
      write_run_succeeded(writer_->last_insert_rowid(), run.output, now);
    }
    update_experiment_status(id, now);
    transaction.commit();
    return id;
  });
}

void Store::write_run_succeeded(std::int64_t run_id, const RunOutput& output, double now) {
  {
    auto insert = writer_->prepare(
        "INSERT OR REPLACE INTO checkpoints (run_id, t_s, collected, per_robot_json) "
        "VALUES (?,?,?,?)");
    for (const auto& checkpoint : output.checkpoints) {
      insert->bind(1, run_id).bind(2, checkpoint.t_s).bind(3, checkpoint.collected);
      insert->bind(4, checkpoint.per_robot_json);
      insert->run();
    }
  }
  {
    auto clear = writer_->prepare("DELETE FROM events WHERE run_id = ?");
    clear->bind(1, run_id);
    clear->run();
    auto insert = writer_->prepare(
        "INSERT INTO events (run_id, seq, t_s, robot, kind, success) VALUES (?,?,?,?,?,?)");
    std::int64_t seq = 0;
    for (const auto& event : output.events) {
      insert->bind(1, run_id).bind(2, seq++).bind(3, event.t_s).bind(4, event.robot);
      insert->bind(5, event.kind).bind(6, event.success ? 1 : 0);
      insert->run();
    }
  }
  if (output.world_json) {
    auto insert =
        writer_->prepare("INSERT OR REPLACE INTO run_worlds (run_id, world_json) VALUES (?, ?)");
    insert->bind(1, run_id).bind(2, *output.world_json);
    insert->run();
  }
  {
    auto update = writer_->prepare(R"(
      UPDATE runs SET status = 'succeeded', progress = 1, finished_at = ?2, wall_s = ?3,
             simulated_s = ?4, metrics_json = ?5, result_json = ?6, gland_names_json = ?7,
             error = NULL
      WHERE id = ?1)");
    update->bind(1, run_id).bind(2, now).bind(3, output.wall_s).bind(4, output.simulated_s);
    update->bind(5, output.metrics_json).bind(6, output.result_json);
    update->bind(7, output.gland_names_json);
    update->run();
  }
}

void Store::finish_run_failed(std::int64_t run_id, const std::string& error, double now) {
  return write(false, [&]() -> void {
    WriteTransaction transaction(*writer_);
    const std::int64_t experiment_id = experiment_of(*writer_, run_id);
    delete_run_outputs(run_id);
    auto update = writer_->prepare(
        "UPDATE runs SET status = 'failed', finished_at = ?2, error = ?3 WHERE id = ?1");
    update->bind(1, run_id).bind(2, now).bind(3, error);
    update->run();
    update_experiment_status(experiment_id, now);
    transaction.commit();
  });
}

void Store::finish_run_cancelled(std::int64_t run_id, double now) {
  return write(false, [&]() -> void {
    WriteTransaction transaction(*writer_);
    const std::int64_t experiment_id = experiment_of(*writer_, run_id);
    delete_run_outputs(run_id);
    auto update = writer_->prepare(
        "UPDATE runs SET status = 'cancelled', finished_at = ?2 WHERE id = ?1 "
        "AND status IN ('queued', 'running')");
    update->bind(1, run_id).bind(2, now);
    update->run();
    update_experiment_status(experiment_id, now);
    transaction.commit();
  });
}

void Store::requeue_run(std::int64_t run_id) {
  return write(false, [&]() -> void {
    WriteTransaction transaction(*writer_);
    delete_run_outputs(run_id);
    auto update = writer_->prepare(
        "UPDATE runs SET status = 'queued', progress = 0, started_at = NULL WHERE id = ? "
        "AND status = 'running'");
    update->bind(1, run_id);
    update->run();
    transaction.commit();
  });
}

Store::AbandonedRuns Store::recover_abandoned_runs(int max_crashes, double now) {
  return write(false, [&]() -> AbandonedRuns {
    WriteTransaction transaction(*writer_);
    struct Abandoned {
      std::int64_t id, experiment_id;
      int crashes;
    };
    std::vector<Abandoned> abandoned;
    {
      auto select = writer_->prepare(
          "SELECT id, experiment_id, crashes + 1 FROM runs WHERE status = 'running'");
      while (select->step())
        abandoned.push_back(
            {select->int64(0), select->int64(1), static_cast<int>(select->int64(2))});
    }
    AbandonedRuns outcome;
    for (const auto& run : abandoned) {
      delete_run_outputs(run.id);
      if (run.crashes >= max_crashes) {
        auto fail = writer_->prepare(
            "UPDATE runs SET status = 'failed', crashes = ?2, finished_at = ?3, error = ?4 "
            "WHERE id = ?1");
        fail->bind(1, run.id).bind(2, run.crashes).bind(3, now);
        fail->bind(4, "crashed the server " + std::to_string(run.crashes) +
                          (run.crashes == 1 ? " time" : " times") +
                          " (it was running when the process died); not tried again");
        fail->run();
        update_experiment_status(run.experiment_id, now);
        ++outcome.failed;
      } else {
        auto requeue = writer_->prepare(
            "UPDATE runs SET status = 'queued', progress = 0, started_at = NULL, crashes = ?2 "
            "WHERE id = ?1");
        requeue->bind(1, run.id).bind(2, run.crashes);
        requeue->run();
        ++outcome.requeued;
      }
    }
    transaction.commit();
    return outcome;
  });
}

CancelResult Store::cancel_experiment(std::int64_t experiment_id, double now) {
  return write(false, [&]() -> CancelResult {
    WriteTransaction transaction(*writer_);
    CancelResult result;
    {
      auto select = writer_->prepare("SELECT status FROM experiments WHERE id = ?");
      select->bind(1, experiment_id);
      if (!select->step()) return result;
      result.status = select->text(0);
    }
    if (result.status != status_queued && result.status != status_running) {
      result.outcome = CancelOutcome::already_finished;
      return result;
    }
    {
      auto mark = writer_->prepare("UPDATE experiments SET cancel_requested = 1 WHERE id = ?");
      mark->bind(1, experiment_id);
      mark->run();
      auto queued = writer_->prepare(
          "UPDATE runs SET status = 'cancelled', finished_at = ?2 "
          "WHERE experiment_id = ?1 AND status = 'queued'");
      queued->bind(1, experiment_id).bind(2, now);
      queued->run();
      auto running =
          writer_->prepare("SELECT id FROM runs WHERE experiment_id = ? AND status = 'running'");
      running->bind(1, experiment_id);
      while (running->step()) result.running_run_ids.push_back(running->int64(0));
    }
    update_experiment_status(experiment_id, now);
    transaction.commit();
    result.outcome = CancelOutcome::cancelled;
    result.status = result.running_run_ids.empty() ? status_cancelled : status_running;
    return result;
  });
}

DeleteOutcome Store::delete_experiment(std::int64_t experiment_id) {
  return write(false, [&]() -> DeleteOutcome {
    WriteTransaction transaction(*writer_);
    {
      auto select = writer_->prepare(
          "SELECT (SELECT count(*) FROM runs WHERE experiment_id = ?1 AND status = 'running') "
          "FROM experiments WHERE id = ?1");
      select->bind(1, experiment_id);
      if (!select->step()) return DeleteOutcome::not_found;
      if (select->int64(0) > 0) return DeleteOutcome::still_running;
    }
    // ON DELETE CASCADE removes runs, checkpoints, events, traces and worlds.
    auto remove = writer_->prepare("DELETE FROM experiments WHERE id = ?");
    remove->bind(1, experiment_id);
    remove->run();
    transaction.commit();
    return DeleteOutcome::deleted;
  });
}

std::vector<ExperimentRow> Store::list_experiments(int limit, std::optional<std::int64_t> before_id,
                                                   const std::optional<std::string>& status) {
  auto connection = reader();
  auto select = connection->prepare(std::string(experiment_columns) +
                                    "WHERE (?1 IS NULL OR e.id < ?1) AND (?2 IS NULL OR "
                                    "e.status = ?2) GROUP BY e.id ORDER BY e.id DESC LIMIT ?3");
  select->bind(1, before_id).bind(2, status).bind(3, limit);
  std::vector<ExperimentRow> rows;
  while (select->step()) rows.push_back(read_experiment(*select));
  return rows;
}

std::optional<ExperimentRow> Store::experiment(std::int64_t id) {
  auto connection = reader();
  auto select =
      connection->prepare(std::string(experiment_columns) + "WHERE e.id = ? GROUP BY e.id");
  select->bind(1, id);
  if (!select->step()) return std::nullopt;
  return read_experiment(*select);
}

std::vector<RunRow> Store::runs_of(std::int64_t experiment_id) {
  auto connection = reader();
  auto select = connection->prepare(std::string(run_columns) +
                                    "WHERE experiment_id = ? ORDER BY robots, repetition");
  select->bind(1, experiment_id);
  std::vector<RunRow> rows;
  while (select->step()) rows.push_back(read_run(*select));
  return rows;
}

std::optional<RunRow> Store::run(std::int64_t id) {
  auto connection = reader();
  auto select = connection->prepare(std::string(run_columns) + "WHERE id = ?");
  select->bind(1, id);
  if (!select->step()) return std::nullopt;
  return read_run(*select);
}

std::vector<CheckpointRow> Store::checkpoints(std::int64_t run_id) {
  auto connection = reader();
  auto select = connection->prepare(
      "SELECT t_s, collected, per_robot_json FROM checkpoints WHERE run_id = ? ORDER BY t_s");
  select->bind(1, run_id);
  std::vector<CheckpointRow> rows;
  while (select->step())
    rows.push_back({select->real(0), static_cast<int>(select->int64(1)), select->text(2)});
  return rows;
}

std::vector<ExperimentCheckpointRow> Store::experiment_checkpoints(std::int64_t experiment_id) {
  auto connection = reader();
  auto select = connection->prepare(R"(
    SELECT r.id, r.robots, r.repetition, r.seed, c.t_s, c.collected, c.per_robot_json
    FROM runs r JOIN checkpoints c ON c.run_id = r.id
    WHERE r.experiment_id = ? AND r.status = 'succeeded'
    ORDER BY r.robots, r.repetition, c.t_s)");
  select->bind(1, experiment_id);
  std::vector<ExperimentCheckpointRow> rows;
  while (select->step()) {
    ExperimentCheckpointRow row;
    row.run_id = select->int64(0);
    row.robots = static_cast<int>(select->int64(1));
    row.repetition = static_cast<int>(select->int64(2));
    row.seed = static_cast<std::uint64_t>(select->int64(3));
    row.checkpoint = {select->real(4), static_cast<int>(select->int64(5)), select->text(6)};
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<EventRow> Store::events(std::int64_t run_id) {
  auto connection = reader();
  auto select = connection->prepare(
      "SELECT t_s, robot, kind, success FROM events WHERE run_id = ? ORDER BY seq");
  select->bind(1, run_id);
  std::vector<EventRow> rows;
  while (select->step())
    rows.push_back({select->real(0), static_cast<int>(select->int64(1)), select->text(2),
                    select->int64(3) != 0});
  return rows;
}

void Store::for_each_trace(std::int64_t run_id, const TraceQuery& query,
                           const std::function<void(const TraceRowData&)>& row) {
  auto connection = reader();
  auto select = connection->prepare(
      "SELECT t_s, robots FROM trace_samples WHERE run_id = ?1 AND t_s >= ?2 AND t_s <= ?3 "
      "ORDER BY t_s");
  constexpr double unbounded = std::numeric_limits<double>::infinity();
  select->bind(1, run_id).bind(2, query.from_s.value_or(-unbounded));
  select->bind(3, query.to_s.value_or(unbounded));
  TraceRowData data;
  while (select->step())
    for_each_trace_robot(select->real(0), select->blob(1), query.robot, data, row);
}

std::optional<std::string> Store::run_world(std::int64_t run_id) {
  auto connection = reader();
  auto select = connection->prepare("SELECT world_json FROM run_worlds WHERE run_id = ?");
  select->bind(1, run_id);
  if (!select->step()) return std::nullopt;
  return select->text(0);
}

QueueStats Store::queue_stats() {
  auto connection = reader();
  auto select = connection->prepare(
      "SELECT coalesce(sum(status = 'queued'), 0), coalesce(sum(status = 'running'), 0) "
      "FROM runs WHERE status IN ('queued', 'running')");
  QueueStats stats;
  if (select->step()) {
    stats.queued = static_cast<int>(select->int64(0));
    stats.running = static_cast<int>(select->int64(1));
  }
  return stats;
}

std::optional<int> Store::schema_version() noexcept {
  try {
    auto connection = reader();
    return static_cast<int>(connection->scalar("PRAGMA user_version"));
  } catch (...) {
    return std::nullopt;
  }
}

std::string Store::integrity_check() {
  auto connection = reader();
  auto select = connection->prepare("PRAGMA integrity_check");
  std::string result;
  while (select->step()) {
    if (!result.empty()) result.push_back('\n');
    result.append(select->text(0));
  }
  return result;
}

}  // namespace endoswarm::store
