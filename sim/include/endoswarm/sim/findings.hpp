// The paper's claims (Timmis, Murray & Neal, after figures 4 and 5) judged by
// statistical tests on a study's runs, and the project's own checks beside
// them (issue 20; issue 7 before it). Each is HOLDS, DOES NOT HOLD, or not
// evaluated (when the study lacks the robot counts or checkpoints it needs),
// with the test, its p-value, the effect and its confidence interval behind the
// verdict. No hand-set slack: a claim holds when its test says so at `alpha`.
// Plain functions of plain data, unit-tested on synthetic runs.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "endoswarm/sim/stats.hpp"
#include "endoswarm/sim/sweep.hpp"

namespace endoswarm::sim {

/// One robot count of a study.
struct CountSummary {
  int robots = 0;
  int runs = 0;
  /// Collected rubbish in total and per robot, one entry per checkpoint.
  std::vector<BoxStats> total;
  std::vector<BoxStats> per_robot;
  /// The values behind them: one vector per checkpoint, one value per run.
  std::vector<std::vector<double>> total_values;
  std::vector<std::vector<double>> per_robot_values;
  /// Means over the runs of the count.
  double crashes_per_run = 0;
  /// Runs in which at least one robot crashed.
  int runs_with_crash = 0;
  double recharges_per_run = 0;
  /// Fraction of runs in which at least one robot recharged.
  double runs_with_recharge = 0;
  /// Robot-seconds with the beacon lit, per run.
  double beacon_on_s_per_run = 0;
  /// Blocking at the bin: robot-seconds spent carrying within the scenario's
  /// entrance_radius_m of a bin's entrance, per piece delivered (absent when
  /// nothing was delivered).
  std::optional<double> entrance_s_per_delivery;
  /// Flocking (mean nearest-neighbour distance, m; absent for one robot) and
  /// dispersion (fraction of arena cells visited, the mean and one value per run).
  std::optional<double> mean_nearest_neighbour_m;
  double coverage_fraction = 0;
  std::vector<double> coverage_values;
};

struct StudySummary {
  std::vector<double> checkpoints_s;
  /// Pieces of rubbish in the world.
  int rubbish_total = 20;
  double duration_s = 0;
  /// Sorted by robot count.
  std::vector<CountSummary> counts;

  const CountSummary* count(int robots) const;
  /// Index of the checkpoint at t_s, if the study recorded one.
  std::optional<std::size_t> checkpoint(double t_s) const;
};

/// Builds the summary from the runs of run_study (any order); `rubbish_total`
/// from the scenario.
StudySummary summarize(const std::vector<StudyRun>& runs, const std::vector<double>& checkpoints_s,
                       int rubbish_total, double duration_s);

enum class Verdict { holds, does_not_hold, not_evaluated };
/// "HOLDS", "DOES NOT HOLD", "NOT EVALUATED".
const char* verdict_text(Verdict verdict) noexcept;

struct Finding {
  /// Stable identifier, e.g. "rise_300" (tests and the CI guard use it).
  std::string id;
  /// The claim in words, with the test that judges it.
  std::string statement;
  /// The paper's own words for a claim of the paper; empty for the project's checks.
  std::string quote;
  Verdict verdict = Verdict::not_evaluated;
  /// The numbers behind the verdict: statistic, p-value, effect and interval.
  std::string evidence;
  bool from_paper() const { return !quote.empty(); }
};

/// A p-value with two significant digits, as the reports print it ("0.031", "4.2e-07").
std::string p_value_text(double p);

/// How many of the paper's claims (`from_paper`) or of the project's checks hold.
struct HeldCount {
  std::size_t held = 0, of = 0;
};
HeldCount held(const std::vector<Finding>& findings, bool from_paper);

/// How the claims are judged. Nothing here is slack to make a claim pass: the
/// significance level and confidence are the conventional ones, "strong"
/// correlation is Cohen's (1988) "large", and the crash count is the paper's.
struct FindingOptions {
  /// Early and late checkpoints, seconds (figures 4(a)/5(a) and 4(b)/5(b)).
  double early_s = 300;
  double late_s = 1200;
  /// Significance level of every test, one-sided where the claim has a direction.
  double alpha = 0.05;
  /// Confidence of every interval.
  double confidence = 0.95;
  /// "A strong positive correlation": Spearman's rho at least this.
  double strong_correlation = 0.5;
  /// Bootstrap resamples for the intervals and the arg-max / arg-min probabilities.
  int bootstrap_resamples = 2000;
  std::uint64_t bootstrap_seed = 1;
  /// The paper's world-1 crashes: runs with a crash among its runs. It reports
  /// three (the 3-robot outlier of 4(b), and two crashes at the bin, both with
  /// five robots) in seventy.
  int paper_runs_with_crash = 3;
  int paper_runs = 70;
  /// The project's recharge check: fraction of runs of at least late_s with a recharge.
  double recharge_runs_fraction = 0.5;
};

/// Every claim, in a fixed order: first the paper's
///   rise_300, rise_1200, level_out_300, drop_1200, five_best_1200,
///   five_smallest_iqr_1200, five_smallest_iqr_per_robot_1200,
///   per_robot_falls_300, per_robot_falls_1200, crashes_rare,
/// then the project's own
///   interference_after_five, blocking_after_five, robots_recharge, beacon_used,
///   dispersion_grows.
std::vector<Finding> evaluate_findings(const StudySummary& study,
                                       const FindingOptions& options = {});

/// How often each finding would hold in a study of `runs_per_count` runs per
/// robot count drawn from `runs` (a bootstrap of the study's design): for
/// each of `resamples` draws, every robot count of `runs` gets that many of its
/// runs picked with replacement, and the findings are judged on them (with
/// 200 inner bootstrap resamples each, to keep the cost bounded). One
/// fraction per finding, in the order of evaluate_findings; a finding that is
/// not evaluated on `runs` gets 0. Deterministic for a given `seed`.
std::vector<double> resampled_hold_rates(const std::vector<StudyRun>& runs,
                                         const std::vector<double>& checkpoints_s,
                                         int rubbish_total, double duration_s, int runs_per_count,
                                         int resamples, std::uint64_t seed,
                                         const FindingOptions& options = {});

}  // namespace endoswarm::sim
