// The `endoswarm` subcommands. Each add_*_command registers one subcommand on
// the application; its callback runs the command and stores its exit status.
#pragma once

#include <stdexcept>
#include <string>

namespace CLI {
class App;
}

namespace endoswarm::cli {

/// Exit statuses shared by every subcommand.
inline constexpr int exit_ok = 0;
inline constexpr int exit_failure = 1;  // the command ran and failed (I/O, runtime)
inline constexpr int exit_usage = 2;    // bad flags or bad input: nothing was done

/// Thrown by a command for input it cannot accept; main prints it and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Context {
  int exit_code = exit_ok;
};

void add_run_command(CLI::App& app, Context& context);
void add_sweep_command(CLI::App& app, Context& context);
void add_train_command(CLI::App& app, Context& context);
void add_serve_command(CLI::App& app, Context& context);
void add_migrate_command(CLI::App& app, Context& context);
void add_db_command(CLI::App& app, Context& context);
void add_health_command(CLI::App& app, Context& context);
void add_reproduce_command(CLI::App& app, Context& context);
void add_plan_command(CLI::App& app, Context& context);
void add_collect_command(CLI::App& app, Context& context);

}  // namespace endoswarm::cli
