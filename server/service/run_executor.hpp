// Executes a claimed run with the simulator and translates its result into
// store rows. The only place the service turns rows into sim types and back.
#pragma once

#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "endoswarm/sim/experiment.hpp"
#include "endoswarm/sim/run.hpp"
#include "service/worker_pool.hpp"

namespace endoswarm::service {

/// Gives a run's live observer (the WebSocket hub), or nullptr when nobody
/// watches. Called on the worker thread just before the run starts.
using ObserverFactory = std::function<std::shared_ptr<sim::RunObserver>(const store::RunRow&)>;

/// The experiments a worker pool has claimed runs of lately, each read back
/// from its stored canonical JSON once (sim::from_stored_json: the scenario
/// found, the parameter overrides merged and loaded), not again for each of its
/// runs. Keyed by the stored text itself, so a deleted experiment whose id is
/// given again is never mistaken for the new one. Holds `capacity` experiments
/// at the most (their JSON and resolved spec), the least recently used leaving
/// first. Thread-safe.
class StoredExperiments {
 public:
  static constexpr std::size_t capacity = 8;
  /// The resolved spec of `config_json`; throws what from_stored_json throws.
  std::shared_ptr<const sim::ExperimentSpec> resolve(const std::string& config_json);

 private:
  std::mutex mutex_;
  std::deque<std::pair<std::string, std::shared_ptr<const sim::ExperimentSpec>>> entries_;
};

/// The sim::RunConfig of a claimed run (what `endoswarm run` would be given),
/// its experiment resolved through `experiments` when given.
sim::RunConfig run_config(const store::ClaimedRun& claimed,
                          StoredExperiments* experiments = nullptr);

/// The store row of one trace row; `glands` activations and concentrations
/// are kept (the run's gland count).
store::TraceRowData trace_row_data(const sim::TraceRow& row, std::size_t glands);

/// Store rows of a finished run.
ExecutedRun executed_run(const sim::RunResult& result, std::optional<std::string> world_json);

/// A RunExecutor that simulates; `observers` may be empty.
RunExecutor simulation_executor(ObserverFactory observers = {});

}  // namespace endoswarm::service
