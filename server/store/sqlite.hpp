// A thin RAII layer over the SQLite C API: a connection that caches its prepared
// statements, a statement with typed bind and column accessors, and a
// transaction guard. Every failure throws StoreError with SQLite's message.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace endoswarm::store {

/// A database failure (I/O, constraint, corrupt file, refused schema).
class StoreError : public std::runtime_error {
 public:
  explicit StoreError(const std::string& message, int sqlite_code = 0)
      : std::runtime_error(message), sqlite_code_(sqlite_code) {}
  /// SQLite's extended result code (SQLITE_FULL, SQLITE_IOERR_WRITE, ...), or 0
  /// when the failure is not SQLite's.
  int sqlite_code() const { return sqlite_code_; }

 private:
  int sqlite_code_ = 0;
};

/// A database file this process will not open, left untouched: not an SQLite
/// file, another application's, newer than the binary, damaged, or in use by
/// another endoswarm process (DatabaseInUse). The CLI's exit status 2.
class DatabaseRefused : public StoreError {
 public:
  using StoreError::StoreError;
};

class Statement {
 public:
  explicit Statement(sqlite3_stmt* statement) : statement_(statement) {}

  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, std::int64_t{value}); }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view text);
  Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Statement& bind_blob(int index, const void* data, std::size_t size);
  Statement& bind_null(int index);
  template <class T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind_null(index);
  }

  /// Advances to the next row; false when the statement is done.
  bool step();
  /// Runs a statement that returns no rows.
  void run() {
    while (step()) {
    }
  }

  bool is_null(int column) const;
  std::int64_t int64(int column) const { return sqlite3_column_int64(statement_, column); }
  double real(int column) const { return sqlite3_column_double(statement_, column); }
  std::string text(int column) const;
  std::optional<double> optional_real(int column) const;
  std::optional<std::string> optional_text(int column) const;
  std::string_view blob(int column) const;

 private:
  sqlite3_stmt* statement_;
};

/// A reset, cleared statement taken from the cache; resets again when dropped.
class CachedStatement {
 public:
  explicit CachedStatement(sqlite3_stmt* statement) : statement_(statement), view_(statement) {}
  ~CachedStatement() {
    sqlite3_reset(statement_);
    sqlite3_clear_bindings(statement_);
  }
  CachedStatement(const CachedStatement&) = delete;
  CachedStatement& operator=(const CachedStatement&) = delete;
  Statement* operator->() { return &view_; }
  Statement& operator*() { return view_; }

 private:
  sqlite3_stmt* statement_;
  Statement view_;
};

enum class OpenMode { read_write_create, read_write, read_only };

class Connection {
 public:
  Connection(const std::string& path, OpenMode mode);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Runs one or more statements without results (schema, pragmas).
  void exec(std::string_view sql);
  /// The prepared statement for `sql`, compiled once and reused.
  CachedStatement prepare(const std::string& sql);
  /// A single integer (e.g. PRAGMA user_version).
  std::int64_t scalar(const std::string& sql);
  std::int64_t last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }
  int changes() const { return sqlite3_changes(db_); }
  sqlite3* handle() const { return db_; }
  [[noreturn]] void fail(std::string_view what) const;

 private:
  sqlite3* db_ = nullptr;
  std::unordered_map<std::string, sqlite3_stmt*> cache_;
};

/// BEGIN IMMEDIATE ... COMMIT, rolled back unless commit() is called.
class WriteTransaction {
 public:
  explicit WriteTransaction(Connection& connection);
  ~WriteTransaction();
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;
  void commit();

 private:
  Connection& connection_;
  bool open_ = true;
};

/// Read transaction (BEGIN DEFERRED): one consistent snapshot for several queries.
class ReadTransaction {
 public:
  explicit ReadTransaction(Connection& connection);
  ~ReadTransaction();
  ReadTransaction(const ReadTransaction&) = delete;
  ReadTransaction& operator=(const ReadTransaction&) = delete;

 private:
  Connection& connection_;
};

}  // namespace endoswarm::store
