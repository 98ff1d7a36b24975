// One experiment, whatever asks for it: the body of POST /api/experiments, an
// import's "experiment", `endoswarm plan`, `endoswarm sweep` and the worker
// that runs a stored experiment's runs all hold an ExperimentSpec. It is read
// and validated once, at the edge (from_json, every problem at once with its
// JSON pointer, against one Limits), expanded into its runs once (expand:
// robot counts outer, repetitions inner, seeds from run_seed) and turned into
// a run's configuration once (run_config). to_json is the canonical JSON a
// stored experiment keeps and the API echoes.
//
// The limits are documented in docs/reliability.md ("Limits").
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/core/problems.hpp"
#include "endoswarm/sim/run.hpp"

namespace endoswarm::controller {
struct Params;
}

namespace endoswarm::sim {

struct Scenario;

/// What one experiment may ask for. The defaults are what an experiment may
/// be anywhere (a plan, an import, a sweep); request_limits is what one
/// POST /api/experiments may ask for.
struct Limits {
  int max_robots = 1000;
  int max_runs_per_count = 100000;
  double min_duration_s = 1.0;
  double max_duration_s = 86400.0;
  /// robot counts x runs_per_count.
  std::int64_t max_runs = 1'000'000;
  /// robots x runs x duration_s summed over the experiment.
  double max_robot_seconds = 1e9;
  /// `priority` from -max_priority to max_priority.
  int max_priority = 1000;
  /// Trace rows (robots x samples) summed over every run of the experiment.
  double max_trace_rows = 5e7;
  double max_speed = 1000.0;
  std::size_t max_checkpoints = 1000;
  std::size_t max_name_chars = 200;
};

/// The tighter bound of one request to a server (POST /api/experiments):
/// 1000 runs per count, 10,000 runs, and a per-experiment budget of 1e8
/// robot-seconds (serve --experiment-budget-robot-s replaces that one). It
/// refuses a week's queue in one request (world1 with 8 robots x 1000 runs x
/// 86 400 s is 6.9e8) and takes 1000 robots for a day (8.64e7).
inline constexpr Limits request_limits = {
    .max_runs_per_count = 1000, .max_runs = 10000, .max_robot_seconds = 1e8};

struct ExperimentSpec {
  std::string name = "experiment";
  /// The scenario's name: a built-in one, or the name of `scenario_model`'s document.
  std::string scenario;
  /// Sorted, without repeats.
  std::vector<int> robot_counts;
  int runs_per_count = 1;
  double duration_s = 0;
  /// Sorted, without repeats, each in (0, duration_s].
  std::vector<double> checkpoints_s;
  std::uint64_t seed = 1;
  /// Seconds between trace samples; 0 records none.
  double trace_interval_s = 0;
  /// 0 = as fast as possible; else simulated seconds per wall second.
  double speed = 0;
  /// Overrides of the controller's default.json (RFC 7386 merge patch); null when none.
  nlohmann::json params = nullptr;
  /// Experiments of higher priority are run first; equal ones take turns. Default 0.
  int priority = 0;

  /// What the runs use, resolved from `scenario` and `params` (not part of
  /// the JSON): the scenario (a built-in one unless given) and the full
  /// parameters (null: the defaults).
  std::shared_ptr<const Scenario> scenario_model;
  std::shared_ptr<const controller::Params> params_model;

  std::size_t run_count() const { return robot_counts.size() * std::size_t(runs_per_count); }
  /// robots x runs x duration_s, summed over the runs: the work a budget counts.
  double robot_seconds() const {
    double robots = 0;
    for (int n : robot_counts) robots += n;
    return robots * runs_per_count * duration_s;
  }
};

/// One run of an experiment.
struct RunKey {
  int robots = 1;
  int repetition = 0;
  std::uint64_t seed = 0;
  friend bool operator==(const RunKey&, const RunKey&) = default;
};

/// Every problem with `spec` held to `limits` (empty when valid), each at the
/// JSON pointer of its field in to_json(spec). A robot count the scenario
/// cannot take (sim::validate) is named by its index in sorted robot_counts.
/// Needs spec.scenario_model (or a built-in `scenario`).
std::vector<Problem> validate(const ExperimentSpec& spec, const Limits& limits = {});

/// What the simulator refuses of the runs of `spec` (sim::validate of each
/// robot count's run configuration with `controller`), a robot count's problem
/// at "/robot_counts/I", each problem once. Needs spec.scenario_model.
std::vector<Problem> run_problems(const ExperimentSpec& spec,
                                  ControllerKind controller = ControllerKind::neural_endocrine);

/// Reads and validates an experiment (the body of POST /api/experiments):
/// throws ValidationError("experiment request", every problem). The result is
/// normalised (sorted, without repeats, defaults filled in) and resolved.
/// `scenario`, when given, is the experiment's scenario in place of a built-in
/// one (an import of a plan made from a scenario file); "scenario" must then
/// be its name.
ExperimentSpec from_json(const nlohmann::json& body, const Limits& limits = {},
                         std::shared_ptr<const Scenario> scenario = nullptr);

/// Reads back what to_json stored, without validating it again (it was
/// validated before it was stored); resolves a built-in scenario by name
/// (`scenario`, when given, instead; scenario_model stays null for a name
/// that is not built in) and the parameters.
ExperimentSpec from_stored_json(const nlohmann::json& stored,
                                std::shared_ptr<const Scenario> scenario = nullptr);

/// The canonical JSON: what is stored and echoed by the API.
nlohmann::json to_json(const ExperimentSpec& spec);

/// One run per (robot count, repetition), robot counts outer and repetitions
/// inner, seeded with run_seed(spec.seed, robots, repetition).
std::vector<RunKey> expand(const ExperimentSpec& spec);

/// The configuration of the run `key` of `spec`.
RunConfig run_config(const ExperimentSpec& spec, const RunKey& key);

}  // namespace endoswarm::sim
