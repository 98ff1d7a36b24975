#include "store/migrator.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "store/temp_dir.hpp"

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
  for (const char* table : {"experiments", "runs", "checkpoints", "events", "traces", "run_worlds"})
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

TEST(Migrator, TracesFromBeforeTheFlagsReadAsBeaconOffAndNotCrashed) {
  // Version 2 stored no beacon or crashed columns; 0003 adds them to existing rows.
  TempDir dir;
  const auto path = dir.file("v2.sqlite");
  migrate(path, builtin_migrations().first(2));
  {
    Connection connection(path, OpenMode::read_write);
    connection.exec(
        "INSERT INTO experiments (id, name, config_json, runs_total, created_at) "
        "VALUES (1, 'old', '{}', 1, 1.0)");
    connection.exec(
        "INSERT INTO runs (id, experiment_id, robots, repetition, seed, queued_at) "
        "VALUES (1, 1, 2, 0, 7, 1.0)");
    connection.exec(
        "INSERT INTO traces (run_id, t_s, robot, x_m, y_m, theta_rad, speed_mps, battery, "
        "carrying, behaviour, activation, concentration) "
        "VALUES (1, 0.5, 0, 1, 2, 0, 0, 1, 1, 'networks', x'', x''), "
        "(1, 0.5, 1, 3, 4, 0, 0, 1, 0, 'networks', x'', x'')");
  }
  ASSERT_GE(latest_schema_version(), 3);
  migrate(path);
  Connection connection(path, OpenMode::read_write);
  EXPECT_EQ(connection.scalar("SELECT count(*) FROM traces WHERE beacon = 0 AND crashed = 0"), 2);
  EXPECT_EQ(connection.scalar("SELECT sum(carrying) FROM traces"), 1);
  // New rows take both flags.
  connection.exec(
      "INSERT INTO traces (run_id, t_s, robot, x_m, y_m, theta_rad, speed_mps, battery, "
      "carrying, beacon, crashed, behaviour, activation, concentration) "
      "VALUES (1, 1.0, 0, 1, 2, 0, 0, 1, 0, 1, 1, 'networks', x'', x'')");
  EXPECT_EQ(connection.scalar("SELECT count(*) FROM traces WHERE beacon = 1 AND crashed = 1"), 1);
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
