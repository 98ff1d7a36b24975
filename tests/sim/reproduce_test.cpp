// sim::reproduce: the reproduction's statistics on hand-computed inputs, and
// the whole protocol on a tiny spec (its structure, and the same results on a
// second call and at another thread count).
#include "endoswarm/sim/reproduce.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/addons.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::sim {
namespace {

// A run of `robots` robots with `collected` pieces at each checkpoint (300 s, 1200 s).
StudyRun run_with(int robots, std::vector<int> collected, int repetition = 0) {
  StudyRun r;
  r.robots = robots;
  r.repetition = repetition;
  const std::vector<double> times = {300, 1200};
  for (std::size_t k = 0; k < collected.size(); ++k)
    r.checkpoints.push_back(Checkpoint{times[k], collected[k], {}});
  return r;
}

TEST(ReproduceStatistics, CollectedAtReadsACheckpointInTotalOrPerRobot) {
  const auto r = run_with(4, {6, 10});
  EXPECT_EQ(collected_at(r, 0), 6);
  EXPECT_EQ(collected_at(r, 1), 10);
  EXPECT_EQ(collected_at(r, 1, true), 2.5);
  EXPECT_EQ(collected_at(r, 2), 0);  // no such checkpoint
  EXPECT_EQ(collected_values({run_with(1, {1, 2}), run_with(2, {3, 7})}, true),
            (std::vector<double>{1, 3}));
  EXPECT_EQ(collected_values({run_with(1, {1, 2}), run_with(2, {3, 7})}, false),
            (std::vector<double>{2, 7}));
  // A run without checkpoints counts 0 at its "last" one.
  EXPECT_EQ(collected_values({StudyRun{}}, false), (std::vector<double>{0}));
}

TEST(ReproduceStatistics, AblationEffectsAreMedianChangesAndMeanPairedDifferences) {
  // Full model at 1200 s: 10, 12, 14 (median 12); at 300 s: 4, 6, 8 (median 6).
  // A variant: 5, 12, 8 (median 8), paired differences -5, 0, -6 (mean -11/3);
  // at 300 s: 1, 2, 9 (median 2).
  std::vector<AblationVariant> variants = {
      {"full model", "nothing", {run_with(5, {4, 10}), run_with(5, {6, 12}), run_with(5, {8, 14})}},
      {"seek_bin", "`seek_bin`", {run_with(5, {1, 5}), run_with(5, {2, 12}), run_with(5, {9, 8})}},
      {"none", "no runs", {}}};
  const auto effects = ablation_effects(variants);
  ASSERT_EQ(effects.size(), 3u);
  EXPECT_TRUE(effects[0].reference);
  EXPECT_EQ(effects[0].last.median, 12);
  EXPECT_EQ(effects[0].last.min, 10);
  EXPECT_EQ(effects[0].last.max, 14);
  EXPECT_EQ(effects[0].median_change, 0);
  EXPECT_EQ(effects[0].mean_paired_change, 0);
  EXPECT_EQ(effects[0].early_median, 6);
  EXPECT_FALSE(effects[1].reference);
  EXPECT_EQ(effects[1].last.median, 8);
  EXPECT_EQ(effects[1].last.q1, 6.5);  // type 7: 5 + 0.5 * (8 - 5)
  EXPECT_EQ(effects[1].last.q3, 10);   // 8 + 0.5 * (12 - 8)
  EXPECT_EQ(effects[1].median_change, -4);
  EXPECT_DOUBLE_EQ(effects[1].mean_paired_change, -11.0 / 3.0);
  EXPECT_EQ(effects[1].early_median, 2);
  EXPECT_EQ(effects[1].early_median_change, -4);
  // Without runs: no paired difference (0), an empty box.
  EXPECT_EQ(effects[2].mean_paired_change, 0);
  EXPECT_EQ(effects[2].last.n, 0u);
  EXPECT_TRUE(ablation_effects({}).empty());
}

TEST(ReproduceStatistics, ShiftTestIsHodgesLehmannAndTwoSidedMannWhitney) {
  // Every x below every y: U = 0; the nine differences x - y are
  // -5, -4, -4, -3, -3, -3, -2, -2, -1, median -3; the exact two-sided p is
  // 2 / C(6, 3) = 0.1.
  const std::vector<double> x = {1, 2, 3}, y = {4, 5, 6};
  const auto t = shift_test(x, y);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->shift.estimate, -3);
  EXPECT_EQ(t->test.statistic, 0);
  EXPECT_TRUE(t->test.exact);
  EXPECT_NEAR(t->test.p, 0.1, 1e-12);
  EXPECT_LE(t->shift.interval.lower, -3);
  EXPECT_GE(t->shift.interval.upper, -3);
  EXPECT_FALSE(shift_test(x, std::vector<double>{}));
  EXPECT_FALSE(shift_test(std::vector<double>{}, y));
}

TEST(ReproduceStatistics, CrashTallyCountsRunsWithACrashOverEveryCount) {
  std::vector<StudyRun> runs;
  for (int n : {1, 2})
    for (int rep = 0; rep < 3; ++rep) {
      auto r = run_with(n, {1, 2}, rep);
      r.crashes = (n == 2 && rep > 0) ? 2 : 0;
      runs.push_back(r);
    }
  const auto tally = crash_tally(summarize(runs, {300, 1200}, 20, 1200));
  EXPECT_EQ(tally.runs, 6);
  EXPECT_EQ(tally.runs_with_crash, 2);
  EXPECT_EQ(crash_tally(StudySummary{}).runs, 0);
}

Finding claim(std::string id, Verdict verdict, bool paper = true) {
  Finding f;
  f.id = std::move(id);
  f.verdict = verdict;
  if (paper) f.quote = "the paper's words";
  return f;
}

TEST(ReproduceStatistics, ChangedClaimsAreThePaperClaimsWhoseHoldingFlips) {
  const std::vector<Finding> reference = {
      claim("a", Verdict::holds), claim("b", Verdict::does_not_hold),
      claim("c", Verdict::not_evaluated), claim("d", Verdict::holds),
      claim("own", Verdict::does_not_hold, false)};
  const std::vector<Finding> variant = {
      claim("a", Verdict::does_not_hold), claim("b", Verdict::holds),
      claim("c", Verdict::does_not_hold),                                // neither holds: no change
      claim("d", Verdict::holds), claim("own", Verdict::holds, false)};  // not the paper's
  const auto changes = changed_claims(reference, variant);
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0].id, "a");
  EXPECT_FALSE(changes[0].holds_now);
  EXPECT_EQ(changes[1].id, "b");
  EXPECT_TRUE(changes[1].holds_now);
  // Only the findings both have.
  EXPECT_TRUE(changed_claims(reference, {}).empty());
}

TEST(ReproduceStatistics, TallySeedsCountsEachFindingOverTheSeeds) {
  const std::vector<Finding> main = {claim("a", Verdict::holds), claim("b", Verdict::does_not_hold),
                                     claim("own", Verdict::holds, false)};
  const std::vector<SeedCheck> checks = {
      {1002,
       {claim("a", Verdict::holds), claim("b", Verdict::holds),
        claim("own", Verdict::not_evaluated, false)}},
      {1003, {claim("a", Verdict::does_not_hold)}}};  // fewer findings: the rest count as not held
  const auto t = tally_seeds(main, checks);
  EXPECT_EQ(t.seeds, 3u);
  EXPECT_EQ(t.held, (std::vector<std::size_t>{2, 1, 1}));
  EXPECT_EQ(t.claims.held, 3u);
  EXPECT_EQ(t.claims.of, 6u);
  EXPECT_EQ(t.checks.held, 1u);
  EXPECT_EQ(t.checks.of, 3u);
  const auto alone = tally_seeds(main, {});
  EXPECT_EQ(alone.seeds, 1u);
  EXPECT_EQ(alone.held, (std::vector<std::size_t>{1, 0, 1}));
}

TEST(ReproduceStatistics, MeanConcentrationsAverageTheRunsThatReportThem) {
  const auto& params = *controller::default_params();
  const auto glands = controller::gland_names(params);
  ASSERT_FALSE(glands.empty());
  std::vector<StudyRun> runs(3);
  runs[0].metrics = std::make_shared<nlohmann::json>(
      nlohmann::json{{"mean_concentration", {{glands.front(), 0.2}}}});
  runs[1].metrics = std::make_shared<nlohmann::json>(
      nlohmann::json{{"mean_concentration", {{glands.front(), 0.6}}}});
  // runs[2] has no metrics: not counted.
  const auto constants = mean_concentrations(runs, params);
  ASSERT_EQ(constants.size(), glands.size());
  EXPECT_DOUBLE_EQ(constants[glands.front()].get<double>(), 0.4);
  for (std::size_t g = 1; g < glands.size(); ++g)
    EXPECT_EQ(constants[glands[g]].get<double>(), 0.0) << glands[g];  // reported by no run
  EXPECT_EQ(mean_concentrations({}, params)[glands.front()].get<double>(), 0.0);
}

TEST(ReproduceStatistics, CheckpointsAndTuningSeeds) {
  EXPECT_EQ(reproduce_checkpoints(1200), (std::vector<double>{300, 1200}));
  EXPECT_EQ(reproduce_checkpoints(300), (std::vector<double>{300}));
  EXPECT_EQ(reproduce_checkpoints(20), (std::vector<double>{20}));
  const auto& params = *controller::default_params();
  const std::vector<std::uint64_t> extra = {40, 3, 40};
  auto expected = params.provenance.tuned_on_study_seeds;
  expected.insert(expected.end(), {3, 40});
  std::sort(expected.begin(), expected.end());
  expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
  EXPECT_EQ(tuning_seeds(params, extra), expected);
}

// The tiny reproduction: robots 1 and 2, two runs each, 20 simulated seconds,
// the ablation at 2 robots (so its full model is the main study's runs), one
// check seed, world2, and 20 resampled studies.
ReproduceSpec tiny_spec(int threads) {
  ReproduceSpec spec;
  spec.scenario = find_builtin_scenario("world1");
  spec.world2 = find_builtin_scenario("world2");
  spec.robot_counts = {1, 2};
  spec.runs_per_count = 2;
  spec.seed = 1001;
  spec.check_seeds = {1002};
  spec.resamples = 20;
  spec.duration_s = 20;
  spec.ablation_robots = 2;
  spec.threads = threads;
  return spec;
}

std::size_t applicable_addons(const ReproduceSpec& spec) {
  RunConfig base;
  base.scenario = spec.scenario;
  return static_cast<std::size_t>(std::count_if(
      addons().begin(), addons().end(), [&](const AddOn& a) { return addon_applies(a, base); }));
}

TEST(Reproduce, RunsEveryStudyOfTheProtocolInOrder) {
  auto spec = tiny_spec(2);
  std::size_t calls = 0, last_done = 0, total = 0;
  std::vector<std::string> stages;
  spec.on_progress = [&](std::string_view stage, std::size_t done, std::size_t of) {
    ++calls;
    last_done = done;
    total = of;
    if (stages.empty() || stages.back() != stage) stages.emplace_back(stage);
  };
  const auto r = reproduce(spec);
  const std::size_t addon_count = applicable_addons(spec);
  ASSERT_GT(addon_count, 0u);
  const std::size_t runs =
      4 * (1 + 1 + 1 + 1 + addon_count + 1) + 2 * (controller::behaviour_count + 2);
  EXPECT_EQ(reproduce_run_count(spec), runs);
  EXPECT_EQ(total, runs);
  EXPECT_EQ(last_done, runs);
  // Every run reports once, but the ablation's full model, taken from the main study.
  EXPECT_EQ(calls, runs - 2 + 1);
  ASSERT_GE(stages.size(), 5u);
  EXPECT_EQ(stages[0], "world1, neural-endocrine");
  EXPECT_EQ(stages[1], "seed 1002");
  EXPECT_EQ(stages[2].rfind("add-on ", 0), 0u);
  EXPECT_EQ(stages[stages.size() - 2], "world1, FSM baseline");
  EXPECT_EQ(stages.back(), "world2, neural-endocrine");

  EXPECT_EQ(r.seed, 1001u);
  EXPECT_EQ(r.runs_per_count, 2);
  EXPECT_EQ(r.checkpoints_s, (std::vector<double>{20}));
  EXPECT_EQ(r.threads, 2);
  EXPECT_EQ(r.tuning_seeds, tuning_seeds(*controller::default_params()));
  EXPECT_EQ(r.params, controller::params_document(*controller::default_params()));
  EXPECT_EQ(r.main.key, "world1");
  EXPECT_EQ(r.main.title, "world1, neural-endocrine");
  ASSERT_EQ(r.main.runs.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const int robots = i < 2 ? 1 : 2;
    const int rep = static_cast<int>(i % 2);
    EXPECT_EQ(r.main.runs[i].robots, robots);
    EXPECT_EQ(r.main.runs[i].seed, run_seed(1001, robots, rep));
  }
  EXPECT_EQ(r.main.summary.counts.size(), 2u);
  EXPECT_EQ(r.main.findings.size(), 15u);

  ASSERT_EQ(r.seed_checks.size(), 1u);
  EXPECT_EQ(r.seed_checks[0].seed, 1002u);
  EXPECT_EQ(r.seed_checks[0].findings.size(), 15u);
  ASSERT_EQ(r.pooled.counts.size(), 2u);
  EXPECT_EQ(r.pooled.counts[0].runs, 4);  // two seeds' two runs
  EXPECT_EQ(r.pooled_findings.size(), 15u);
  EXPECT_EQ(r.pooled_hold_rates.size(), 15u);
  EXPECT_EQ(r.resamples, 20);
  EXPECT_EQ(r.resample_runs, 2);  // runs_per_count when not given

  ASSERT_EQ(r.addons.size(), addon_count + 1);
  EXPECT_EQ(r.addons.back().name, "all");
  for (const auto& v : r.addons) EXPECT_EQ(v.findings.size(), 15u) << v.name;

  ASSERT_EQ(r.ablation.size(), controller::behaviour_count + 2);
  EXPECT_EQ(r.ablation.front().name, "full model");
  ASSERT_EQ(r.ablation.front().runs.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_EQ(r.ablation.front().runs[i].seed, r.main.runs[2 + i].seed);
  EXPECT_EQ(r.ablation[1].name,
            std::string(controller::behaviour_name(static_cast<controller::Behaviour>(0))));
  EXPECT_EQ(r.ablation.back().name, "hormones constant");
  for (const auto& v : r.ablation) {
    ASSERT_EQ(v.runs.size(), 2u) << v.name;
    // The variants run the full model's seeds: the comparisons are paired.
    for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(v.runs[i].seed, r.main.runs[2 + i].seed);
  }
  EXPECT_EQ(r.constant_hormones.size(),
            controller::gland_names(*controller::default_params()).size());

  ASSERT_EQ(r.others.size(), 2u);
  EXPECT_EQ(r.others[0].key, "world1-fsm");
  EXPECT_EQ(r.others[0].controller, ControllerKind::fsm);
  EXPECT_EQ(r.others[0].scenario, "world1");
  EXPECT_EQ(r.others[1].key, "world2");
  EXPECT_EQ(r.others[1].scenario, "world2");
  EXPECT_EQ(r.others[1].controller, ControllerKind::neural_endocrine);
  for (const auto& s : r.others) EXPECT_EQ(s.runs.size(), 4u) << s.key;
}

// The results without wall times, as one JSON document to compare.
nlohmann::json run_json(const StudyRun& run) {
  nlohmann::json checkpoints = nlohmann::json::array();
  for (const auto& c : run.checkpoints) checkpoints.push_back({c.t_s, c.collected});
  nlohmann::json metrics = run.metrics ? *run.metrics : nlohmann::json();
  if (metrics.is_object())
    for (const char* key : {"wall_s", "real_time_factor", "physics_wall_s"}) metrics.erase(key);
  return {{"robots", run.robots},       {"repetition", run.repetition}, {"seed", run.seed},
          {"checkpoints", checkpoints}, {"crashes", run.crashes},       {"metrics", metrics}};
}

nlohmann::json findings_json(const std::vector<Finding>& findings) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& f : findings) out.push_back({f.id, verdict_text(f.verdict), f.evidence});
  return out;
}

nlohmann::json study_json(const ReproduceStudy& s) {
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& run : s.runs) runs.push_back(run_json(run));
  return {{"key", s.key}, {"runs", runs}, {"findings", findings_json(s.findings)}};
}

nlohmann::json results(const Reproduction& r) {
  nlohmann::json j;
  j["main"] = study_json(r.main);
  for (const auto& s : r.others) j["others"].push_back(study_json(s));
  for (const auto& c : r.seed_checks) j["seed_checks"].push_back(findings_json(c.findings));
  for (const auto& v : r.addons) j["addons"].push_back({v.name, findings_json(v.findings)});
  for (const auto& v : r.ablation) {
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& run : v.runs) runs.push_back(run_json(run));
    j["ablation"].push_back({v.name, runs});
  }
  j["constant_hormones"] = r.constant_hormones;
  j["pooled"] = findings_json(r.pooled_findings);
  j["hold_rates"] = r.pooled_hold_rates;
  return j;
}

TEST(Reproduce, IsTheSameOnASecondCallAndAtAnyThreadCount) {
  const auto once = results(reproduce(tiny_spec(2)));
  const auto again = results(reproduce(tiny_spec(2)));
  EXPECT_EQ(once, again);
  const auto one_thread = results(reproduce(tiny_spec(1)));
  EXPECT_EQ(once, one_thread);
  EXPECT_EQ(once["ablation"].size(), controller::behaviour_count + 2);
}

TEST(Reproduce, SkipsTheParts) {
  auto spec = tiny_spec(2);
  spec.world2 = nullptr;
  spec.check_seeds.clear();
  spec.ablation = spec.baseline = spec.addons = false;
  EXPECT_EQ(reproduce_run_count(spec), 4u);
  const auto r = reproduce(spec);
  EXPECT_EQ(r.main.runs.size(), 4u);
  EXPECT_TRUE(r.others.empty());
  EXPECT_TRUE(r.ablation.empty());
  EXPECT_TRUE(r.addons.empty());
  EXPECT_TRUE(r.seed_checks.empty());
  EXPECT_TRUE(r.pooled_findings.empty());
  EXPECT_EQ(r.resamples, 0);
  // The FSM controller has no ablations and no baseline, whatever the switches.
  auto fsm = tiny_spec(2);
  fsm.world2 = nullptr;
  fsm.check_seeds.clear();
  fsm.controller = ControllerKind::fsm;
  EXPECT_EQ(reproduce_run_count(fsm), 4u);
  const auto f = reproduce(fsm);
  EXPECT_EQ(f.main.title, "world1, FSM baseline");
  EXPECT_TRUE(f.others.empty());
  EXPECT_TRUE(f.ablation.empty());
  EXPECT_TRUE(f.addons.empty());
}

TEST(Reproduce, RefusesAnInvalidSpecBeforeRunning) {
  bool ran = false;
  auto spec = tiny_spec(1);
  spec.on_progress = [&](std::string_view, std::size_t, std::size_t) { ran = true; };
  spec.robot_counts = {1, 100000};
  EXPECT_THROW(reproduce(spec), ValidationError);
  spec = tiny_spec(1);
  spec.on_progress = [&](std::string_view, std::size_t, std::size_t) { ran = true; };
  spec.tuning_seeds = {1002};  // a check seed
  try {
    reproduce(spec);
    ADD_FAILURE() << "a tuning seed was judged on";
  } catch (const ValidationError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].path, "/check_seeds/0");
  }
  spec = tiny_spec(1);
  spec.scenario = nullptr;
  EXPECT_THROW(reproduce(spec), ValidationError);
  spec = tiny_spec(1);
  spec.runs_per_count = 0;
  EXPECT_THROW(reproduce(spec), ValidationError);
  EXPECT_FALSE(ran);
}

}  // namespace
}  // namespace endoswarm::sim
