// The SQLite layer on real database files: every bind and column type, the
// statement cache and its resets, errors with SQLite's extended codes, the open
// modes, and the write and read transactions.
#include "store/sqlite.hpp"

#include <gmock/gmock.h>

#include <filesystem>

#include "store/temp_dir.hpp"

namespace endoswarm::store {
namespace {

using ::testing::HasSubstr;

class SqliteTest : public ::testing::Test {
 protected:
  SqliteTest() { connection.exec("CREATE TABLE items (id INTEGER PRIMARY KEY, name TEXT UNIQUE)"); }
  int items() { return int(connection.scalar("SELECT count(*) FROM items")); }
  void insert_item(std::string_view name) {
    connection.prepare("INSERT INTO items (name) VALUES (?)")->bind(1, name).run();
  }

  endoswarm::test::TempDir dir;
  std::string path = dir.file("sqlite.db");
  Connection connection{path, OpenMode::read_write_create};
};

// Statements on `connection` that SQLite holds prepared.
int prepared_statements(const Connection& connection) {
  int count = 0;
  for (sqlite3_stmt* s = sqlite3_next_stmt(connection.handle(), nullptr); s;
       s = sqlite3_next_stmt(connection.handle(), s))
    ++count;
  return count;
}

TEST_F(SqliteTest, BindsAndReadsBackEveryType) {
  connection.exec("CREATE TABLE typed (i INTEGER, r REAL, t TEXT, b BLOB, n, e BLOB)");
  const std::string text("a\0b", 3);
  const std::string bytes("\x00\xff\x01", 3);
  connection.prepare("INSERT INTO typed VALUES (?, ?, ?, ?, ?, ?)")
      ->bind(1, std::int64_t{-9223372036854775807LL - 1})
      .bind(2, 1.0 / 3.0)
      .bind(3, std::string_view(text))
      .bind_blob(4, bytes.data(), bytes.size())
      .bind(5, std::optional<double>{})
      .bind_blob(6, nullptr, 0)
      .run();
  auto select = connection.prepare("SELECT i, r, t, b, n, e, typeof(e) FROM typed");
  ASSERT_TRUE(select->step());
  EXPECT_EQ(select->int64(0), -9223372036854775807LL - 1);
  EXPECT_EQ(select->real(1), 1.0 / 3.0);
  EXPECT_EQ(select->text(2), text);
  EXPECT_EQ(select->blob(3), bytes);
  EXPECT_TRUE(select->is_null(4));
  EXPECT_EQ(select->optional_real(4), std::nullopt);
  EXPECT_EQ(select->optional_text(4), std::nullopt);
  EXPECT_EQ(select->optional_real(1), 1.0 / 3.0);
  EXPECT_EQ(select->optional_text(2), text);
  // An empty blob is a zero-length BLOB, not NULL.
  EXPECT_FALSE(select->is_null(5));
  EXPECT_EQ(select->text(6), "blob");
  EXPECT_FALSE(select->step());
}

TEST_F(SqliteTest, PreparesEachStatementOnceAndResetsItWhenDropped) {
  for (const char* name : {"a", "b", "c"}) insert_item(name);
  const int before = prepared_statements(connection);
  {
    auto first = connection.prepare("SELECT name FROM items WHERE id >= ? ORDER BY id");
    first->bind(1, 2);
    ASSERT_TRUE(first->step());
    EXPECT_EQ(first->text(0), "b");
  }
  // The same statement again: from its first row, its parameter unbound (NULL).
  auto again = connection.prepare("SELECT name FROM items WHERE id >= ? ORDER BY id");
  EXPECT_FALSE(again->step());
  EXPECT_EQ(prepared_statements(connection), before + 1);
  EXPECT_EQ(connection.scalar("SELECT 42"), 42);
  EXPECT_EQ(connection.scalar("SELECT 1 WHERE 0"), 0);
}

TEST_F(SqliteTest, AFailedStepThrowsWithSqlitesCodeAndTheStatementStaysUsable) {
  insert_item("a");
  try {
    insert_item("a");
    FAIL() << "a repeated UNIQUE value was inserted";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.sqlite_code(), SQLITE_CONSTRAINT_UNIQUE);
    EXPECT_THAT(error.what(), HasSubstr("UNIQUE constraint failed: items.name"));
  }
  insert_item("b");
  EXPECT_EQ(items(), 2);
  EXPECT_EQ(connection.changes(), 1);
  EXPECT_EQ(connection.last_insert_rowid(), 2);
}

TEST_F(SqliteTest, BadSqlThrowsNamingIt) {
  try {
    connection.prepare("SELEC 1");
    FAIL() << "SELEC 1 was prepared";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.sqlite_code(), SQLITE_ERROR);
    EXPECT_THAT(error.what(), HasSubstr("preparing 'SELEC 1'"));
  }
  EXPECT_THROW(connection.exec("CREATE TABLE items (x)"), StoreError);
}

TEST_F(SqliteTest, OpenModesCreateWriteOrOnlyRead) {
  const auto missing = dir.file("missing.db");
  try {
    Connection refused(missing, OpenMode::read_write);
    FAIL() << "a missing file was opened";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.sqlite_code(), SQLITE_CANTOPEN);
    EXPECT_THAT(error.what(), HasSubstr(missing));
  }
  EXPECT_FALSE(std::filesystem::exists(missing));
  insert_item("a");
  Connection reader(path, OpenMode::read_only);
  EXPECT_EQ(reader.scalar("SELECT count(*) FROM items"), 1);
  try {
    reader.exec("INSERT INTO items (name) VALUES ('b')");
    FAIL() << "a read-only connection wrote";
  } catch (const StoreError& error) {
    EXPECT_EQ(error.sqlite_code() & 0xff, SQLITE_READONLY);
  }
  Connection writer(path, OpenMode::read_write);
  writer.exec("INSERT INTO items (name) VALUES ('b')");
  EXPECT_EQ(items(), 2);
}

TEST_F(SqliteTest, AWriteTransactionRollsBackUnlessCommitted) {
  {
    WriteTransaction transaction(connection);
    insert_item("dropped");
    EXPECT_EQ(items(), 1);
  }
  EXPECT_EQ(items(), 0);
  {
    WriteTransaction transaction(connection);
    insert_item("kept");
    transaction.commit();
  }
  Connection other(path, OpenMode::read_only);
  EXPECT_EQ(other.scalar("SELECT count(*) FROM items"), 1);
}

TEST_F(SqliteTest, AReadTransactionSeesOneSnapshot) {
  connection.exec("PRAGMA journal_mode=WAL");
  insert_item("a");
  Connection reader(path, OpenMode::read_only);
  {
    ReadTransaction snapshot(reader);
    EXPECT_EQ(reader.scalar("SELECT count(*) FROM items"), 1);
    insert_item("b");
    EXPECT_EQ(reader.scalar("SELECT count(*) FROM items"), 1);
  }
  EXPECT_EQ(reader.scalar("SELECT count(*) FROM items"), 2);
}

}  // namespace
}  // namespace endoswarm::store
