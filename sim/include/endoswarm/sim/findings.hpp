// The paper's findings (issue 7, after figures 4 and 5 of Timmis, Murray & Neal)
// evaluated by code on a study's statistics: each is HOLDS, DOES NOT HOLD, or
// not evaluated (when the study lacks the robot counts or checkpoints it needs),
// with the numbers behind the verdict. A plain function of plain statistics, so
// that every finding is unit-tested on synthetic numbers.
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
  /// Means over the runs of the count.
  double crashes_per_run = 0;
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
  /// dispersion (fraction of arena cells visited).
  std::optional<double> mean_nearest_neighbour_m;
  double coverage_fraction = 0;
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
  /// The finding in words.
  std::string statement;
  Verdict verdict = Verdict::not_evaluated;
  /// The numbers behind the verdict.
  std::string evidence;
};

/// Thresholds of the findings (defaults: the wording of issue 7).
struct FindingThresholds {
  /// Five robots' median at the late checkpoint, as a fraction of the rubbish.
  double five_median_fraction = 0.9;
  /// "Nearly the smallest" interquartile range: within this many pieces of the smallest.
  double iqr_slack = 1.0;
  /// 6- and 7-robot medians at the early checkpoint at most this fraction above 5 robots'.
  double plateau_fraction = 0.10;
  /// Fraction of late-checkpoint runs in which robots recharge.
  double recharge_runs_fraction = 0.5;
  /// Early and late checkpoints, seconds.
  double early_s = 300;
  double late_s = 1200;
};

/// Every finding, in a fixed order:
///   rise_300, rise_1200, five_collect_most, five_smallest_iqr, plateau_after_five,
///   interference_after_five, blocking_after_five, per_robot_falls_300, per_robot_falls_1200,
///   robots_recharge, beacon_used, flocking_dispersion_measured.
std::vector<Finding> evaluate_findings(const StudySummary& study,
                                       const FindingThresholds& thresholds = {});

/// How often each finding would hold in a study of `runs_per_count` runs per
/// robot count drawn from `runs` (a bootstrap of the study's design): for
/// each of `resamples` draws, every robot count of `runs` gets that many of its
/// runs picked with replacement, and the findings are judged on them. One
/// fraction per finding, in the order of evaluate_findings; a finding that is
/// not evaluated on `runs` gets 0. Deterministic for a given `seed`.
std::vector<double> resampled_hold_rates(const std::vector<StudyRun>& runs,
                                         const std::vector<double>& checkpoints_s,
                                         int rubbish_total, double duration_s, int runs_per_count,
                                         int resamples, std::uint64_t seed,
                                         const FindingThresholds& thresholds = {});

}  // namespace endoswarm::sim
