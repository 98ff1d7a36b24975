#include "service/views.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <utility>
#include <vector>

#include "endoswarm/sim/stats.hpp"

namespace endoswarm::service {
namespace {

using nlohmann::json;

// Unix seconds as ISO 8601 UTC with milliseconds ("2024-05-01T12:00:00.250Z").
std::string iso_time(double unix_s) {
  const auto seconds = static_cast<std::time_t>(std::floor(unix_s));
  const int millis = static_cast<int>((unix_s - std::floor(unix_s)) * 1000.0);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const auto n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof text - n, ".%03dZ", std::min(millis, 999));
  return text;
}

json optional_time(const std::optional<double>& unix_s) {
  return unix_s ? json(iso_time(*unix_s)) : json(nullptr);
}

json optional_number(const std::optional<double>& value) {
  return value ? json(*value) : json(nullptr);
}

// The stored configuration as the API shows it: the text as stored (to_json
// wrote it, so it is JSON), except that a row stored before "params" was left
// out when empty has its "params": null removed. No parse on the common path.
std::string config_text(const std::string& stored) {
  if (stored.find("\"params\":null") == std::string::npos) return stored;
  json config = json::parse(stored);
  if (const auto it = config.find("params"); it != config.end() && it->is_null()) config.erase(it);
  return config.dump();
}

// `object` (a JSON object's text) with "config": `config` as its first member.
std::string with_config(std::string object, const std::string& config) {
  object.insert(1, "\"config\":" + config + (object.size() > 2 ? "," : ""));
  return object;
}

// An experiment's document without its "config".
json experiment_body(store::Store& store, const WorkerPool& workers,
                     const store::ExperimentRow& row, bool with_statistics) {
  const int done = row.runs_succeeded + row.runs_failed + row.runs_cancelled;
  const double running = row.runs_running > 0 ? workers.running_progress(row.id) : 0.0;
  const double fraction =
      row.runs_total > 0 ? std::min(1.0, (done + running) / row.runs_total) : 1.0;
  json eta = nullptr;
  if (is_terminal(row.status)) {
    eta = 0.0;
  } else if (row.mean_run_wall_s) {
    const double remaining_runs = row.runs_queued + row.runs_running - running;
    eta = remaining_runs * *row.mean_run_wall_s / std::max(1, workers.size());
  }
  const std::string self = "/api/experiments/" + std::to_string(row.id);
  json body = {
      {"id", row.id},
      {"name", row.name},
      {"status", to_string(row.status)},
      {"cancel_requested", row.cancel_requested},
      {"created_at", iso_time(row.created_at)},
      {"started_at", optional_time(row.started_at)},
      {"finished_at", optional_time(row.finished_at)},
      {"progress",
       {{"runs_total", row.runs_total},
        {"runs_done", done},
        {"runs_queued", row.runs_queued},
        {"runs_running", row.runs_running},
        {"runs_succeeded", row.runs_succeeded},
        {"runs_failed", row.runs_failed},
        {"runs_cancelled", row.runs_cancelled},
        {"fraction", fraction},
        {"eta_s", eta}}},
      {"links",
       {{"self", self},
        {"runs", self + "/runs"},
        {"results_csv", self + "/results.csv"},
        {"cancel", self + "/cancel"}}},
  };
  if (with_statistics) {
    // Boxplots per robot count x checkpoint, over the succeeded runs.
    std::map<std::pair<int, double>, std::pair<std::vector<double>, std::vector<double>>> groups;
    for (const auto& row_checkpoint : store.experiment_checkpoints(row.id)) {
      auto& [total, per_robot] = groups[{row_checkpoint.robots, row_checkpoint.checkpoint.t_s}];
      total.push_back(row_checkpoint.checkpoint.collected);
      per_robot.push_back(double(row_checkpoint.checkpoint.collected) / row_checkpoint.robots);
    }
    auto& statistics = body["statistics"] = json::array();
    for (const auto& [key, samples] : groups)
      statistics.push_back({{"robots", key.first},
                            {"t_s", key.second},
                            {"collected", sim::to_json(sim::box_stats(samples.first))},
                            {"collected_per_robot", sim::to_json(sim::box_stats(samples.second))}});
  }
  return body;
}

}  // namespace

json run_summary_view(const store::RunRow& run, const WorkerPool& workers) {
  double progress = run.progress;
  if (run.status == store::RunStatus::running) progress = workers.progress(run.id).value_or(0.0);
  const std::string self = "/api/runs/" + std::to_string(run.id);
  return json{
      {"id", run.id},
      {"experiment_id", run.experiment_id},
      {"status", to_string(run.status)},
      {"progress", progress},
      {"robots", run.robots},
      {"repetition", run.repetition},
      {"seed", run.seed},
      {"attempts", run.attempts},
      {"timings",
       {{"queued_at", iso_time(run.queued_at)},
        {"started_at", optional_time(run.started_at)},
        {"finished_at", optional_time(run.finished_at)},
        {"wall_s", optional_number(run.wall_s)},
        {"simulated_s", optional_number(run.simulated_s)}}},
      {"error", run.error ? json(*run.error) : json(nullptr)},
      {"links",
       {{"self", self},
        {"events", self + "/events"},
        {"trace", self + "/trace"},
        {"experiment", "/api/experiments/" + std::to_string(run.experiment_id)}}},
  };
}

std::optional<json> run_view(store::Store& store, const WorkerPool& workers, std::int64_t run_id) {
  const auto run = store.run(run_id);
  if (!run) return std::nullopt;
  json body = run_summary_view(*run, workers);
  json checkpoints = json::array();
  for (const auto& c : store.checkpoints(run_id))
    checkpoints.push_back(
        {{"t_s", c.t_s}, {"collected", c.collected}, {"per_robot", json::parse(c.per_robot_json)}});
  body["checkpoints"] = std::move(checkpoints);
  body["metrics"] = run->metrics_json ? json::parse(*run->metrics_json) : json(nullptr);
  body["gland_names"] = run->gland_names_json ? json::parse(*run->gland_names_json) : json::array();
  return body;
}

std::string experiment_view_text(store::Store& store, const WorkerPool& workers,
                                 const store::ExperimentRow& row, bool with_statistics) {
  return with_config(experiment_body(store, workers, row, with_statistics).dump(),
                     config_text(row.config_json));
}

std::optional<json> experiment_view(store::Store& store, const WorkerPool& workers,
                                    std::int64_t experiment_id) {
  const auto row = store.experiment(experiment_id);
  if (!row) return std::nullopt;
  json body = experiment_body(store, workers, *row, true);
  body["config"] = json::parse(config_text(row->config_json));
  return body;
}

}  // namespace endoswarm::service
