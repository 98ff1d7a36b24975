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
         avg(CASE WHEN r.status = 'succeeded' THEN r.wall_s END) )";
// Its experiments with their runs, counted by a GROUP BY e.id.
constexpr const char* experiments_with_runs =
    "FROM experiments e LEFT JOIN runs r ON r.experiment_id = e.id ";

constexpr const char* run_columns = R"(
  SELECT id, experiment_id, robots, repetition, seed, status, progress, attempts, queued_at,
         started_at, finished_at, wall_s, simulated_s, error, metrics_json, result_json,
         gland_names_json FROM runs )";

// A status column's text as the enum; the schema's CHECK admits no other text.
RunStatus read_status(Statement& s, int column) {
  const auto text = s.text(column);
  if (const auto status = parse_run_status(text)) return *status;
  throw StoreError("unknown status '" + text + "' in the database");
}

ExperimentRow read_experiment(Statement& s) {
  ExperimentRow row;
  row.id = s.int64(0);
  row.name = s.text(1);
  row.config_json = s.text(2);
  row.status = read_status(s, 3);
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
  row.status = read_status(s, 5);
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
  // Import sessions (see ImportSession): TEMP, so only this connection sees them.
  writer_->exec(R"(
    CREATE TEMP TABLE import_sessions (
      id INTEGER PRIMARY KEY AUTOINCREMENT,
      plan_id TEXT NOT NULL UNIQUE,
      name TEXT NOT NULL,
      config_json TEXT NOT NULL,
      runs_total INTEGER NOT NULL,
      updated_at REAL NOT NULL);
    CREATE TEMP TABLE import_runs (
      session_id INTEGER NOT NULL REFERENCES import_sessions (id) ON DELETE CASCADE,
      run_index INTEGER NOT NULL,
      payload TEXT NOT NULL,
      PRIMARY KEY (session_id, run_index)) WITHOUT ROWID;
    CREATE TEMP TABLE import_traces (
      session_id INTEGER NOT NULL REFERENCES import_sessions (id) ON DELETE CASCADE,
      run_index INTEGER NOT NULL,
      t_s REAL NOT NULL,
      robots BLOB NOT NULL,
      PRIMARY KEY (session_id, run_index, t_s)) WITHOUT ROWID;)");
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
  // Times the transaction, whatever its outcome, once the writer is held.
  struct Timer {
    const std::function<void(double)>& observer;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    ~Timer() {
      if (observer)
        observer(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
  } timer{write_observer_};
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

namespace {
// Robot-seconds of the queued and running runs: robots x their experiment's
// duration, one duration read per experiment.
constexpr const char* held_work_sql = R"(
  SELECT coalesce(sum(held.robots * json_extract(e.config_json, '$.duration_s')), 0)
  FROM (SELECT experiment_id, sum(robots) AS robots FROM runs
        WHERE status IN ('queued', 'running') GROUP BY experiment_id) held
  JOIN experiments e ON e.id = held.experiment_id)";
}  // namespace

std::int64_t Store::create_experiment(const std::string& name, const std::string& config_json,
                                      std::span<const NewRun> runs, double now, int priority,
                                      std::optional<WorkBudget> budget) {
  return write(true, [&]() -> std::int64_t {
    WriteTransaction transaction(*writer_);
    if (budget) {
      auto held = writer_->prepare(held_work_sql);
      const double held_robot_seconds = held->step() ? held->real(0) : 0.0;
      if (held_robot_seconds + budget->new_robot_seconds > budget->max_robot_seconds)
        throw WorkBudgetExceeded(held_robot_seconds, *budget);
    }
    {
      auto insert = writer_->prepare(
          "INSERT INTO experiments (name, config_json, runs_total, created_at, priority) "
          "VALUES (?, ?, ?, ?, ?)");
      insert->bind(1, name).bind(2, config_json).bind(3, static_cast<int>(runs.size()));
      insert->bind(4, now).bind(5, priority);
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
      // The fair queue (migration 0006): highest priority, then the experiment
      // served longest ago, then the oldest; its oldest queued run.
      auto claim = writer_->prepare(R"(
        UPDATE runs SET status = 'running', started_at = ?1, attempts = attempts + 1, progress = 0
        WHERE id = (SELECT r.id FROM runs r
                    WHERE r.status = 'queued' AND r.experiment_id = (
                      SELECT e.id FROM experiments e
                      WHERE e.status IN ('queued', 'running') AND EXISTS (
                        SELECT 1 FROM runs q WHERE q.status = 'queued' AND q.experiment_id = e.id)
                      ORDER BY e.priority DESC, e.last_claim, e.id LIMIT 1)
                    ORDER BY r.id LIMIT 1)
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
      auto served = writer_->prepare(
          "UPDATE experiments SET last_claim = (SELECT max(last_claim) FROM experiments) + 1 "
          "WHERE id = ?");
      served->bind(1, claimed->run.experiment_id);
      served->run();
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

std::optional<std::int64_t> Store::experiment_of_plan(const std::string& plan_id) {
  auto connection = reader();
  auto select = connection->prepare(
      "SELECT id FROM experiments WHERE json_extract(config_json, '$.plan_id') = ? "
      "ORDER BY id LIMIT 1");
  select->bind(1, plan_id);
  if (!select->step()) return std::nullopt;
  return select->int64(0);
}

namespace {
std::optional<ImportSession> read_import_session(Connection& connection, std::int64_t id) {
  auto select = connection.prepare(
      "SELECT s.id, s.plan_id, s.name, s.config_json, s.runs_total, s.updated_at, "
      "(SELECT count(*) FROM import_runs r WHERE r.session_id = s.id) "
      "FROM import_sessions s WHERE s.id = ?");
  select->bind(1, id);
  if (!select->step()) return std::nullopt;
  ImportSession session;
  session.id = select->int64(0);
  session.plan_id = select->text(1);
  session.name = select->text(2);
  session.config_json = select->text(3);
  session.runs_total = static_cast<int>(select->int64(4));
  session.updated_at = select->real(5);
  session.runs_received = static_cast<int>(select->int64(6));
  return session;
}

void touch_import_session(Connection& connection, std::int64_t id, double now) {
  auto update = connection.prepare("UPDATE import_sessions SET updated_at = ? WHERE id = ?");
  update->bind(1, now).bind(2, id);
  update->run();
  if (connection.changes() == 0) throw StoreError("no import session " + std::to_string(id));
}
}  // namespace

ImportOpening Store::open_import(const std::string& plan_id, const std::string& name,
                                 const std::string& config_json, int runs_total, double now,
                                 int max_sessions, double idle_s) {
  return write(false, [&]() -> ImportOpening {
    WriteTransaction transaction(*writer_);
    ImportOpening opening;
    {
      auto select = writer_->prepare(
          "SELECT id FROM experiments WHERE json_extract(config_json, '$.plan_id') = ? "
          "ORDER BY id LIMIT 1");
      select->bind(1, plan_id);
      if (select->step()) {
        opening.experiment_id = select->int64(0);
        return opening;
      }
    }
    {
      auto drop = writer_->prepare("DELETE FROM import_sessions WHERE updated_at < ?");
      drop->bind(1, now - idle_s);
      drop->run();
    }
    std::optional<std::int64_t> id;
    {
      // The same plan opened with another experiment (with traces now, say)
      // starts afresh; with the same one it resumes.
      auto drop = writer_->prepare(
          "DELETE FROM import_sessions WHERE plan_id = ? AND config_json <> ?");
      drop->bind(1, plan_id).bind(2, config_json);
      drop->run();
      auto select = writer_->prepare("SELECT id FROM import_sessions WHERE plan_id = ?");
      select->bind(1, plan_id);
      if (select->step()) id = select->int64(0);
    }
    if (id) {
      opening.resumed = true;
    } else {
      auto count = writer_->prepare("SELECT count(*) FROM import_sessions");
      count->step();
      opening.open_sessions = static_cast<int>(count->int64(0));
      if (opening.open_sessions >= max_sessions) return opening;
      auto insert = writer_->prepare(
          "INSERT INTO import_sessions (plan_id, name, config_json, runs_total, updated_at) "
          "VALUES (?, ?, ?, ?, ?)");
      insert->bind(1, plan_id).bind(2, name).bind(3, config_json).bind(4, runs_total);
      insert->bind(5, now);
      insert->run();
      id = writer_->last_insert_rowid();
    }
    touch_import_session(*writer_, *id, now);
    opening.session = read_import_session(*writer_, *id);
    transaction.commit();
    return opening;
  });
}

std::optional<ImportSession> Store::import_session(std::int64_t session_id) {
  return write(false, [&] { return read_import_session(*writer_, session_id); });
}

void Store::stage_import_runs(std::int64_t session_id,
                              std::span<const std::pair<int, std::string>> runs, double now) {
  write(false, [&]() -> void {
    WriteTransaction transaction(*writer_);
    touch_import_session(*writer_, session_id, now);
    auto insert = writer_->prepare(
        "INSERT OR REPLACE INTO import_runs (session_id, run_index, payload) VALUES (?, ?, ?)");
    for (const auto& [index, payload] : runs) {
      insert->bind(1, session_id).bind(2, index).bind(3, payload);
      insert->run();
    }
    transaction.commit();
  });
}

std::optional<std::string> Store::staged_import_run(std::int64_t session_id, int index) {
  return write(false, [&]() -> std::optional<std::string> {
    auto select = writer_->prepare(
        "SELECT payload FROM import_runs WHERE session_id = ? AND run_index = ?");
    select->bind(1, session_id).bind(2, index);
    if (!select->step()) return std::nullopt;
    return select->text(0);
  });
}

bool Store::stage_import_trace(std::int64_t session_id, int index,
                               std::span<const TraceRowData> rows, std::int64_t max_samples,
                               double now) {
  return write(false, [&]() -> bool {
    WriteTransaction transaction(*writer_);
    touch_import_session(*writer_, session_id, now);
    auto insert = writer_->prepare(
        "INSERT OR REPLACE INTO import_traces (session_id, run_index, t_s, robots) "
        "VALUES (?, ?, ?, ?)");
    std::string blob;
    for (std::size_t i = 0; i < rows.size();) {
      begin_trace_sample(blob);
      std::size_t j = i;
      for (; j < rows.size() && rows[j].t_s == rows[i].t_s; ++j) append_trace_robot(blob, rows[j]);
      insert->bind(1, session_id).bind(2, index).bind(3, rows[i].t_s);
      insert->bind_blob(4, blob.data(), blob.size());
      insert->run();
      i = j;
    }
    auto count = writer_->prepare(
        "SELECT count(*) FROM import_traces WHERE session_id = ? AND run_index = ?");
    count->bind(1, session_id).bind(2, index);
    count->step();
    if (count->int64(0) > max_samples) return false;  // rolled back
    transaction.commit();
    return true;
  });
}

std::vector<int> Store::missing_import_runs(std::int64_t session_id, int limit) {
  return write(false, [&] {
    std::vector<int> missing;
    const auto session = read_import_session(*writer_, session_id);
    if (!session) return missing;
    auto select = writer_->prepare(
        "SELECT run_index FROM import_runs WHERE session_id = ? ORDER BY run_index");
    select->bind(1, session_id);
    int next = 0;
    const auto add_until = [&](int end) {
      for (; next < end && int(missing.size()) < limit; ++next) missing.push_back(next);
      next = end + 1;
    };
    while (select->step() && int(missing.size()) < limit) add_until(int(select->int64(0)));
    add_until(session->runs_total);
    return missing;
  });
}

std::int64_t Store::commit_import(std::int64_t session_id, std::span<const NewRun> expected,
                                  const std::function<RunOutput(std::string_view)>& decode,
                                  double now) {
  return write(true, [&]() -> std::int64_t {
    WriteTransaction transaction(*writer_);
    const auto session = read_import_session(*writer_, session_id);
    if (!session) throw StoreError("no import session " + std::to_string(session_id));
    if (session->runs_received != session->runs_total ||
        std::size_t(session->runs_total) != expected.size())
      throw StoreError("import session " + std::to_string(session_id) + " is not complete");
    {
      auto insert = writer_->prepare(
          "INSERT INTO experiments (name, config_json, runs_total, created_at, started_at) "
          "VALUES (?, ?, ?, ?, ?)");
      insert->bind(1, session->name).bind(2, session->config_json);
      insert->bind(3, session->runs_total).bind(4, now).bind(5, now);
      insert->run();
    }
    const std::int64_t id = writer_->last_insert_rowid();
    auto select = writer_->prepare(
        "SELECT run_index, payload FROM import_runs WHERE session_id = ? ORDER BY run_index");
    select->bind(1, session_id);
    auto insert_run = writer_->prepare(
        "INSERT INTO runs (experiment_id, robots, repetition, seed, queued_at, started_at, "
        "attempts) VALUES (?,?,?,?,?,?,1)");
    auto copy_trace = writer_->prepare(
        "INSERT INTO trace_samples (run_id, t_s, robots) SELECT ?, t_s, robots "
        "FROM import_traces WHERE session_id = ? AND run_index = ? ORDER BY t_s");
    while (select->step()) {
      const auto index = static_cast<std::size_t>(select->int64(0));
      const auto& run = expected[index];
      insert_run->bind(1, id).bind(2, run.robots).bind(3, run.repetition);
      insert_run->bind(4, static_cast<std::int64_t>(run.seed)).bind(5, now).bind(6, now);
      insert_run->run();
      const auto run_id = writer_->last_insert_rowid();
      write_run_succeeded(run_id, decode(select->text(1)), now);
      copy_trace->bind(1, run_id).bind(2, session_id).bind(3, static_cast<std::int64_t>(index));
      copy_trace->run();
    }
    update_experiment_status(id, now);
    {
      auto drop = writer_->prepare("DELETE FROM import_sessions WHERE id = ?");
      drop->bind(1, session_id);
      drop->run();
    }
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

void Store::begin_trace(std::int64_t run_id, const std::string& gland_names_json) {
  return write(false, [&]() -> void {
    WriteTransaction transaction(*writer_);
    auto drop = writer_->prepare("DELETE FROM trace_samples WHERE run_id = ?");
    drop->bind(1, run_id);
    drop->run();
    auto update = writer_->prepare(
        "UPDATE runs SET gland_names_json = ?2 WHERE id = ?1 AND status = 'running'");
    update->bind(1, run_id).bind(2, gland_names_json);
    update->run();
    transaction.commit();
  });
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
      result.status = read_status(*select, 0);
    }
    if (is_terminal(result.status)) {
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
    result.status =
        result.running_run_ids.empty() ? ExperimentStatus::cancelled : ExperimentStatus::running;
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

namespace {
// The page's experiments as an index range: `id < ?1` on the rowid (or on
// experiments_by_status with a status), newest first, at most ?3.
std::string page_of_experiments(const char* columns, bool with_status) {
  return std::string("SELECT ") + columns + " FROM experiments WHERE id < ?1" +
         (with_status ? " AND status = ?2" : " AND ?2 IS NULL") + " ORDER BY id DESC LIMIT ?3";
}
constexpr std::int64_t no_cursor = std::numeric_limits<std::int64_t>::max();
// The filter's text for ?2 (NULL: every status).
std::optional<std::string_view> status_text(std::optional<ExperimentStatus> status) {
  if (!status) return std::nullopt;
  return to_string(*status);
}
}  // namespace

std::vector<ExperimentRow> Store::list_experiments(int limit, std::optional<std::int64_t> before_id,
                                                   std::optional<ExperimentStatus> status) {
  auto connection = reader();
  // The page first, then its runs counted: the join never sees other experiments.
  auto select = connection->prepare(std::string(experiment_columns) + "FROM (" +
                                    page_of_experiments("*", status.has_value()) +
                                    ") e LEFT JOIN runs r ON r.experiment_id = e.id "
                                    "GROUP BY e.id ORDER BY e.id DESC");
  select->bind(1, before_id.value_or(no_cursor)).bind(2, status_text(status)).bind(3, limit);
  std::vector<ExperimentRow> rows;
  while (select->step()) rows.push_back(read_experiment(*select));
  return rows;
}

std::vector<ExperimentHead> Store::list_experiment_heads(int limit,
                                                         std::optional<std::int64_t> before_id,
                                                         std::optional<ExperimentStatus> status) {
  auto connection = reader();
  auto select = connection->prepare(page_of_experiments("id, status", status.has_value()));
  select->bind(1, before_id.value_or(no_cursor)).bind(2, status_text(status)).bind(3, limit);
  std::vector<ExperimentHead> heads;
  while (select->step()) heads.push_back({select->int64(0), read_status(*select, 1)});
  return heads;
}

std::optional<ExperimentRow> Store::experiment(std::int64_t id) {
  auto connection = reader();
  auto select =
      connection->prepare(std::string(experiment_columns) + experiments_with_runs +
                          "WHERE e.id = ? GROUP BY e.id");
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

namespace {
// SQLite's LIMIT for "at most n" (a negative LIMIT has none).
std::int64_t sql_limit(std::size_t n) {
  return n > std::size_t(std::numeric_limits<std::int64_t>::max()) ? -1 : std::int64_t(n);
}
}  // namespace

std::vector<ExperimentCheckpointRow> Store::experiment_checkpoints(
    std::int64_t experiment_id, std::optional<ExperimentCheckpointCursor> after,
    std::size_t max_rows) {
  auto connection = reader();
  // Row values compare in order: the page starts strictly after the cursor.
  auto select = connection->prepare(R"(
    SELECT r.id, r.robots, r.repetition, r.seed, c.t_s, c.collected, c.per_robot_json
    FROM runs r JOIN checkpoints c ON c.run_id = r.id
    WHERE r.experiment_id = ?1 AND r.status = 'succeeded'
      AND (r.robots, r.repetition, c.t_s) > (?2, ?3, ?4)
    ORDER BY r.robots, r.repetition, c.t_s
    LIMIT ?5)");
  // Without a cursor, one before every run.
  const auto from =
      after.value_or(ExperimentCheckpointCursor{-1, -1, -std::numeric_limits<double>::infinity()});
  select->bind(1, experiment_id).bind(2, from.robots).bind(3, from.repetition).bind(4, from.t_s);
  select->bind(5, sql_limit(max_rows));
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
  for_each_trace_page(run_id, query, std::nullopt, std::numeric_limits<std::size_t>::max(), row);
}

std::optional<double> Store::for_each_trace_page(
    std::int64_t run_id, const TraceQuery& query, std::optional<double> after_s,
    std::size_t max_samples, const std::function<void(const TraceRowData&)>& row) {
  auto connection = reader();
  // One lower bound, so that the index range starts there: a later page begins
  // after the last sample read (which is past from_s already).
  auto select = connection->prepare(
      after_s ? "SELECT t_s, robots FROM trace_samples WHERE run_id = ?1 AND t_s > ?2 "
                "AND t_s <= ?3 ORDER BY t_s LIMIT ?4"
              : "SELECT t_s, robots FROM trace_samples WHERE run_id = ?1 AND t_s >= ?2 "
                "AND t_s <= ?3 ORDER BY t_s LIMIT ?4");
  constexpr double unbounded = std::numeric_limits<double>::infinity();
  select->bind(1, run_id).bind(2, after_s ? *after_s : query.from_s.value_or(-unbounded));
  select->bind(3, query.to_s.value_or(unbounded));
  select->bind(4, sql_limit(max_samples));
  TraceRowData data;
  std::optional<double> last;
  while (select->step()) {
    last = select->real(0);
    for_each_trace_robot(*last, select->blob(1), query.robot, data, row);
  }
  return last;
}

std::optional<double> Store::last_trace_time(std::int64_t run_id, const TraceQuery& query) {
  auto connection = reader();
  auto select = connection->prepare(
      "SELECT max(t_s) FROM trace_samples WHERE run_id = ?1 AND t_s >= ?2 AND t_s <= ?3");
  constexpr double unbounded = std::numeric_limits<double>::infinity();
  select->bind(1, run_id).bind(2, query.from_s.value_or(-unbounded));
  select->bind(3, query.to_s.value_or(unbounded));
  if (!select->step() || select->is_null(0)) return std::nullopt;
  return select->real(0);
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

double Store::held_robot_seconds() {
  auto connection = reader();
  auto select = connection->prepare(held_work_sql);
  return select->step() ? select->real(0) : 0.0;
}

std::vector<std::pair<RunStatus, std::int64_t>> Store::run_counts() {
  auto connection = reader();
  auto select = connection->prepare("SELECT status, count(*) FROM runs GROUP BY status");
  std::vector<std::pair<RunStatus, std::int64_t>> counts;
  while (select->step()) counts.emplace_back(read_status(*select, 0), select->int64(1));
  return counts;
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
