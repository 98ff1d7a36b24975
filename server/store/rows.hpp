// The rows the store reads and writes. Plain data: the store knows rows, not
// simulation types; the service translates between the two.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/run_status.hpp"

namespace endoswarm::store {

struct ExperimentRow {
  std::int64_t id = 0;
  std::string name;
  /// The validated request, as JSON text.
  std::string config_json;
  ExperimentStatus status = ExperimentStatus::queued;
  bool cancel_requested = false;
  int runs_total = 0;
  /// Unix seconds.
  double created_at = 0;
  std::optional<double> started_at, finished_at;
  // Counts of its runs by status, and the mean wall time of the succeeded ones.
  int runs_queued = 0, runs_running = 0, runs_succeeded = 0, runs_failed = 0, runs_cancelled = 0;
  std::optional<double> mean_run_wall_s;
};

/// What a list page needs first: an experiment's id and status.
struct ExperimentHead {
  std::int64_t id = 0;
  ExperimentStatus status = ExperimentStatus::queued;
};

/// One run to create with its experiment.
struct NewRun {
  int robots = 1;
  int repetition = 0;
  std::uint64_t seed = 0;
};

struct RunRow {
  std::int64_t id = 0;
  std::int64_t experiment_id = 0;
  int robots = 0;
  int repetition = 0;
  std::uint64_t seed = 0;
  RunStatus status = RunStatus::queued;
  double progress = 0;
  int attempts = 0;
  double queued_at = 0;
  std::optional<double> started_at, finished_at, wall_s, simulated_s;
  std::optional<std::string> error, metrics_json, result_json, gland_names_json;
};

/// A run a worker has claimed, with the configuration of its experiment.
struct ClaimedRun {
  RunRow run;
  std::string experiment_config_json;
};

struct CheckpointRow {
  double t_s = 0;
  int collected = 0;
  /// JSON array of per-robot counts.
  std::string per_robot_json;
};

/// A checkpoint together with the run it belongs to (experiment statistics, CSV).
struct ExperimentCheckpointRow {
  std::int64_t run_id = 0;
  int robots = 0;
  int repetition = 0;
  std::uint64_t seed = 0;
  CheckpointRow checkpoint;
};

struct EventRow {
  double t_s = 0;
  int robot = 0;
  std::string kind;
  bool success = true;
};

struct TraceRowData {
  double t_s = 0;
  int robot = 0;
  double x_m = 0, y_m = 0, theta_rad = 0, speed_mps = 0, battery = 0;
  bool carrying = false;
  /// Beacon lit; stopped by a crash (disabled or stalled).
  bool beacon = false, crashed = false;
  std::string behaviour;
  std::vector<double> activation, concentration;
  bool operator==(const TraceRowData&) const = default;
};

/// Filters of a trace read; unset means no bound.
struct TraceQuery {
  std::optional<int> robot;
  std::optional<double> from_s, to_s;
};

/// Where a page of an experiment's checkpoints starts: after this run key and
/// time (GET /api/experiments/{id}/results.csv reads them page by page).
struct ExperimentCheckpointCursor {
  int robots = 0;
  int repetition = 0;
  double t_s = 0;
};

/// Everything a succeeded run produced, committed with its status.
struct RunOutput {
  std::vector<CheckpointRow> checkpoints;
  std::vector<EventRow> events;
  std::string metrics_json = "{}";
  std::string result_json = "{}";
  std::string gland_names_json = "[]";
  std::optional<std::string> world_json;
  double wall_s = 0;
  double simulated_s = 0;
};

struct QueueStats {
  int queued = 0;
  int running = 0;
};

}  // namespace endoswarm::store
