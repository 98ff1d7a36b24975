// Issue 7's findings as code: each one reads the study's boxplot statistics
// and metrics and says whether it holds, with the numbers behind it.
#include "endoswarm/sim/findings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::sim {
namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", v);
  std::string s = buffer;
  // 18.00 -> 18, 0.50 -> 0.5: the numbers read as the table prints them.
  while (s.find('.') != std::string::npos && (s.back() == '0' || s.back() == '.')) {
    const bool dot = s.back() == '.';
    s.pop_back();
    if (dot) break;
  }
  return s;
}

std::string seconds(double t) {
  return num(t) + " s";
}

Finding make(std::string id, std::string statement) {
  Finding f;
  f.id = std::move(id);
  f.statement = std::move(statement);
  return f;
}

void not_evaluated(Finding& f, std::string why) {
  f.verdict = Verdict::not_evaluated;
  f.evidence = std::move(why);
}

void decide(Finding& f, bool holds, std::string evidence) {
  f.verdict = holds ? Verdict::holds : Verdict::does_not_hold;
  f.evidence = std::move(evidence);
}

// The counts 1..5 of the study, or empty when one is missing.
std::vector<const CountSummary*> one_to_five(const StudySummary& s) {
  std::vector<const CountSummary*> out;
  for (int n = 1; n <= 5; ++n) {
    const CountSummary* c = s.count(n);
    if (!c) return {};
    out.push_back(c);
  }
  return out;
}

std::string medians_text(const std::vector<const CountSummary*>& counts, std::size_t checkpoint,
                         bool per_robot) {
  std::string text;
  for (const auto* c : counts) {
    if (!text.empty()) text += ", ";
    const auto& b = per_robot ? c->per_robot[checkpoint] : c->total[checkpoint];
    text += std::to_string(c->robots) + ": " + num(b.median);
  }
  return text;
}

Finding rise(const StudySummary& s, double t_s, bool strict, const char* id) {
  Finding f = make(id, strict ? "At " + seconds(t_s) +
                                    ", the median total collected rises strictly from each robot "
                                    "count to the next, 1 to 5 robots"
                              : "At " + seconds(t_s) +
                                    ", total collected rises with the number of robots from 1 to "
                                    "5 (medians never fall, and 5 robots collect more than 1)");
  const auto c = s.checkpoint(t_s);
  const auto counts = one_to_five(s);
  if (!c || counts.empty()) {
    not_evaluated(f, "needs robot counts 1-5 and a checkpoint at " + seconds(t_s));
    return f;
  }
  bool holds = true;
  for (std::size_t i = 1; i < counts.size(); ++i) {
    const double prev = counts[i - 1]->total[*c].median, now = counts[i]->total[*c].median;
    holds = holds && (strict ? now > prev : now >= prev);
  }
  if (!strict) holds = holds && counts.back()->total[*c].median > counts.front()->total[*c].median;
  decide(f, holds, "medians by robot count: " + medians_text(counts, *c, false));
  return f;
}

Finding five_collect_most(const StudySummary& s, const FindingThresholds& t) {
  const double needed = t.five_median_fraction * s.rubbish_total;
  Finding f = make("five_collect_most",
                   "At " + seconds(t.late_s) + ", five robots collect a median of at least " +
                       num(needed) + " of the " + std::to_string(s.rubbish_total) + " pieces");
  const auto c = s.checkpoint(t.late_s);
  const CountSummary* five = s.count(5);
  if (!c || !five) {
    not_evaluated(f, "needs 5 robots and a checkpoint at " + seconds(t.late_s));
    return f;
  }
  const double m = five->total[*c].median;
  decide(f, m >= needed, "median of 5 robots: " + num(m) + " (needed " + num(needed) + ")");
  return f;
}

Finding five_smallest_iqr(const StudySummary& s, const FindingThresholds& t) {
  Finding f = make("five_smallest_iqr",
                   "At " + seconds(t.late_s) +
                       ", five robots have the smallest or nearly the smallest interquartile "
                       "range of total collected (within " +
                       num(t.iqr_slack) + " piece of the smallest)");
  const auto c = s.checkpoint(t.late_s);
  const CountSummary* five = s.count(5);
  if (!c || !five || s.counts.size() < 2) {
    not_evaluated(f, "needs 5 robots, another count and a checkpoint at " + seconds(t.late_s));
    return f;
  }
  double smallest = 1e300;
  int smallest_n = 0;
  std::string text;
  for (const auto& n : s.counts) {
    const double iqr = n.total[*c].q3 - n.total[*c].q1;
    if (iqr < smallest) smallest = iqr, smallest_n = n.robots;
    if (!text.empty()) text += ", ";
    text += std::to_string(n.robots) + ": " + num(iqr);
  }
  const double five_iqr = five->total[*c].q3 - five->total[*c].q1;
  decide(f, five_iqr <= smallest + t.iqr_slack,
         "IQR by robot count: " + text + "; smallest " + num(smallest) + " (" +
             std::to_string(smallest_n) + " robots)");
  return f;
}

std::vector<const CountSummary*> beyond_five(const StudySummary& s) {
  std::vector<const CountSummary*> out;
  for (const auto& c : s.counts)
    if (c.robots > 5) out.push_back(&c);
  return out;
}

Finding plateau_after_five(const StudySummary& s, const FindingThresholds& t) {
  Finding f =
      make("plateau_after_five", "Beyond five robots the gain stops: at " + seconds(t.early_s) +
                                     ", the medians of more than five robots are at "
                                     "most " +
                                     num(100 * t.plateau_fraction) + "% above the 5-robot median");
  const auto c = s.checkpoint(t.early_s);
  const CountSummary* five = s.count(5);
  const auto more = beyond_five(s);
  if (!c || !five || more.empty()) {
    not_evaluated(f, "needs 5 robots, more than 5 and a checkpoint at " + seconds(t.early_s));
    return f;
  }
  const double limit = (1 + t.plateau_fraction) * five->total[*c].median;
  bool holds = true;
  std::string text = "5: " + num(five->total[*c].median);
  for (const auto* m : more) {
    holds = holds && m->total[*c].median <= limit;
    text += ", " + std::to_string(m->robots) + ": " + num(m->total[*c].median);
  }
  decide(f, holds, "medians: " + text + "; limit " + num(limit));
  return f;
}

// Holds when `value` is larger with every count beyond five than with five
// (a count without a value fails); not evaluated without five robots, a value
// for them, or a count beyond five.
Finding larger_beyond_five(const StudySummary& s, Finding f,
                           std::optional<double> (*value)(const CountSummary&),
                           const std::string& needs, const std::string& what) {
  const CountSummary* five = s.count(5);
  const auto more = beyond_five(s);
  const auto at_five = five ? value(*five) : std::nullopt;
  if (!at_five || more.empty()) {
    not_evaluated(f, needs);
    return f;
  }
  bool holds = true;
  std::string text = "5: " + num(*at_five);
  for (const auto* m : more) {
    const auto v = value(*m);
    holds = holds && v && *v > *at_five;
    text += ", " + std::to_string(m->robots) + ": " + (v ? num(*v) : std::string("none"));
  }
  decide(f, holds, what + ": " + text);
  return f;
}

Finding interference_after_five(const StudySummary& s) {
  return larger_beyond_five(
      s,
      make("interference_after_five",
           "Interference is visible beyond five robots: more crashes per run with 6 and 7 robots "
           "than with 5"),
      [](const CountSummary& c) -> std::optional<double> { return c.crashes_per_run; },
      "needs 5 robots and more than 5", "mean crashes per run");
}

Finding blocking_after_five(const StudySummary& s) {
  return larger_beyond_five(
      s,
      make("blocking_after_five",
           "Robots block each other at the bin entrance beyond five robots: more robot-seconds "
           "carrying near the entrance per piece delivered with 6 and 7 robots than with 5"),
      [](const CountSummary& c) { return c.entrance_s_per_delivery; },
      "needs 5 robots that deliver, and more than 5",
      "robot-seconds near the entrance per delivery");
}

Finding per_robot_falls(const StudySummary& s, double t_s, const char* id) {
  Finding f = make(id, "At " + seconds(t_s) +
                           ", collected per robot falls as robots are added (medians never "
                           "rise from one count to the next, and the most robots collect "
                           "less each than the fewest)");
  const auto c = s.checkpoint(t_s);
  if (!c || s.counts.size() < 2) {
    not_evaluated(f, "needs two robot counts and a checkpoint at " + seconds(t_s));
    return f;
  }
  std::vector<const CountSummary*> counts;
  for (const auto& n : s.counts) counts.push_back(&n);
  bool holds = counts.back()->per_robot[*c].median < counts.front()->per_robot[*c].median;
  for (std::size_t i = 1; i < counts.size(); ++i)
    holds = holds && counts[i]->per_robot[*c].median <= counts[i - 1]->per_robot[*c].median;
  decide(f, holds, "per-robot medians by robot count: " + medians_text(counts, *c, true));
  return f;
}

Finding robots_recharge(const StudySummary& s, const FindingThresholds& t) {
  Finding f =
      make("robots_recharge", "Robots recharge in " + seconds(t.late_s) + " runs (in at least " +
                                  num(100 * t.recharge_runs_fraction) + "% of the runs)");
  if (s.duration_s < t.late_s || s.counts.empty()) {
    not_evaluated(f, "needs runs of at least " + seconds(t.late_s));
    return f;
  }
  double runs = 0, with = 0, recharges = 0;
  for (const auto& c : s.counts) {
    runs += c.runs;
    with += c.runs_with_recharge * c.runs;
    recharges += c.recharges_per_run * c.runs;
  }
  const double fraction = runs > 0 ? with / runs : 0;
  decide(f, fraction >= t.recharge_runs_fraction,
         num(with) + " of " + num(runs) + " runs had a recharge (" + num(100 * fraction) + "%); " +
             num(recharges) + " recharges in all");
  return f;
}

Finding beacon_used(const StudySummary& s) {
  Finding f = make("beacon_used",
                   "The beacon is used: robots light it (the signal-bin reflex) during the runs");
  if (s.counts.empty()) {
    not_evaluated(f, "no runs");
    return f;
  }
  double total = 0;
  std::string text;
  for (const auto& c : s.counts) {
    total += c.beacon_on_s_per_run;
    if (!text.empty()) text += ", ";
    text += std::to_string(c.robots) + ": " + num(c.beacon_on_s_per_run);
  }
  decide(f, total > 0, "robot-seconds with the beacon lit per run: " + text);
  return f;
}

Finding flocking_dispersion(const StudySummary& s) {
  Finding f = make("flocking_dispersion_measured",
                   "Flocking (mean nearest-neighbour distance) and dispersion (fraction of the "
                   "arena visited) are measurable");
  bool any_group = false, holds = !s.counts.empty();
  std::string text;
  for (const auto& c : s.counts) {
    if (!text.empty()) text += "; ";
    text += std::to_string(c.robots) + ": coverage " + num(c.coverage_fraction);
    holds = holds && c.coverage_fraction > 0;
    if (c.robots >= 2) {
      any_group = true;
      const bool ok = c.mean_nearest_neighbour_m && std::isfinite(*c.mean_nearest_neighbour_m) &&
                      *c.mean_nearest_neighbour_m > 0;
      holds = holds && ok;
      text += ", nearest neighbour " +
              (c.mean_nearest_neighbour_m ? num(*c.mean_nearest_neighbour_m) + " m" : "none");
    }
  }
  if (!any_group) {
    not_evaluated(f, "needs a count of at least 2 robots");
    return f;
  }
  decide(f, holds, text);
  return f;
}

}  // namespace

const CountSummary* StudySummary::count(int robots) const {
  for (const auto& c : counts)
    if (c.robots == robots) return &c;
  return nullptr;
}

std::optional<std::size_t> StudySummary::checkpoint(double t_s) const {
  for (std::size_t i = 0; i < checkpoints_s.size(); ++i)
    if (std::abs(checkpoints_s[i] - t_s) < 1e-9) return i;
  return std::nullopt;
}

StudySummary summarize(const std::vector<StudyRun>& runs, const std::vector<double>& checkpoints_s,
                       int rubbish_total, double duration_s) {
  StudySummary s;
  s.checkpoints_s = checkpoints_s;
  s.rubbish_total = rubbish_total;
  s.duration_s = duration_s;
  std::map<int, std::vector<const StudyRun*>> by_count;
  for (const auto& r : runs) by_count[r.robots].push_back(&r);
  for (const auto& [n, group] : by_count) {
    CountSummary c;
    c.robots = n;
    c.runs = static_cast<int>(group.size());
    for (std::size_t k = 0; k < checkpoints_s.size(); ++k) {
      std::vector<double> total, per_robot;
      for (const auto* r : group) {
        const int collected = k < r->checkpoints.size() ? r->checkpoints[k].collected : 0;
        total.push_back(collected);
        per_robot.push_back(static_cast<double>(collected) / n);
      }
      c.total.push_back(box_stats(total));
      c.per_robot.push_back(box_stats(per_robot));
    }
    double nn_sum = 0, coverage = 0, entrance_s = 0;
    int nn_runs = 0, delivered = 0;
    for (const auto* r : group) {
      static const nlohmann::json none = nlohmann::json::object();
      const nlohmann::json& m = r->metrics ? *r->metrics : none;
      const int recharges = m.value("recharges", 0);
      c.crashes_per_run += r->crashes;
      c.recharges_per_run += recharges;
      c.runs_with_recharge += recharges > 0 ? 1 : 0;
      c.beacon_on_s_per_run += m.value("beacon_on_s", 0.0);
      entrance_s += m.value("bin_entrance_carrying_s", 0.0);
      delivered += m.value("collected", 0);
      coverage += m.value("coverage_fraction", 0.0);
      if (auto nn = m.find("mean_nearest_neighbour_m"); nn != m.end() && nn->is_number()) {
        nn_sum += nn->get<double>();
        ++nn_runs;
      }
    }
    const double k = c.runs > 0 ? c.runs : 1;
    c.crashes_per_run /= k;
    c.recharges_per_run /= k;
    c.runs_with_recharge /= k;
    c.beacon_on_s_per_run /= k;
    c.coverage_fraction = coverage / k;
    if (nn_runs > 0) c.mean_nearest_neighbour_m = nn_sum / nn_runs;
    if (delivered > 0) c.entrance_s_per_delivery = entrance_s / delivered;
    s.counts.push_back(std::move(c));
  }
  return s;
}

const char* verdict_text(Verdict verdict) noexcept {
  switch (verdict) {
    case Verdict::holds:
      return "HOLDS";
    case Verdict::does_not_hold:
      return "DOES NOT HOLD";
    case Verdict::not_evaluated:
      return "NOT EVALUATED";
  }
  return "?";
}

std::vector<Finding> evaluate_findings(const StudySummary& s, const FindingThresholds& t) {
  return {rise(s, t.early_s, true, "rise_300"),
          rise(s, t.late_s, false, "rise_1200"),
          five_collect_most(s, t),
          five_smallest_iqr(s, t),
          plateau_after_five(s, t),
          interference_after_five(s),
          blocking_after_five(s),
          per_robot_falls(s, t.early_s, "per_robot_falls_300"),
          per_robot_falls(s, t.late_s, "per_robot_falls_1200"),
          robots_recharge(s, t),
          beacon_used(s),
          flocking_dispersion(s)};
}

std::vector<double> resampled_hold_rates(const std::vector<StudyRun>& runs,
                                         const std::vector<double>& checkpoints_s,
                                         int rubbish_total, double duration_s, int runs_per_count,
                                         int resamples, std::uint64_t seed,
                                         const FindingThresholds& thresholds) {
  std::map<int, std::vector<const StudyRun*>> by_count;
  for (const auto& r : runs) by_count[r.robots].push_back(&r);
  std::vector<double> held;
  if (by_count.empty() || runs_per_count < 1 || resamples < 1) return held;
  std::vector<StudyRun> sample;
  sample.reserve(by_count.size() * static_cast<std::size_t>(runs_per_count));
  std::uint64_t draw = mix_seed(seed);
  for (int b = 0; b < resamples; ++b) {
    sample.clear();
    for (const auto& [n, group] : by_count)
      for (int j = 0; j < runs_per_count; ++j) {
        // Each draw hashes the one before (mix_seed is a bijection on 64 bits),
        // not a library distribution: the same picks on every platform.
        draw = mix_seed(draw);
        sample.push_back(*group[draw % group.size()]);
      }
    const auto findings =
        evaluate_findings(summarize(sample, checkpoints_s, rubbish_total, duration_s), thresholds);
    if (held.empty()) held.assign(findings.size(), 0.0);
    for (std::size_t f = 0; f < findings.size(); ++f)
      held[f] += findings[f].verdict == Verdict::holds ? 1.0 : 0.0;
  }
  for (auto& h : held) h /= resamples;
  return held;
}

}  // namespace endoswarm::sim
