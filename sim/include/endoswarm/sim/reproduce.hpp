// The whole study of issue 7 as library code (issue 21): the paper's study
// (robot counts x runs, checkpoints 300 s and the duration), the main study
// again on other study seeds and on their runs pooled, the add-on ablation, the
// behaviour ablation (each behaviour disabled in turn, and constant hormones),
// the FSM baseline on the same seeds and the same study on a second scenario;
// and the statistics of the ablation and of the comparisons. Plain data in,
// plain data out: no files, no text. `endoswarm reproduce` parses its flags
// into a ReproduceSpec and renders the Reproduction (server/cli/reproduce_report.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "endoswarm/sim/findings.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/statistics.hpp"
#include "endoswarm/sim/stats.hpp"
#include "endoswarm/sim/sweep.hpp"

namespace endoswarm::controller {
struct Params;
}

namespace endoswarm::sim {

/// The inputs of a reproduction.
struct ReproduceSpec {
  /// The main study's scenario (required) and the second study's (null: none).
  std::shared_ptr<const Scenario> scenario;
  std::shared_ptr<const Scenario> world2;
  /// Robot counts of every study but the ablation, in order.
  std::vector<int> robot_counts;
  /// Repetitions per robot count (and of each ablation variant), >= 1.
  int runs_per_count = 10;
  /// Runs per count of the studies resampled from the pooled runs (0: runs_per_count).
  int resample_runs = 0;
  /// Resampled studies behind the pooled hold rates.
  int resamples = 1000;
  /// Study seed of the main study; run seeds derive from it (seeds.hpp).
  std::uint64_t seed = 1001;
  /// The main study again on these study seeds; their runs and the main
  /// study's are also judged pooled.
  std::vector<std::uint64_t> check_seeds;
  /// Study seeds the parameters were tuned on, beside their provenance's.
  std::vector<std::uint64_t> tuning_seeds;
  /// Simulated seconds per run; the checkpoints are reproduce_checkpoints(duration_s).
  double duration_s = 1200;
  /// Robots of the behaviour ablation.
  int ablation_robots = 5;
  /// Controller parameters (null: the built-in default).
  std::shared_ptr<const controller::Params> params;
  ControllerKind controller = ControllerKind::neural_endocrine;
  /// The parts after the main study (the ablations and the baseline only for
  /// the neural-endocrine controller).
  bool ablation = true, baseline = true, addons = true;
  /// Worker threads, >= 1; the results do not depend on it.
  int threads = 1;
  /// Called after each finished run with the stage's name ("world1,
  /// neural-endocrine", "seed 1002", "add-on NAME", "ablation", ...), the runs
  /// finished in all and the runs of the whole reproduction (reproduce_run_count),
  /// under a lock, on a worker thread; may be empty.
  std::function<void(std::string_view stage, std::size_t done, std::size_t total)> on_progress;
};

/// One study: a scenario and controller over robot counts x repetitions.
struct ReproduceStudy {
  std::string key;    // e.g. "world1", "world1-fsm"
  std::string title;  // e.g. "world1, neural-endocrine"
  std::string scenario;
  ControllerKind controller = ControllerKind::neural_endocrine;
  std::vector<StudyRun> runs;
  StudySummary summary;
  std::vector<Finding> findings;
  double wall_s = 0;
};

/// One ablation variant: the ablation_robots study with one switch set.
struct AblationVariant {
  std::string name;         // "full model", a behaviour name or "hormones constant"
  std::string description;  // what was switched off
  std::vector<StudyRun> runs;
};

/// The main study with one add-on switched off (or all of them: name "all").
struct AddOnVariant {
  std::string name;   // the add-on's name, or "all"
  std::string paper;  // the paper's reading that switching it off restores
  StudySummary summary;
  std::vector<Finding> findings;
};

/// The main study again on another study seed: only its findings are kept.
struct SeedCheck {
  std::uint64_t seed = 0;
  std::vector<Finding> findings;
};

/// Everything a reproduction ran and computed.
struct Reproduction {
  std::uint64_t seed = 1;
  /// Study seeds the parameters were tuned on (their provenance and the
  /// spec's tuning_seeds), sorted: none of them is judged on.
  std::vector<std::uint64_t> tuning_seeds;
  int runs_per_count = 10;
  double duration_s = 1200;
  std::vector<double> checkpoints_s;
  int threads = 1;
  /// The parameter document of the full model.
  nlohmann::json params;
  ReproduceStudy main;                 // the paper's study
  std::vector<ReproduceStudy> others;  // the FSM baseline, world2
  int ablation_robots = 5;
  std::vector<AblationVariant> ablation;  // the first is the full model
  nlohmann::json constant_hormones;       // the constants of the "hormones constant" variant
  std::vector<SeedCheck> seed_checks;     // the main study's findings on the check seeds
  std::vector<AddOnVariant> addons;       // the add-on ablation (empty without it)
  /// With check seeds: the runs of the main study and of every check seed
  /// together, judged as one study.
  StudySummary pooled;
  std::vector<Finding> pooled_findings;
  /// How often each finding holds in a study of resample_runs runs per count
  /// resampled from the pooled runs (resampled_hold_rates), in its order.
  std::vector<double> pooled_hold_rates;
  int resamples = 0;
  int resample_runs = 0;  // runs per count of each resampled study
  double wall_s = 0;
};

/// The checkpoints of a reproduction of `duration_s`: 300 s and the duration,
/// or the duration alone when it is at most 300 s.
std::vector<double> reproduce_checkpoints(double duration_s);

/// The tuning seeds of `params` (provenance.tuned_on_study_seeds) and `extra`,
/// sorted, each once.
std::vector<std::uint64_t> tuning_seeds(const controller::Params& params,
                                        std::span<const std::uint64_t> extra = {});

/// Runs of the whole reproduction (the total of on_progress).
std::size_t reproduce_run_count(const ReproduceSpec& spec);

/// Runs every study of `spec`, in a fixed order (main, check seeds, add-ons,
/// ablation, baseline, world2), and judges them. Deterministic for a given
/// spec, whatever its threads. Throws ValidationError for an invalid spec (a
/// robot count a scenario cannot hold, a tuning seed among the study seeds,
/// ...) before running anything.
Reproduction reproduce(const ReproduceSpec& spec);

// The statistics of a reproduction, beside evaluate_findings (findings.hpp).

/// Pieces of rubbish `run` had collected at its checkpoint `checkpoint` (0 when
/// it has none such), in total or per robot.
double collected_at(const StudyRun& run, std::size_t checkpoint, bool per_robot = false);

/// collected_at of every run at its first checkpoint (`first`) or its last.
std::vector<double> collected_values(const std::vector<StudyRun>& runs, bool first);

/// Each gland's mean concentration over the runs' metrics (the constants of
/// the "hormones constant" ablation); 0 for a gland no run reports.
nlohmann::json mean_concentrations(const std::vector<StudyRun>& runs,
                                   const controller::Params& params);

/// One ablation variant against the full model (the first variant), on the
/// collected total at the last checkpoint and at the first.
struct AblationEffect {
  /// The full model itself (whose changes are 0).
  bool reference = false;
  /// At the last checkpoint.
  BoxStats last;
  /// last.median minus the full model's.
  double median_change = 0;
  /// The mean over the variant's runs of the paired differences against the
  /// full model's run of the same seed (0 without runs).
  double mean_paired_change = 0;
  /// The median at the first checkpoint, and its change.
  double early_median = 0;
  double early_median_change = 0;
};

/// One effect per variant, in order; the first variant is the reference.
std::vector<AblationEffect> ablation_effects(const std::vector<AblationVariant>& variants);

/// The Hodges–Lehmann shift of a against b and the two-sided Mann–Whitney test.
struct ShiftTest {
  Shift shift;
  TestResult test;
};

/// Empty when either sample is.
std::optional<ShiftTest> shift_test(std::span<const double> a, std::span<const double> b);

/// Runs of a study and those of them with a crash, over every robot count.
struct CrashTally {
  int runs = 0, runs_with_crash = 0;
};
CrashTally crash_tally(const StudySummary& summary);

/// A claim of the paper whose verdict differs between a reference study and a variant.
struct ClaimChange {
  std::string id;
  /// It holds in the variant (and not in the reference), or the other way round.
  bool holds_now = false;
};

/// The paper's claims that hold in one of `reference`, `variant` and not in the
/// other, in the order of evaluate_findings.
std::vector<ClaimChange> changed_claims(const std::vector<Finding>& reference,
                                        const std::vector<Finding>& variant);

/// The main study's findings over its seed and every check seed.
struct SeedTally {
  /// Seeds judged on: the main study's and the check seeds.
  std::size_t seeds = 0;
  /// Per finding of the main study, in its order: on how many seeds it holds.
  std::vector<std::size_t> held;
  /// The verdicts on the paper's claims, and on the project's checks, over all
  /// seeds: how many hold, of how many.
  HeldCount claims, checks;
};
SeedTally tally_seeds(const std::vector<Finding>& main, const std::vector<SeedCheck>& checks);

}  // namespace endoswarm::sim
