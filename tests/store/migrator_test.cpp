#include "store/migrator.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "store/store.hpp"
#include "store/temp_dir.hpp"
#include "store/v3_traces.hpp"

namespace endoswarm::store {
namespace {

using endoswarm::test::read_bytes;
using endoswarm::test::TempDir;
using endoswarm::test::write_bytes;
using ::testing::HasSubstr;

std::int64_t pragma(const std::string& path, const std::string& name) {
  Connection connection(path, OpenMode::read_write);
  return connection.scalar("PRAGMA " + name);
}

std::string error_of(const std::string& path) {
  try {
    migrate(path);
  } catch (const StoreError& e) {
    return e.what();
  }
  return "";
}

TEST(Migrator, BuiltinMigrationsAreNumberedFromOne) {
  const auto migrations = builtin_migrations();
  ASSERT_GE(migrations.size(), 2u);
  for (std::size_t i = 0; i < migrations.size(); ++i)
    EXPECT_EQ(migrations[i].version, int(i) + 1) << migrations[i].name;
  EXPECT_EQ(migrations.front().name, "0001_init.sql");
  EXPECT_EQ(latest_schema_version(), int(migrations.size()));
}

TEST(Migrator, CreatesAnEmptyDatabaseAtTheLatestVersion) {
  TempDir dir;
  const auto path = dir.file("new.sqlite");
  const auto report = migrate(path);
  EXPECT_EQ(report.from_version, 0);
  EXPECT_EQ(report.to_version, latest_schema_version());
  EXPECT_EQ(pragma(path, "user_version"), latest_schema_version());
  EXPECT_EQ(pragma(path, "application_id"), application_id);
  Connection connection(path, OpenMode::read_write);
  for (const char* table :
       {"experiments", "runs", "checkpoints", "events", "trace_samples", "run_worlds"})
    EXPECT_EQ(connection.scalar(std::string("SELECT count(*) FROM sqlite_schema WHERE name = '") +
                                table + "'"),
              1)
        << table;
  auto mode = connection.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(mode->step());
  EXPECT_EQ(mode->text(0), "wal");
}

TEST(Migrator, SecondRunChangesNothing) {
  TempDir dir;
  const auto path = dir.file("db.sqlite");
  migrate(path);
  const auto report = migrate(path);
  EXPECT_EQ(report.from_version, latest_schema_version());
  EXPECT_EQ(report.to_version, latest_schema_version());
}

TEST(Migrator, UpgradesFromEveryEarlierVersionKeepingData) {
  const auto all = builtin_migrations();
  for (std::size_t version = 1; version < all.size(); ++version) {
    TempDir dir;
    const auto path = dir.file("old.sqlite");
    const auto old = migrate(path, all.first(version));
    ASSERT_EQ(old.to_version, int(version));
    {
      Connection connection(path, OpenMode::read_write);
      connection.exec(
          "INSERT INTO experiments (name, config_json, runs_total, created_at) "
          "VALUES ('kept', '{}', 0, 1.5)");
    }
    const auto report = migrate(path);
    EXPECT_EQ(report.from_version, int(version));
    EXPECT_EQ(report.to_version, latest_schema_version());
    Connection connection(path, OpenMode::read_write);
    EXPECT_EQ(connection.scalar("SELECT count(*) FROM experiments WHERE name = 'kept'"), 1);
  }
}

std::vector<TraceRowData> traces_of(Store& store, std::int64_t run_id) {
  std::vector<TraceRowData> rows;
  store.for_each_trace(run_id, {}, [&](const TraceRowData& row) { rows.push_back(row); });
  return rows;
}

void insert_run(Connection& connection, int id, int robots) {
  connection.exec(
      "INSERT OR IGNORE INTO experiments (id, name, config_json, runs_total, created_at) "
      "VALUES (1, 'old', '{}', 2, 1.0)");
  connection.exec(
      "INSERT INTO runs (id, experiment_id, robots, repetition, seed, queued_at) "
      "VALUES (" +
      std::to_string(id) + ", 1, " + std::to_string(robots) + ", " + std::to_string(id) +
      ", 7, 1.0)");
}

TEST(Migrator, TracesFromBeforeTheFlagsReadAsBeaconOffAndNotCrashed) {
  // Version 2 stored no beacon or crashed columns; 0003 added them to existing rows.
  TempDir dir;
  const auto path = dir.file("v2.sqlite");
  migrate(path, builtin_migrations().first(2));
  {
    Connection connection(path, OpenMode::read_write);
    insert_run(connection, 1, 2);
    connection.exec(
        "INSERT INTO traces (run_id, t_s, robot, x_m, y_m, theta_rad, speed_mps, battery, "
        "carrying, behaviour, activation, concentration) "
        "VALUES (1, 0.5, 0, 1, 2, 0, 0, 1, 1, 'networks', x'', x''), "
        "(1, 0.5, 1, 3, 4, 0, 0, 1, 0, 'networks', x'', x'')");
  }
  ASSERT_GE(latest_schema_version(), 3);
  Store store(path);
  const auto rows = traces_of(store, 1);
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    EXPECT_FALSE(row.beacon);
    EXPECT_FALSE(row.crashed);
    EXPECT_TRUE(row.activation.empty());
  }
  EXPECT_TRUE(rows[0].carrying);
  EXPECT_FALSE(rows[1].carrying);
  EXPECT_EQ(rows[1].x_m, 3.0);
}

TEST(Migrator, Version3TracesArePackedOneRowPerSampleWithEveryValueKept) {
  // 0004 replaces one row per robot and sample by one row per sample.
  TempDir dir;
  const auto path = dir.file("v3.sqlite");
  migrate(path, builtin_migrations().first(3));
  const auto three_robots = endoswarm::test::varied_trace_rows(3, 40);
  const auto one_robot = endoswarm::test::varied_trace_rows(1, 7);
  {
    Connection connection(path, OpenMode::read_write);
    insert_run(connection, 1, 3);
    insert_run(connection, 2, 1);
    // Inserted newest first: the migration orders them.
    std::vector<TraceRowData> reversed(three_robots.rbegin(), three_robots.rend());
    endoswarm::test::insert_v3_trace_rows(connection, 1, reversed);
    endoswarm::test::insert_v3_trace_rows(connection, 2, one_robot);
  }
  Store store(path);
  {
    Connection connection(path, OpenMode::read_only);
    EXPECT_EQ(connection.scalar("SELECT count(*) FROM sqlite_schema WHERE name = 'traces'"), 0);
    EXPECT_EQ(connection.scalar("SELECT count(*) FROM trace_samples WHERE run_id = 1"), 40);
    EXPECT_EQ(connection.scalar("SELECT count(*) FROM trace_samples WHERE run_id = 2"), 7);
  }
  // Every value as inserted, bit for bit, in (t_s, robot) order.
  EXPECT_TRUE(traces_of(store, 1) == three_robots);
  EXPECT_TRUE(traces_of(store, 2) == one_robot);
  // Deleting the experiment still removes its packed traces (ON DELETE CASCADE).
  EXPECT_EQ(store.delete_experiment(1), DeleteOutcome::deleted);
  EXPECT_TRUE(traces_of(store, 1).empty());
  Connection connection(path, OpenMode::read_only);
  EXPECT_EQ(connection.scalar("SELECT count(*) FROM trace_samples"), 0);
}

TEST(Migrator, RefusesANewerDatabaseWithoutTouchingIt) {
  TempDir dir;
  const auto path = dir.file("newer.sqlite");
  migrate(path);
  {
    Connection connection(path, OpenMode::read_write);
    connection.exec("PRAGMA journal_mode = DELETE");
    connection.exec("PRAGMA user_version = " + std::to_string(latest_schema_version() + 5));
  }
  const auto before = read_bytes(path);
  const auto message = error_of(path);
  EXPECT_THAT(message, HasSubstr("newer than this endoswarm"));
  EXPECT_THAT(message, HasSubstr(std::to_string(latest_schema_version() + 5)));
  EXPECT_EQ(read_bytes(path), before);
}

TEST(Migrator, RefusesAFileThatIsNotSqliteAndLeavesItsBytes) {
  TempDir dir;
  const auto path = dir.file("notes.txt");
  const std::string bytes = "these are my lab notes, not a database\n";
  write_bytes(path, bytes);
  EXPECT_THAT(error_of(path), HasSubstr("not an SQLite database"));
  EXPECT_EQ(read_bytes(path), bytes);
}

TEST(Migrator, RefusesAnotherApplicationsDatabaseAndLeavesItsBytes) {
  TempDir dir;
  const auto path = dir.file("foreign.sqlite");
  {
    Connection connection(path, OpenMode::read_write_create);
    connection.exec("CREATE TABLE invoices (id INTEGER PRIMARY KEY, amount REAL)");
    connection.exec("INSERT INTO invoices (amount) VALUES (12.5)");
  }
  const auto before = read_bytes(path);
  EXPECT_THAT(error_of(path), HasSubstr("another application"));
  EXPECT_EQ(read_bytes(path), before);
}

TEST(Migrator, RefusesACorruptDatabaseAndLeavesItsBytes) {
  TempDir dir;
  const auto path = dir.file("corrupt.sqlite");
  std::string bytes = std::string("SQLite format 3") + '\0';
  bytes += std::string(4096, '\x5a');
  write_bytes(path, bytes);
  EXPECT_THAT(error_of(path), HasSubstr("refusing"));
  EXPECT_EQ(read_bytes(path), bytes);
}

TEST(Migrator, AFailingMigrationRollsBackAndKeepsTheVersion) {
  TempDir dir;
  const auto path = dir.file("db.sqlite");
  const auto all = builtin_migrations();
  std::vector<Migration> broken(all.begin(), all.end());
  broken.push_back({int(all.size()) + 1, "9999_broken.sql",
                    "CREATE TABLE half_done (x INTEGER); THIS IS NOT SQL;"});
  EXPECT_THROW(migrate(path, broken), StoreError);
  EXPECT_EQ(pragma(path, "user_version"), latest_schema_version());
  Connection connection(path, OpenMode::read_write);
  EXPECT_EQ(connection.scalar("SELECT count(*) FROM sqlite_schema WHERE name = 'half_done'"), 0);
}

}  // namespace
}  // namespace endoswarm::store
