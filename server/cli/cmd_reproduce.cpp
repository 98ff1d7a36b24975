// `endoswarm reproduce`: the whole study of issue 7 in one command. The paper's
// study (robots 1-7 x runs, checkpoints 300 s and the duration), the ablation
// (each behaviour disabled in turn, and constant hormones, at 5 robots), the FSM
// baseline on the same seeds, and the same study on world2; writes a Markdown
// report with boxplot figures and every finding evaluated. The protocol and its
// statistics are sim::reproduce (sim/include/endoswarm/sim/reproduce.hpp); this
// parses the flags, prints the progress and the verdicts, and writes the report.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>
#include <thread>

#include "cli/commands.hpp"
#include "cli/controller_flag.hpp"
#include "cli/parse.hpp"
#include "cli/reproduce_report.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/findings.hpp"
#include "endoswarm/sim/reproduce.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::cli {

std::shared_ptr<const controller::Params> params_from_flag(const std::string& path);  // --params

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct ReproduceOptions {
  int threads = 0;
  std::string out = "reproduction";
  std::string report;
  int runs = 10;
  int resample_runs = 0;  // runs per count of the resampled studies (not given: runs)
  // The default study seed: none that the built-in parameters were tuned on
  // (their provenance lists 1-32).
  std::uint64_t seed = 1001;
  std::string scenario = "world1";
  std::string world2 = "world2";
  std::string robots = "1-7";
  double duration_s = 1200;
  int ablation_robots = 5;
  std::string params_file;
  std::string controller = "neural_endocrine";
  bool no_ablation = false, no_baseline = false, no_addons = false;
  std::string check_seeds;   // e.g. "1002-1009": the main study again on these study seeds
  std::string tuning_seeds;  // seeds not to judge on, beside the parameters' provenance
};

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The progress line on a terminal: "reproduce: STAGE  done/total runs, T s".
class Progress {
 public:
  Progress() : enabled_(isatty(STDERR_FILENO)) {}
  std::function<void(std::string_view, std::size_t, std::size_t)> callback() {
    if (!enabled_) return {};
    return [this](std::string_view stage, std::size_t done, std::size_t total) {
      const std::string name(stage);
      std::fprintf(stderr, "\rreproduce: %-28s %zu/%zu runs, %.0f s   ", name.c_str(), done, total,
                   seconds_since(start_));
      std::fflush(stderr);
    };
  }
  void finish() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  Clock::time_point start_ = Clock::now();
};

// "  LABEL: H of N of the paper's claims hold; h of n of the project's checks".
void print_held(const std::string& label, const std::vector<sim::Finding>& findings) {
  const auto claims = sim::held(findings, true), checks = sim::held(findings, false);
  std::cout << "  " << label << ": " << claims.held << " of " << claims.of
            << " of the paper's claims hold; " << checks.held << " of " << checks.of
            << " of the project's checks\n";
}

}  // namespace

void add_reproduce_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<ReproduceOptions>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Run the paper's whole study, the ablation, the FSM baseline and world2; write a report");
  cmd->add_option("--threads", o->threads, "Worker threads (default: hardware concurrency)");
  cmd->add_option("--out", o->out, "Directory for the report and its figures")
      ->capture_default_str();
  cmd->add_option("--report", o->report,
                  "Report file (default: OUT/report.md); figure links are relative to it");
  cmd->add_option("--runs", o->runs, "Repetitions per robot count")->capture_default_str();
  cmd->add_option("--seed", o->seed,
                  "Study seed of the main study (a test seed); run seeds derive from it")
      ->capture_default_str();
  cmd->add_option("--scenario", o->scenario, "Scenario of the main study")->capture_default_str();
  cmd->add_option("--world2", o->world2, "Scenario of the second study, or 'none'")
      ->capture_default_str();
  cmd->add_option("--robots", o->robots, "Robot counts, e.g. 1-7 or 1,3,5")->capture_default_str();
  cmd->add_option("--duration", o->duration_s,
                  "Simulated seconds per run (checkpoints: 300 s and the duration)")
      ->capture_default_str();
  cmd->add_option("--ablation-robots", o->ablation_robots, "Robots in the ablation runs")
      ->capture_default_str();
  cmd->add_option("--params", o->params_file, "Controller parameter file (JSON)");
  cmd->add_option("--controller", o->controller, controller_flag_help)->capture_default_str();
  cmd->add_option("--check-seeds", o->check_seeds,
                  "Study seeds on which to run the main study again and judge its findings, "
                  "e.g. 1002-1009 (a table of which hold where); test seeds, like --seed");
  cmd->add_option("--tuning-seeds", o->tuning_seeds,
                  "Study seeds the parameters were tuned on, beside those their provenance "
                  "lists; reproduce refuses to judge on any of them, e.g. 1-32");
  auto* resample_runs =
      cmd->add_option("--resample-runs", o->resample_runs,
                      "With --check-seeds: runs per robot count of the studies resampled from the "
                      "pooled runs, to estimate how often each finding holds (default: --runs)");
  cmd->add_flag("--no-ablation", o->no_ablation, "Skip the ablation");
  cmd->add_flag("--no-baseline", o->no_baseline, "Skip the FSM baseline");
  cmd->add_flag("--no-addons", o->no_addons,
                "Skip the add-on ablation (the main study with each mechanism the paper does "
                "not describe switched off, and with all of them off)");
  cmd->callback([o, resample_runs, &context] {
    const auto counts = parse_int_set("--robots", o->robots, 1, 1000);
    const auto check_seeds = o->check_seeds.empty()
                                 ? std::vector<int>{}
                                 : parse_int_set("--check-seeds", o->check_seeds, 0, 1 << 30);
    const auto extra_tuning = o->tuning_seeds.empty()
                                  ? std::vector<int>{}
                                  : parse_int_set("--tuning-seeds", o->tuning_seeds, 0, 1 << 30);
    if (o->runs < 1 || o->runs > 1000)
      throw UsageError("--runs: must be from 1 to 1000 (got " + std::to_string(o->runs) + ")");
    if (resample_runs->count() == 0) o->resample_runs = o->runs;
    if (o->resample_runs < 1 || o->resample_runs > 1000)
      throw UsageError("--resample-runs: must be from 1 to 1000 (got " +
                       std::to_string(o->resample_runs) + ")");
    if (!(o->duration_s > 0) || o->duration_s > 86400)
      throw UsageError("--duration: must be greater than 0 and at most 86400 seconds");
    if (o->ablation_robots < 1 || o->ablation_robots > 1000)
      throw UsageError("--ablation-robots: must be from 1 to 1000");
    if (o->out.empty()) throw UsageError("--out: must name a directory");
    int threads = o->threads;
    if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (threads < 1 || threads > 1024)
      throw UsageError("--threads: must be from 1 to 1024 (got " + std::to_string(threads) + ")");
    const auto kind = controller_from_flag(o->controller);
    // Fail before minutes of simulation, not after.
    require_gnuplot();
    const fs::path out_dir = o->out;
    const fs::path report_file = o->report.empty() ? out_dir / "report.md" : fs::path(o->report);
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec || !fs::is_directory(out_dir))
      throw UsageError("--out: cannot create directory '" + o->out + "'");

    sim::ReproduceSpec spec;
    spec.scenario = sim::resolve_scenario(o->scenario);
    spec.robot_counts = counts;
    spec.runs_per_count = o->runs;
    spec.resample_runs = o->resample_runs;
    spec.seed = o->seed;
    spec.check_seeds.assign(check_seeds.begin(), check_seeds.end());
    spec.tuning_seeds.assign(extra_tuning.begin(), extra_tuning.end());
    spec.duration_s = o->duration_s;
    spec.ablation_robots = o->ablation_robots;
    spec.params = params_from_flag(o->params_file);
    spec.controller = kind;
    spec.ablation = !o->no_ablation;
    spec.baseline = !o->no_baseline;
    spec.addons = !o->no_addons;
    spec.threads = threads;
    const auto params = spec.params ? spec.params : controller::default_params();
    // Seed discipline: the claims are judged only on seeds no tuning has seen.
    const auto tuning = sim::tuning_seeds(*params, spec.tuning_seeds);
    const std::string params_name =
        o->params_file.empty() ? "controller/params/default.json" : o->params_file;
    const auto refuse_tuning_seed = [&](const char* flag, std::uint64_t seed) {
      if (!std::binary_search(tuning.begin(), tuning.end(), seed)) return;
      const bool from_file = std::find(params->provenance.tuned_on_study_seeds.begin(),
                                       params->provenance.tuned_on_study_seeds.end(),
                                       seed) != params->provenance.tuned_on_study_seeds.end();
      throw UsageError(std::string(flag) + ": study seed " + std::to_string(seed) +
                       " is a tuning seed (" +
                       (from_file ? "listed in provenance.tuned_on_study_seeds of " + params_name
                                  : std::string("given with --tuning-seeds")) +
                       "); a claim judged on the seeds it was tuned on proves nothing: judge on "
                       "other seeds");
    };
    refuse_tuning_seed("--seed", o->seed);
    for (const int seed : check_seeds) refuse_tuning_seed("--check-seeds", seed);
    if (o->world2 != "none") spec.world2 = sim::resolve_scenario(o->world2, "--world2");
    sim::RunConfig config;
    config.duration_s = o->duration_s;
    config.checkpoints_s = sim::reproduce_checkpoints(o->duration_s);
    config.params = spec.params;
    config.controller = kind;
    for (const auto& scenario : {spec.scenario, spec.world2}) {
      if (!scenario) continue;
      config.scenario = scenario;
      for (const int n : counts) {
        config.robots = n;
        if (auto problems = sim::validate(config); !problems.empty())
          throw ValidationError("reproduce --robots " + std::to_string(n), problems);
      }
    }

    Progress progress;
    spec.on_progress = progress.callback();
    const auto reproduction = sim::reproduce(spec);
    progress.finish();
    const std::string params_source = o->params_file.empty()
                                          ? "the built-in controller/params/default.json"
                                          : "`" + o->params_file + "`";
    write_report(reproduction, params_source, report_file, out_dir);
    const auto& report = reproduction;
    std::cout << "reproduce: wrote " << report_file.string() << " (" << report.wall_s
              << " s wall)\n";
    std::cout << "  the paper's claims on study seed " << o->seed << " (a test seed):\n";
    bool checks_begun = false;  // the paper's claims come first, then the project's checks
    for (const auto& f : report.main.findings) {
      if (!f.from_paper() && !checks_begun) {
        checks_begun = true;
        std::cout << "  the project's own checks:\n";
      }
      std::cout << "  " << sim::verdict_text(f.verdict) << ": " << f.id << " — " << f.evidence
                << '\n';
    }
    for (const auto& c : report.seed_checks)
      print_held("seed " + std::to_string(c.seed), c.findings);
    for (const auto& v : report.addons) print_held("add-on " + v.name + " off", v.findings);
    if (!report.pooled_findings.empty()) {
      print_held("all seeds pooled", report.pooled_findings);
      for (std::size_t f = 0; f < report.pooled_hold_rates.size(); ++f)
        std::cout << "  in a study of " << o->resample_runs
                  << " runs per count, resampled: " << report.pooled_findings[f].id << " holds "
                  << std::lround(100 * report.pooled_hold_rates[f]) << "% of the time\n";
    }
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli
