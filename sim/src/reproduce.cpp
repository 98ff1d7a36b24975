// The reproduction's protocol and its statistics (reproduce.hpp): which
// studies run, in which order, on which seeds, and the numbers the report shows.
#include "endoswarm/sim/reproduce.hpp"

#include <algorithm>
#include <chrono>
#include <iterator>
#include <set>
#include <string>
#include <utility>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/addons.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::sim {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The runs finished so far over the stages, for ReproduceSpec::on_progress.
class Progress {
 public:
  Progress(const ReproduceSpec& spec, std::size_t total) : spec_(spec), total_(total) {}

  // The run_study callback of one stage (empty without on_progress).
  std::function<void(std::size_t, std::size_t)> stage(std::string name) {
    if (!spec_.on_progress) return {};
    const std::size_t before = done_;
    return [this, name = std::move(name), before](std::size_t finished, std::size_t) {
      done_ = before + finished;
      spec_.on_progress(name, done_, total_);
    };
  }

  // A stage whose runs were taken from another study.
  void skip(std::string name, std::size_t runs) {
    if (auto advance = stage(std::move(name))) advance(runs, 0);
  }

 private:
  const ReproduceSpec& spec_;
  std::size_t total_, done_ = 0;
};

std::vector<StudyRun> study(const RunConfig& base, const std::vector<int>& counts,
                            std::uint64_t seed, const ReproduceSpec& spec,
                            std::function<void(std::size_t, std::size_t)> progress) {
  StudyOptions s;
  s.threads = spec.threads;
  s.on_progress = std::move(progress);
  return run_study(study_spec(base, counts, spec.runs_per_count, seed), s, base.controller);
}

StudySummary summarize_runs(const std::vector<StudyRun>& runs, const RunConfig& base) {
  int rubbish = 20;
  if (!runs.empty() && runs.front().metrics)
    rubbish = runs.front().metrics->value("rubbish_total", 20);
  return summarize(runs, base.checkpoints_s, rubbish, base.duration_s);
}

ReproduceStudy make_study(std::string key, std::string title, const RunConfig& base,
                          const ReproduceSpec& spec, Progress& progress,
                          const FindingOptions& thresholds) {
  ReproduceStudy s;
  s.key = std::move(key);
  s.title = std::move(title);
  s.scenario = scenario_name(*base.scenario);
  s.controller = base.controller;
  const auto start = Clock::now();
  s.runs = study(base, spec.robot_counts, spec.seed, spec, progress.stage(s.title));
  s.wall_s = seconds_since(start);
  s.summary = summarize_runs(s.runs, base);
  s.findings = evaluate_findings(s.summary, thresholds);
  return s;
}

bool neural_endocrine(const ReproduceSpec& spec) {
  return spec.controller == ControllerKind::neural_endocrine;
}

// The add-ons of the add-on ablation (none when it is not run).
std::vector<const AddOn*> addons_to_ablate(const ReproduceSpec& spec, const RunConfig& base) {
  std::vector<const AddOn*> off;
  if (spec.addons && neural_endocrine(spec))
    for (const auto& a : addons())
      if (addon_applies(a, base)) off.push_back(&a);
  return off;
}

RunConfig base_config(const ReproduceSpec& spec) {
  RunConfig base;
  base.scenario = spec.scenario;
  base.duration_s = spec.duration_s;
  base.checkpoints_s = reproduce_checkpoints(spec.duration_s);
  base.params = spec.params;
  base.controller = spec.controller;
  return base;
}

void validate(const ReproduceSpec& spec, const std::vector<std::uint64_t>& tuning) {
  std::vector<Problem> problems;
  if (!spec.scenario) problems.push_back({"/scenario", "is required"});
  if (spec.robot_counts.empty()) problems.push_back({"/robot_counts", "must not be empty"});
  if (spec.runs_per_count < 1)
    problems.push_back({"/runs_per_count",
                        "must be at least 1 (got " + std::to_string(spec.runs_per_count) + ")"});
  if (spec.resample_runs < 0) problems.push_back({"/resample_runs", "must not be negative"});
  if (spec.resamples < 1) problems.push_back({"/resamples", "must be at least 1"});
  if (spec.threads < 1)
    problems.push_back(
        {"/threads", "must be at least 1 (got " + std::to_string(spec.threads) + ")"});
  if (!(spec.duration_s > 0)) problems.push_back({"/duration_s", "must be greater than 0"});
  if (spec.ablation_robots < 1) problems.push_back({"/ablation_robots", "must be at least 1"});
  const auto is_tuning = [&](std::uint64_t seed) {
    return std::binary_search(tuning.begin(), tuning.end(), seed);
  };
  if (is_tuning(spec.seed))
    problems.push_back({"/seed", "study seed " + std::to_string(spec.seed) +
                                     " is a tuning seed: judge on other seeds"});
  for (std::size_t i = 0; i < spec.check_seeds.size(); ++i)
    if (is_tuning(spec.check_seeds[i]))
      problems.push_back({"/check_seeds/" + std::to_string(i),
                          "study seed " + std::to_string(spec.check_seeds[i]) +
                              " is a tuning seed: judge on other seeds"});
  if (problems.empty()) {
    auto c = base_config(spec);
    for (const auto& scenario : {spec.scenario, spec.world2}) {
      if (!scenario) continue;
      c.scenario = scenario;
      for (std::size_t i = 0; i < spec.robot_counts.size(); ++i) {
        c.robots = spec.robot_counts[i];
        for (auto& p : sim::validate(c)) {
          if (p.path == "/robots") p.path = "/robot_counts/" + std::to_string(i);
          problems.push_back(std::move(p));
        }
      }
    }
  }
  if (!problems.empty()) throw ValidationError("reproduction", std::move(problems));
}

}  // namespace

std::vector<double> reproduce_checkpoints(double duration_s) {
  return duration_s > 300 ? std::vector<double>{300, duration_s} : std::vector<double>{duration_s};
}

std::vector<std::uint64_t> tuning_seeds(const controller::Params& params,
                                        std::span<const std::uint64_t> extra) {
  std::set<std::uint64_t> seeds(params.provenance.tuned_on_study_seeds.begin(),
                                params.provenance.tuned_on_study_seeds.end());
  seeds.insert(extra.begin(), extra.end());
  return {seeds.begin(), seeds.end()};
}

std::size_t reproduce_run_count(const ReproduceSpec& spec) {
  const auto base = base_config(spec);
  const bool ablation = spec.ablation && neural_endocrine(spec);
  const bool baseline = spec.baseline && neural_endocrine(spec);
  const auto addons = spec.scenario ? addons_to_ablate(spec, base) : std::vector<const AddOn*>{};
  const auto runs = static_cast<std::size_t>(std::max(spec.runs_per_count, 0));
  const std::size_t per_study = spec.robot_counts.size() * runs;
  return per_study * (1 + spec.check_seeds.size() + (baseline ? 1 : 0) + (spec.world2 ? 1 : 0) +
                      (addons.empty() ? 0 : addons.size() + 1)) +
         (ablation ? (controller::behaviour_count + 2) * runs : 0);
}

Reproduction reproduce(const ReproduceSpec& spec) {
  const auto params = spec.params ? spec.params : controller::default_params();
  const auto tuning = tuning_seeds(*params, spec.tuning_seeds);
  validate(spec, tuning);
  const auto base = base_config(spec);
  FindingOptions thresholds;
  thresholds.early_s = base.checkpoints_s.front();
  thresholds.late_s = base.checkpoints_s.back();
  thresholds.bootstrap_seed = spec.seed;
  const bool ablation = spec.ablation && neural_endocrine(spec);
  const bool baseline = spec.baseline && neural_endocrine(spec);
  const auto addons = addons_to_ablate(spec, base);
  Progress progress(spec, reproduce_run_count(spec));
  const auto start = Clock::now();

  Reproduction r;
  r.seed = spec.seed;
  r.tuning_seeds = tuning;
  r.runs_per_count = spec.runs_per_count;
  r.duration_s = spec.duration_s;
  r.checkpoints_s = base.checkpoints_s;
  r.threads = spec.threads;
  r.params = controller::params_document(*params);
  r.ablation_robots = spec.ablation_robots;
  const std::string name = scenario_name(*base.scenario);
  const std::string controller_title =
      spec.controller == ControllerKind::fsm ? "FSM baseline" : "neural-endocrine";
  r.main = make_study(name, name + ", " + controller_title, base, spec, progress, thresholds);

  // The main study's runs and every check seed's, judged together below.
  std::vector<StudyRun> pooled;
  if (!spec.check_seeds.empty()) pooled = r.main.runs;
  for (const std::uint64_t seed : spec.check_seeds) {
    auto runs =
        study(base, spec.robot_counts, seed, spec, progress.stage("seed " + std::to_string(seed)));
    r.seed_checks.push_back({seed, evaluate_findings(summarize_runs(runs, base), thresholds)});
    pooled.insert(pooled.end(), std::make_move_iterator(runs.begin()),
                  std::make_move_iterator(runs.end()));
  }
  if (!pooled.empty()) {
    r.pooled = summarize_runs(pooled, base);
    r.pooled_findings = evaluate_findings(r.pooled, thresholds);
    r.resamples = spec.resamples;
    r.resample_runs = spec.resample_runs > 0 ? spec.resample_runs : spec.runs_per_count;
    r.pooled_hold_rates =
        resampled_hold_rates(pooled, base.checkpoints_s, r.pooled.rubbish_total, base.duration_s,
                             r.resample_runs, r.resamples, spec.seed, thresholds);
  }

  // The add-on ablation: the main study with each add-on off, then all off.
  for (std::size_t k = 0; k <= addons.size() && !addons.empty(); ++k) {
    const bool all = k == addons.size();
    const auto off = all ? addons : std::vector<const AddOn*>{addons[k]};
    const auto config = with_addons_off(base, off);
    AddOnVariant v;
    v.name = all ? "all" : addons[k]->name;
    v.paper = all ? "every add-on at the paper's reading" : addons[k]->paper;
    const auto runs =
        study(config, spec.robot_counts, spec.seed, spec, progress.stage("add-on " + v.name));
    v.summary = summarize_runs(runs, config);
    v.findings = evaluate_findings(v.summary, thresholds);
    r.addons.push_back(std::move(v));
  }

  if (ablation) {
    auto variant = [&](std::string vname, std::string description, nlohmann::json switches) {
      auto document = r.params;
      document["ablation"] = std::move(switches);
      auto config = base;
      config.params = controller::load_params(document);
      AblationVariant v;
      v.name = std::move(vname);
      v.description = std::move(description);
      v.runs = study(config, {spec.ablation_robots}, spec.seed, spec, progress.stage("ablation"));
      r.ablation.push_back(std::move(v));
    };
    // The full model at the ablation's robot count (the same seeds as the
    // variants): the main study's runs when it has that count (run seeds
    // depend only on the study seed, robots and repetition), else run now.
    std::vector<StudyRun> reference;
    for (const auto& run : r.main.runs)
      if (run.robots == spec.ablation_robots) reference.push_back(run);
    if (reference.empty()) {
      variant("full model", "nothing", nlohmann::json::object());
    } else {
      r.ablation.push_back({"full model", "nothing", std::move(reference)});
      progress.skip("ablation", static_cast<std::size_t>(spec.runs_per_count));
    }
    for (std::size_t b = 0; b < controller::behaviour_count; ++b) {
      const std::string behaviour(
          controller::behaviour_name(static_cast<controller::Behaviour>(b)));
      variant(behaviour, "`" + behaviour + "`", {{"disabled", {behaviour}}});
    }
    r.constant_hormones = mean_concentrations(r.ablation.front().runs, *params);
    variant("hormones constant", "hormone modulation (constant concentrations)",
            {{"constant_hormones", r.constant_hormones}});
  }
  if (baseline) {
    auto config = base;
    config.controller = ControllerKind::fsm;
    r.others.push_back(
        make_study(name + "-fsm", name + ", FSM baseline", config, spec, progress, thresholds));
  }
  if (spec.world2) {
    auto config = base;
    config.scenario = spec.world2;
    const std::string world2 = scenario_name(*spec.world2);
    r.others.push_back(
        make_study(world2, world2 + ", " + controller_title, config, spec, progress, thresholds));
  }
  r.wall_s = seconds_since(start);
  return r;
}

double collected_at(const StudyRun& run, std::size_t checkpoint, bool per_robot) {
  const int collected =
      checkpoint < run.checkpoints.size() ? run.checkpoints[checkpoint].collected : 0;
  return per_robot ? static_cast<double>(collected) / run.robots : collected;
}

std::vector<double> collected_values(const std::vector<StudyRun>& runs, bool first) {
  std::vector<double> values;
  values.reserve(runs.size());
  for (const auto& run : runs)
    values.push_back(collected_at(run, first ? 0 : run.checkpoints.size() - 1));
  return values;
}

nlohmann::json mean_concentrations(const std::vector<StudyRun>& runs,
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

std::vector<AblationEffect> ablation_effects(const std::vector<AblationVariant>& variants) {
  std::vector<AblationEffect> effects;
  if (variants.empty()) return effects;
  const auto& full = variants.front();
  const std::vector<double> full_values = collected_values(full.runs, false);
  const double full_median = box_stats(full_values).median;
  const double full_early = box_stats(collected_values(full.runs, true)).median;
  for (const auto& v : variants) {
    const std::vector<double> values = collected_values(v.runs, false);
    double paired = 0;
    for (std::size_t i = 0; i < values.size() && i < full_values.size(); ++i)
      paired += values[i] - full_values[i];
    AblationEffect e;
    e.reference = &v == &full;
    e.last = box_stats(values);
    e.early_median = box_stats(collected_values(v.runs, true)).median;
    if (!e.reference) {
      e.median_change = e.last.median - full_median;
      e.mean_paired_change = values.empty() ? 0 : paired / values.size();
      e.early_median_change = e.early_median - full_early;
    }
    effects.push_back(std::move(e));
  }
  return effects;
}

std::optional<ShiftTest> shift_test(std::span<const double> a, std::span<const double> b) {
  if (a.empty() || b.empty()) return std::nullopt;
  return ShiftTest{hodges_lehmann(a, b), mann_whitney(a, b, Alternative::two_sided)};
}

CrashTally crash_tally(const StudySummary& summary) {
  CrashTally t;
  for (const auto& c : summary.counts) {
    t.runs += c.runs;
    t.runs_with_crash += c.runs_with_crash;
  }
  return t;
}

std::vector<ClaimChange> changed_claims(const std::vector<Finding>& reference,
                                        const std::vector<Finding>& variant) {
  std::vector<ClaimChange> changes;
  for (std::size_t f = 0; f < variant.size() && f < reference.size(); ++f) {
    if (!variant[f].from_paper()) continue;
    const bool now = variant[f].verdict == Verdict::holds;
    const bool before = reference[f].verdict == Verdict::holds;
    if (now != before) changes.push_back({variant[f].id, now});
  }
  return changes;
}

SeedTally tally_seeds(const std::vector<Finding>& main, const std::vector<SeedCheck>& checks) {
  SeedTally t;
  t.seeds = 1 + checks.size();
  for (std::size_t f = 0; f < main.size(); ++f) {
    std::size_t held = main[f].verdict == Verdict::holds ? 1 : 0;
    for (const auto& c : checks)
      if (f < c.findings.size() && c.findings[f].verdict == Verdict::holds) ++held;
    t.held.push_back(held);
    auto& count = main[f].from_paper() ? t.claims : t.checks;
    count.of += t.seeds;
    count.held += held;
  }
  return t;
}

}  // namespace endoswarm::sim
