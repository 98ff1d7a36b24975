// The CI guard of issue 7: a reduced study of world1 (robots 1, 3, 5; six
// runs; 1200 s) whose findings must keep their direction, so that a change that
// breaks foraging fails CI. The thresholds are constants here, set from the
// model as calibrated (docs/reproduction.md has the full study): on seed 1
// the medians at 1200 s are 9, 16.5 and 19.5 for 1, 3 and 5 robots, and the
// FSM's 5-robot median is 17. The thresholds leave room below those numbers,
// so the guard checks direction and rough level, not the paper's every finding.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "endoswarm/sim/findings.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/sweep.hpp"

namespace endoswarm::sim {
namespace {

// --- the reduced study -------------------------------------------------------
constexpr std::uint64_t guard_seed = 1;
constexpr int guard_runs = 6;
constexpr double guard_duration_s = 1200;
const std::vector<int> guard_counts = {1, 3, 5};
// --- thresholds ----------------------------------------------------------------
// Median total collected at 1200 s: one robot at least this many...
constexpr double min_one_robot_median = 6;
// ... and three robots at least this many more than one robot.
constexpr double min_median_gain = 5;
// Five robots collect at least this many in total (median), and no fewer than three.
constexpr double min_five_robot_median = 16;
// The FSM baseline forages too: five robots collect at least this many in total
// (median; 17 on this seed, max 20, since it avoids robots in view,
// holds echoes, looks around and yields; 2.5 before).
constexpr double min_fsm_five_robot_median = 10;
// world2 forages too: five robots collect at least this many (median; 17 on
// this seed, runs 13 to 19; 0 before world2 got world1's robot: corner sonars,
// stuck_s and the bin seen at its entrance).
constexpr double min_world2_five_robot_median = 10;

StudySummary reduced_study(ControllerKind controller, const std::vector<int>& counts,
                           const char* scenario = "world1") {
  RunConfig base;
  base.scenario = find_builtin_scenario(scenario);
  base.duration_s = guard_duration_s;
  base.checkpoints_s = {guard_duration_s};
  base.controller = controller;
  StudyOptions options;
  options.threads = 2;
  const auto runs =
      run_study(study_spec(base, counts, guard_runs, guard_seed), options, base.controller);
  return summarize(runs, base.checkpoints_s, runs.front().metrics->value("rubbish_total", 20),
                   guard_duration_s);
}

TEST(ForagingGuard, MoreRobotsCollectMore) {
  const auto s = reduced_study(ControllerKind::neural_endocrine, guard_counts);
  ASSERT_EQ(s.counts.size(), guard_counts.size());
  for (const auto& c : s.counts)
    std::printf("guard: %d robots, median %.1f (q1 %.1f, q3 %.1f), per robot %.2f\n", c.robots,
                c.total[0].median, c.total[0].q1, c.total[0].q3, c.per_robot[0].median);
  EXPECT_GE(s.count(1)->total[0].median, min_one_robot_median);
  EXPECT_GE(s.count(3)->total[0].median, s.count(1)->total[0].median + min_median_gain);
  EXPECT_GE(s.count(5)->total[0].median, min_five_robot_median);
  EXPECT_GE(s.count(5)->total[0].median, s.count(3)->total[0].median);
  // Per robot, five collect less than one (figure 5's direction; between three
  // and five the medians are within each other's spread in this small study).
  EXPECT_LT(s.count(5)->per_robot[0].median, s.count(1)->per_robot[0].median);
  // The findings code agrees where this study can judge.
  FindingOptions t;
  t.early_s = t.late_s = guard_duration_s;
  int judged = 0;
  for (const auto& f : evaluate_findings(s, t)) {
    if (f.id == "beacon_used" || f.id == "dispersion_grows") {
      ++judged;
      EXPECT_EQ(f.verdict, Verdict::holds) << f.id << ": " << f.evidence;
    }
  }
  EXPECT_EQ(judged, 2) << "a finding this guard checks is gone or renamed";
}

TEST(ForagingGuard, FsmBaselineForages) {
  const auto s = reduced_study(ControllerKind::fsm, {5});
  std::printf("guard: FSM 5 robots, median %.1f, max %.1f\n", s.counts.front().total[0].median,
              s.counts.front().total[0].max);
  EXPECT_GE(s.counts.front().total[0].median, min_fsm_five_robot_median);
}

TEST(ForagingGuard, World2Forages) {
  const auto s = reduced_study(ControllerKind::neural_endocrine, {5}, "world2");
  std::printf("guard: world2 5 robots, median %.1f, max %.1f\n", s.counts.front().total[0].median,
              s.counts.front().total[0].max);
  EXPECT_GE(s.counts.front().total[0].median, min_world2_five_robot_median);
}

}  // namespace
}  // namespace endoswarm::sim
