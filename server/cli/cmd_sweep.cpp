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
#include "cli/params_flag.hpp"
#include "cli/parse.hpp"
#include "cli/sweep_report.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/seeds.hpp"
#include "endoswarm/sim/stats.hpp"
#include "endoswarm/sim/sweep.hpp"

namespace endoswarm::cli {

namespace {

struct SweepOptions {
  std::string scenario;
  std::string robots = "1-7";
  int runs = 10;
  double duration_s = 1200;
  std::string checkpoints;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string params_file;
  std::string controller = "neural_endocrine";
  bool json = false, csv = false;
};

using Job = SweepRun;

// Runs every job on `threads` threads (sim::run_study); results land in the jobs themselves.
void run_all(std::vector<Job>& jobs, const sim::RunConfig& base, const std::vector<int>& counts,
             int runs, std::uint64_t seed, int threads) {
  const bool progress = isatty(STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  sim::StudyOptions study;
  study.robot_counts = counts;
  study.runs_per_count = runs;
  study.seed = seed;
  study.threads = threads;
  if (progress)
    study.on_progress = [start](std::size_t finished, std::size_t total) {
      const double wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\rsweep: %zu/%zu runs, %.1f s", finished, total, wall_s);
      std::fflush(stderr);
    };
  auto results = sim::run_study(base, study);
  if (progress) std::fprintf(stderr, "\n");
  // run_study returns counts outer, repetitions inner: the order the jobs were made in.
  for (std::size_t i = 0; i < jobs.size() && i < results.size(); ++i) {
    jobs[i].checkpoints = std::move(results[i].checkpoints);
    jobs[i].crashes = results[i].crashes;
  }
}

}  // namespace

void add_sweep_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Run the paper's experiment: every robot count x runs, in parallel, with boxplot statistics");
  cmd->add_option("--scenario", o->scenario, "Built-in scenario or a .json file")->required();
  cmd->add_option("--robots", o->robots, "Robot counts, e.g. 1-7 or 1,3,5")->capture_default_str();
  cmd->add_option("--runs", o->runs, "Repetitions per robot count")->capture_default_str();
  cmd->add_option("--duration", o->duration_s, "Simulated duration of each run, seconds")
      ->capture_default_str();
  cmd->add_option("--checkpoints", o->checkpoints,
                  "Times to record, seconds (default: the duration)");
  cmd->add_option("--seed", o->seed, "Sweep seed; run seeds derive from it")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (default: hardware concurrency)");
  cmd->add_option("--params", o->params_file, "Controller parameter file (JSON)");
  cmd->add_option("--controller", o->controller, controller_flag_help)->capture_default_str();
  auto* json_flag = cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("--csv", o->csv, "Print CSV")->excludes(json_flag);
  cmd->callback([o, &context] {
    const auto robot_counts = parse_int_set("--robots", o->robots, 1, 1000);
    if (o->runs < 1 || o->runs > 100000)
      throw UsageError("--runs: must be from 1 to 100000 (got " + std::to_string(o->runs) + ")");
    if (!(o->duration_s > 0) || o->duration_s > 86400)
      throw UsageError("--duration: must be greater than 0 and at most 86400 seconds");
    const auto checkpoints = o->checkpoints.empty()
                                 ? std::vector<double>{o->duration_s}
                                 : parse_number_list("--checkpoints", o->checkpoints);
    for (const double t : checkpoints)
      if (t <= 0 || t > o->duration_s)
        throw UsageError("--checkpoints: " + format_number(t) + " s is not within the run (0, " +
                         format_number(o->duration_s) + "] s");
    int threads = o->threads;
    if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (threads < 1 || threads > 1024)
      throw UsageError("--threads: must be from 1 to 1024 (got " + std::to_string(threads) + ")");
    sim::RunConfig base;
    base.scenario = sim::resolve_scenario(o->scenario);
    base.duration_s = o->duration_s;
    base.checkpoints_s = checkpoints;
    base.params = params_from_flag(o->params_file);
    base.controller = controller_from_flag(o->controller);
    for (const int n : robot_counts) {
      base.robots = n;
      if (auto problems = sim::validate(base); !problems.empty())
        throw ValidationError("sweep --robots " + std::to_string(n), problems);
    }
    std::vector<Job> jobs;
    for (const int n : robot_counts)
      for (int rep = 0; rep < o->runs; ++rep)
        jobs.push_back(
            {n,
             rep,
             sim::run_seed(o->seed, static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(rep)),
             {},
             0});
    const auto start = std::chrono::steady_clock::now();
    run_all(jobs, base, robot_counts, o->runs, o->seed, threads);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const SweepHeader header{o->scenario,   robot_counts, o->runs,
                             o->duration_s, o->seed,      checkpoints};
    print_sweep_report(std::cout,
                       o->json  ? ReportFormat::json
                       : o->csv ? ReportFormat::csv
                                : ReportFormat::table,
                       header, jobs, wall_s);
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli
