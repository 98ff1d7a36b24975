// The report of `endoswarm reproduce`: Markdown with the statistics, the
// findings and the boxplot figures (SVG, drawn by gnuplot as a child process).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/sim/findings.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/sweep.hpp"

namespace endoswarm::cli {

/// One study (a scenario and controller over robot counts x repetitions).
struct ReportStudy {
  std::string key;    // file-name prefix of its figures, e.g. "world1"
  std::string title;  // section title
  std::string scenario;
  sim::ControllerKind controller = sim::ControllerKind::neural_endocrine;
  std::vector<sim::StudyRun> runs;
  sim::StudySummary summary;
  std::vector<sim::Finding> findings;
  double wall_s = 0;
};

/// One ablation variant: the 5-robot study with one switch set.
struct AblationVariant {
  std::string name;         // "full model", a behaviour name or "hormones constant"
  std::string description;  // what was switched off
  std::vector<sim::StudyRun> runs;
};

/// The main study with one add-on switched off (or all of them: name "all").
struct AddOnVariant {
  std::string name;   // the add-on's name, or "all"
  std::string paper;  // the paper's reading that switching it off restores
  sim::StudySummary summary;
  std::vector<sim::Finding> findings;
};

/// The main study again on another study seed: only its findings are kept.
struct SeedCheck {
  std::uint64_t seed = 0;
  std::vector<sim::Finding> findings;
};

struct Report {
  std::uint64_t seed = 1;
  // Study seeds the parameters were tuned on (their provenance and
  // --tuning-seeds): none of them is judged on.
  std::vector<std::uint64_t> tuning_seeds;
  int runs_per_count = 10;
  double duration_s = 1200;
  std::vector<double> checkpoints_s;
  int threads = 1;
  std::string params_source;        // "built-in default.json" or the --params file
  nlohmann::json params;            // the parameter document of the full model
  ReportStudy main;                 // the paper's study
  std::vector<ReportStudy> others;  // the FSM baseline, world2, ...
  int ablation_robots = 5;
  std::vector<AblationVariant> ablation;  // the first is the full model
  nlohmann::json constant_hormones;       // the constants of the "hormones constant" variant
  std::vector<SeedCheck> seed_checks;     // --check-seeds: the main study's findings elsewhere
  std::vector<AddOnVariant> addons;       // the add-on ablation (empty with --no-addons)
  // With --check-seeds: the runs of the main study and of every check seed
  // together, judged as one study (the model's curve with less sampling noise).
  sim::StudySummary pooled;
  std::vector<sim::Finding> pooled_findings;
  // How often each finding holds in a study of resample_runs runs per count
  // resampled from the pooled runs (resampled_hold_rates), in its order.
  std::vector<double> pooled_hold_rates;
  int resamples = 0;
  int resample_runs = 0;  // runs per count of each resampled study
  double wall_s = 0;
};

/// Throws std::runtime_error with a clear message when no gnuplot is on PATH.
void require_gnuplot();

/// Writes `report_file` (Markdown) and its figures into `figures_dir` (SVG
/// and the gnuplot data and script), links relative to the report's folder.
void write_report(const Report& report, const std::filesystem::path& report_file,
                  const std::filesystem::path& figures_dir);

}  // namespace endoswarm::cli
