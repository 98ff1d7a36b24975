// `endoswarm reproduce`: the whole study of issue 7 in one command. The paper's
// study (robots 1-7 x runs, checkpoints 300 s and the duration), the ablation
// (each behaviour disabled in turn, and constant hormones, at 5 robots), the FSM
// baseline on the same seeds, and the same study on world2; writes a Markdown
// report with boxplot figures and every finding evaluated.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>

#include "cli/commands.hpp"
#include "cli/controller_flag.hpp"
#include "cli/parse.hpp"
#include "cli/reproduce_report.hpp"
#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/addons.hpp"
#include "endoswarm/sim/findings.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/sweep.hpp"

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

class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), enabled_(isatty(STDERR_FILENO)) {}
  std::function<void(std::size_t, std::size_t)> stage(std::string name) {
    if (!enabled_) return {};
    const std::size_t before = done_;
    return [this, name = std::move(name), before](std::size_t finished, std::size_t) {
      done_ = before + finished;
      std::fprintf(stderr, "\rreproduce: %-28s %zu/%zu runs, %.0f s   ", name.c_str(), done_,
                   total_, seconds_since(start_));
      std::fflush(stderr);
    };
  }
  void finish() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  std::size_t total_, done_ = 0;
  bool enabled_;
  Clock::time_point start_ = Clock::now();
};

std::vector<sim::StudyRun> study(const sim::RunConfig& base, const std::vector<int>& counts,
                                 const ReproduceOptions& o, int threads,
                                 std::function<void(std::size_t, std::size_t)> progress) {
  sim::StudyOptions s;
  s.robot_counts = counts;
  s.runs_per_count = o.runs;
  s.seed = o.seed;
  s.threads = threads;
  s.on_progress = std::move(progress);
  return sim::run_study(base, s);
}

// "  LABEL: H of N of the paper's claims hold; h of n of the project's checks".
void print_held(const std::string& label, const std::vector<sim::Finding>& findings) {
  const auto claims = sim::held(findings, true), checks = sim::held(findings, false);
  std::cout << "  " << label << ": " << claims.held << " of " << claims.of
            << " of the paper's claims hold; " << checks.held << " of " << checks.of
            << " of the project's checks\n";
}

sim::StudySummary summarize_runs(const std::vector<sim::StudyRun>& runs,
                                 const sim::RunConfig& base) {
  int rubbish = 20;
  if (!runs.empty() && runs.front().metrics)
    rubbish = runs.front().metrics->value("rubbish_total", 20);
  return sim::summarize(runs, base.checkpoints_s, rubbish, base.duration_s);
}

ReportStudy make_study(std::string key, std::string title, const sim::RunConfig& base,
                       const std::vector<int>& counts, const ReproduceOptions& o, int threads,
                       Progress& progress, const sim::FindingOptions& thresholds) {
  ReportStudy s;
  s.key = std::move(key);
  s.title = std::move(title);
  s.scenario = sim::scenario_name(*base.scenario);
  s.controller = base.controller;
  const auto start = Clock::now();
  s.runs = study(base, counts, o, threads, progress.stage(s.title));
  s.wall_s = seconds_since(start);
  s.summary = summarize_runs(s.runs, base);
  s.findings = sim::evaluate_findings(s.summary, thresholds);
  return s;
}

// Each gland's mean concentration over the runs (the constants of the
// "hormones constant" ablation).
nlohmann::json mean_concentrations(const std::vector<sim::StudyRun>& runs,
                                   const controller::Params& params) {
  nlohmann::json constants = nlohmann::json::object();
  for (const auto& name : controller::gland_names(params)) {
    double sum = 0;
    int n = 0;
    for (const auto& r : runs)
      if (r.metrics && r.metrics->contains("mean_concentration")) {
        sum += (*r.metrics)["mean_concentration"].value(name, 0.0);
        ++n;
      }
    constants[name] = n > 0 ? sum / n : 0.0;
  }
  return constants;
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

    sim::RunConfig base;
    base.scenario = sim::resolve_scenario(o->scenario);
    base.duration_s = o->duration_s;
    base.checkpoints_s = o->duration_s > 300 ? std::vector<double>{300, o->duration_s}
                                             : std::vector<double>{o->duration_s};
    base.params = params_from_flag(o->params_file);
    base.controller = kind;
    const auto params = base.params ? base.params : controller::default_params();
    // Seed discipline: the claims are judged only on seeds no tuning has seen.
    std::set<std::uint64_t> tuning(params->provenance.tuned_on_study_seeds.begin(),
                                   params->provenance.tuned_on_study_seeds.end());
    for (const int seed : extra_tuning) tuning.insert(static_cast<std::uint64_t>(seed));
    const std::string params_name =
        o->params_file.empty() ? "controller/params/default.json" : o->params_file;
    const auto refuse_tuning_seed = [&](const char* flag, std::uint64_t seed) {
      if (!tuning.contains(seed)) return;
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
    std::shared_ptr<const sim::Scenario> world2;
    if (o->world2 != "none") world2 = sim::resolve_scenario(o->world2, "--world2");
    for (const auto& scenario : {base.scenario, world2}) {
      if (!scenario) continue;
      auto c = base;
      c.scenario = scenario;
      for (const int n : counts) {
        c.robots = n;
        if (auto problems = sim::validate(c); !problems.empty())
          throw ValidationError("reproduce --robots " + std::to_string(n), problems);
      }
    }
    sim::FindingOptions thresholds;
    thresholds.early_s = base.checkpoints_s.front();
    thresholds.late_s = base.checkpoints_s.back();
    thresholds.bootstrap_seed = o->seed;

    const bool ablation = !o->no_ablation && kind == sim::ControllerKind::neural_endocrine;
    const bool baseline = !o->no_baseline && kind == sim::ControllerKind::neural_endocrine;
    std::vector<const sim::AddOn*> addons;
    if (!o->no_addons && kind == sim::ControllerKind::neural_endocrine)
      for (const auto& a : sim::addons())
        if (sim::addon_applies(a, base)) addons.push_back(&a);
    const std::size_t per_study = counts.size() * static_cast<std::size_t>(o->runs);
    const std::size_t total =
        per_study * (1 + check_seeds.size() + (baseline ? 1 : 0) + (world2 ? 1 : 0) +
                     (addons.empty() ? 0 : addons.size() + 1)) +
        (ablation ? (controller::behaviour_count + 2) * static_cast<std::size_t>(o->runs) : 0);
    Progress progress(total);
    const auto start = Clock::now();

    Report report;
    report.seed = o->seed;
    report.tuning_seeds.assign(tuning.begin(), tuning.end());
    report.runs_per_count = o->runs;
    report.duration_s = o->duration_s;
    report.checkpoints_s = base.checkpoints_s;
    report.threads = threads;
    report.params_source = o->params_file.empty() ? "the built-in controller/params/default.json"
                                                  : "`" + o->params_file + "`";
    report.params = controller::params_document(*params);
    report.ablation_robots = o->ablation_robots;
    const std::string name = sim::scenario_name(*base.scenario);
    const std::string controller_title =
        kind == sim::ControllerKind::fsm ? "FSM baseline" : "neural-endocrine";
    report.main = make_study(name, name + ", " + controller_title, base, counts, *o, threads,
                             progress, thresholds);

    // The main study's runs and every check seed's, judged together below.
    std::vector<sim::StudyRun> pooled;
    if (!check_seeds.empty()) pooled = report.main.runs;
    for (const int seed : check_seeds) {
      auto again = *o;
      again.seed = static_cast<std::uint64_t>(seed);
      auto runs =
          study(base, counts, again, threads, progress.stage("seed " + std::to_string(seed)));
      report.seed_checks.push_back(
          {again.seed, sim::evaluate_findings(summarize_runs(runs, base), thresholds)});
      pooled.insert(pooled.end(), std::make_move_iterator(runs.begin()),
                    std::make_move_iterator(runs.end()));
    }
    if (!pooled.empty()) {
      report.pooled = summarize_runs(pooled, base);
      report.pooled_findings = sim::evaluate_findings(report.pooled, thresholds);
      report.resamples = 1000;
      report.resample_runs = o->resample_runs;
      report.pooled_hold_rates = sim::resampled_hold_rates(
          pooled, base.checkpoints_s, report.pooled.rubbish_total, base.duration_s,
          o->resample_runs, report.resamples, o->seed, thresholds);
    }

    // The add-on ablation: the main study with each add-on off, then all off.
    for (std::size_t k = 0; k <= addons.size() && !addons.empty(); ++k) {
      const bool all = k == addons.size();
      const auto off = all ? addons : std::vector<const sim::AddOn*>{addons[k]};
      const auto config = sim::with_addons_off(base, off);
      AddOnVariant v;
      v.name = all ? "all" : addons[k]->name;
      v.paper = all ? "every add-on at the paper's reading" : addons[k]->paper;
      const auto runs = study(config, counts, *o, threads, progress.stage("add-on " + v.name));
      v.summary = summarize_runs(runs, config);
      v.findings = sim::evaluate_findings(v.summary, thresholds);
      report.addons.push_back(std::move(v));
    }

    if (ablation) {
      auto variant = [&](std::string vname, std::string description, nlohmann::json switches) {
        auto document = report.params;
        document["ablation"] = std::move(switches);
        auto config = base;
        config.params = controller::load_params(document);
        AblationVariant v;
        v.name = std::move(vname);
        v.description = std::move(description);
        v.runs = study(config, {o->ablation_robots}, *o, threads, progress.stage("ablation"));
        report.ablation.push_back(std::move(v));
      };
      // The full model at the ablation's robot count (the same seeds as the variants):
      // the main study's runs when it has that count (run seeds depend only on the
      // study seed, robots and repetition), else run now.
      std::vector<sim::StudyRun> reference;
      for (const auto& run : report.main.runs)
        if (run.robots == o->ablation_robots) reference.push_back(run);
      if (reference.empty()) {
        variant("full model", "nothing", nlohmann::json::object());
      } else {
        report.ablation.push_back({"full model", "nothing", std::move(reference)});
        if (auto advance = progress.stage("ablation"))
          advance(static_cast<std::size_t>(o->runs), 0);
      }
      for (std::size_t b = 0; b < controller::behaviour_count; ++b) {
        const std::string behaviour(
            controller::behaviour_name(static_cast<controller::Behaviour>(b)));
        variant(behaviour, "`" + behaviour + "`", {{"disabled", {behaviour}}});
      }
      report.constant_hormones = mean_concentrations(report.ablation.front().runs, *params);
      variant("hormones constant", "hormone modulation (constant concentrations)",
              {{"constant_hormones", report.constant_hormones}});
    }
    if (baseline) {
      auto config = base;
      config.controller = sim::ControllerKind::fsm;
      report.others.push_back(make_study(name + "-fsm", name + ", FSM baseline", config, counts, *o,
                                         threads, progress, thresholds));
    }
    if (world2) {
      auto config = base;
      config.scenario = world2;
      report.others.push_back(make_study(sim::scenario_name(*world2),
                                         sim::scenario_name(*world2) + ", " + controller_title,
                                         config, counts, *o, threads, progress, thresholds));
    }
    progress.finish();
    report.wall_s = seconds_since(start);
    write_report(report, report_file, out_dir);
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
