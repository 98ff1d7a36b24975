#include "service/experiment_config.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "endoswarm/controller/params.hpp"
#include "endoswarm/core/json_depth.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::service {
namespace {

using nlohmann::json;

// Largest integer a JSON number keeps exactly in every client (2^53).
constexpr std::uint64_t max_json_integer = 9007199254740992ULL;

std::string format_number(double value) {
  json j = value;
  return j.dump();
}

class Checker {
 public:
  explicit Checker(std::vector<Problem>& problems) : problems_(problems) {}

  void add(std::string path, std::string message) {
    problems_.push_back({std::move(path), std::move(message)});
  }

  std::optional<double> number(const json& value, const std::string& path, double min, double max) {
    if (!value.is_number()) {
      add(path, "must be a number");
      return std::nullopt;
    }
    const double v = value.get<double>();
    if (!std::isfinite(v) || v < min || v > max) {
      add(path, "must be from " + format_number(min) + " to " + format_number(max));
      return std::nullopt;
    }
    return v;
  }

  std::optional<std::int64_t> integer(const json& value, const std::string& path, std::int64_t min,
                                      std::int64_t max) {
    if (!is_integer(value)) {
      add(path, "must be a whole number");
      return std::nullopt;
    }
    // Integers are compared exactly (2^53 + 1 is not 2^53); a number written
    // with a fraction or exponent is a double, exact only below 2^53.
    const bool in_range =
        value.is_number_unsigned()  ? value.get<std::uint64_t>() <= std::uint64_t(max) &&
                                         (min <= 0 || value.get<std::uint64_t>() >= std::uint64_t(min))
        : value.is_number_integer() ? value.get<std::int64_t>() >= min &&
                                          value.get<std::int64_t>() <= max
                                    : value.get<double>() >= double(min) &&
                                          value.get<double>() <= double(max) &&
                                          std::fabs(value.get<double>()) < double(max_json_integer);
    if (!in_range) {
      add(path, "must be from " + std::to_string(min) + " to " + std::to_string(max));
      return std::nullopt;
    }
    return value.is_number_integer() ? value.get<std::int64_t>()
                                     : static_cast<std::int64_t>(value.get<double>());
  }

  static bool is_integer(const json& value) {
    if (value.is_number_integer()) return true;
    if (!value.is_number_float()) return false;
    const double v = value.get<double>();
    return std::isfinite(v) && std::floor(v) == v;
  }

 private:
  std::vector<Problem>& problems_;
};

const std::set<std::string>& known_fields() {
  static const std::set<std::string> fields = {
      "name",          "scenario", "robot_counts",     "runs_per_count", "duration_s",
      "checkpoints_s", "seed",     "trace_interval_s", "speed",          "params",
      "priority"};
  return fields;
}

}  // namespace

ExperimentConfig parse_experiment_request(const json& body, const ExperimentLimits& limits,
                                          std::shared_ptr<const sim::Scenario> custom_scenario) {
  std::vector<Problem> problems;
  Checker check(problems);
  ExperimentConfig config;
  if (!body.is_object()) {
    check.add("", "the request body must be a JSON object");
    throw ValidationError("experiment request", problems);
  }
  // Stored configurations are dumped and params merged, both recursively.
  if (nested_deeper_than(body, max_json_depth)) {
    check.add("", "the request body is nested more than " + std::to_string(max_json_depth) +
                      " levels deep");
    throw ValidationError("experiment request", problems);
  }
  for (const auto& [key, value] : body.items())
    if (!known_fields().contains(key)) check.add("/" + key, "is not a field of an experiment");

  if (const auto name = body.find("name"); name != body.end() && !name->is_null()) {
    if (!name->is_string())
      check.add("/name", "must be a string");
    else if (name->get_ref<const std::string&>().size() > 200)
      check.add("/name", "must be at most 200 characters");
    else if (!name->get_ref<const std::string&>().empty())
      config.name = name->get<std::string>();
  }

  if (const auto scenario = body.find("scenario"); scenario == body.end()) {
    check.add("/scenario", "is required");
  } else if (!scenario->is_string()) {
    check.add("/scenario", "must be a string");
  } else {
    config.scenario = scenario->get<std::string>();
    if (custom_scenario) {
      if (config.scenario != sim::scenario_name(*custom_scenario))
        check.add("/scenario", "must be '" + sim::scenario_name(*custom_scenario) +
                                   "', the name of the scenario document");
    } else if (!sim::find_builtin_scenario(config.scenario)) {
      std::string known;
      for (const auto& n : sim::builtin_scenario_names()) {
        if (!known.empty()) known += ", ";
        known += n;
      }
      check.add("/scenario", "unknown scenario '" + config.scenario + "' (known: " + known + ")");
    }
  }

  bool counts_ok = false;
  if (const auto counts = body.find("robot_counts"); counts == body.end()) {
    check.add("/robot_counts", "is required");
  } else if (!counts->is_array() || counts->empty()) {
    check.add("/robot_counts", "must be a non-empty array of robot counts");
  } else if (counts->size() > std::size_t(limits.max_robots)) {
    check.add("/robot_counts",
              "must list at most " + std::to_string(limits.max_robots) + " counts");
  } else {
    counts_ok = true;
    for (std::size_t i = 0; i < counts->size(); ++i) {
      const auto v =
          check.integer((*counts)[i], "/robot_counts/" + std::to_string(i), 1, limits.max_robots);
      if (v)
        config.robot_counts.push_back(int(*v));
      else
        counts_ok = false;
    }
    std::sort(config.robot_counts.begin(), config.robot_counts.end());
    if (std::adjacent_find(config.robot_counts.begin(), config.robot_counts.end()) !=
        config.robot_counts.end()) {
      check.add("/robot_counts", "must not repeat a robot count");
      counts_ok = false;
    }
  }

  bool runs_ok = false;
  if (const auto runs = body.find("runs_per_count"); runs == body.end()) {
    check.add("/runs_per_count", "is required");
  } else if (const auto v = check.integer(*runs, "/runs_per_count", 1, limits.max_runs_per_count)) {
    config.runs_per_count = int(*v);
    runs_ok = true;
  }

  bool duration_ok = false;
  if (const auto duration = body.find("duration_s"); duration == body.end()) {
    check.add("/duration_s", "is required");
  } else if (const auto v = check.number(*duration, "/duration_s", limits.min_duration_s,
                                         limits.max_duration_s)) {
    config.duration_s = *v;
    duration_ok = true;
  }

  if (const auto checkpoints = body.find("checkpoints_s"); checkpoints == body.end()) {
    check.add("/checkpoints_s", "is required");
  } else if (!checkpoints->is_array() || checkpoints->empty() || checkpoints->size() > 1000) {
    check.add("/checkpoints_s", "must be an array of 1 to 1000 times in seconds");
  } else {
    for (std::size_t i = 0; i < checkpoints->size(); ++i) {
      const std::string path = "/checkpoints_s/" + std::to_string(i);
      const auto& value = (*checkpoints)[i];
      if (!value.is_number() || !std::isfinite(value.get<double>())) {
        check.add(path, "must be a number");
        continue;
      }
      const double t = value.get<double>();
      if (t <= 0)
        check.add(path, "must be after the start (> 0 s)");
      else if (duration_ok && t > config.duration_s)
        check.add(path, "must be within the duration (" + format_number(config.duration_s) + " s)");
      else
        config.checkpoints_s.push_back(t);
    }
    std::sort(config.checkpoints_s.begin(), config.checkpoints_s.end());
    config.checkpoints_s.erase(
        std::unique(config.checkpoints_s.begin(), config.checkpoints_s.end()),
        config.checkpoints_s.end());
  }

  if (const auto seed = body.find("seed"); seed != body.end() && !seed->is_null()) {
    if (const auto v = check.integer(*seed, "/seed", 0, std::int64_t(max_json_integer)))
      config.seed = std::uint64_t(*v);
  }

  if (const auto interval = body.find("trace_interval_s");
      interval != body.end() && !interval->is_null()) {
    if (const auto v = check.number(*interval, "/trace_interval_s", 0, limits.max_duration_s)) {
      if (*v > 0 && *v < 0.1)
        check.add("/trace_interval_s", "must be 0 (no trace) or at least 0.1 (one control tick)");
      else
        config.trace_interval_s = *v;
    }
  }

  if (const auto speed = body.find("speed"); speed != body.end() && !speed->is_null()) {
    if (const auto v = check.number(*speed, "/speed", 0, limits.max_speed)) config.speed = *v;
  }

  if (const auto priority = body.find("priority");
      priority != body.end() && !priority->is_null()) {
    if (const auto v = check.integer(*priority, "/priority", -limits.max_priority,
                                     limits.max_priority))
      config.priority = int(*v);
  }

  if (const auto params = body.find("params"); params != body.end() && !params->is_null()) {
    if (!params->is_object()) {
      check.add("/params", "must be an object of overrides of the default parameters");
    } else {
      try {
        controller::params_with_overrides(*params);
        config.params = *params;
      } catch (const ValidationError& e) {
        for (const auto& p : e.problems()) check.add("/params" + p.path, p.message);
      }
    }
  }

  // Whole-experiment budgets, once the parts they need are valid.
  if (counts_ok && runs_ok) {
    const auto runs = std::int64_t(config.robot_counts.size()) * config.runs_per_count;
    if (runs > limits.max_runs)
      check.add("/runs_per_count", "the experiment would have " + std::to_string(runs) +
                                       " runs; at most " + std::to_string(limits.max_runs) +
                                       " are allowed");
    if (duration_ok) {
      const double robot_seconds = config.robot_seconds();
      if (robot_seconds > limits.max_robot_seconds)
        check.add("/duration_s", "the experiment would simulate " + format_number(robot_seconds) +
                                     " robot-seconds (robots x runs x duration_s); the "
                                     "per-experiment budget is " +
                                     format_number(limits.max_robot_seconds));
      if (config.trace_interval_s > 0) {
        const double rows = robot_seconds / config.trace_interval_s;
        if (rows > limits.max_trace_rows)
          check.add("/trace_interval_s", "the experiment would store " + format_number(rows) +
                                             " trace rows; at most " +
                                             format_number(limits.max_trace_rows) +
                                             " are allowed (use a longer interval)");
      }
    }
  }

  // What only the simulator knows (e.g. start places of the scenario), per robot count.
  if (problems.empty()) {
    sim::RunConfig run;
    run.scenario = custom_scenario ? custom_scenario : sim::find_builtin_scenario(config.scenario);
    run.duration_s = config.duration_s;
    run.checkpoints_s = config.checkpoints_s;
    run.trace_interval_s = config.trace_interval_s;
    run.speed = config.speed;
    if (!config.params.is_null()) run.params = controller::params_with_overrides(config.params);
    std::set<std::pair<std::string, std::string>> seen;
    for (std::size_t i = 0; i < config.robot_counts.size(); ++i) {
      run.robots = config.robot_counts[i];
      for (auto& problem : sim::validate(run)) {
        if (problem.path == "/robots") problem.path = "/robot_counts/" + std::to_string(i);
        if (seen.insert({problem.path, problem.message}).second)
          check.add(problem.path, problem.message);
      }
    }
  }

  if (!problems.empty()) throw ValidationError("experiment request", std::move(problems));
  return config;
}

json to_json(const ExperimentConfig& config) {
  json stored{{"name", config.name},
              {"scenario", config.scenario},
              {"robot_counts", config.robot_counts},
              {"runs_per_count", config.runs_per_count},
              {"duration_s", config.duration_s},
              {"checkpoints_s", config.checkpoints_s},
              {"seed", config.seed},
              {"trace_interval_s", config.trace_interval_s},
              {"speed", config.speed},
              {"priority", config.priority}};
  // No overrides: no "params" (the document has it an object when present).
  if (!config.params.is_null()) stored["params"] = config.params;
  return stored;
}

ExperimentConfig config_from_json(const json& stored) {
  ExperimentConfig config;
  config.name = stored.value("name", config.name);
  config.scenario = stored.at("scenario").get<std::string>();
  config.robot_counts = stored.at("robot_counts").get<std::vector<int>>();
  config.runs_per_count = stored.at("runs_per_count").get<int>();
  config.duration_s = stored.at("duration_s").get<double>();
  config.checkpoints_s = stored.at("checkpoints_s").get<std::vector<double>>();
  config.seed = stored.value("seed", std::uint64_t{1});
  config.trace_interval_s = stored.value("trace_interval_s", 0.0);
  config.speed = stored.value("speed", 0.0);
  config.priority = stored.value("priority", 0);
  config.params = stored.contains("params") ? stored.at("params") : json(nullptr);
  return config;
}

std::vector<store::NewRun> expand_runs(const ExperimentConfig& config) {
  std::vector<store::NewRun> runs;
  runs.reserve(config.run_count());
  for (int robots : config.robot_counts)
    for (int repetition = 0; repetition < config.runs_per_count; ++repetition)
      runs.push_back(
          {robots, repetition,
           sim::run_seed(config.seed, std::uint32_t(robots), std::uint32_t(repetition))});
  return runs;
}

}  // namespace endoswarm::service
