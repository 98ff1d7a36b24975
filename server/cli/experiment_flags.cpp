#include "cli/experiment_flags.hpp"

#include <utility>

#include "cli/commands.hpp"
#include "cli/params_flag.hpp"
#include "cli/parse.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::cli {

std::vector<CLI::Option*> add_experiment_flags(CLI::App& cmd, ExperimentFlags& f) {
  return {cmd.add_option("--robots", f.robots, "Robot counts, e.g. 1-7 or 1,3,5")
              ->capture_default_str(),
          cmd.add_option("--runs", f.runs, "Repetitions per robot count")->capture_default_str(),
          cmd.add_option("--duration", f.duration_s, "Simulated duration of each run, seconds")
              ->capture_default_str(),
          cmd.add_option("--checkpoints", f.checkpoints,
                         "Times to record, seconds (default: the duration)"),
          cmd.add_option("--seed", f.seed, "Sweep seed; run seeds derive from it")
              ->capture_default_str()};
}

CLI::Option* add_params_flag(CLI::App& cmd, ExperimentFlags& f) {
  return cmd.add_option("--params", f.params_file, "Controller parameter file (JSON)");
}

std::string experiment_flag(const std::string& pointer) {
  static const std::pair<const char*, const char*> flags[] = {
      {"/robot_counts", "--robots"}, {"/runs_per_count", "--runs"},
      {"/duration_s", "--duration"}, {"/checkpoints_s", "--checkpoints"},
      {"/seed", "--seed"},           {"/trace_interval_s", "--trace-interval"},
      {"/name", "--name"},           {"/scenario", "--scenario"},
      {"/speed", "--speed"}};
  for (const auto& [field, flag] : flags)
    if (pointer.rfind(field, 0) == 0) return flag;
  return pointer;
}

sim::ExperimentSpec spec_from_flags(const ExperimentFlags& f, const std::string& what,
                                    const sim::Limits& limits) {
  sim::ExperimentSpec spec;
  spec.robot_counts = parse_int_set("--robots", f.robots, 1, limits.max_robots);
  spec.checkpoints_s = f.checkpoints.empty() ? std::vector<double>{f.duration_s}
                                             : parse_number_list("--checkpoints", f.checkpoints);
  // --runs, --duration, --checkpoints and --name are held to the limits by
  // sim::validate below, with every other problem; a trace is only here bounded
  // by the duration as well.
  if (f.trace_interval_s != 0 && !(f.trace_interval_s >= 0.1 && f.trace_interval_s <= f.duration_s))
    throw UsageError("--trace-interval: must be 0 or from 0.1 s to the duration");
  spec.scenario_model = sim::resolve_scenario(f.scenario);
  spec.scenario = sim::scenario_name(*spec.scenario_model);
  spec.params_model = params_from_flag(f.params_file);
  spec.runs_per_count = f.runs;
  spec.duration_s = f.duration_s;
  spec.seed = f.seed;
  spec.trace_interval_s = f.trace_interval_s;
  if (!f.name.empty()) spec.name = f.name;
  if (auto problems = sim::validate(spec, limits); !problems.empty()) {
    for (auto& p : problems) p.path = experiment_flag(p.path);
    throw ValidationError(what, std::move(problems));
  }
  return spec;
}

}  // namespace endoswarm::cli
