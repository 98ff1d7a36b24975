// `endoswarm plan`: expands a sweep (from flags, or from the JSON body of
// POST /api/experiments) into a self-contained plan file for a cluster's job
// array, and prints how many runs it holds.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.hpp"
#include "cli/params_flag.hpp"
#include "cli/parse.hpp"
#include "cli/plan.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "service/experiment_config.hpp"

namespace endoswarm::cli {
namespace {

struct PlanOptions {
  std::string experiment_file;
  std::string scenario;
  std::string robots = "1-7";
  int runs = 10;
  double duration_s = 1200;
  std::string checkpoints;
  std::uint64_t seed = 1;
  std::string params_file;
  std::string name;
  double trace_interval_s = 0;
  std::string out;
};

Plan plan_from_flags(const PlanOptions& o) {
  Plan plan;
  plan.robot_counts = parse_int_set("--robots", o.robots, 1, 1000);
  if (o.runs < 1 || o.runs > 100000)
    throw UsageError("--runs: must be from 1 to 100000 (got " + std::to_string(o.runs) + ")");
  if (!(o.duration_s > 0) || o.duration_s > 86400)
    throw UsageError("--duration: must be greater than 0 and at most 86400 seconds");
  plan.checkpoints_s = o.checkpoints.empty() ? std::vector<double>{o.duration_s}
                                             : parse_number_list("--checkpoints", o.checkpoints);
  for (const double t : plan.checkpoints_s)
    if (t <= 0 || t > o.duration_s)
      throw UsageError("--checkpoints: " + format_number(t) + " s is not within the run (0, " +
                       format_number(o.duration_s) + "] s");
  if (o.trace_interval_s != 0 && !(o.trace_interval_s >= 0.1 && o.trace_interval_s <= o.duration_s))
    throw UsageError("--trace-interval: must be 0 or from 0.1 s to the duration");
  if (o.name.size() > 200) throw UsageError("--name: must be at most 200 characters");
  const auto scenario = sim::resolve_scenario(o.scenario);
  plan.scenario_document = sim::scenario_document(*scenario);
  plan.params_document = controller::params_document(*params_from_flag(o.params_file));
  plan.runs_per_count = o.runs;
  plan.duration_s = o.duration_s;
  plan.seed = o.seed;
  plan.trace_interval_s = o.trace_interval_s;
  if (!o.name.empty()) plan.name = o.name;
  return plan;
}

// The experiment request is validated by the service's own validator, so a
// plan accepts exactly what POST /api/experiments accepts.
Plan plan_from_experiment(const std::string& path) {
  const auto body = sim::read_json_file(path, "--experiment");
  service::ExperimentConfig config;
  try {
    config = service::parse_experiment_request(body);
  } catch (const ValidationError& e) {
    throw ValidationError("experiment file " + path, e.problems());
  }
  Plan plan;
  plan.name = config.name;
  plan.scenario_document = sim::scenario_document(*sim::find_builtin_scenario(config.scenario));
  plan.params_document =
      config.params.is_null()
          ? controller::default_params_json()
          : controller::params_document(*controller::params_with_overrides(config.params));
  plan.robot_counts = config.robot_counts;
  plan.runs_per_count = config.runs_per_count;
  plan.duration_s = config.duration_s;
  plan.checkpoints_s = config.checkpoints_s;
  plan.seed = config.seed;
  plan.trace_interval_s = config.trace_interval_s;
  plan.speed = config.speed;
  return plan;
}

}  // namespace

void add_plan_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Expand a sweep into a self-contained plan file for a cluster job array");
  auto* experiment =
      cmd->add_option("--experiment", o->experiment_file,
                      "JSON file with the body of POST /api/experiments (instead of the flags)");
  auto* scenario = cmd->add_option("--scenario", o->scenario, "Built-in scenario or a .json file");
  scenario->excludes(experiment);
  for (auto* flag :
       {cmd->add_option("--robots", o->robots, "Robot counts, e.g. 1-7 or 1,3,5")
            ->capture_default_str(),
        cmd->add_option("--runs", o->runs, "Repetitions per robot count")->capture_default_str(),
        cmd->add_option("--duration", o->duration_s, "Simulated duration of each run, seconds")
            ->capture_default_str(),
        cmd->add_option("--checkpoints", o->checkpoints,
                        "Times to record, seconds (default: the duration)"),
        cmd->add_option("--seed", o->seed, "Sweep seed; run seeds derive from it")
            ->capture_default_str(),
        cmd->add_option("--params", o->params_file, "Controller parameter file (JSON)"),
        cmd->add_option("--name", o->name, "Name of the experiment"),
        cmd->add_option("--trace-interval", o->trace_interval_s,
                        "Trace interval for `run --plan --trace`, seconds (0: 0.1)")})
    flag->excludes(experiment);
  cmd->add_option("--out", o->out, "Plan file to write")->required();
  cmd->callback([o, &context] {
    if (o->experiment_file.empty() && o->scenario.empty())
      throw UsageError("plan: give --scenario (with the sweep's flags) or --experiment FILE");
    {
      const std::filesystem::path out(o->out);
      std::error_code ec;
      if (std::filesystem::is_directory(out, ec))
        throw UsageError("--out: '" + o->out + "' is a directory; give the plan file's name");
      const auto parent =
          out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
      if (!std::filesystem::is_directory(parent, ec))
        throw UsageError("--out: the directory of '" + o->out + "' does not exist");
    }
    Plan plan =
        o->experiment_file.empty() ? plan_from_flags(*o) : plan_from_experiment(o->experiment_file);
    finish_plan(plan);
    const auto text = plan_json(plan).dump() + "\n";
    write_file_atomically(o->out, "--out", [&](std::ostream& out) { out << text; });
    std::cout << plan.runs.size() << " runs (" << plan.robot_counts.size() << " robot counts x "
              << plan.runs_per_count << "), plan " << plan.id << ", written to " << o->out << "\n";
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli
