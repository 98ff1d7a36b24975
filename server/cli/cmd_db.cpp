// `endoswarm db check|backup|vacuum --db FILE`: look after a database file.
// check and backup are safe while a server uses the file (they only read;
// backup goes through SQLite's online backup API); vacuum rewrites the file and
// so refuses while a server holds it.
#include <sqlite3.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli/commands.hpp"
#include "store/instance_lock.hpp"
#include "store/migrator.hpp"
#include "store/sqlite.hpp"

namespace endoswarm::cli {
namespace {

struct DbFlags {
  std::string db;
  bool quick = false;
  std::string to;
};

// An existing SQLite file, or a usage error (exit status 2).
void require_database(const std::string& command, const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error))
    throw UsageError("db " + command + ": no such file: " + path);
  try {
    store::check_sqlite_header(path);
  } catch (const store::DatabaseRefused& e) {
    throw UsageError("db " + command + ": " + e.what());
  }
}

int check(const DbFlags& flags) {
  require_database("check", flags.db);
  store::Connection connection(flags.db, store::OpenMode::read_only);
  const auto check = flags.quick ? store::IntegrityCheck::quick : store::IntegrityCheck::full;
  const auto problems = store::integrity_problems(connection, check, 100);
  if (problems.empty()) {
    std::cout << flags.db << ": ok (" << (flags.quick ? "quick_check" : "integrity_check")
              << ")\n";
    return exit_ok;
  }
  std::cout << flags.db << ": damaged\n" << problems << "\n";
  return exit_failure;
}

int backup(const DbFlags& flags) {
  require_database("backup", flags.db);
  std::error_code error;
  if (std::filesystem::exists(flags.to, error))
    throw UsageError("db backup: --to " + flags.to + " exists; give a new file");
  const std::string partial = flags.to + ".partial";
  std::filesystem::remove(partial, error);
  store::Connection source(flags.db, store::OpenMode::read_only);
  int pages = 0;
  {
    store::Connection copy(partial, store::OpenMode::read_write_create);
    sqlite3_backup* job = sqlite3_backup_init(copy.handle(), "main", source.handle(), "main");
    if (job == nullptr) copy.fail("starting the backup");
    // A few pages at a time, so that a server writing meanwhile is not held up.
    int rc = SQLITE_OK;
    while ((rc = sqlite3_backup_step(job, 64)) == SQLITE_OK || rc == SQLITE_BUSY ||
           rc == SQLITE_LOCKED)
      if (rc != SQLITE_OK) sqlite3_sleep(5);
    pages = sqlite3_backup_pagecount(job);
    sqlite3_backup_finish(job);
    if (rc != SQLITE_DONE) {
      std::filesystem::remove(partial, error);
      throw std::runtime_error(std::string("backup failed: ") + sqlite3_errstr(rc));
    }
    if (const auto problems = store::integrity_problems(copy, store::IntegrityCheck::quick);
        !problems.empty()) {
      std::filesystem::remove(partial, error);
      throw std::runtime_error("the backup does not pass quick_check: " + problems);
    }
  }
  std::filesystem::rename(partial, flags.to);
  std::cout << "backed up " << flags.db << " to " << flags.to << " (" << pages << " pages)\n";
  return exit_ok;
}

int vacuum(const DbFlags& flags) {
  require_database("vacuum", flags.db);
  std::optional<store::InstanceLock> lock;
  try {
    lock.emplace(flags.db);
  } catch (const store::DatabaseInUse& e) {
    throw UsageError(std::string("db vacuum: ") + e.what());
  }
  const auto before = std::filesystem::file_size(flags.db);
  {
    store::Connection connection(flags.db, store::OpenMode::read_write);
    connection.exec("VACUUM");
    connection.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  std::cout << "vacuumed " << flags.db << ": " << before << " -> "
            << std::filesystem::file_size(flags.db) << " bytes\n";
  return exit_ok;
}

}  // namespace

void add_db_command(CLI::App& app, Context& context) {
  auto flags = std::make_shared<DbFlags>();
  auto* db = app.add_subcommand("db", "Check, back up or vacuum a database file");
  db->require_subcommand(1);
  auto* check_command = db->add_subcommand(
      "check", "Check the file (PRAGMA integrity_check): exit 0 when sound, 1 when damaged");
  check_command->add_option("--db", flags->db, "SQLite database file")->required();
  check_command->add_flag("--quick", flags->quick, "PRAGMA quick_check instead (faster)");
  check_command->callback([flags, &context] { context.exit_code = check(*flags); });
  auto* backup_command = db->add_subcommand(
      "backup", "Copy the file through SQLite's online backup (safe while serving)");
  backup_command->add_option("--db", flags->db, "SQLite database file")->required();
  backup_command->add_option("--to", flags->to, "The new file to write")->required();
  backup_command->callback([flags, &context] { context.exit_code = backup(*flags); });
  auto* vacuum_command = db->add_subcommand(
      "vacuum", "Rewrite the file compactly (refused while a server uses it)");
  vacuum_command->add_option("--db", flags->db, "SQLite database file")->required();
  vacuum_command->callback([flags, &context] { context.exit_code = vacuum(*flags); });
}

}  // namespace endoswarm::cli
