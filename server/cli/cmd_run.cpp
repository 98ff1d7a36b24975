// `endoswarm run`: one headless run; prints one JSON object (scenario, robots,
// seed, duration_s, checkpoints, metrics, wall_s, real_time_factor) and can
// write the trace and the events as CSV.
#include <CLI/CLI.hpp>
#include <charconv>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.hpp"
#include "cli/controller_flag.hpp"
#include "cli/parse.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::cli {
namespace {

struct RunOptions {
  std::string scenario;
  int robots = 1;
  double duration_s = 1200;
  std::uint64_t seed = 1;
  std::string checkpoints;
  std::string params_file;
  std::string controller = "neural_endocrine";
  std::string trace_csv;
  double trace_interval_s = 0.1;
  std::string events_csv;
  double speed = 0;
};

// Shortest decimal form that reads back to the same double.
void put_number(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, ec == std::errc{} ? end : buffer);
}

void write_trace(std::ostream& out, const sim::RunResult& r) {
  std::string line =
      "t_s,robot,x_m,y_m,theta_rad,speed_mps,battery,carrying,beacon,crashed,behaviour";
  for (const auto& g : r.gland_names) line += ",a_" + g + ",c_" + g;
  out << line << '\n';
  const std::size_t glands = std::min(r.gland_names.size(), controller::max_glands);
  for (const auto& row : r.trace) {
    line.clear();
    put_number(line, row.t_s);
    line += ',' + std::to_string(row.robot) + ',';
    for (const double v : {row.x_m, row.y_m, row.theta_rad, row.speed_mps, row.battery}) {
      put_number(line, v);
      line += ',';
    }
    line += row.carrying ? "1," : "0,";
    line += row.beacon ? "1," : "0,";
    line += row.crashed ? "1," : "0,";
    line += controller::fap_name(row.behaviour);
    for (std::size_t g = 0; g < glands; ++g) {
      line += ',';
      put_number(line, row.activation[g]);
      line += ',';
      put_number(line, row.concentration[g]);
    }
    out << line << '\n';
  }
}

void write_events(std::ostream& out, const sim::RunResult& r) {
  out << "t_s,robot,event,success\n";
  std::string line;
  for (const auto& e : r.events) {
    line.clear();
    put_number(line, e.t_s);
    line += ',' + std::to_string(e.robot) + ',' + std::string(sim::event_kind_name(e.kind)) +
            (e.success ? ",1" : ",0");
    out << line << '\n';
  }
}

std::ofstream open_output(const std::string& path, const char* flag) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw std::runtime_error(std::string(flag) + ": cannot write '" + path + "'");
  return file;
}

void check_run_flags(const RunOptions& o, const std::vector<double>& checkpoints) {
  if (o.robots < 1 || o.robots > 1000)
    throw UsageError("--robots: must be from 1 to 1000 (got " + std::to_string(o.robots) + ")");
  if (!(o.duration_s > 0) || o.duration_s > 86400)
    throw UsageError("--duration: must be greater than 0 and at most 86400 seconds");
  for (const double t : checkpoints)
    if (t <= 0 || t > o.duration_s)
      throw UsageError("--checkpoints: " + nlohmann::json(t).dump() +
                       " s is not within the run (0, " + nlohmann::json(o.duration_s).dump() +
                       "] s");
  if (!(o.trace_interval_s > 0) || o.trace_interval_s > o.duration_s)
    throw UsageError("--trace-interval: must be greater than 0 and at most the duration");
  if (!(o.speed >= 0)) throw UsageError("--speed: must be 0 (as fast as possible) or positive");
}

}  // namespace

/// Controller parameters from --params FILE, or the built-in default when empty.
std::shared_ptr<const controller::Params> params_from_flag(const std::string& path) {
  if (path.empty()) return controller::default_params();
  const auto document = sim::read_json_file(path, "--params");
  try {
    return controller::load_params(document);
  } catch (const ValidationError& e) {
    throw ValidationError("parameter file " + path, e.problems());
  }
}

void add_run_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd =
      app.add_subcommand("run", "Run one headless foraging run and print its result as JSON");
  cmd->add_option("--scenario", o->scenario,
                  "Built-in scenario (world1, world2, large1000) or a .json file")
      ->required();
  cmd->add_option("--robots", o->robots, "Number of robots, 1 to 1000")->capture_default_str();
  cmd->add_option("--duration", o->duration_s, "Simulated duration, seconds (at most 86400)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Run seed (rubbish, start headings, controllers)")
      ->capture_default_str();
  cmd->add_option(
      "--checkpoints", o->checkpoints,
      "Times to record collected rubbish, seconds, e.g. 300,1200 (default: the duration)");
  cmd->add_option("--params", o->params_file, "Controller parameter file (JSON)");
  cmd->add_option("--controller", o->controller, controller_flag_help)->capture_default_str();
  cmd->add_option("--trace-csv", o->trace_csv, "Write the trace (one row per robot per sample)");
  cmd->add_option("--trace-interval", o->trace_interval_s, "Trace interval, seconds")
      ->capture_default_str();
  cmd->add_option("--events-csv", o->events_csv, "Write the events (pickup, drop, dock, ...)");
  cmd->add_option("--speed", o->speed, "0 = as fast as possible, else simulated s per wall s")
      ->capture_default_str();
  cmd->callback([o, &context] {
    const auto checkpoints = o->checkpoints.empty()
                                 ? std::vector<double>{o->duration_s}
                                 : parse_number_list("--checkpoints", o->checkpoints);
    check_run_flags(*o, checkpoints);
    sim::RunConfig config;
    config.scenario = sim::resolve_scenario(o->scenario);
    config.robots = o->robots;
    config.duration_s = o->duration_s;
    config.seed = o->seed;
    config.checkpoints_s = checkpoints;
    config.trace_interval_s = o->trace_csv.empty() ? 0.0 : o->trace_interval_s;
    config.speed = o->speed;
    config.params = params_from_flag(o->params_file);
    config.controller = controller_from_flag(o->controller);
    if (auto problems = sim::validate(config); !problems.empty())
      throw ValidationError("run", problems);
    // Open the outputs first: a bad path fails before the run, not after it.
    std::ofstream trace, events;
    if (!o->trace_csv.empty()) trace = open_output(o->trace_csv, "--trace-csv");
    if (!o->events_csv.empty()) events = open_output(o->events_csv, "--events-csv");
    const auto result = sim::run(config);
    if (trace.is_open()) write_trace(trace, result);
    if (events.is_open()) write_events(events, result);
    std::cout << sim::result_json(result).dump(2) << '\n';
    if ((trace.is_open() && !trace.flush()) || (events.is_open() && !events.flush())) {
      std::cerr << "endoswarm: error: could not write the CSV output\n";
      context.exit_code = exit_failure;
      return;
    }
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli
