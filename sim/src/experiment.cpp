// ExperimentSpec: read and validated in one pass (JsonReader, every problem at
// once), expanded into its runs, and turned into each run's RunConfig.
#include "endoswarm/sim/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "endoswarm/controller/params.hpp"
#include "endoswarm/core/json_depth.hpp"
#include "endoswarm/core/json_reader.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/seeds.hpp"

namespace endoswarm::sim {
namespace {

using nlohmann::json;

// Largest integer a JSON number keeps exactly in every client (2^53).
constexpr std::int64_t max_json_integer = 9007199254740992LL;

std::string format_number(double value) {
  return json(value).dump();
}

struct Read {
  ExperimentSpec spec;
  std::vector<Problem> problems;
};

// Reads `body` held to `limits`; the spec is normalised (sorted, without
// repeats) and resolved when there are no problems. `scenario` replaces the
// built-in one and `params` the parameters made from the body's overrides.
Read read_experiment(const json& body, const Limits& limits,
                     std::shared_ptr<const Scenario> custom_scenario,
                     std::shared_ptr<const controller::Params> params_model = nullptr) {
  Read out;
  JsonReader r;
  ExperimentSpec& spec = out.spec;
  if (!body.is_object()) {
    r.fail("", "the request body must be a JSON object");
    out.problems = std::move(r.problems);
    return out;
  }
  // Stored experiments are dumped and params merged, both recursively.
  if (nested_deeper_than(body, max_json_depth)) {
    r.fail("", "the request body is nested more than " + std::to_string(max_json_depth) +
                   " levels deep");
    out.problems = std::move(r.problems);
    return out;
  }
  r.object(body, "",
           {"name", "scenario", "robot_counts", "runs_per_count", "duration_s", "checkpoints_s",
            "seed", "trace_interval_s", "speed", "params", "priority"},
           {"scenario", "robot_counts", "runs_per_count", "duration_s", "checkpoints_s"});

  if (const auto name = body.find("name"); name != body.end() && !name->is_null()) {
    if (const auto text = r.string(body, "", "name")) {
      if (text->size() > limits.max_name_chars)
        r.fail("/name", "must be at most " + std::to_string(limits.max_name_chars) + " characters");
      else if (!text->empty())
        spec.name = *text;
    }
  }

  if (const auto name = r.string(body, "", "scenario")) {
    spec.scenario = *name;
    if (custom_scenario) {
      if (spec.scenario != scenario_name(*custom_scenario))
        r.fail("/scenario", "must be '" + scenario_name(*custom_scenario) +
                                "', the name of the scenario document");
    } else if (!find_builtin_scenario(spec.scenario)) {
      std::string known;
      for (const auto& n : builtin_scenario_names()) {
        if (!known.empty()) known += ", ";
        known += n;
      }
      r.fail("/scenario", "unknown scenario '" + spec.scenario + "' (known: " + known + ")");
    }
  }

  bool counts_ok = false;
  if (const auto counts = body.find("robot_counts"); counts == body.end()) {
    // required: reported by object()
  } else if (!counts->is_array() || counts->empty()) {
    r.fail("/robot_counts", "must be a non-empty array of robot counts");
  } else if (counts->size() > std::size_t(limits.max_robots)) {
    r.fail("/robot_counts", "must list at most " + std::to_string(limits.max_robots) + " counts");
  } else {
    counts_ok = true;
    for (std::size_t i = 0; i < counts->size(); ++i) {
      const auto v =
          r.integer_value((*counts)[i], "/robot_counts/" + std::to_string(i), 1, limits.max_robots);
      if (v)
        spec.robot_counts.push_back(int(*v));
      else
        counts_ok = false;
    }
    std::sort(spec.robot_counts.begin(), spec.robot_counts.end());
    if (std::adjacent_find(spec.robot_counts.begin(), spec.robot_counts.end()) !=
        spec.robot_counts.end()) {
      r.fail("/robot_counts", "must not repeat a robot count");
      counts_ok = false;
    }
  }

  bool runs_ok = false;
  if (const auto v = r.integer(body, "", "runs_per_count", 1, limits.max_runs_per_count)) {
    spec.runs_per_count = int(*v);
    runs_ok = true;
  }

  bool duration_ok = false;
  if (const auto v =
          r.number(body, "", "duration_s", limits.min_duration_s, limits.max_duration_s)) {
    spec.duration_s = *v;
    duration_ok = true;
  }

  if (const auto checkpoints = body.find("checkpoints_s"); checkpoints == body.end()) {
    // required: reported by object()
  } else if (!checkpoints->is_array() || checkpoints->empty() ||
             checkpoints->size() > limits.max_checkpoints) {
    r.fail("/checkpoints_s", "must be an array of 1 to " + std::to_string(limits.max_checkpoints) +
                                 " times in seconds");
  } else {
    for (std::size_t i = 0; i < checkpoints->size(); ++i) {
      const std::string path = "/checkpoints_s/" + std::to_string(i);
      const auto& value = (*checkpoints)[i];
      if (!value.is_number() || !std::isfinite(value.get<double>())) {
        r.fail(path, "must be a number");
        continue;
      }
      const double t = value.get<double>();
      if (t <= 0)
        r.fail(path, "must be after the start (> 0 s)");
      else if (duration_ok && t > spec.duration_s)
        r.fail(path, "must be within the duration (" + format_number(spec.duration_s) + " s)");
      else
        spec.checkpoints_s.push_back(t);
    }
    std::sort(spec.checkpoints_s.begin(), spec.checkpoints_s.end());
    spec.checkpoints_s.erase(std::unique(spec.checkpoints_s.begin(), spec.checkpoints_s.end()),
                             spec.checkpoints_s.end());
  }

  if (const auto seed = body.find("seed"); seed != body.end() && !seed->is_null()) {
    if (const auto v = r.integer_value(*seed, "/seed", 0, max_json_integer))
      spec.seed = std::uint64_t(*v);
  }

  if (const auto interval = body.find("trace_interval_s");
      interval != body.end() && !interval->is_null()) {
    if (const auto v = r.number_value(*interval, "/trace_interval_s", 0, limits.max_duration_s)) {
      if (*v > 0 && *v < 0.1)
        r.fail("/trace_interval_s", "must be 0 (no trace) or at least 0.1 (one control tick)");
      else
        spec.trace_interval_s = *v;
    }
  }

  if (const auto speed = body.find("speed"); speed != body.end() && !speed->is_null()) {
    if (const auto v = r.number_value(*speed, "/speed", 0, limits.max_speed)) spec.speed = *v;
  }

  if (const auto priority = body.find("priority"); priority != body.end() && !priority->is_null()) {
    if (const auto v =
            r.integer_value(*priority, "/priority", -limits.max_priority, limits.max_priority))
      spec.priority = int(*v);
  }

  std::shared_ptr<const controller::Params> params = std::move(params_model);
  if (const auto overrides = body.find("params");
      overrides != body.end() && !overrides->is_null()) {
    if (!overrides->is_object()) {
      r.fail("/params", "must be an object of overrides of the default parameters");
    } else {
      try {
        const auto merged = controller::params_with_overrides(*overrides);
        if (!params) params = merged;
        spec.params = *overrides;
      } catch (const ValidationError& e) {
        for (const auto& p : e.problems()) r.fail("/params" + p.path, p.message);
      }
    }
  }

  // Whole-experiment budgets, once the parts they need are valid.
  if (counts_ok && runs_ok) {
    const auto runs = std::int64_t(spec.robot_counts.size()) * spec.runs_per_count;
    if (runs > limits.max_runs)
      r.fail("/runs_per_count", "the experiment would have " + std::to_string(runs) +
                                    " runs; at most " + std::to_string(limits.max_runs) +
                                    " are allowed");
    if (duration_ok) {
      const double robot_seconds = spec.robot_seconds();
      if (robot_seconds > limits.max_robot_seconds)
        r.fail("/duration_s", "the experiment would simulate " + format_number(robot_seconds) +
                                  " robot-seconds (robots x runs x duration_s); the "
                                  "per-experiment budget is " +
                                  format_number(limits.max_robot_seconds));
      if (spec.trace_interval_s > 0) {
        const double rows = robot_seconds / spec.trace_interval_s;
        if (rows > limits.max_trace_rows)
          r.fail("/trace_interval_s",
                 "the experiment would store " + format_number(rows) + " trace rows; at most " +
                     format_number(limits.max_trace_rows) + " are allowed (use a longer interval)");
      }
    }
  }

  // What only the simulator knows (e.g. start places of the scenario), per robot count.
  if (r.problems.empty()) {
    spec.scenario_model = custom_scenario ? custom_scenario : find_builtin_scenario(spec.scenario);
    spec.params_model = params;
    for (auto& problem : run_problems(spec))
      r.fail(std::move(problem.path), std::move(problem.message));
    if (!r.problems.empty()) {
      spec.scenario_model = nullptr;
      spec.params_model = nullptr;
    }
  }
  out.problems = std::move(r.problems);
  return out;
}

}  // namespace

std::vector<Problem> run_problems(const ExperimentSpec& spec, ControllerKind controller) {
  std::vector<Problem> problems;
  std::set<std::pair<std::string, std::string>> seen;
  for (std::size_t i = 0; i < spec.robot_counts.size(); ++i) {
    auto config = run_config(spec, {spec.robot_counts[i], 0, spec.seed});
    config.controller = controller;
    for (auto& problem : validate(config)) {
      if (problem.path == "/robots") problem.path = "/robot_counts/" + std::to_string(i);
      if (seen.insert({problem.path, problem.message}).second)
        problems.push_back(std::move(problem));
    }
  }
  return problems;
}

std::vector<Problem> validate(const ExperimentSpec& spec, const Limits& limits) {
  return read_experiment(to_json(spec), limits, spec.scenario_model, spec.params_model).problems;
}

ExperimentSpec from_json(const json& body, const Limits& limits,
                         std::shared_ptr<const Scenario> scenario) {
  auto result = read_experiment(body, limits, std::move(scenario));
  if (!result.problems.empty())
    throw ValidationError("experiment request", std::move(result.problems));
  return std::move(result.spec);
}

ExperimentSpec from_stored_json(const json& stored, std::shared_ptr<const Scenario> scenario) {
  ExperimentSpec spec;
  spec.name = stored.value("name", spec.name);
  spec.scenario = stored.at("scenario").get<std::string>();
  spec.robot_counts = stored.at("robot_counts").get<std::vector<int>>();
  spec.runs_per_count = stored.at("runs_per_count").get<int>();
  spec.duration_s = stored.at("duration_s").get<double>();
  spec.checkpoints_s = stored.at("checkpoints_s").get<std::vector<double>>();
  spec.seed = stored.value("seed", std::uint64_t{1});
  spec.trace_interval_s = stored.value("trace_interval_s", 0.0);
  spec.speed = stored.value("speed", 0.0);
  spec.priority = stored.value("priority", 0);
  spec.params = stored.contains("params") ? stored.at("params") : json(nullptr);
  spec.scenario_model = scenario ? std::move(scenario) : find_builtin_scenario(spec.scenario);
  if (!spec.params.is_null()) spec.params_model = controller::params_with_overrides(spec.params);
  return spec;
}

json to_json(const ExperimentSpec& spec) {
  json stored{{"name", spec.name},
              {"scenario", spec.scenario},
              {"robot_counts", spec.robot_counts},
              {"runs_per_count", spec.runs_per_count},
              {"duration_s", spec.duration_s},
              {"checkpoints_s", spec.checkpoints_s},
              {"seed", spec.seed},
              {"trace_interval_s", spec.trace_interval_s},
              {"speed", spec.speed},
              {"priority", spec.priority}};
  // No overrides: no "params" (the document has it an object when present).
  if (!spec.params.is_null()) stored["params"] = spec.params;
  return stored;
}

std::vector<RunKey> expand(const ExperimentSpec& spec) {
  std::vector<RunKey> runs;
  runs.reserve(spec.run_count());
  for (const int robots : spec.robot_counts)
    for (int repetition = 0; repetition < spec.runs_per_count; ++repetition)
      runs.push_back({robots, repetition,
                      run_seed(spec.seed, std::uint32_t(robots), std::uint32_t(repetition))});
  return runs;
}

RunConfig run_config(const ExperimentSpec& spec, const RunKey& key) {
  RunConfig config;
  config.scenario = spec.scenario_model;
  config.params = spec.params_model;
  config.robots = key.robots;
  config.seed = key.seed;
  config.duration_s = spec.duration_s;
  config.checkpoints_s = spec.checkpoints_s;
  config.trace_interval_s = spec.trace_interval_s;
  config.speed = spec.speed;
  return config;
}

}  // namespace endoswarm::sim
