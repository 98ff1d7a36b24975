// The paper's claims judged on synthetic runs: one test per claim, each
// checking both verdicts (and "not evaluated" where the study lacks the data).
#include "endoswarm/sim/findings.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <nlohmann/json.hpp>

namespace endoswarm::sim {
namespace {

// Collected by `robots` in repetition `rep` at the early and the late checkpoint.
using Collected = std::function<int(int robots, int rep)>;

// A world-1 shaped study in the paper's design (1-7 robots, 10 runs, 300 s
// and 1200 s): totals rise strongly to five robots and level out at 300 s;
// at 1200 s five robots collect the most, all but one run 19, so they also
// have the smallest spread in total and per robot; six and seven collect
// fewer. Two runs of 70 crash (one with 6 robots, one with 7).
int paper_early(int n, int rep) {
  return n <= 5 ? 2 * n + rep % 3 : 10 + rep % 3;
}
int paper_late(int n, int rep) {
  if (n == 5) return rep == 0 ? 20 : 19;
  return n < 5 ? 4 * n + rep % 4 : 22 - n + rep % 4 - 3;
}

std::vector<StudyRun> study_runs(const Collected& early = paper_early,
                                 const Collected& late = paper_late, int runs_per_count = 10,
                                 const std::function<int(int, int)>& crashes = {}) {
  std::vector<StudyRun> runs;
  for (int n = 1; n <= 7; ++n)
    for (int rep = 0; rep < runs_per_count; ++rep) {
      StudyRun r;
      r.robots = n;
      r.repetition = rep;
      r.crashes = crashes ? crashes(n, rep) : (n >= 6 && rep == 0 ? 1 : 0);
      const int collected = late(n, rep);
      r.checkpoints = {Checkpoint{300, early(n, rep), {}}, Checkpoint{1200, collected, {}}};
      r.metrics = std::make_shared<nlohmann::json>(nlohmann::json{
          {"recharges", 1},
          {"beacon_on_s", 100.0},
          {"collected", collected},
          {"bin_entrance_carrying_s", double(n * collected)},
          {"coverage_fraction", 0.1 * n + 0.001 * rep},
          {"mean_nearest_neighbour_m", n > 1 ? nlohmann::json(3.0 / n) : nlohmann::json()}});
      runs.push_back(std::move(r));
    }
  return runs;
}

StudySummary summary_of(const std::vector<StudyRun>& runs) {
  return summarize(runs, {300, 1200}, 20, 1200);
}

const Finding& find(const std::vector<Finding>& findings, const std::string& id) {
  for (const auto& f : findings)
    if (f.id == id) return f;
  throw std::runtime_error("no finding " + id);
}

Finding finding(const std::vector<StudyRun>& runs, const std::string& id) {
  return find(evaluate_findings(summary_of(runs)), id);
}

Verdict verdict(const std::vector<StudyRun>& runs, const std::string& id) {
  return finding(runs, id).verdict;
}

// The runs without those of `robots`.
std::vector<StudyRun> without(std::vector<StudyRun> runs, std::initializer_list<int> robots) {
  std::erase_if(runs, [&](const StudyRun& r) {
    return std::find(robots.begin(), robots.end(), r.robots) != robots.end();
  });
  return runs;
}

TEST(Findings, PaperLikeStudyHoldsEveryClaim) {
  const auto findings = evaluate_findings(summary_of(study_runs()));
  ASSERT_EQ(findings.size(), 15u);
  for (const auto& f : findings) {
    EXPECT_EQ(f.verdict, Verdict::holds) << f.id << ": " << f.evidence;
    EXPECT_FALSE(f.evidence.empty()) << f.id;
  }
  // The paper's claims come first, each with its quote; the project's after.
  for (std::size_t i = 0; i < findings.size(); ++i)
    EXPECT_EQ(findings[i].from_paper(), i < 10) << findings[i].id;
}

TEST(Findings, RiseNeedsASignificantStrongTrend) {
  const auto rising = finding(study_runs(), "rise_300");
  EXPECT_NE(rising.evidence.find("Jonckheere–Terpstra"), std::string::npos) << rising.evidence;
  EXPECT_NE(rising.evidence.find("Spearman ρ = 0.9"), std::string::npos) << rising.evidence;
  // The same collection whatever the robot count: no trend.
  const auto flat = [](int, int rep) { return 6 + rep % 3; };
  EXPECT_EQ(verdict(study_runs(flat), "rise_300"), Verdict::does_not_hold);
  EXPECT_EQ(verdict(study_runs(paper_early, flat), "rise_1200"), Verdict::does_not_hold);
  // A trend that 200 runs per count make significant but that is weak
  // (rho about 0.1): not the paper's "strong positive correlation".
  const auto weak = [](int n, int rep) {
    return (rep * 7) % 19 + (n <= 5 && rep % 5 == 0 ? n : 0);
  };
  const auto weak_rise = finding(study_runs(weak, paper_late, 200), "rise_300");
  EXPECT_EQ(weak_rise.verdict, Verdict::does_not_hold) << weak_rise.evidence;
  EXPECT_NE(weak_rise.evidence.find("p = "), std::string::npos);
  EXPECT_EQ(verdict(without(study_runs(), {2}), "rise_300"), Verdict::not_evaluated);
}

TEST(Findings, LevelOutFailsWhenMoreRobotsCollectSignificantlyMore) {
  const auto gain = [](int n, int rep) { return n <= 5 ? 2 * n + rep % 3 : 16 + rep % 3; };
  const auto f = finding(study_runs(gain), "level_out_300");
  EXPECT_EQ(f.verdict, Verdict::does_not_hold);
  EXPECT_NE(f.evidence.find("6 vs 5: Mann–Whitney U = 100"), std::string::npos) << f.evidence;
  EXPECT_NE(f.evidence.find("Hodges–Lehmann shift 6"), std::string::npos) << f.evidence;
  EXPECT_EQ(verdict(without(study_runs(), {6, 7}), "level_out_300"), Verdict::not_evaluated);
}

TEST(Findings, DropNeedsSixAndSevenEachSignificantlyBelowFive) {
  const Collected level = [](int n, int rep) {
    return n < 5 ? 4 * n + rep % 4 : rep == 0 ? 20 : 19;
  };
  EXPECT_EQ(verdict(study_runs(paper_early, level), "drop_1200"), Verdict::does_not_hold);
  // Only seven robots drop: six do not, so the drop after five does not hold.
  const Collected seven = [&](int n, int rep) { return n == 7 ? 14 + rep % 3 : level(n, rep); };
  EXPECT_EQ(verdict(study_runs(paper_early, seven), "drop_1200"), Verdict::does_not_hold);
  EXPECT_EQ(verdict(without(study_runs(), {5}), "drop_1200"), Verdict::not_evaluated);
}

TEST(Findings, FiveBestIsTheMostProbableArgMaxOfTheMedian) {
  const auto f = finding(study_runs(), "five_best_1200");
  EXPECT_NE(f.evidence.find("P(5 is best) = 1"), std::string::npos) << f.evidence;
  const auto four_best = [](int n, int rep) { return n == 4 ? 20 : paper_late(n, rep); };
  EXPECT_EQ(verdict(study_runs(paper_early, four_best), "five_best_1200"), Verdict::does_not_hold);
  EXPECT_EQ(verdict(without(study_runs(), {1, 2, 3, 4, 6, 7}), "five_best_1200"),
            Verdict::not_evaluated);
}

TEST(Findings, FiveSmallestIqrInTotalAndPerRobot) {
  EXPECT_EQ(verdict(study_runs(), "five_smallest_iqr_1200"), Verdict::holds);
  EXPECT_EQ(verdict(study_runs(), "five_smallest_iqr_per_robot_1200"), Verdict::holds);
  // Five spread over 14..20, one robot always 5: one robot is the steadiest.
  const auto spread = [](int n, int rep) {
    return n == 5 ? 14 + rep % 7 : n == 1 ? 5 : paper_late(n, rep);
  };
  EXPECT_EQ(verdict(study_runs(paper_early, spread), "five_smallest_iqr_1200"),
            Verdict::does_not_hold);
  EXPECT_EQ(verdict(study_runs(paper_early, spread), "five_smallest_iqr_per_robot_1200"),
            Verdict::does_not_hold);
}

TEST(Findings, PerRobotFallsNeedsASignificantDecreasingTrend) {
  EXPECT_EQ(verdict(study_runs(), "per_robot_falls_300"), Verdict::holds);
  // Every robot collects two pieces, however many there are: no fall per robot.
  const auto two_each = [](int n, int rep) { return (2 + rep % 2) * n; };
  EXPECT_EQ(verdict(study_runs(two_each), "per_robot_falls_300"), Verdict::does_not_hold);
  EXPECT_EQ(verdict(study_runs(two_each), "per_robot_falls_1200"), Verdict::holds);
  EXPECT_EQ(verdict(without(study_runs(), {1, 2, 3, 4, 5, 6}), "per_robot_falls_300"),
            Verdict::not_evaluated);
}

TEST(Findings, CrashesRareAgainstThePapersThreeInSeventy) {
  const auto rare = finding(study_runs(), "crashes_rare");
  EXPECT_EQ(rare.verdict, Verdict::holds);
  EXPECT_NE(rare.evidence.find("2 of 70 runs had a crash"), std::string::npos) << rare.evidence;
  // Seven runs in seventy (10 %): not significantly more than 3 in 70 (Fisher p = 0.16).
  const auto seven = [](int n, int rep) { return rep == 0 ? 1 : 0 * n; };
  EXPECT_EQ(verdict(study_runs(paper_early, paper_late, 10, seven), "crashes_rare"),
            Verdict::holds);
  // Every five-robot run and more crashes: 30 in 70.
  const auto often = [](int n, int) { return n >= 5 ? 2 : 0; };
  EXPECT_EQ(verdict(study_runs(paper_early, paper_late, 10, often), "crashes_rare"),
            Verdict::does_not_hold);
  EXPECT_EQ(verdict({}, "crashes_rare"), Verdict::not_evaluated);
}

TEST(Findings, InterferenceNeedsMoreCrashesBeyondFive) {
  const auto none = [](int, int) { return 0; };
  EXPECT_EQ(verdict(study_runs(paper_early, paper_late, 10, none), "interference_after_five"),
            Verdict::does_not_hold);
  EXPECT_EQ(verdict(without(study_runs(), {6, 7}), "interference_after_five"),
            Verdict::not_evaluated);
  EXPECT_EQ(verdict(without(study_runs(), {5}), "interference_after_five"), Verdict::not_evaluated);
}

TEST(Findings, BlockingNeedsLongerWaitsAtTheEntranceBeyondFive) {
  auto runs = study_runs();
  for (auto& r : runs)
    if (r.robots == 7) {
      auto m = *r.metrics;
      m["bin_entrance_carrying_s"] = 1.0;  // less waiting per delivery than five robots
      r.metrics = std::make_shared<nlohmann::json>(m);
    }
  EXPECT_EQ(verdict(runs, "blocking_after_five"), Verdict::does_not_hold);
  EXPECT_EQ(verdict(without(study_runs(), {5}), "blocking_after_five"), Verdict::not_evaluated);
}

TEST(Findings, RobotsRechargeInLongRuns) {
  auto runs = study_runs();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    auto m = *runs[i].metrics;
    m["recharges"] = i % 5 < 2 ? 1 : 0;  // 40 % of the runs
    runs[i].metrics = std::make_shared<nlohmann::json>(m);
  }
  EXPECT_EQ(verdict(runs, "robots_recharge"), Verdict::does_not_hold);
  EXPECT_EQ(
      find(evaluate_findings(summarize(study_runs(), {300}, 20, 300)), "robots_recharge").verdict,
      Verdict::not_evaluated);
}

TEST(Findings, BeaconUsed) {
  auto runs = study_runs();
  for (auto& r : runs) {
    auto m = *r.metrics;
    m["beacon_on_s"] = 0.0;
    r.metrics = std::make_shared<nlohmann::json>(m);
  }
  EXPECT_EQ(verdict(runs, "beacon_used"), Verdict::does_not_hold);
  EXPECT_EQ(verdict({}, "beacon_used"), Verdict::not_evaluated);
}

TEST(Findings, DispersionGrowsWithTheRobots) {
  auto runs = study_runs();
  for (auto& r : runs) {
    auto m = *r.metrics;
    m["coverage_fraction"] = 0.3 + 0.01 * (r.repetition % 3);  // the same whatever the count
    r.metrics = std::make_shared<nlohmann::json>(m);
  }
  EXPECT_EQ(verdict(runs, "dispersion_grows"), Verdict::does_not_hold);
  EXPECT_EQ(verdict(without(study_runs(), {2, 3, 4, 5, 6, 7}), "dispersion_grows"),
            Verdict::not_evaluated);
}

TEST(Findings, TheSameStudyAndBootstrapSeedGiveTheSameEvidence) {
  const auto a = evaluate_findings(summary_of(study_runs()));
  const auto b = evaluate_findings(summary_of(study_runs()));
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].evidence, b[i].evidence) << a[i].id;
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
  EXPECT_EQ(s.counts[1].runs_with_crash, 3);
  EXPECT_EQ(s.counts[1].total_values[0], (std::vector<double>{4, 5, 6}));
  EXPECT_EQ(s.counts[1].per_robot_values[0], (std::vector<double>{2, 2.5, 3}));
  EXPECT_EQ(s.counts[0].coverage_values, (std::vector<double>{0.25, 0.25, 0.25}));
  EXPECT_DOUBLE_EQ(s.counts[0].recharges_per_run, 1);  // 0, 1, 2
  EXPECT_NEAR(s.counts[0].runs_with_recharge, 2.0 / 3, 1e-12);
  EXPECT_FALSE(s.counts[0].mean_nearest_neighbour_m.has_value());
  EXPECT_DOUBLE_EQ(*s.counts[1].mean_nearest_neighbour_m, 2.0);
  EXPECT_FALSE(s.counts[0].entrance_s_per_delivery.has_value());  // nothing delivered
  EXPECT_DOUBLE_EQ(*s.counts[1].entrance_s_per_delivery, 2.0);    // 12 s over 1 + 2 + 3 pieces
}

std::size_t finding_index(const std::string& id) {
  const auto all = evaluate_findings(StudySummary{});
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i].id == id) return i;
  return all.size();
}

TEST(Findings, ResampledHoldRatesEstimateHowOftenAStudyShowsAFinding) {
  // Against a paper that saw no crash, a resampled study holds "crashes are
  // rare" only when none of its runs crashed (one crash of one or of three
  // runs is significantly more than 0 of 70: Fisher p = 1/71 and 3/73).
  FindingOptions o;
  o.paper_runs_with_crash = 0;
  std::vector<StudyRun> runs(3);
  for (int i = 0; i < 3; ++i) {
    runs[i].robots = 2;
    runs[i].repetition = i;
    runs[i].crashes = i == 0 ? 1 : 0;
    runs[i].checkpoints = {Checkpoint{300, 4, {}}};
  }
  const auto crashes = finding_index("crashes_rare");
  const auto one = resampled_hold_rates(runs, {300}, 20, 300, 1, 6000, 7, o);
  ASSERT_EQ(one.size(), evaluate_findings(StudySummary{}).size());
  EXPECT_NEAR(one[crashes], 2.0 / 3, 0.02);
  const auto three = resampled_hold_rates(runs, {300}, 20, 300, 3, 6000, 7, o);
  EXPECT_NEAR(three[crashes], 8.0 / 27, 0.02);
  // The same seed draws the same studies.
  EXPECT_EQ(resampled_hold_rates(runs, {300}, 20, 300, 3, 500, 7, o),
            resampled_hold_rates(runs, {300}, 20, 300, 3, 500, 7, o));
  // Findings not evaluated here (one robot count) never hold.
  EXPECT_EQ(one[finding_index("level_out_300")], 0.0);
  EXPECT_TRUE(resampled_hold_rates({}, {300}, 20, 300, 3, 100, 1, o).empty());
}

}  // namespace
}  // namespace endoswarm::sim
