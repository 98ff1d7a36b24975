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
#include "cli/parse.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/seeds.hpp"
#include "endoswarm/sim/stats.hpp"
#include "endoswarm/sim/sweep.hpp"

namespace endoswarm::cli {

std::shared_ptr<const controller::Params> params_from_flag(const std::string& path);  // cmd_run.cpp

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

struct Job {
  int robots = 0;
  int repetition = 0;
  std::uint64_t seed = 0;
  std::vector<sim::Checkpoint> checkpoints;
  int crashes = 0;
};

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

// Statistics of total and per-robot collected rubbish at checkpoint `c` over the runs of `robots`.
std::pair<sim::BoxStats, sim::BoxStats> stats_at(const std::vector<Job>& jobs, int robots,
                                                 std::size_t c) {
  std::vector<double> total, per_robot;
  for (const auto& j : jobs) {
    if (j.robots != robots) continue;
    total.push_back(j.checkpoints[c].collected);
    per_robot.push_back(static_cast<double>(j.checkpoints[c].collected) / robots);
  }
  return {sim::box_stats(total), sim::box_stats(per_robot)};
}

nlohmann::json sweep_json(const SweepOptions& o, const std::vector<int>& robot_counts,
                          const std::vector<double>& checkpoints, const std::vector<Job>& jobs,
                          double wall_s) {
  auto groups = nlohmann::json::array();
  for (const int n : robot_counts) {
    auto at = nlohmann::json::array();
    for (std::size_t c = 0; c < checkpoints.size(); ++c) {
      const auto [total, per_robot] = stats_at(jobs, n, c);
      at.push_back({{"t_s", checkpoints[c]},
                    {"collected", sim::to_json(total)},
                    {"per_robot", sim::to_json(per_robot)}});
    }
    auto runs = nlohmann::json::array();
    for (const auto& j : jobs) {
      if (j.robots != n) continue;
      auto collected = nlohmann::json::array();
      for (const auto& c : j.checkpoints) collected.push_back(c.collected);
      runs.push_back({{"repetition", j.repetition},
                      {"seed", j.seed},
                      {"collected", collected},
                      {"crashes", j.crashes}});
    }
    groups.push_back({{"robots", n}, {"checkpoints", at}, {"runs", runs}});
  }
  const double simulated_s = static_cast<double>(jobs.size()) * o.duration_s;
  return {{"scenario", o.scenario},
          {"robots", robot_counts},
          {"runs", o.runs},
          {"duration_s", o.duration_s},
          {"seed", o.seed},
          {"checkpoints_s", checkpoints},
          {"results", groups},
          {"wall_s", wall_s},
          {"real_time_factor", wall_s > 0 ? simulated_s / wall_s : 0.0}};
}

std::string number(double v) {
  return nlohmann::json(v).dump();
}

std::string outliers_text(const sim::BoxStats& s, const char* separator) {
  std::string text;
  for (const double v : s.outliers) {
    if (!text.empty()) text.append(separator);
    text.append(number(v));
  }
  return text;
}

void print_csv(std::ostream& out, const nlohmann::json& j) {
  out << "robots,t_s,measure,n,min,q1,median,q3,max,outliers,seeds\n";
  for (const auto& g : j["results"]) {
    std::string seeds;
    for (const auto& r : g["runs"]) {
      if (!seeds.empty()) seeds.push_back(';');
      seeds.append(r["seed"].dump());
    }
    for (const auto& c : g["checkpoints"])
      for (const char* measure : {"collected", "per_robot"}) {
        const auto& s = c[measure];
        std::string outliers;
        for (const auto& v : s["outliers"]) {
          if (!outliers.empty()) outliers.push_back(';');
          outliers.append(v.dump());
        }
        out << g["robots"] << ',' << c["t_s"].dump() << ',' << measure << ',' << s["n"] << ','
            << s["min"].dump() << ',' << s["q1"].dump() << ',' << s["median"].dump() << ','
            << s["q3"].dump() << ',' << s["max"].dump() << ',' << outliers << ',' << seeds << '\n';
      }
  }
}

void print_table(std::ostream& out, const SweepOptions& o, const std::vector<int>& robot_counts,
                 const std::vector<double>& checkpoints, const std::vector<Job>& jobs,
                 double wall_s) {
  char line[256];
  out << "sweep of " << o.scenario << ": " << o.runs << " runs of " << number(o.duration_s)
      << " s per robot count, seed " << o.seed << ", " << number(wall_s) << " s wall\n\n";
  std::snprintf(line, sizeof line, "%6s %7s | %-38s | %-38s\n", "robots", "t_s",
                "collected: min q1 median q3 max", "per robot: min q1 median q3 max");
  out << line;
  for (const int n : robot_counts)
    for (std::size_t c = 0; c < checkpoints.size(); ++c) {
      const auto [t, p] = stats_at(jobs, n, c);
      std::snprintf(
          line, sizeof line,
          "%6d %7s | %4.0f %5.2f %6.2f %5.2f %4.0f  %-12s| %5.2f %5.2f %5.2f %5.2f %5.2f  %s\n", n,
          number(checkpoints[c]).c_str(), t.min, t.q1, t.median, t.q3, t.max,
          outliers_text(t, " ").c_str(), p.min, p.q1, p.median, p.q3, p.max,
          outliers_text(p, " ").c_str());
      out << line;
    }
  out << "\nrun seeds (rerun one with: endoswarm run --scenario " << o.scenario
      << " --robots N --seed S --duration " << number(o.duration_s) << "):\n";
  for (const int n : robot_counts) {
    out << "  robots " << n << ":";
    for (const auto& j : jobs)
      if (j.robots == n) out << ' ' << j.seed;
    out << '\n';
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
        throw UsageError("--checkpoints: " + number(t) + " s is not within the run (0, " +
                         number(o->duration_s) + "] s");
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
    const auto j = sweep_json(*o, robot_counts, checkpoints, jobs, wall_s);
    if (o->json)
      std::cout << j.dump(2) << '\n';
    else if (o->csv)
      print_csv(std::cout, j);
    else
      print_table(std::cout, *o, robot_counts, checkpoints, jobs, wall_s);
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli
