// `endoswarm sweep`: the paper's experiment in one command. Every robot count
// times every repetition, in parallel on N threads; each run's seed is
// sim::run_seed(seed, robots, repetition), so the output does not depend on N
// and any run can be repeated alone with `endoswarm run --seed`.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "cli/commands.hpp"
#include "cli/controller_flag.hpp"
#include "cli/experiment_flags.hpp"
#include "cli/sweep_report.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/stats.hpp"
#include "endoswarm/sim/sweep.hpp"

namespace endoswarm::cli {

namespace {

struct SweepOptions {
  ExperimentFlags experiment;
  int threads = 0;
  std::string controller = "neural_endocrine";
  bool json = false, csv = false;
};

using Job = SweepRun;

// Runs every run of `spec` on `threads` threads (sim::run_study), in sim::expand's order.
std::vector<Job> run_all(const sim::ExperimentSpec& spec, sim::ControllerKind controller,
                         int threads) {
  const bool progress = isatty(STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  sim::StudyOptions study;
  study.threads = threads;
  if (progress)
    study.on_progress = [start](std::size_t finished, std::size_t total) {
      const double wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\rsweep: %zu/%zu runs, %.1f s", finished, total, wall_s);
      std::fflush(stderr);
    };
  auto results = sim::run_study(spec, study, controller);
  if (progress) std::fprintf(stderr, "\n");
  std::vector<Job> jobs;
  for (auto& r : results)
    jobs.push_back({r.robots, r.repetition, r.seed, std::move(r.checkpoints), r.crashes});
  return jobs;
}

}  // namespace

void add_sweep_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Run the paper's experiment: every robot count x runs, in parallel, with boxplot statistics");
  cmd->add_option("--scenario", o->experiment.scenario, "Built-in scenario or a .json file")
      ->required();
  add_experiment_flags(*cmd, o->experiment);
  cmd->add_option("--threads", o->threads, "Worker threads (default: hardware concurrency)");
  add_params_flag(*cmd, o->experiment);
  cmd->add_option("--controller", o->controller, controller_flag_help)->capture_default_str();
  auto* json_flag = cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("--csv", o->csv, "Print CSV")->excludes(json_flag);
  cmd->callback([o, &context] {
    const auto spec = spec_from_flags(o->experiment, "sweep");
    int threads = o->threads;
    if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (threads < 1 || threads > 1024)
      throw UsageError("--threads: must be from 1 to 1024 (got " + std::to_string(threads) + ")");
    const auto controller = controller_from_flag(o->controller);
    const auto start = std::chrono::steady_clock::now();
    const auto jobs = run_all(spec, controller, threads);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    print_sweep_report(std::cout,
                       o->json  ? ReportFormat::json
                       : o->csv ? ReportFormat::csv
                                : ReportFormat::table,
                       spec, o->experiment.scenario /* as given: a name or a file */, jobs, wall_s);
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli
