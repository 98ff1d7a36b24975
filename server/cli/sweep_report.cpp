#include "cli/sweep_report.hpp"

#include <cstdio>
#include <ostream>

#include "cli/parse.hpp"
#include "endoswarm/sim/stats.hpp"

namespace endoswarm::cli {
namespace {

// Statistics of total and per-robot collected rubbish at checkpoint `c` over the runs of `robots`.
std::pair<sim::BoxStats, sim::BoxStats> stats_at(const std::vector<SweepRun>& jobs, int robots,
                                                 std::size_t c) {
  std::vector<double> total, per_robot;
  for (const auto& j : jobs) {
    if (j.robots != robots) continue;
    total.push_back(j.checkpoints[c].collected);
    per_robot.push_back(static_cast<double>(j.checkpoints[c].collected) / robots);
  }
  return {sim::box_stats(total), sim::box_stats(per_robot)};
}

nlohmann::json sweep_json_of(const sim::ExperimentSpec& o, const std::string& scenario,
                             const std::vector<SweepRun>& jobs, double wall_s) {
  const auto& robot_counts = o.robot_counts;
  const auto& checkpoints = o.checkpoints_s;
  auto groups = nlohmann::json::array();
  for (const int n : robot_counts) {
    auto at = nlohmann::json::array();
    for (std::size_t c = 0; c < checkpoints.size(); ++c) {
      const auto [total, per_robot] = stats_at(jobs, n, c);
      at.push_back({{"t_s", checkpoints[c]},
                    {"collected", sim::to_json(total)},
                    {"per_robot", sim::to_json(per_robot)}});
    }
    auto runs = nlohmann::json::array();
    for (const auto& j : jobs) {
      if (j.robots != n) continue;
      auto collected = nlohmann::json::array();
      for (const auto& c : j.checkpoints) collected.push_back(c.collected);
      runs.push_back({{"repetition", j.repetition},
                      {"seed", j.seed},
                      {"collected", collected},
                      {"crashes", j.crashes}});
    }
    groups.push_back({{"robots", n}, {"checkpoints", at}, {"runs", runs}});
  }
  const double simulated_s = static_cast<double>(jobs.size()) * o.duration_s;
  return {{"scenario", scenario},
          {"robots", robot_counts},
          {"runs", o.runs_per_count},
          {"duration_s", o.duration_s},
          {"seed", o.seed},
          {"checkpoints_s", checkpoints},
          {"results", groups},
          {"wall_s", wall_s},
          {"real_time_factor", wall_s > 0 ? simulated_s / wall_s : 0.0}};
}

std::string outliers_text(const sim::BoxStats& s, const char* separator) {
  std::string text;
  for (const double v : s.outliers) {
    if (!text.empty()) text.append(separator);
    text.append(format_number(v));
  }
  return text;
}

void print_csv(std::ostream& out, const nlohmann::json& j) {
  out << "robots,t_s,measure,n,min,q1,median,q3,max,outliers,seeds\n";
  for (const auto& g : j["results"]) {
    std::string seeds;
    for (const auto& r : g["runs"]) {
      if (!seeds.empty()) seeds.push_back(';');
      seeds.append(r["seed"].dump());
    }
    for (const auto& c : g["checkpoints"])
      for (const char* measure : {"collected", "per_robot"}) {
        const auto& s = c[measure];
        std::string outliers;
        for (const auto& v : s["outliers"]) {
          if (!outliers.empty()) outliers.push_back(';');
          outliers.append(v.dump());
        }
        out << g["robots"] << ',' << c["t_s"].dump() << ',' << measure << ',' << s["n"] << ','
            << s["min"].dump() << ',' << s["q1"].dump() << ',' << s["median"].dump() << ','
            << s["q3"].dump() << ',' << s["max"].dump() << ',' << outliers << ',' << seeds << '\n';
      }
  }
}

void print_table(std::ostream& out, const sim::ExperimentSpec& o, const std::string& scenario,
                 const std::vector<SweepRun>& jobs, double wall_s) {
  const auto& robot_counts = o.robot_counts;
  const auto& checkpoints = o.checkpoints_s;
  char line[256];
  out << "sweep of " << scenario << ": " << o.runs_per_count << " runs of "
      << format_number(o.duration_s) << " s per robot count, seed " << o.seed << ", "
      << format_number(wall_s) << " s wall\n\n";
  std::snprintf(line, sizeof line, "%6s %7s | %-38s | %-38s\n", "robots", "t_s",
                "collected: min q1 median q3 max", "per robot: min q1 median q3 max");
  out << line;
  for (const int n : robot_counts)
    for (std::size_t c = 0; c < checkpoints.size(); ++c) {
      const auto [t, p] = stats_at(jobs, n, c);
      std::snprintf(
          line, sizeof line,
          "%6d %7s | %4.0f %5.2f %6.2f %5.2f %4.0f  %-12s| %5.2f %5.2f %5.2f %5.2f %5.2f  %s\n", n,
          format_number(checkpoints[c]).c_str(), t.min, t.q1, t.median, t.q3, t.max,
          outliers_text(t, " ").c_str(), p.min, p.q1, p.median, p.q3, p.max,
          outliers_text(p, " ").c_str());
      out << line;
    }
  out << "\nrun seeds (rerun one with: endoswarm run --scenario " << scenario
      << " --robots N --seed S --duration " << format_number(o.duration_s) << "):\n";
  for (const int n : robot_counts) {
    out << "  robots " << n << ":";
    for (const auto& j : jobs)
      if (j.robots == n) out << ' ' << j.seed;
    out << '\n';
  }
}

}  // namespace

nlohmann::json sweep_json(const sim::ExperimentSpec& spec, const std::string& scenario,
                          const std::vector<SweepRun>& runs, double wall_s) {
  return sweep_json_of(spec, scenario, runs, wall_s);
}

void print_sweep_report(std::ostream& out, ReportFormat format, const sim::ExperimentSpec& spec,
                        const std::string& scenario, const std::vector<SweepRun>& runs,
                        double wall_s) {
  switch (format) {
    case ReportFormat::json:
      out << sweep_json_of(spec, scenario, runs, wall_s).dump(2) << '\n';
      break;
    case ReportFormat::csv:
      print_csv(out, sweep_json_of(spec, scenario, runs, wall_s));
      break;
    case ReportFormat::table:
      print_table(out, spec, scenario, runs, wall_s);
      break;
  }
}

}  // namespace endoswarm::cli
