// An experiment request (POST /api/experiments) validated at the edge: every
// problem is reported at once with its JSON pointer, then the experiment is
// expanded into one run per (robot count, repetition) with its own seed.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "endoswarm/core/problems.hpp"
#include "store/rows.hpp"

namespace endoswarm::sim {
struct Scenario;
}

namespace endoswarm::service {

/// Limits on what one experiment may ask for.
struct ExperimentLimits {
  int max_robots = 1000;
  int max_runs_per_count = 1000;
  double min_duration_s = 1.0;
  double max_duration_s = 86400.0;
  int max_runs = 10000;
  /// The per-experiment budget: robots x runs x duration_s summed over the
  /// experiment. A served experiment has the server's (ApiOptions::limits,
  /// 1e8 by default); plans and imports this one.
  double max_robot_seconds = 1e9;
  /// `priority` from -max_priority to max_priority.
  int max_priority = 1000;
  /// Trace rows (robots x samples) summed over every run of the experiment.
  double max_trace_rows = 5e7;
  double max_speed = 1000.0;
};

struct ExperimentConfig {
  std::string name = "experiment";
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
  /// Experiments of higher priority are run first; equal ones take turns
  /// (round-robin, one run each). Default 0.
  int priority = 0;

  std::size_t run_count() const { return robot_counts.size() * std::size_t(runs_per_count); }
  /// robots x runs x duration_s, summed over the runs: the work a budget counts.
  double robot_seconds() const {
    double robots = 0;
    for (int n : robot_counts) robots += n;
    return robots * runs_per_count * duration_s;
  }
};

/// Validates a request body; throws ValidationError naming every invalid field.
/// `scenario`, when given, is the experiment's scenario in place of a built-in
/// one (an import of a plan made from a scenario file); the body's "scenario"
/// must then be its name.
ExperimentConfig parse_experiment_request(const nlohmann::json& body,
                                          const ExperimentLimits& limits = {},
                                          std::shared_ptr<const sim::Scenario> scenario = nullptr);

/// The normalised configuration as stored (and echoed by the API).
nlohmann::json to_json(const ExperimentConfig& config);
/// Reads a stored configuration back (no validation: it was validated before storing).
ExperimentConfig config_from_json(const nlohmann::json& stored);

/// One run per (robot count, repetition), seeded with sim::run_seed.
std::vector<store::NewRun> expand_runs(const ExperimentConfig& config);

}  // namespace endoswarm::service
