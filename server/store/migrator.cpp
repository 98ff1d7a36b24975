#include "store/migrator.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "endoswarm/core/embedded.hpp"
#include "store/trace_samples.hpp"

ENDOSWARM_DECLARE_EMBEDDED(endoswarm::store::data)

namespace endoswarm::store {
namespace {

std::vector<Migration> load_builtin() {
  std::vector<Migration> migrations;
  for (const auto& file : data::embedded_files()) {
    const std::string name(file.name);
    int version = 0;
    for (char c : name.substr(0, name.find('_'))) {
      if (c < '0' || c > '9') throw StoreError("migration file without a number: " + name);
      version = version * 10 + (c - '0');
    }
    migrations.push_back({version, name, file.text});
  }
  std::sort(migrations.begin(), migrations.end(),
            [](const Migration& a, const Migration& b) { return a.version < b.version; });
  for (std::size_t i = 0; i < migrations.size(); ++i)
    if (migrations[i].version != static_cast<int>(i) + 1)
      throw StoreError("migrations are not numbered 1, 2, 3, ...: " + migrations[i].name);
  return migrations;
}

}  // namespace

void check_sqlite_header(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return;
  if (!std::filesystem::is_regular_file(path, error))
    throw DatabaseRefused("refusing " + path + ": not a regular file");
  if (std::filesystem::file_size(path, error) == 0) return;
  std::ifstream in(path, std::ios::binary);
  std::array<char, 16> header{};
  in.read(header.data(), header.size());
  if (in.gcount() != 16 || std::memcmp(header.data(), "SQLite format 3\0", 16) != 0)
    throw DatabaseRefused("refusing " + path + ": not an SQLite database (left unchanged)");
}

std::span<const Migration> builtin_migrations() {
  static const std::vector<Migration> migrations = load_builtin();
  return migrations;
}

int latest_schema_version() {
  return static_cast<int>(builtin_migrations().size());
}

MigrationReport migrate(Connection& connection, std::span<const Migration> migrations) {
  const int latest = static_cast<int>(migrations.size());
  // SQL functions that migrations call (0004 packs the old traces).
  register_trace_functions(connection.handle());
  MigrationReport report;
  report.from_version = static_cast<int>(connection.scalar("PRAGMA user_version"));
  report.to_version = report.from_version;
  for (const auto& migration : migrations) {
    if (migration.version <= report.to_version) continue;
    WriteTransaction transaction(connection);
    // Another process may have migrated since we looked.
    const int current = static_cast<int>(connection.scalar("PRAGMA user_version"));
    if (current >= migration.version) {
      report.to_version = current;
      continue;
    }
    try {
      connection.exec(migration.sql);
    } catch (const StoreError& e) {
      throw StoreError("migration " + migration.name + " failed: " + e.what());
    }
    connection.exec("PRAGMA user_version = " + std::to_string(migration.version));
    transaction.commit();
    report.to_version = migration.version;
  }
  if (report.to_version > latest)
    throw StoreError("database schema version " + std::to_string(report.to_version) +
                     " is newer than this endoswarm (" + std::to_string(latest) + ")");
  return report;
}

std::string integrity_problems(Connection& connection, IntegrityCheck check, int max_lines) {
  std::string problems;
  try {
    auto select =
        connection.prepare(check == IntegrityCheck::quick
                               ? "PRAGMA quick_check(" + std::to_string(max_lines) + ")"
                               : "PRAGMA integrity_check(" + std::to_string(max_lines) + ")");
    while (select->step()) {
      const auto line = select->text(0);
      if (line == "ok") continue;
      if (!problems.empty()) problems += '\n';
      problems += line;
    }
  } catch (const StoreError& e) {
    // A file too damaged for the check to run: that is its finding.
    if (!problems.empty()) problems += '\n';
    problems += e.what();
  }
  return problems;
}

MigrationReport migrate(const std::string& path, std::span<const Migration> migrations,
                        IntegrityCheck check) {
  check_sqlite_header(path);
  Connection connection(path, OpenMode::read_write_create);
  const int latest = static_cast<int>(migrations.size());
  std::int64_t version = 0, app_id = 0, objects = 0;
  try {
    version = connection.scalar("PRAGMA user_version");
    app_id = connection.scalar("PRAGMA application_id");
    objects = connection.scalar("SELECT count(*) FROM sqlite_schema");
  } catch (const StoreError& e) {
    throw DatabaseRefused("refusing " + path + ": unreadable database (" + e.what() + ")");
  }
  if (app_id != application_id && (version != 0 || objects != 0))
    throw DatabaseRefused("refusing " + path +
                     ": it is an SQLite database of another application (no endoswarm "
                     "application_id); left unchanged");
  if (version > latest)
    throw DatabaseRefused("refusing " + path + ": its schema version " + std::to_string(version) +
                     " is newer than this endoswarm binary supports (" + std::to_string(latest) +
                     "); upgrade endoswarm");
  if (objects != 0) {
    const auto problems = integrity_problems(connection, check);
    if (!problems.empty())
      throw DatabaseRefused(
          "refusing " + path + ": it is damaged (" +
          (check == IntegrityCheck::quick ? "PRAGMA quick_check" : "PRAGMA integrity_check") +
          ": " + problems.substr(0, problems.find('\n')) +
          "); left unchanged: restore a backup, or see `endoswarm db check --db " + path + "`");
  }
  connection.exec("PRAGMA journal_mode = WAL");
  connection.exec("PRAGMA foreign_keys = ON");
  return migrate(connection, migrations);
}

}  // namespace endoswarm::store
