// Executes a claimed run with the simulator and translates its result into
// store rows. The only place the service turns rows into sim types and back.
#pragma once

#include <functional>
#include <memory>

#include "endoswarm/sim/run.hpp"
#include "service/worker_pool.hpp"

namespace endoswarm::service {

/// Gives a run's live observer (the WebSocket hub), or nullptr when nobody
/// watches. Called on the worker thread just before the run starts.
using ObserverFactory = std::function<std::shared_ptr<sim::RunObserver>(const store::RunRow&)>;

/// The sim::RunConfig of a claimed run (what `endoswarm run` would be given).
sim::RunConfig run_config(const store::ClaimedRun& claimed);

/// The store row of one trace row; `glands` activations and concentrations
/// are kept (the run's gland count).
store::TraceRowData trace_row_data(const sim::TraceRow& row, std::size_t glands);

/// Store rows of a finished run.
ExecutedRun executed_run(const sim::RunResult& result, std::optional<std::string> world_json);

/// A RunExecutor that simulates; `observers` may be empty.
RunExecutor simulation_executor(ObserverFactory observers = {});

}  // namespace endoswarm::service
