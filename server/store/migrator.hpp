// Schema migrations: the numbered files migrations/NNNN_name.sql compiled into
// the binary, applied in order, each in its own transaction, with the schema
// version kept in PRAGMA user_version. Files that are not ours are refused
// before anything is written to them.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "store/sqlite.hpp"

namespace endoswarm::store {

/// PRAGMA application_id of an endoswarm database (set by 0001_init.sql).
inline constexpr std::int64_t application_id = 1164862547;

struct Migration {
  int version = 0;   // the file's number, 1-based and consecutive
  std::string name;  // file name, e.g. "0001_init.sql"
  std::string_view sql;
};

/// The migrations compiled into this binary, in version order.
std::span<const Migration> builtin_migrations();

/// The schema version this binary writes (the last migration's number).
int latest_schema_version();

/// Refuses (DatabaseRefused) a path that is not a regular file, or a non-empty
/// file whose first 16 bytes are not SQLite's magic string; a missing or empty
/// file passes.
void check_sqlite_header(const std::string& path);

/// How thoroughly a file is checked before it is used: `quick` is PRAGMA
/// quick_check (page structure, O(pages)), `full` PRAGMA integrity_check (also
/// indexes against their tables).
enum class IntegrityCheck { quick, full };

/// The check's findings on `connection`: empty when the file is sound, else
/// SQLite's messages, one per line (at most `max_lines`), or the error that
/// stopped the check from running.
std::string integrity_problems(Connection& connection, IntegrityCheck check,
                               int max_lines = 20);

struct MigrationReport {
  int from_version = 0;
  int to_version = 0;
};

/// Opens (or creates) `path`, checks that it is an endoswarm database no newer
/// than `migrations`, switches it to WAL and applies the pending migrations.
/// Throws DatabaseRefused, leaving the file's bytes untouched, when it is not
/// an SQLite file, is another application's database, is newer than the
/// binary, or fails `check` (run on every existing endoswarm file).
MigrationReport migrate(const std::string& path,
                        std::span<const Migration> migrations = builtin_migrations(),
                        IntegrityCheck check = IntegrityCheck::quick);

/// Applies pending migrations on an already checked, open connection.
MigrationReport migrate(Connection& connection, std::span<const Migration> migrations);

}  // namespace endoswarm::store
