// Every finding of issue 7 on synthetic statistics: one test per finding, each
// checking both verdicts (and "not evaluated" where the study lacks the data).
#include "endoswarm/sim/findings.hpp"

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

namespace endoswarm::sim {
namespace {

BoxStats box(double median, double iqr = 2.0) {
  BoxStats b;
  b.n = 10;
  b.median = median;
  b.q1 = median - iqr / 2;
  b.q3 = median + iqr / 2;
  b.min = b.q1 - 1;
  b.max = b.q3 + 1;
  return b;
}

// A study shaped like the paper's world 1: totals rising to 5 robots, then flat;
// per-robot falling; five robots the most consistent; crashes growing.
StudySummary paper_like() {
  StudySummary s;
  s.checkpoints_s = {300, 1200};
  s.rubbish_total = 20;
  s.duration_s = 1200;
  const std::map<int, std::pair<double, double>> medians = {
      {1, {2, 6}},   {2, {4, 10}},      {3, {6, 14}},   {4, {8, 16}},
      {5, {10, 19}}, {6, {10.5, 18.5}}, {7, {10.5, 18}}};
  for (const auto& [n, m] : medians) {
    CountSummary c;
    c.robots = n;
    c.runs = 10;
    c.total = {box(m.first), box(m.second, n == 5 ? 1.0 : 3.0)};
    c.per_robot = {box(m.first / n, 0.2), box(m.second / n, 0.2)};
    c.crashes_per_run = n;
    c.recharges_per_run = 2;
    c.runs_with_recharge = 1.0;
    c.beacon_on_s_per_run = 100.0 * n;
    c.entrance_s_per_delivery = 5.0 * n;
    if (n > 1) c.mean_nearest_neighbour_m = 3.0 / n;
    c.coverage_fraction = 0.1 * n;
    s.counts.push_back(c);
  }
  return s;
}

const Finding& find(const std::vector<Finding>& findings, const std::string& id) {
  for (const auto& f : findings)
    if (f.id == id) return f;
  throw std::runtime_error("no finding " + id);
}

Verdict verdict(const StudySummary& s, const std::string& id) {
  return find(evaluate_findings(s), id).verdict;
}

CountSummary& count(StudySummary& s, int n) {
  for (auto& c : s.counts)
    if (c.robots == n) return c;
  throw std::runtime_error("no count");
}

TEST(Findings, PaperLikeStudyHoldsEverything) {
  const auto findings = evaluate_findings(paper_like());
  ASSERT_EQ(findings.size(), 12u);
  for (const auto& f : findings) {
    EXPECT_EQ(f.verdict, Verdict::holds) << f.id << ": " << f.evidence;
    EXPECT_FALSE(f.evidence.empty()) << f.id;
  }
}

TEST(Findings, Rise300NeedsStrictRise) {
  auto s = paper_like();
  EXPECT_EQ(verdict(s, "rise_300"), Verdict::holds);
  EXPECT_NE(find(evaluate_findings(s), "rise_300").evidence.find("3: 6"), std::string::npos);
  count(s, 4).total[0].median = 6;  // equal to 3 robots: not strict
  EXPECT_EQ(verdict(s, "rise_300"), Verdict::does_not_hold);
  s.counts.erase(s.counts.begin() + 1);  // no 2 robots
  EXPECT_EQ(verdict(s, "rise_300"), Verdict::not_evaluated);
}

TEST(Findings, Rise1200AllowsTiesButNotFalls) {
  auto s = paper_like();
  count(s, 4).total[1].median = 14;  // tie with 3 robots is still a rise overall
  EXPECT_EQ(verdict(s, "rise_1200"), Verdict::holds);
  count(s, 4).total[1].median = 13;  // a fall from 3 to 4
  EXPECT_EQ(verdict(s, "rise_1200"), Verdict::does_not_hold);
  s.checkpoints_s = {300, 600};  // no checkpoint at 1200 s
  EXPECT_EQ(verdict(s, "rise_1200"), Verdict::not_evaluated);
  s = paper_like();
  s.counts.erase(s.counts.begin() + 2);  // no 3 robots
  EXPECT_EQ(verdict(s, "rise_1200"), Verdict::not_evaluated);
}

TEST(Findings, FiveCollectMostNeedsEighteenOfTwenty) {
  auto s = paper_like();
  count(s, 5).total[1].median = 18;
  EXPECT_EQ(verdict(s, "five_collect_most"), Verdict::holds);
  count(s, 5).total[1].median = 17.5;
  EXPECT_EQ(verdict(s, "five_collect_most"), Verdict::does_not_hold);
  s.checkpoints_s = {300, 600};
  EXPECT_EQ(verdict(s, "five_collect_most"), Verdict::not_evaluated);
}

TEST(Findings, FiveSmallestIqrAllowsOnePieceOfSlack) {
  auto s = paper_like();
  count(s, 2).total[1].q1 = 9.9;  // IQR 0.2, smaller than five's 1.0 but within one piece
  count(s, 2).total[1].q3 = 10.1;
  EXPECT_EQ(verdict(s, "five_smallest_iqr"), Verdict::holds);
  count(s, 5).total[1].q1 = 17;  // five's IQR 3: more than one piece above 0.2
  count(s, 5).total[1].q3 = 20;
  EXPECT_EQ(verdict(s, "five_smallest_iqr"), Verdict::does_not_hold);
  s.counts.erase(s.counts.begin(), s.counts.begin() + 4);
  s.counts.resize(1);  // five robots alone: nothing to compare with
  ASSERT_EQ(s.counts[0].robots, 5);
  EXPECT_EQ(verdict(s, "five_smallest_iqr"), Verdict::not_evaluated);
  s = paper_like();
  s.checkpoints_s = {300, 600};
  EXPECT_EQ(verdict(s, "five_smallest_iqr"), Verdict::not_evaluated);
}

TEST(Findings, PlateauAfterFiveAllowsTenPercent) {
  auto s = paper_like();
  count(s, 7).total[0].median = 11;  // exactly 10% above 10
  EXPECT_EQ(verdict(s, "plateau_after_five"), Verdict::holds);
  count(s, 7).total[0].median = 11.5;
  EXPECT_EQ(verdict(s, "plateau_after_five"), Verdict::does_not_hold);
  s.counts.resize(5);  // 1-5 only
  EXPECT_EQ(verdict(s, "plateau_after_five"), Verdict::not_evaluated);
}

TEST(Findings, InterferenceNeedsMoreCrashesBeyondFive) {
  auto s = paper_like();
  EXPECT_EQ(verdict(s, "interference_after_five"), Verdict::holds);
  count(s, 6).crashes_per_run = count(s, 5).crashes_per_run;
  EXPECT_EQ(verdict(s, "interference_after_five"), Verdict::does_not_hold);
  s.counts.resize(5);  // 1-5 only
  EXPECT_EQ(verdict(s, "interference_after_five"), Verdict::not_evaluated);
  s = paper_like();
  s.counts.erase(s.counts.begin() + 4);  // no 5 robots
  EXPECT_EQ(verdict(s, "interference_after_five"), Verdict::not_evaluated);
}

TEST(Findings, BlockingNeedsLongerWaitsAtTheEntranceBeyondFive) {
  auto s = paper_like();
  EXPECT_EQ(verdict(s, "blocking_after_five"), Verdict::holds);
  count(s, 7).entrance_s_per_delivery = 25.0;  // equal to five robots': no more blocking
  EXPECT_EQ(verdict(s, "blocking_after_five"), Verdict::does_not_hold);
  count(s, 7).entrance_s_per_delivery.reset();  // seven robots delivered nothing
  EXPECT_EQ(verdict(s, "blocking_after_five"), Verdict::does_not_hold);
  count(s, 5).entrance_s_per_delivery.reset();
  EXPECT_EQ(verdict(s, "blocking_after_five"), Verdict::not_evaluated);
}

TEST(Findings, PerRobotFallsAtEachCheckpoint) {
  auto s = paper_like();
  EXPECT_EQ(verdict(s, "per_robot_falls_300"), Verdict::holds);
  EXPECT_EQ(verdict(s, "per_robot_falls_1200"), Verdict::holds);
  count(s, 3).per_robot[0].median = 5;  // 3 robots each collect more than 2 robots do
  EXPECT_EQ(verdict(s, "per_robot_falls_300"), Verdict::does_not_hold);
  EXPECT_EQ(verdict(s, "per_robot_falls_1200"), Verdict::holds);
  count(s, 7).per_robot[1].median = count(s, 1).per_robot[1].median + 1;
  EXPECT_EQ(verdict(s, "per_robot_falls_1200"), Verdict::does_not_hold);
  s.checkpoints_s = {600, 1200};  // no checkpoint at 300 s
  EXPECT_EQ(verdict(s, "per_robot_falls_300"), Verdict::not_evaluated);
  s.counts.resize(1);  // one robot count: nothing falls or rises
  EXPECT_EQ(verdict(s, "per_robot_falls_1200"), Verdict::not_evaluated);
}

TEST(Findings, RobotsRechargeInLongRuns) {
  auto s = paper_like();
  for (auto& c : s.counts) c.runs_with_recharge = 0.5;
  EXPECT_EQ(verdict(s, "robots_recharge"), Verdict::holds);
  for (auto& c : s.counts) c.runs_with_recharge = 0.4;
  EXPECT_EQ(verdict(s, "robots_recharge"), Verdict::does_not_hold);
  s.duration_s = 300;
  EXPECT_EQ(verdict(s, "robots_recharge"), Verdict::not_evaluated);
}

TEST(Findings, BeaconUsed) {
  auto s = paper_like();
  EXPECT_EQ(verdict(s, "beacon_used"), Verdict::holds);
  for (auto& c : s.counts) c.beacon_on_s_per_run = 0;
  EXPECT_EQ(verdict(s, "beacon_used"), Verdict::does_not_hold);
  s.counts.clear();
  EXPECT_EQ(verdict(s, "beacon_used"), Verdict::not_evaluated);
}

TEST(Findings, FlockingAndDispersionMeasured) {
  auto s = paper_like();
  EXPECT_EQ(verdict(s, "flocking_dispersion_measured"), Verdict::holds);
  count(s, 3).mean_nearest_neighbour_m.reset();
  EXPECT_EQ(verdict(s, "flocking_dispersion_measured"), Verdict::does_not_hold);
  s.counts.resize(1);  // one robot: nothing to flock with
  EXPECT_EQ(verdict(s, "flocking_dispersion_measured"), Verdict::not_evaluated);
}

TEST(Findings, SummarizeGroupsRunsByCount) {
  std::vector<StudyRun> runs;
  for (int n : {1, 2})
    for (int rep = 0; rep < 3; ++rep) {
      StudyRun r;
      r.robots = n;
      r.repetition = rep;
      r.crashes = n;
      r.checkpoints = {Checkpoint{300, 2 * n + rep, {}}};
      auto m = std::make_shared<nlohmann::json>(nlohmann::json{
          {"recharges", rep},
          {"beacon_on_s", 10.0},
          {"collected", n == 1 ? 0 : rep + 1},
          {"bin_entrance_carrying_s", 4.0},
          {"coverage_fraction", 0.25},
          {"mean_nearest_neighbour_m", n > 1 ? nlohmann::json(2.0) : nlohmann::json()}});
      r.metrics = m;
      runs.push_back(r);
    }
  const auto s = summarize(runs, {300}, 20, 300);
  ASSERT_EQ(s.counts.size(), 2u);
  EXPECT_EQ(s.counts[1].robots, 2);
  EXPECT_DOUBLE_EQ(s.counts[1].total[0].median, 5);  // 4, 5, 6
  EXPECT_DOUBLE_EQ(s.counts[1].per_robot[0].median, 2.5);
  EXPECT_DOUBLE_EQ(s.counts[1].crashes_per_run, 2);
  EXPECT_DOUBLE_EQ(s.counts[0].recharges_per_run, 1);  // 0, 1, 2
  EXPECT_NEAR(s.counts[0].runs_with_recharge, 2.0 / 3, 1e-12);
  EXPECT_FALSE(s.counts[0].mean_nearest_neighbour_m.has_value());
  EXPECT_DOUBLE_EQ(*s.counts[1].mean_nearest_neighbour_m, 2.0);
  EXPECT_FALSE(s.counts[0].entrance_s_per_delivery.has_value());  // nothing delivered
  EXPECT_DOUBLE_EQ(*s.counts[1].entrance_s_per_delivery, 2.0);    // 12 s over 1 + 2 + 3 pieces
}

// Runs of counts 1-5 at one 300 s checkpoint: count n collects 2n in every run,
// except five robots, whose runs collect `five` each.
std::vector<StudyRun> rise_runs(const std::vector<int>& five) {
  std::vector<StudyRun> runs;
  for (int n = 1; n <= 5; ++n) {
    const std::vector<int> collected = n == 5 ? five : std::vector<int>{2 * n};
    for (std::size_t rep = 0; rep < collected.size(); ++rep) {
      StudyRun r;
      r.robots = n;
      r.repetition = static_cast<int>(rep);
      r.checkpoints = {Checkpoint{300, collected[rep], {}}};
      runs.push_back(r);
    }
  }
  return runs;
}

std::size_t finding_index(const std::string& id) {
  const auto all = evaluate_findings(StudySummary{});
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i].id == id) return i;
  return all.size();
}

TEST(Findings, ResampledHoldRatesEstimateHowOftenAStudyShowsAFinding) {
  FindingThresholds t;
  t.late_s = 300;
  const auto rise = finding_index("rise_300");
  // Four robots always collect 8; five collect 8 in two runs of three and 20 in one.
  const auto runs = rise_runs({8, 8, 20});
  // One run per count: the rise holds when that run is the 20, a third of the time.
  const auto one = resampled_hold_rates(runs, {300}, 20, 300, 1, 6000, 7, t);
  ASSERT_EQ(one.size(), evaluate_findings(StudySummary{}).size());
  EXPECT_NEAR(one[rise], 1.0 / 3, 0.02);
  // Three runs: the median is 20 when at least two picks are, 7/27 of the time.
  const auto three = resampled_hold_rates(runs, {300}, 20, 300, 3, 6000, 7, t);
  EXPECT_NEAR(three[rise], 7.0 / 27, 0.02);
  // The same seed draws the same studies; a finding that always holds holds every time.
  EXPECT_EQ(resampled_hold_rates(runs, {300}, 20, 300, 3, 500, 7, t),
            resampled_hold_rates(runs, {300}, 20, 300, 3, 500, 7, t));
  EXPECT_EQ(resampled_hold_rates(rise_runs({12}), {300}, 20, 300, 10, 200, 1, t)[rise], 1.0);
  // Findings not evaluated here (no six or seven robots) never hold.
  EXPECT_EQ(one[finding_index("plateau_after_five")], 0.0);
  EXPECT_TRUE(resampled_hold_rates({}, {300}, 20, 300, 3, 100, 1, t).empty());
}

}  // namespace
}  // namespace endoswarm::sim
