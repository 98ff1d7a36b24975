// The live hub in the worker's run executor and its look-ups through the views.
#include "service/live_run.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "service/views.hpp"

namespace endoswarm::service {

RunExecutor live_simulation_executor(std::shared_ptr<LiveHub> hub) {
  // The observer is created when the run starts (its world comes first).
  auto simulate = simulation_executor([hub](const store::RunRow& run) {
    return std::shared_ptr<sim::RunObserver>(hub->run_started(run.id, run.experiment_id));
  });
  return
      [hub, simulate = std::move(simulate)](const store::ClaimedRun& claimed, RunControl& control) {
        ExecutedRun executed = simulate(claimed, control);
        // What the worker records: the outcome, or back in the queue.
        const char* const outcome = control.requeue.load()
                                        ? to_string(store::RunStatus::queued)
                                        : to_string(store::run_status(executed.status));
        // Announced once the results are committed, with the run as GET
        // /api/runs/{id} gives it then: a viewer told "finished" can fetch the
        // stored run, world and trace at once.
        executed.after_recorded = [hub, run_id = claimed.run.id,
                                   experiment_id = claimed.run.experiment_id, outcome] {
          std::optional<nlohmann::json> state;
          try {
            state = hub->find_run(run_id);
          } catch (const std::exception& e) {
            spdlog::warn("event=live_final_state_unread run={} error=\"{}\"", run_id, e.what());
          }
          if (!state) state = nlohmann::json{{"id", run_id}, {"experiment_id", experiment_id}};
          // A row that does not say the outcome was not recorded (the store
          // refused it; the worker pool retries): the outcome, as it will be.
          const char* const running = to_string(store::RunStatus::running);
          if (state->value("status", running) == running) (*state)["status"] = outcome;
          hub->run_finished(run_id, experiment_id, std::move(*state));
        };
        return executed;
      };
}

void connect_hub_to_views(LiveHub& hub, store::Store& store, const WorkerPool& workers) {
  hub.set_lookups(
      [&store, &workers](std::int64_t run_id) { return run_view(store, workers, run_id); },
      [&store, &workers](std::int64_t experiment_id) {
        return experiment_view(store, workers, experiment_id);
      });
}

}  // namespace endoswarm::service
