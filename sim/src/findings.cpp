// The paper's claims as code (issue 20): each reads the study's per-run values,
// runs the test its wording calls for, and says whether it holds, with the
// statistic, the p-value, the effect and its interval behind the verdict.
#include "endoswarm/sim/findings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "endoswarm/sim/seeds.hpp"
#include "endoswarm/sim/statistics.hpp"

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
  return s == "-0" ? "0" : s;
}

std::string interval_text(const Interval& i) {
  // Appended piece by piece: GCC 12 warns (-Wstringop-overflow) on the
  // chain of operator+ once it is inlined here.
  std::string text = "[";
  text += num(i.lower);
  text += ", ";
  text += num(i.upper);
  text += "]";
  return text;
}

std::string seconds(double t) {
  return num(t) + " s";
}

Finding make(std::string id, std::string statement, std::string quote = {}) {
  Finding f;
  f.id = std::move(id);
  f.statement = std::move(statement);
  f.quote = std::move(quote);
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

const char* const quote_rise =
    "Both the graphs show a strong positive correlation between the number of robots and the "
    "number of pieces of rubbish collected, until the case where five robots were used";
const char* const quote_level =
    "at which the performance starts to level out and even drops in figure 4(b). [...] the fact "
    "that it is observed in 4(a) [...] indicates that interference starts to have an effect "
    "after five robots";
const char* const quote_drop = "the performance starts to level out and even drops in figure 4(b)";
const char* const quote_best =
    "The case with five robots also had the smallest interquartile range showing that five "
    "robots not only performed the best, but did so consistently";
const char* const quote_per_robot_iqr =
    "the smallest interquartile range is observed for the case where there were five robots, "
    "showing that a group of five robots is most consistent on an individual level";
const char* const quote_per_robot =
    "as to be expected, in both graphs the number of pieces drops as more robots are added";
const char* const quote_crashes =
    "two robots crashed whilst entering and leaving the bin [...] Only one other crash at the "
    "bin was observed in the seventy experiments of world 1";

// The counts from..to of the study (all present), or empty when one is missing.
std::vector<const CountSummary*> counts_between(const StudySummary& s, int from, int to) {
  std::vector<const CountSummary*> out;
  for (int n = from; n <= to; ++n) {
    const CountSummary* c = s.count(n);
    if (!c || c->runs == 0) return {};
    out.push_back(c);
  }
  return out;
}

// Every count of the study that has runs, in order.
std::vector<const CountSummary*> counts_with_runs(const StudySummary& s) {
  std::vector<const CountSummary*> out;
  for (const auto& c : s.counts)
    if (c.runs > 0) out.push_back(&c);
  return out;
}

std::vector<const CountSummary*> beyond_five(const StudySummary& s) {
  std::vector<const CountSummary*> out;
  for (const auto& c : s.counts)
    if (c.robots > 5 && c.runs > 0) out.push_back(&c);
  return out;
}

const std::vector<double>& values_of(const CountSummary& c, std::size_t checkpoint,
                                     bool per_robot) {
  return per_robot ? c.per_robot_values[checkpoint] : c.total_values[checkpoint];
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

// Spearman's rho between robot count and the values over every run of
// `counts`, and its percentile interval from a bootstrap stratified by count.
std::pair<double, Interval> correlation(const std::vector<const CountSummary*>& counts,
                                        std::size_t checkpoint, bool per_robot,
                                        const FindingOptions& o) {
  std::vector<double> robots, values;
  for (const auto* c : counts)
    for (const double v : values_of(*c, checkpoint, per_robot)) {
      robots.push_back(c->robots);
      values.push_back(v);
    }
  const double rho = spearman(robots, values);
  Draws draws(o.bootstrap_seed);
  std::vector<double> rhos, drawn, sample;
  rhos.reserve(static_cast<std::size_t>(o.bootstrap_resamples));
  for (int b = 0; b < o.bootstrap_resamples; ++b) {
    sample.clear();
    for (const auto* c : counts) {
      resample(values_of(*c, checkpoint, per_robot), draws, drawn);
      sample.insert(sample.end(), drawn.begin(), drawn.end());
    }
    rhos.push_back(spearman(robots, sample));
  }
  return {rho, rhos.empty() ? Interval{rho, rho} : percentile_interval(rhos, o.confidence)};
}

// A monotone trend over `counts` at a checkpoint: Jonckheere–Terpstra and Spearman.
struct Trend {
  TestResult test;
  double rho = 0;
  Interval rho_interval;
  std::string text;
};

Trend trend(const std::vector<const CountSummary*>& counts, std::size_t checkpoint, bool per_robot,
            Alternative direction, const FindingOptions& o) {
  std::vector<std::vector<double>> groups;
  std::size_t runs = 0;
  for (const auto* c : counts) {
    groups.push_back(values_of(*c, checkpoint, per_robot));
    runs += groups.back().size();
  }
  Trend t;
  t.test = jonckheere_terpstra(groups, direction);
  std::tie(t.rho, t.rho_interval) = correlation(counts, checkpoint, per_robot, o);
  t.text = "Jonckheere–Terpstra J = " + num(t.test.statistic) + ", z = " + num(t.test.z) +
           ", one-sided p = " + p_value_text(t.test.p) + "; Spearman ρ = " + num(t.rho) + " " +
           interval_text(t.rho_interval) + " over " + std::to_string(runs) + " runs; medians " +
           medians_text(counts, checkpoint, per_robot);
  return t;
}

Finding rise(const StudySummary& s, double t_s, const char* id, const FindingOptions& o) {
  Finding f =
      make(id,
           "At " + seconds(t_s) +
               ", total collected rises strongly with the number of robots from 1 to 5 "
               "(Jonckheere–Terpstra one-sided p < " +
               num(o.alpha) + ", and Spearman's ρ at least " + num(o.strong_correlation) + ")",
           quote_rise);
  const auto c = s.checkpoint(t_s);
  const auto counts = counts_between(s, 1, 5);
  if (!c || counts.empty()) {
    not_evaluated(f, "needs robot counts 1-5 and a checkpoint at " + seconds(t_s));
    return f;
  }
  const auto t = trend(counts, *c, false, Alternative::greater, o);
  decide(f, t.test.p < o.alpha && t.rho >= o.strong_correlation, t.text);
  return f;
}

// Mann–Whitney of each count beyond five against five at a checkpoint, with
// the Hodges–Lehmann shift (more robots minus five).
struct Comparison {
  int robots = 0;
  TestResult test;
  Shift shift;
};

std::vector<Comparison> against_five(const CountSummary& five,
                                     const std::vector<const CountSummary*>& more,
                                     std::size_t checkpoint, Alternative alternative,
                                     const FindingOptions& o) {
  std::vector<Comparison> out;
  const auto& base = five.total_values[checkpoint];
  for (const auto* m : more) {
    const auto& values = m->total_values[checkpoint];
    out.push_back({m->robots, mann_whitney(values, base, alternative),
                   hodges_lehmann(values, base, o.confidence)});
  }
  return out;
}

std::string comparisons_text(const std::vector<Comparison>& cs, const char* side) {
  std::string text;
  for (const auto& c : cs) {
    if (!text.empty()) text += "; ";
    text += std::to_string(c.robots) + " vs 5: Mann–Whitney U = " + num(c.test.statistic) +
            ", one-sided (" + side + ") p = " + p_value_text(c.test.p) + (c.test.exact ? " exact" : "") +
            ", Hodges–Lehmann shift " + num(c.shift.estimate) + " " +
            interval_text(c.shift.interval);
  }
  return text;
}

// Every count beyond five against five at t_s, one-sided Mann–Whitney in
// `direction`: holds when each comparison is significant (`significant`; an
// intersection-union test, so no correction is needed) or when none is.
Finding against_five_at(const StudySummary& s, Finding f, double t_s, Alternative direction,
                        bool significant, const FindingOptions& o) {
  const auto c = s.checkpoint(t_s);
  const CountSummary* five = s.count(5);
  const auto more = beyond_five(s);
  if (!c || !five || five->runs == 0 || more.empty()) {
    not_evaluated(f, "needs 5 robots, more than 5 and a checkpoint at " + seconds(t_s));
    return f;
  }
  const auto cs = against_five(*five, more, *c, direction, o);
  bool holds = true;
  for (const auto& x : cs) holds = holds && (x.test.p < o.alpha) == significant;
  decide(f, holds, comparisons_text(cs, direction == Alternative::greater ? "more" : "fewer"));
  return f;
}

Finding level_out(const StudySummary& s, const FindingOptions& o) {
  return against_five_at(
      s,
      make("level_out_300",
           "At " + seconds(o.early_s) +
               ", more than five robots collect no more than five do (for 6 and for 7 robots, a "
               "one-sided Mann–Whitney test for \"more\" is not significant at " +
               num(o.alpha) + "; the interval shows how large a gain is not excluded)",
           quote_level),
      o.early_s, Alternative::greater, false, o);
}

Finding drop(const StudySummary& s, const FindingOptions& o) {
  return against_five_at(s,
                         make("drop_1200",
                              "At " + seconds(o.late_s) +
                                  ", more than five robots collect less than five do (6 and 7 "
                                  "robots each significantly fewer, one-sided Mann–Whitney p < " +
                                  num(o.alpha) + ")",
                              quote_drop),
                         o.late_s, Alternative::less, true, o);
}

enum class Best { highest_median, smallest_iqr };

// The bootstrap probability of each count being the best (ties share): every
// count's runs resampled, the statistic recomputed, the best counted.
std::vector<double> best_probabilities(const std::vector<const CountSummary*>& counts,
                                       std::size_t checkpoint, bool per_robot, Best best,
                                       const FindingOptions& o) {
  std::vector<double> credit(counts.size(), 0.0), stat(counts.size());
  Draws draws(o.bootstrap_seed);
  std::vector<double> drawn;
  for (int b = 0; b < o.bootstrap_resamples; ++b) {
    for (std::size_t i = 0; i < counts.size(); ++i) {
      resample(values_of(*counts[i], checkpoint, per_robot), draws, drawn);
      std::sort(drawn.begin(), drawn.end());
      stat[i] = best == Best::highest_median
                    ? sorted_quantile(drawn, 0.5)
                    : -(sorted_quantile(drawn, 0.75) - sorted_quantile(drawn, 0.25));
    }
    const double top = *std::max_element(stat.begin(), stat.end());
    std::size_t tied = 0;
    for (const double v : stat) tied += std::abs(v - top) < 1e-9 ? 1 : 0;
    for (std::size_t i = 0; i < counts.size(); ++i)
      if (std::abs(stat[i] - top) < 1e-9) credit[i] += 1.0 / static_cast<double>(tied);
  }
  for (auto& c : credit) c /= std::max(1, o.bootstrap_resamples);
  return credit;
}

Finding five_is_best(const StudySummary& s, const char* id, bool per_robot, Best best,
                     const FindingOptions& o) {
  const std::string what =
      best == Best::highest_median ? "the highest median" : "the smallest interquartile range";
  const std::string of = per_robot ? "collected per robot" : "total collected";
  Finding f = make(id,
                   "At " + seconds(o.late_s) + ", five robots have " + what + " of " + of +
                       " (five is the most probable best count in a bootstrap of every count's "
                       "runs; ties share)",
                   best == Best::highest_median ? quote_best
                   : per_robot                  ? quote_per_robot_iqr
                                                : quote_best);
  const auto c = s.checkpoint(o.late_s);
  const auto counts = counts_with_runs(s);
  const CountSummary* five = s.count(5);
  if (!c || !five || five->runs == 0 || counts.size() < 2) {
    not_evaluated(f, "needs 5 robots, another count and a checkpoint at " + seconds(o.late_s));
    return f;
  }
  const auto p = best_probabilities(counts, *c, per_robot, best, o);
  std::size_t five_at = 0, other = counts.size();
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i]->robots == 5) five_at = i;
  }
  for (std::size_t i = 0; i < counts.size(); ++i)
    if (i != five_at && (other == counts.size() || p[i] > p[other])) other = i;
  std::string observed;
  for (const auto* n : counts) {
    const auto& b = per_robot ? n->per_robot[*c] : n->total[*c];
    if (!observed.empty()) observed += ", ";
    observed += std::to_string(n->robots) + ": " +
                num(best == Best::highest_median ? b.median : b.q3 - b.q1);
  }
  decide(f, p[five_at] > p[other],
         "P(5 is best) = " + num(p[five_at]) + ", next " + std::to_string(counts[other]->robots) +
             " robots " + num(p[other]) + " (" + std::to_string(o.bootstrap_resamples) +
             " resamples); " + (best == Best::highest_median ? "medians " : "IQRs ") + observed);
  return f;
}

Finding per_robot_falls(const StudySummary& s, double t_s, const char* id,
                        const FindingOptions& o) {
  Finding f = make(id,
                   "At " + seconds(t_s) +
                       ", collected per robot falls as robots are added, over every robot count "
                       "(Jonckheere–Terpstra one-sided p < " +
                       num(o.alpha) + ")",
                   quote_per_robot);
  const auto c = s.checkpoint(t_s);
  const auto counts = counts_with_runs(s);
  if (!c || counts.size() < 2) {
    not_evaluated(f, "needs two robot counts and a checkpoint at " + seconds(t_s));
    return f;
  }
  const auto t = trend(counts, *c, true, Alternative::less, o);
  decide(f, t.test.p < o.alpha, t.text);
  return f;
}

Finding crashes_rare(const StudySummary& s, const FindingOptions& o) {
  Finding f =
      make("crashes_rare",
           "Crashes are as rare as in the paper: the share of runs with a crash is not "
           "significantly above the paper's " +
               std::to_string(o.paper_runs_with_crash) + " of " + std::to_string(o.paper_runs) +
               " (one-sided Fisher exact test at " + num(o.alpha) + ")",
           quote_crashes);
  int runs = 0, with = 0;
  for (const auto& c : s.counts) {
    runs += c.runs;
    with += c.runs_with_crash;
  }
  if (runs == 0) {
    not_evaluated(f, "no runs");
    return f;
  }
  const double p =
      fisher_exact(with, runs, o.paper_runs_with_crash, o.paper_runs, Alternative::greater);
  std::string by_count;
  for (const auto& c : s.counts) {
    if (!by_count.empty()) by_count += ", ";
    by_count += std::to_string(c.robots) + ": " + std::to_string(c.runs_with_crash);
  }
  decide(f, p >= o.alpha,
         std::to_string(with) + " of " + std::to_string(runs) + " runs had a crash (" +
             num(100.0 * with / runs) + "%, paper " +
             num(100.0 * o.paper_runs_with_crash / o.paper_runs) + "%); Fisher one-sided p = " +
             p_value_text(p) + "; runs with a crash by robot count: " + by_count);
  return f;
}

// --- the project's own checks ------------------------------------------------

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

Finding robots_recharge(const StudySummary& s, const FindingOptions& o) {
  Finding f =
      make("robots_recharge", "Robots recharge in " + seconds(o.late_s) + " runs (in at least " +
                                  num(100 * o.recharge_runs_fraction) + "% of the runs)");
  if (s.duration_s < o.late_s || s.counts.empty()) {
    not_evaluated(f, "needs runs of at least " + seconds(o.late_s));
    return f;
  }
  double runs = 0, with = 0, recharges = 0;
  for (const auto& c : s.counts) {
    runs += c.runs;
    with += c.runs_with_recharge * c.runs;
    recharges += c.recharges_per_run * c.runs;
  }
  const double fraction = runs > 0 ? with / runs : 0;
  decide(f, fraction >= o.recharge_runs_fraction,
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

Finding dispersion_grows(const StudySummary& s, const FindingOptions& o) {
  Finding f = make("dispersion_grows",
                   "The swarm disperses: the fraction of the arena visited rises with the number "
                   "of robots (Jonckheere–Terpstra one-sided p < " +
                       num(o.alpha) + ")");
  std::vector<std::vector<double>> groups;
  std::string text;
  for (const auto& c : s.counts) {
    if (c.coverage_values.empty()) continue;
    groups.push_back(c.coverage_values);
    if (!text.empty()) text += ", ";
    text += std::to_string(c.robots) + ": " + num(100 * c.coverage_fraction) + "%";
  }
  if (groups.size() < 2) {
    not_evaluated(f, "needs two robot counts");
    return f;
  }
  const auto t = jonckheere_terpstra(groups, Alternative::greater);
  decide(f, t.p < o.alpha,
         "Jonckheere–Terpstra z = " + num(t.z) + ", one-sided p = " + p_value_text(t.p) +
             "; mean arena visited " + text);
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
      c.total_values.push_back(std::move(total));
      c.per_robot_values.push_back(std::move(per_robot));
    }
    double nn_sum = 0, coverage = 0, entrance_s = 0;
    int nn_runs = 0, delivered = 0;
    for (const auto* r : group) {
      static const nlohmann::json none = nlohmann::json::object();
      const nlohmann::json& m = r->metrics ? *r->metrics : none;
      const int recharges = m.value("recharges", 0);
      c.crashes_per_run += r->crashes;
      c.runs_with_crash += r->crashes > 0 ? 1 : 0;
      c.recharges_per_run += recharges;
      c.runs_with_recharge += recharges > 0 ? 1 : 0;
      c.beacon_on_s_per_run += m.value("beacon_on_s", 0.0);
      entrance_s += m.value("bin_entrance_carrying_s", 0.0);
      delivered += m.value("collected", 0);
      coverage += m.value("coverage_fraction", 0.0);
      c.coverage_values.push_back(m.value("coverage_fraction", 0.0));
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

std::string p_value_text(double p) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, p >= 0.001 ? "%.2g" : "%.1e", p);
  return buffer;
}

HeldCount held(const std::vector<Finding>& findings, bool from_paper) {
  HeldCount count;
  for (const auto& f : findings) {
    if (f.from_paper() != from_paper) continue;
    ++count.of;
    count.held += f.verdict == Verdict::holds ? 1 : 0;
  }
  return count;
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

std::vector<Finding> evaluate_findings(const StudySummary& s, const FindingOptions& o) {
  return {rise(s, o.early_s, "rise_300", o),
          rise(s, o.late_s, "rise_1200", o),
          level_out(s, o),
          drop(s, o),
          five_is_best(s, "five_best_1200", false, Best::highest_median, o),
          five_is_best(s, "five_smallest_iqr_1200", false, Best::smallest_iqr, o),
          five_is_best(s, "five_smallest_iqr_per_robot_1200", true, Best::smallest_iqr, o),
          per_robot_falls(s, o.early_s, "per_robot_falls_300", o),
          per_robot_falls(s, o.late_s, "per_robot_falls_1200", o),
          crashes_rare(s, o),
          interference_after_five(s),
          blocking_after_five(s),
          robots_recharge(s, o),
          beacon_used(s),
          dispersion_grows(s, o)};
}

std::vector<double> resampled_hold_rates(const std::vector<StudyRun>& runs,
                                         const std::vector<double>& checkpoints_s,
                                         int rubbish_total, double duration_s, int runs_per_count,
                                         int resamples, std::uint64_t seed,
                                         const FindingOptions& options) {
  std::map<int, std::vector<const StudyRun*>> by_count;
  for (const auto& r : runs) by_count[r.robots].push_back(&r);
  std::vector<double> held;
  if (by_count.empty() || runs_per_count < 1 || resamples < 1) return held;
  FindingOptions inner = options;
  inner.bootstrap_resamples = std::min(inner.bootstrap_resamples, 200);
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
        evaluate_findings(summarize(sample, checkpoints_s, rubbish_total, duration_s), inner);
    if (held.empty()) held.assign(findings.size(), 0.0);
    for (std::size_t f = 0; f < findings.size(); ++f)
      held[f] += findings[f].verdict == Verdict::holds ? 1.0 : 0.0;
  }
  for (auto& h : held) h /= resamples;
  return held;
}

}  // namespace endoswarm::sim
