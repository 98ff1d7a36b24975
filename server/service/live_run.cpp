// The live hub in the worker's run executor and its look-ups through the API.
#include "service/live_run.hpp"

#include <nlohmann/json.hpp>
#include <string>
#include <utility>

namespace endoswarm::service {
namespace {

// A stored resource as the API renders it, or nullopt when it answers otherwise.
std::optional<nlohmann::json> get_json(Api& api, const std::string& target) {
  Request request{http::verb::get, target, 11};
  request.set(http::field::host, "localhost");
  const Response response = api.handle(request);
  if (response.result() != http::status::ok) return std::nullopt;
  auto body = nlohmann::json::parse(response.body(), nullptr, false);
  if (body.is_discarded()) return std::nullopt;
  return body;
}

}  // namespace

RunExecutor live_simulation_executor(std::shared_ptr<LiveHub> hub) {
  // The observer is created when the run starts (its world comes first).
  auto simulate = simulation_executor([hub](const store::RunRow& run) {
    return std::shared_ptr<sim::RunObserver>(hub->run_started(run.id, run.experiment_id));
  });
  return
      [hub, simulate = std::move(simulate)](const store::ClaimedRun& claimed, RunControl& control) {
        ExecutedRun executed = simulate(claimed, control);
        const auto& run = claimed.run;
        nlohmann::json final_state = {
            {"id", run.id},
            {"experiment_id", run.experiment_id},
            {"robots", run.robots},
            {"repetition", run.repetition},
            {"seed", run.seed},
            {"status", to_string(store::run_status(executed.status))},
            {"error",
             executed.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(executed.error)}};
        if (control.requeue.load()) final_state["status"] = to_string(store::RunStatus::queued);
        if (!executed.output.result_json.empty()) {
          auto result = nlohmann::json::parse(executed.output.result_json, nullptr, false);
          if (!result.is_discarded()) final_state["result"] = std::move(result);
        }
        // Announced once the results are committed: a viewer told "finished"
        // can fetch the stored run, world and trace at once.
        executed.after_recorded = [hub, run_id = run.id, experiment_id = run.experiment_id,
                                   final_state = std::move(final_state)]() mutable {
          hub->run_finished(run_id, experiment_id, std::move(final_state));
        };
        return executed;
      };
}

void connect_hub_to_api(LiveHub& hub, Api& api) {
  hub.set_lookups(
      [&api](std::int64_t run_id) { return get_json(api, "/api/runs/" + std::to_string(run_id)); },
      [&api](std::int64_t experiment_id) {
        return get_json(api, "/api/experiments/" + std::to_string(experiment_id));
      });
}

}  // namespace endoswarm::service
