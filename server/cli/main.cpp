// endoswarm: the command line. Parsing is CLI11's; each subcommand lives in its
// own cmd_*.cpp and reports its exit status through the shared Context.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "cli/commands.hpp"
#include "endoswarm/core/problems.hpp"
#include "endoswarm/version.hpp"

int main(int argc, char** argv) {
  using namespace endoswarm::cli;
  CLI::App app{"endoswarm: neural-endocrine swarm foraging experiments (Timmis, Murray & Neal)",
               "endoswarm"};
  app.set_version_flag("--version", std::string("endoswarm ") + endoswarm::version);
  // At most one subcommand; "none given" is reported after parsing, so that an
  // unknown word or flag is named in the error rather than hidden behind it.
  app.require_subcommand(0, 1);
  app.fallthrough(false);

  Context context;
  // Subcommands (each helper file registers one).
  add_serve_command(app, context);
  add_migrate_command(app, context);
  add_db_command(app, context);
  add_health_command(app, context);
  add_train_command(app, context);
  add_run_command(app, context);
  add_sweep_command(app, context);
  add_reproduce_command(app, context);
  add_plan_command(app, context);
  add_collect_command(app, context);

  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      std::cerr << "endoswarm: a subcommand is required\nRun 'endoswarm --help' for usage.\n";
      return exit_usage;
    }
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, then a pointer to --help; always status 2 for bad usage.
    std::cerr << "endoswarm: " << e.what() << "\nRun 'endoswarm --help' for usage.\n";
    return exit_usage;
  } catch (const endoswarm::ValidationError& e) {
    std::cerr << "endoswarm: " << e.what() << "\n";
    return exit_usage;
  } catch (const UsageError& e) {
    std::cerr << "endoswarm: " << e.what() << "\n";
    return exit_usage;
  } catch (const std::exception& e) {
    std::cerr << "endoswarm: error: " << e.what() << "\n";
    return exit_failure;
  }
  return context.exit_code;
}
