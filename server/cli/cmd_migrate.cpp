// `endoswarm migrate --db FILE`: applies the schema migrations and exits.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli/commands.hpp"
#include "store/instance_lock.hpp"
#include "store/migrator.hpp"

namespace endoswarm::cli {

void add_migrate_command(CLI::App& app, Context& context) {
  auto db = std::make_shared<std::string>();
  auto* command = app.add_subcommand("migrate", "Create or upgrade a database's schema");
  command->add_option("--db", *db, "SQLite database file")->required();
  command->callback([db, &context] {
    try {
      const store::InstanceLock lock(*db);  // not under a running server
      const auto report = store::migrate(*db);
      std::cout << "migrated " << *db << " from schema version " << report.from_version << " to "
                << report.to_version << "\n";
      context.exit_code = exit_ok;
    } catch (const store::DatabaseRefused& e) {  // in use, foreign, newer or damaged
      throw UsageError(std::string("migrate: ") + e.what());  // exit status 2
    } catch (const store::StoreError& e) {
      std::cerr << "endoswarm migrate: " << e.what() << "\n";
      context.exit_code = exit_failure;
    }
  });
}

}  // namespace endoswarm::cli
