#include "cli/reproduce_report.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "endoswarm/sim/reproduce.hpp"

extern char** environ;

namespace endoswarm::cli {
namespace {

namespace fs = std::filesystem;

std::string num(double v, int decimals = 2) {
  if (!std::isfinite(v)) return "–";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  std::string s = buffer;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s == "-0" ? "0" : s;
}

// One boxplot figure: a box per category (robot count or variant), in order.
struct Figure {
  std::string file;  // e.g. "world1-fig4a" (.dat, .svg)
  std::string title, xlabel, ylabel;
  std::vector<std::pair<std::string, double>> points;
};

Figure study_figure(const sim::ReproduceStudy& s, std::size_t checkpoint, bool per_robot,
                    const std::string& label, double t_s) {
  Figure f;
  f.file = s.key + "-" + label;
  // "fig4a" -> "Fig. 4(a)": the paper's figure this one redraws.
  std::string paper = "Fig. " + label.substr(3, 1);
  if (label.size() > 4) paper += "(" + label.substr(4) + ")";
  f.title = paper + ", " + s.title + ": " +
            (per_robot ? "collected per robot" : "total collected") + " after " + num(t_s) + " s";
  f.xlabel = "robots";
  f.ylabel = per_robot ? "pieces of rubbish per robot" : "pieces of rubbish collected";
  for (const auto& r : s.runs)
    f.points.push_back({std::to_string(r.robots), sim::collected_at(r, checkpoint, per_robot)});
  return f;
}

std::string quote_gnuplot(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    if (ch == '"' || ch == '\\') out.push_back('\\');
    if (ch != '\n') out.push_back(ch);
  }
  return out + "\"";
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
}

// Runs gnuplot on `script` with `dir` as its working directory (file names
// in the script stay relative, so no user-supplied path enters the script).
void run_gnuplot(const fs::path& dir, const std::string& script) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  std::string arg0 = "gnuplot", arg1 = script;
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error(std::string("cannot start gnuplot: ") + std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("gnuplot failed on " + (dir / script).string() +
                             " (its messages are above)");
}

void draw(const fs::path& dir, const std::vector<Figure>& figures) {
  std::ostringstream gp;
  gp << "# Drawn by `endoswarm reproduce`: one boxplot per figure (Tukey whiskers, 1.5 IQR).\n"
        "set terminal svg size 640,420 dynamic noenhanced font 'sans,12' background rgb 'white'\n"
        "set style data boxplot\n"
        "set style boxplot outliers pointtype 7\n"
        "set pointsize 0.5\n"
        "set style fill solid 0.25 border -1\n"
        "set boxwidth 0.5\n"
        "set grid ytics\n"
        "set key off\n";
  for (const auto& f : figures) {
    std::ostringstream data;
    data << "# category value\n";
    for (const auto& [category, v] : f.points) data << quote_gnuplot(category) << ' ' << v << '\n';
    write_file(dir / (f.file + ".dat"), data.str());
    const bool long_labels = !f.points.empty() && f.points.front().first.size() > 3;
    // One box per category, placed at 1, 2, ... in order of appearance; gnuplot
    // cannot autoscale x for factor boxplots, so the range is given.
    // y from 0 with some headroom (also when every value is 0, which gnuplot's
    // autoscale would warn about).
    double y_max = 1;
    for (const auto& point : f.points) y_max = std::max(y_max, point.second);
    y_max *= 1.08;
    std::vector<std::string> categories;
    for (const auto& point : f.points)
      if (std::find(categories.begin(), categories.end(), point.first) == categories.end())
        categories.push_back(point.first);
    gp << "\nset output " << quote_gnuplot(f.file + ".svg") << "\n"
       << "set title " << quote_gnuplot(f.title) << "\n"
       << "set xlabel " << quote_gnuplot(f.xlabel) << "\n"
       << "set ylabel " << quote_gnuplot(f.ylabel) << "\n"
       << (long_labels ? "set xtics rotate by -35\n" : "set xtics norotate\n")
       << "set xrange [0.5:" << categories.size() + 0.5 << "]\n"
       << "set yrange [0:" << y_max << "]\n"
       << "plot " << quote_gnuplot(f.file + ".dat") << " using (1):2:(0.5):1 with boxplot\n";
  }
  write_file(dir / "figures.gp", gp.str());
  run_gnuplot(dir, "figures.gp");
}

// "2 [1, 3] | 0.012": the Hodges–Lehmann shift of a against b with its
// interval, and the two-sided Mann–Whitney p-value.
std::string shift_cells(const std::vector<double>& a, const std::vector<double>& b) {
  const auto t = sim::shift_test(a, b);
  if (!t) return "– | –";
  return num(t->shift.estimate) + " [" + num(t->shift.interval.lower) + ", " +
         num(t->shift.interval.upper) + "] | " + sim::p_value_text(t->test.p);
}

// "H of N": the paper's claims of `findings` that hold.
std::string claims_held(const std::vector<sim::Finding>& findings) {
  const auto count = sim::held(findings, true);
  return std::to_string(count.held) + " of " + std::to_string(count.of);
}

// "9 / 20" for five robots at the first and last checkpoint, and runs with a crash.
std::string five_and_crashes(const sim::StudySummary& s) {
  const auto* five = s.count(5);
  std::string text = "–";
  if (five && !five->total.empty()) {
    text = num(five->total.front().median);
    if (five->total.size() > 1) text += " / " + num(five->total.back().median);
  }
  const auto crashes = sim::crash_tally(s);
  return text + " | " + std::to_string(crashes.runs_with_crash) + " of " +
         std::to_string(crashes.runs);
}

// What comes from the paper's architecture and what from the additions.
void addons_section(std::ostream& md, const sim::Reproduction& r) {
  md << "## Add-on ablation: the paper's architecture without this project's additions\n\n"
     << "Every mechanism the paper does not describe is a named switch (`sim::addons()`, "
        "sim/src/addons.cpp; docs/model.md, \"Add-ons\"). The main study again, on the same "
        "seeds, with each add-on switched to the paper's reading in turn, then with all of them "
        "(which is `--params controller/params/paper.json --scenario world1_paper`). \"Claims\" "
        "counts the paper's claims that hold on this one study; + marks a claim that holds only "
        "with the add-on off, − one that no longer holds.\n\n"
     << "| add-on off | the paper's reading | paper's claims held | changes | 5 robots, median ";
  for (std::size_t k = 0; k < r.checkpoints_s.size(); ++k)
    md << (k ? " / " : "") << num(r.checkpoints_s[k]) << " s";
  md << " | runs with a crash |\n|---|---|---|---|---|---|\n"
     << "| none (the full model) | – | " << claims_held(r.main.findings) << " | – | " << five_and_crashes(r.main.summary) << " |\n";
  for (const auto& v : r.addons) {
    std::string changes;
    for (const auto& change : sim::changed_claims(r.main.findings, v.findings)) {
      if (!changes.empty()) changes += ", ";
      changes += std::string(change.holds_now ? "+" : "−") + "`" + change.id + "`";
    }
    md << "| " << (v.name == "all" ? std::string("**all**") : "`" + v.name + "`") << " | "
       << v.paper << " | " << claims_held(v.findings) << " | "
       << (changes.empty() ? std::string("–") : changes) << " | " << five_and_crashes(v.summary)
       << " |\n";
  }
  md << "\n";
}

// "1–32, 40, 45–46": sorted seeds with runs of consecutive ones joined.
std::string seed_ranges(const std::vector<std::uint64_t>& seeds) {
  std::string text;
  for (std::size_t i = 0; i < seeds.size();) {
    std::size_t j = i;
    while (j + 1 < seeds.size() && seeds[j + 1] == seeds[j] + 1) ++j;
    if (!text.empty()) text += ", ";
    text += std::to_string(seeds[i]);
    if (j > i) text += "–" + std::to_string(seeds[j]);
    i = j + 1;
  }
  return text;
}

std::string box_cells(const sim::BoxStats& b) {
  return num(b.min) + " | " + num(b.q1) + " | " + num(b.median) + " | " + num(b.q3) + " | " +
         num(b.max);
}

// The paper's claims (with its words) or the project's own checks of `findings`.
void findings_table(std::ostream& md, const std::vector<sim::Finding>& findings, bool paper) {
  md << (paper
             ? "| claim and its test | verdict | numbers | the paper's words |\n|---|---|---|---|\n"
             : "| check | verdict | numbers |\n|---|---|---|\n");
  for (const auto& f : findings) {
    if (f.from_paper() != paper) continue;
    md << "| " << f.statement << " | **" << sim::verdict_text(f.verdict) << "** | " << f.evidence
       << " |";
    if (paper) md << " “" << f.quote << "” |";
    md << "\n";
  }
}

void both_tables(std::ostream& md, const std::vector<sim::Finding>& findings,
                 const std::string& level) {
  md << level << " The paper's claims\n\n";
  findings_table(md, findings, true);
  md << "\n"
     << level << " The project's own checks\n\n"
     << "Not claims of the paper: quantities this project measures beside them.\n\n";
  findings_table(md, findings, false);
}

// Each finding of the main study, held or not on its seed and on every --check-seeds seed.
void seed_checks_section(std::ostream& md, const sim::Reproduction& r) {
  md << "### The findings on other seeds\n\n"
     << "The main study again with study seeds";
  for (std::size_t i = 0; i < r.seed_checks.size(); ++i)
    md << (i == 0 ? " " : ", ") << r.seed_checks[i].seed;
  md << " (`--check-seeds`; each seed gives other rubbish, start headings and controller draws "
        "for every run). ✓ holds, ✗ does not.\n\n| finding | seed "
     << r.seed;
  for (const auto& c : r.seed_checks) md << " | " << c.seed;
  md << " | holds on | pooled | in a " << r.resample_runs << "-run study |\n|---|---";
  for (std::size_t i = 0; i < r.seed_checks.size(); ++i) md << "|---";
  md << "|---|---|---|\n";
  const auto tally = sim::tally_seeds(r.main.findings, r.seed_checks);
  for (std::size_t f = 0; f < r.main.findings.size(); ++f) {
    const auto mark = [](const sim::Finding& x) {
      return x.verdict == sim::Verdict::holds           ? "✓"
             : x.verdict == sim::Verdict::does_not_hold ? "✗"
                                                        : "–";
    };
    md << "| `" << r.main.findings[f].id << "`"
       << (r.main.findings[f].from_paper() ? " (paper)" : "") << " | " << mark(r.main.findings[f]);
    for (const auto& c : r.seed_checks) {
      const bool has = f < c.findings.size();
      md << " | " << (has ? mark(c.findings[f]) : "–");
    }
    md << " | " << tally.held[f] << " of " << tally.seeds << " | "
       << (f < r.pooled_findings.size() ? mark(r.pooled_findings[f]) : "–") << " | "
       << (f < r.pooled_hold_rates.size() ? num(100 * r.pooled_hold_rates[f], 0) + "%"
                                          : std::string("–"))
       << " |\n";
  }
  md << "\nIn all, " << tally.claims.held << " of " << tally.claims.of
     << " verdicts on the paper's claims hold, and " << tally.checks.held << " of "
     << tally.checks.of << " on the project's checks.\n\n";
  if (r.pooled_findings.empty()) return;
  const int runs = r.pooled.counts.empty() ? 0 : r.pooled.counts.front().runs;
  md << "### The findings on all these runs pooled\n\n"
     << "The column \"pooled\" above: the runs of the main study and of every seed above "
        "together, "
     << runs
     << " runs per robot count, judged by the same code as one study. Pooling averages out "
        "much of the spread between runs, so this is closer to what the model does on the "
        "whole; a finding that holds here but not on every seed is one that "
     << r.runs_per_count
     << " runs per count do not always resolve. How often they do is the last column: the "
        "fraction of "
     << r.resamples << " studies of " << r.resample_runs
     << " runs per count, drawn with replacement from the pooled runs of each count "
        "(`sim::resampled_hold_rates`, a bootstrap), in which the finding holds.\n\n";
  both_tables(md, r.pooled_findings, "####");
  md << "\n";
}

void stats_table(std::ostream& md, const sim::ReproduceStudy& s) {
  md << "| robots | t (s) | n | total: min | q1 | median | q3 | max | per robot: min | q1 | "
        "median | q3 | max |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : s.summary.counts)
    for (std::size_t k = 0; k < s.summary.checkpoints_s.size(); ++k)
      md << "| " << c.robots << " | " << num(s.summary.checkpoints_s[k]) << " | " << c.runs << " | "
         << box_cells(c.total[k]) << " | " << box_cells(c.per_robot[k]) << " |\n";
}

void metrics_table(std::ostream& md, const sim::ReproduceStudy& s) {
  md << "| robots | crashes / run | carrying at the bin entrance (robot-s / delivery) | "
        "recharges / run | runs with a recharge | beacon lit (robot-s / run) | mean nearest "
        "neighbour (m) | arena visited |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : s.summary.counts)
    md << "| " << c.robots << " | " << num(c.crashes_per_run) << " | "
       << (c.entrance_s_per_delivery ? num(*c.entrance_s_per_delivery, 1) : std::string("–"))
       << " | " << num(c.recharges_per_run) << " | " << num(100 * c.runs_with_recharge, 0) << "% | "
       << num(c.beacon_on_s_per_run, 1) << " | "
       << (c.mean_nearest_neighbour_m ? num(*c.mean_nearest_neighbour_m) : std::string("–"))
       << " | " << num(100 * c.coverage_fraction, 1) << "% |\n";
}

void seeds_list(std::ostream& md, const sim::ReproduceStudy& s, double duration_s) {
  md << "Run seeds (rerun one with `endoswarm run --scenario " << s.scenario
     << (s.controller == sim::ControllerKind::fsm ? " --controller fsm" : "")
     << " --robots N --seed S --duration " << num(duration_s) << "`):\n\n";
  std::map<int, std::string> by_count;
  for (const auto& r : s.runs) {
    // (push_back, not " " + to_string: GCC 12 warns -Wrestrict on the latter.)
    auto& line = by_count[r.robots];
    line.push_back(' ');
    line += std::to_string(r.seed);
  }
  for (const auto& [n, seeds] : by_count) md << "- " << n << " robots:" << seeds << "\n";
  md << "\n";
}

std::string link(const fs::path& report_dir, const fs::path& figures_dir, const std::string& file) {
  return fs::relative(figures_dir / (file + ".svg"), report_dir).generic_string();
}

}  // namespace

void require_gnuplot() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const auto end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? end : end - start);
    if (!dir.empty() && access((fs::path(dir) / "gnuplot").c_str(), X_OK) == 0) return;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  throw std::runtime_error(
      "reproduce draws its figures with gnuplot, which is not on PATH: install the Debian "
      "package gnuplot-nox (scripts/bootstrap does)");
}

void write_report(const sim::Reproduction& r, const std::string& params_source,
                  const fs::path& report_file, const fs::path& figures_dir) {
  fs::create_directories(figures_dir);
  const fs::path report_dir = fs::absolute(report_file).parent_path();
  fs::create_directories(report_dir);
  const fs::path figures_abs = fs::absolute(figures_dir);

  std::vector<Figure> figures;
  // Figures 4(a), 4(b), 5(a), 5(b) of every study; a = first checkpoint, b = last.
  auto study_figures = [&](const sim::ReproduceStudy& s) {
    std::vector<std::string> names;
    const auto& cp = s.summary.checkpoints_s;
    for (const bool per_robot : {false, true})
      for (std::size_t k = 0; k < cp.size(); ++k) {
        const std::string label =
            std::string(per_robot ? "fig5" : "fig4") + (cp.size() == 1       ? ""
                                                        : k == 0             ? "a"
                                                        : k + 1 == cp.size() ? "b"
                                                                             : "x");
        figures.push_back(study_figure(s, k, per_robot, label, cp[k]));
        names.push_back(figures.back().file);
      }
    return names;
  };
  const auto main_figures = study_figures(r.main);
  std::vector<std::vector<std::string>> other_figures;
  for (const auto& s : r.others) other_figures.push_back(study_figures(s));
  std::string ablation_figure;
  if (!r.ablation.empty()) {
    Figure f;
    f.file = r.main.key + "-ablation";
    f.title = "Ablation: total collected after " + num(r.duration_s) + " s, " +
              std::to_string(r.ablation_robots) + " robots";
    f.xlabel = "behaviour disabled";
    f.ylabel = "pieces of rubbish collected";
    for (const auto& v : r.ablation)
      for (const auto& run : v.runs) {
        std::string label = v.name;
        for (char& ch : label)
          if (ch == ' ') ch = '_';
        f.points.push_back({label, sim::collected_at(run, run.checkpoints.size() - 1)});
      }
    figures.push_back(f);
    ablation_figure = f.file;
  }
  draw(figures_abs, figures);

  std::ostringstream md;
  md << "# Reproduction of Timmis, Murray & Neal: foraging with a neural-endocrine swarm\n\n"
     << "Generated by `endoswarm reproduce` (" << r.main.runs.size() << " runs in the main study, "
     << num(r.wall_s, 1) << " s wall on " << r.threads << " threads). Study seed " << r.seed << "; "
     << r.runs_per_count << " runs per robot count; " << num(r.duration_s)
     << " s per run; checkpoints";
  for (std::size_t k = 0; k < r.checkpoints_s.size(); ++k)
    md << (k == 0 ? " " : ", ") << num(r.checkpoints_s[k]) << " s";
  md << ". Controller parameters: " << params_source << ".\n\n"
     << "Each run's seed is `run_seed(study seed, robots, repetition)` (sim/include/endoswarm/"
        "sim/seeds.hpp), so every study below (and the ablation at "
     << r.ablation_robots
     << " robots) runs the same seeds: the comparisons are paired. Statistics: "
        "`sim::box_stats` (quartiles as documented in sim/src/stats.cpp); the figures are "
        "gnuplot boxplots of the same runs (gnuplot's own quartiles, whiskers at 1.5 IQR).\n\n"
     << "**Seeds.** Tuning seeds (the parameters were tuned or judged on these while they were "
        "chosen; nothing here is judged on them): "
     << (r.tuning_seeds.empty() ? std::string("none declared") : seed_ranges(r.tuning_seeds))
     << ". Test seeds (every verdict below): " << r.seed;
  for (const auto& c : r.seed_checks) md << ", " << c.seed;
  md << ".\n\n"
     << "**How the paper's claims are judged.** Each claim is the paper's sentence (quoted beside "
        "it) turned into a test on the runs, at a 5% significance level, one-sided where the "
        "claim has a direction, with no tolerance chosen to make it pass (sim/src/findings.cpp, "
        "sim/src/statistics.cpp): a rise or a fall over robot counts is a Jonckheere–Terpstra "
        "trend test with Spearman's ρ and its bootstrap 95% interval as the effect (\"strong\" "
        "is ρ ≥ 0.5, Cohen's \"large\"); more or fewer than five robots is a Mann–Whitney test "
        "with the Hodges–Lehmann shift and its 95% interval; \"five robots best / most "
        "consistent\" is the bootstrap probability that five is the arg-max of the median (the "
        "arg-min of the interquartile range), which must be the largest of all counts; crashes "
        "are a Fisher exact test against the three runs with a crash the paper reports in its "
        "seventy. A \"level out\" claim holds when no gain is significant; its interval shows how "
        "large a gain the runs cannot exclude.\n\n";

  auto study_section = [&](const sim::ReproduceStudy& s, const std::vector<std::string>& figs) {
    md << "## " << s.title << "\n\n"
       << "Scenario `" << s.scenario << "`, controller `" << sim::controller_kind_name(s.controller)
       << "`, " << s.runs.size() << " runs, " << num(s.wall_s, 1) << " s wall.\n\n";
    both_tables(md, s.findings, "###");
    md << "\n";
    if (&s == &r.main && !r.seed_checks.empty()) seed_checks_section(md, r);
    md << "### Rubbish collected\n\n";
    stats_table(md, s);
    md << "\n";
    for (const auto& f : figs) {
      // The figure's title is its alt text (the SVG has it too).
      std::string alt = f;
      for (const auto& figure : figures)
        if (figure.file == f) alt = figure.title;
      md << "![" << alt << "](" << link(report_dir, figures_abs, f) << ")\n";
    }
    md << "\n### Metrics (means over the runs of each count, whole run)\n\n";
    metrics_table(md, s);
    md << "\n";
    seeds_list(md, s, r.duration_s);
  };
  study_section(r.main, main_figures);
  if (!r.addons.empty()) addons_section(md, r);

  if (!r.ablation.empty()) {
    md << "## Ablation: the role of each behaviour (" << r.ablation_robots << " robots, "
       << num(r.duration_s) << " s)\n\n"
       << "The paper's further work. Each variant switches one behaviour off (parameter file "
          "`\"ablation\": {\"disabled\": [NAME]}`), or holds every hormone at a constant "
          "(`\"constant_hormones\"`: each gland's mean concentration over the full model's "
       << r.ablation_robots << "-robot runs: " << r.constant_hormones.dump()
       << "). Same seeds as the full model; the effect is the change of the median, and the "
          "mean of the paired per-seed differences.";
    // The first checkpoint too when there are two: at the last one five robots
    // may have collected everything, which hides what a behaviour adds to speed.
    const bool early = r.checkpoints_s.size() > 1;
    if (early)
      md << " The last two columns are the median at " << num(r.checkpoints_s.front())
         << " s and its change: by the last checkpoint the full model may have collected all "
            "the rubbish, which hides what a behaviour adds to its speed.";
    md << "\n\n| variant | what is off | min | q1 | median | q3 | max | Δ median | mean paired Δ |"
       << (early ? " median at " + num(r.checkpoints_s.front()) + " s | Δ |" : std::string())
       << "\n|---|---|---|---|---|---|---|---|---|" << (early ? "---|---|" : "") << "\n";
    const auto effects = sim::ablation_effects(r.ablation);
    for (std::size_t i = 0; i < r.ablation.size(); ++i) {
      const auto& v = r.ablation[i];
      const auto& e = effects[i];
      md << "| " << v.name << " | " << v.description << " | " << box_cells(e.last) << " | "
         << (e.reference ? std::string("–") : num(e.median_change)) << " | "
         << (e.reference ? std::string("–") : num(e.mean_paired_change)) << " |";
      if (early)
        md << " " << num(e.early_median) << " | "
           << (e.reference ? std::string("–") : num(e.early_median_change)) << " |";
      md << "\n";
    }
    md << "\n![" << ablation_figure << "](" << link(report_dir, figures_abs, ablation_figure)
       << ")\n\n";
  }

  for (std::size_t i = 0; i < r.others.size(); ++i) study_section(r.others[i], other_figures[i]);

  // The main controller next to the other studies on the same scenario (the baseline).
  for (const auto& s : r.others) {
    if (s.scenario != r.main.scenario || s.controller == r.main.controller) continue;
    md << "## Side by side: " << r.main.title << " vs " << s.title << "\n\n"
       << "| robots | t (s) | " << sim::controller_kind_name(r.main.controller)
       << " median (q1–q3) | " << sim::controller_kind_name(s.controller)
       << " median (q1–q3) | shift (95% interval) | two-sided p | crashes / run | crashes / run "
          "|\n|---|---|---|---|---|---|---|---|\n";
    for (const auto& c : r.main.summary.counts) {
      const auto* o = s.summary.count(c.robots);
      if (!o) continue;
      for (std::size_t k = 0; k < r.main.summary.checkpoints_s.size(); ++k)
        md << "| " << c.robots << " | " << num(r.main.summary.checkpoints_s[k]) << " | "
           << num(c.total[k].median) << " (" << num(c.total[k].q1) << "–" << num(c.total[k].q3)
           << ") | " << num(o->total[k].median) << " (" << num(o->total[k].q1) << "–"
           << num(o->total[k].q3) << ") | " << shift_cells(c.total_values[k], o->total_values[k])
           << " | " << num(c.crashes_per_run) << " | " << num(o->crashes_per_run) << " |\n";
    }
    md << "\nThe shift is the Hodges–Lehmann estimate of "
       << sim::controller_kind_name(r.main.controller) << " minus "
       << sim::controller_kind_name(s.controller)
       << " with its distribution-free 95% interval; p is the two-sided Mann–Whitney test "
          "(exact for ten runs against ten).\n\n";
  }

  // Parameters: everything but the network weights (those are in the file itself).
  nlohmann::json shown = r.params;
  if (shown.is_object() && shown.contains("taxes"))
    for (auto& [name, taxis] : shown["taxes"].items())
      if (taxis.is_object() && taxis.contains("network"))
        taxis["network"] = "(weights: see " + params_source + ")";
  md << "## Parameters\n\n"
     << "Controller parameters from " << params_source
     << " (network weights elided):\n\n<details><summary>parameters</summary>\n\n```json\n"
     << shown.dump(2) << "\n```\n\n</details>\n";
  write_file(report_file, md.str());
}

}  // namespace endoswarm::cli
